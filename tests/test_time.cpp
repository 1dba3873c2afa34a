// Time domain: discretization (ZOH, Tustin, residualization), sampled-data simulation and the
// disturbance generator of Sec. 4.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>

#include "analysis/freqresp.hpp"
#include "analysis/low_frequency_match.hpp"
#include "lti/discretize.hpp"
#include "lti/interconnect.hpp"
#include "sim/disturbance.hpp"
#include "sim/sampled_data.hpp"
#include "synthesis/dob.hpp"
#include "time_study.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using cd = std::complex<double>;

namespace {

using dobshape::test::kEps;

StateSpace first_order(double a, double b) {
    return StateSpace((MatrixXd(1, 1) << -a).finished(), (MatrixXd(1, 1) << b).finished(),
                      (MatrixXd(1, 1) << 1.0).finished(), MatrixXd::Zero(1, 1));
}

StateSpace second_order(double wn, double zeta) {
    MatrixXd A(2, 2), B(2, 1), C(1, 2);
    A << 0.0, 1.0, -wn * wn, -2.0 * zeta * wn;
    B << 0.0, wn * wn;
    C << 1.0, 0.0;
    return StateSpace(A, B, C, MatrixXd::Zero(1, 1));
}

/// Unit-step response of a discrete SISO model at samples 0..N-1.
std::vector<double> discrete_step(const StateSpace& G, Index N) {
    VectorXd x = VectorXd::Zero(G.nx());
    std::vector<double> y(static_cast<std::size_t>(N));
    for (Index k = 0; k < N; ++k) {
        y[static_cast<std::size_t>(k)] = (G.C * x)(0, 0) + G.D(0, 0);
        x = G.A * x + G.B.col(0);
    }
    return y;
}

}  // namespace

TEST_CASE("ZOH of a first-order system is the exact sampled solution", "[time][discretize]") {
    const double a = 300.0, b = 2.0, Ts = 1e-3;
    const StateSpace Gd = c2d_zoh(first_order(a, b), Ts);
    REQUIRE(Gd.Ts == Ts);
    // closed forms: e^{-a Ts} and (1 - e^{-a Ts}) b / a; Padé + squaring is accurate to a few eps
    CHECK(std::abs(Gd.A(0, 0) - std::exp(-a * Ts)) <= 16 * kEps);
    CHECK(std::abs(Gd.B(0, 0) - (1.0 - std::exp(-a * Ts)) * b / a) <= 16 * kEps * b / a);
    // a stiff pole (|a| Ts = 300, as the 1.2e7 rad/s pole of W_x1 at 40 kHz): e^{-300} and b/a
    const StateSpace Gs = c2d_zoh(first_order(1.2e7, 1.2e7), 1.0 / 40000.0);
    CHECK(std::abs(Gs.A(0, 0)) <= 1e-100);
    CHECK(std::abs(Gs.B(0, 0) - 1.0) <= 64 * kEps);
}

TEST_CASE("ZOH of a second-order system reproduces the analytic step response", "[time][discretize]") {
    const double wn = 510.5, zeta = 0.0035, Ts = 1.0 / 40000.0;  // the paper's plant shape
    const StateSpace Gd = c2d_zoh(second_order(wn, zeta), Ts);
    const Index N = 4000;  // 0.1 s: eight periods of the resonance
    const std::vector<double> y = discrete_step(Gd, N);
    const double wd = wn * std::sqrt(1.0 - zeta * zeta), phi = std::acos(zeta);
    double err = 0.0;
    for (Index k = 0; k < N; ++k) {
        const double t = static_cast<double>(k) * Ts;
        const double exact = 1.0 - std::exp(-zeta * wn * t) / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t + phi);
        err = std::max(err, std::abs(y[static_cast<std::size_t>(k)] - exact));
    }
    // rounding accumulates linearly over N steps of a lightly damped recursion: N * eps * 10
    CHECK(err <= 10.0 * static_cast<double>(N) * kEps);
}

TEST_CASE("Tustin matches its definition s = c (z - 1)/(z + 1), with and without prewarping", "[time][discretize]") {
    const double Ts = 1.0 / 40000.0;
    const auto& cs = paper::case_study();
    for (double wp : {0.0, 2.0 * M_PI * 5000.0}) {
        const StateSpace Gd = c2d_tustin(cs.Gx, Ts, wp);
        const double c = wp > 0.0 ? wp / std::tan(wp * Ts / 2.0) : 2.0 / Ts;
        for (cd s : {cd(0.0, 10.0), cd(-50.0, 510.0), cd(0.0, 3.0e4), cd(-1.0e3, 1.0e5)}) {
            const cd z = (c + s) / (c - s);
            const cd gc = evalfr(cs.Gx, s)(0, 0), gd = evalfr(Gd, z)(0, 0);
            // two O(n^3) solves of a balanced 2x2 model near a 0.35 %-damped resonance:
            // conditioning ~ 1/(2 zeta) ~ 150; 1e-12 relative leaves a wide margin
            CHECK(std::abs(gd - gc) <= 1e-12 * std::abs(gc));
        }
        if (wp > 0.0) {  // prewarping: exact at the chosen frequency
            const cd gc = evalfr(cs.Gx, cd(0.0, wp))(0, 0), gd = evalfr(Gd, std::polar(1.0, wp * Ts))(0, 0);
            CHECK(std::abs(gd - gc) <= 1e-12 * std::abs(gc));
        }
    }
    CHECK_THROWS_AS(c2d_tustin(cs.Gx, Ts, M_PI / Ts), InvalidArgument);
    CHECK_THROWS_AS(c2d_tustin(c2d_zoh(cs.Gx, Ts), Ts), InvalidArgument);
    CHECK_THROWS_AS(c2d_zoh(cs.Gx, -1.0), InvalidArgument);
    CHECK_THROWS_AS(c2d_zoh(cs.Gx, std::nan("")), InvalidArgument);
}

TEST_CASE("low-frequency match: ZOH within the half-sample delay, Tustin within its warping", "[time][discretize]") {
    const double Ts = 1.0 / 40000.0, wmax = 0.01 * M_PI / Ts;
    const auto& cs = paper::case_study();
    const FrequencyMatch z = low_frequency_match(cs.Gx, c2d_zoh(cs.Gx, Ts), wmax);
    // ZOH: the hold's half-sample delay |1 - e^{-j w Ts/2}| <= w Ts / 2 at w_max, plus a
    // second-order term of the same size: bound by w_max Ts
    CHECK(z.max_rel_error <= wmax * Ts);
    CHECK(z.max_rel_error > 0.1 * wmax * Ts);  // and the delay really is there
    const FrequencyMatch t = low_frequency_match(cs.Gx, c2d_tustin(cs.Gx, Ts), wmax);
    // Tustin: warping w -> (2/Ts) tan(w Ts/2), relative (w Ts)^2/12 times the log-slope of
    // G_x (<= 1/(2 zeta) ~ 143 near its resonance)
    CHECK(t.max_rel_error <= 143.0 * (wmax * Ts) * (wmax * Ts) / 12.0);
    CHECK_THROWS_AS(low_frequency_match(cs.Gx, c2d_zoh(cs.Gx, Ts), M_PI / Ts), InvalidArgument);
}

TEST_CASE("residualizing a fast mode keeps the DC gain and the slow part", "[time][discretize]") {
    // G = 1/(s+1) + 5e6/(s+1e7) (static gain 0.5 at low frequency for the fast path)
    const StateSpace G = parallel(first_order(1.0, 1.0), first_order(1e7, 5e6));
    const ResidualizationResult r = residualize_fast_modes(G, 1e5);
    REQUIRE(r.sys.nx() == 1);
    REQUIRE(r.removed_poles.size() == 1);
    CHECK(std::abs(r.removed_poles[0] - cd(-1e7, 0.0)) <= 1e-9 * 1e7);
    // DC gain exactly kept (up to rounding of a 2x2 solve)
    CHECK(std::abs(evalfr(r.sys, 0.0)(0, 0) - evalfr(G, 0.0)(0, 0)) <= 1e-12 * 1.5);
    // at w = 1e3 the error is the fast path's phase: |0.5 (1 - 1/(1 + j w/1e7))| ~ 0.5 w/1e7
    const cd s(0.0, 1e3);
    CHECK(std::abs(evalfr(r.sys, s)(0, 0) - evalfr(G, s)(0, 0)) <= 0.5 * 1e3 / 1e7 * 1.01);
    CHECK_THROWS_AS(residualize_fast_modes(parallel(first_order(1.0, 1.0), first_order(-1e7, 1.0)), 1e5), InvalidArgument);
}

TEST_CASE("sampled-data and continuous simulations of the same loop agree on a smooth input", "[time][sim]") {
    // plant 1/(s+10) under ZOH with a PI controller u = -(20 + 400/s)(y - r), 10 kHz
    const double Ts = 1e-4;
    const StateSpace P = first_order(10.0, 1.0);
    // controller [r; y] -> u, positive feedback: u = K (y - r), K = -(20 + 400/s)
    MatrixXd Bk(1, 2), Dk(1, 2);
    Bk << -1.0, 1.0;
    Dk << 20.0, -20.0;
    const StateSpace Kc((MatrixXd(1, 1) << 0.0).finished(), Bk, (MatrixXd(1, 1) << -400.0).finished(), Dk);
    const SampledDataLoop loop(P, c2d_tustin(Kc, Ts));
    const double wr = 2.0 * M_PI * 2.0;  // 2 Hz reference, far below the 10 kHz rate
    const ExogenousInputs w = [&](Index k, Eigen::Ref<VectorXd> r, Eigen::Ref<VectorXd> d) {
        const double t = static_cast<double>(k) * Ts;
        r(0) = std::sin(wr * t);
        d(0) = 0.2 * std::sin(3.0 * wr * t);
    };
    const Index N = 20000;
    const SimulationRecord sd = loop.simulate(N, w, 10);
    const SimulationRecord ct = simulate_continuous_loop(dob_closed_loop(P, Kc), 1, Ts, N, w, 10, 4);
    REQUIRE(sd.kept() == 2000);
    REQUIRE(ct.kept() == 2000);
    double err = 0.0;
    for (Index j = 0; j < sd.kept(); ++j) err = std::max(err, std::abs(sd.y(0, j) - ct.y(0, j)));
    // the sampled controller lags by about half a sample: error ~ |dy/dt| Ts/2 <= (1.2 * 3 wr) Ts
    CHECK(err <= 1.2 * 3.0 * wr * Ts);
    CHECK(err > 0.0);
    // closed-loop stability of the discrete loop
    const VectorXcd p = loop.closed_loop().poles();
    CHECK(p.cwiseAbs().maxCoeff() < 1.0);
    CHECK_THROWS_AS(loop.simulate(0, w), InvalidArgument);
    CHECK_THROWS_AS(SampledDataLoop(P, Kc), InvalidArgument);  // continuous controller
}

TEST_CASE("the paper's sampled-data loops at 40 kHz are stable", "[time][paper]") {
    using paper::LoopCase;
    for (LoopCase c : {LoopCase::NoDob, LoopCase::InnerLoop, LoopCase::Classical}) {
        const SampledDataLoop loop = paper::sampled_loop(c);
        CHECK(loop.sample_time() == 1.0 / paper::kSampleRateHz);
        const VectorXcd p = loop.closed_loop().poles();
        INFO(paper::to_string(c) << ": max |eig| = " << p.cwiseAbs().maxCoeff());
        CHECK(p.cwiseAbs().maxCoeff() < 1.0);
    }
}

TEST_CASE("the disturbance generator is reproducible from its seed and scaled to its peak", "[time][disturbance]") {
    DisturbanceSpec spec;
    spec.duration_s = 0.5;  // short horizon: the test is about the mechanism
    spec.corner_hz = 20.0;
    spec.seed = 42;
    LowFrequencyDisturbance a(spec), b(spec);
    const std::vector<double> da = a.generate(), db = b.generate();
    REQUIRE(da.size() == 20000);
    CHECK(da == db);                 // same seed: bit-identical
    CHECK(a.generate() == da);       // generate() restarts from the seed
    double peak = 0.0;
    for (double v : da) peak = std::max(peak, std::abs(v));
    CHECK(std::abs(peak - 50e-9) <= 4 * kEps * 50e-9);  // one multiplication by the scale
    CHECK(da[0] == 0.0);             // starts from rest
    spec.seed = 43;
    LowFrequencyDisturbance c(spec);
    CHECK(c.generate() != da);
    spec.order = 9;
    CHECK_THROWS_AS(LowFrequencyDisturbance(spec), InvalidArgument);
    spec.order = 0;
    CHECK_THROWS_AS(LowFrequencyDisturbance(spec), InvalidArgument);
    spec.order = 1;
    spec.corner_hz = 30000.0;  // above Nyquist of 40 kHz
    CHECK_THROWS_AS(LowFrequencyDisturbance(spec), InvalidArgument);
}

TEST_CASE("disturbance low-pass of order 1..8: the Butterworth magnitude |F|^2 = 1/(1 + (w/wc)^(2n))", "[time]") {
    DisturbanceSpec spec;
    spec.corner_hz = 20.0;
    spec.duration_s = 0.01;  // the filter is what is tested, not the stream
    for (int n = 1; n <= 8; ++n) {
        spec.order = n;
        const LowFrequencyDisturbance d(spec);
        const StateSpace& F = d.filter();
        CHECK(F.nx() == n);
        const double wc = 2.0 * M_PI * spec.corner_hz;
        const std::vector<double> w = {0.0, 0.5 * wc, wc, 2.0 * wc};
        const auto R = freqresp(F, w);
        for (std::size_t i = 0; i < w.size(); ++i) {
            const double ref = 1.0 / std::sqrt(1.0 + std::pow(w[i] / wc, 2 * n));
            // ZOH at 40 kHz against the continuous closed form: a relative error of order
            // (w Ts)^2 ~ 1e-5 at 2 wc; 1e-4 leaves a factor 10
            CHECK(std::abs(std::abs(R[i](0, 0)) - ref) <= 1e-4 * ref);
        }
    }
}
