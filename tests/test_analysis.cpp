// Tests of src/analysis: frequency response (Hessenberg method) and the H∞ norm.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "analysis/freqresp.hpp"
#include "analysis/hinf_norm.hpp"
#include "linalg/dense.hpp"
#include "matchers.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using cd = std::complex<double>;
using cld = std::complex<long double>;

namespace {

using dobshape::test::kEps;
using dobshape::test::kInf;
using dobshape::test::kPi;

// The paper's plant G_x = k wn^2 / (s^2 + 2 zeta wn s + wn^2).
constexpr double kK = 7.708, kWn = 510.5, kZeta = 0.0035;

using dobshape::test::mat;

/// k/(s/a + 1) (first-order low pass with pole -a and DC gain k).
StateSpace lowpass(double a, double k) { return StateSpace(mat(1, 1, {-a}), mat(1, 1, {a}), mat(1, 1, {k}), mat(1, 1, {0.0})); }

/// k wn^2/(s^2 + 2 zeta wn s + wn^2) in the scaled form x1' = wn x2, x2' = -wn x1 - 2 zeta wn x2 + u,
/// y = k wn x1 (entries of size wn, not wn^2: how a section of a cascade is realized).
StateSpace resonance(double k, double wn, double zeta) {
    return StateSpace(mat(2, 2, {0.0, wn, -wn, -2.0 * zeta * wn}), mat(2, 1, {0.0, 1.0}), mat(1, 2, {k * wn, 0.0}),
                      mat(1, 1, {0.0}));
}

MatrixXd blkdiag(const MatrixXd& X, const MatrixXd& Y) {
    MatrixXd Z = MatrixXd::Zero(X.rows() + Y.rows(), X.cols() + Y.cols());
    Z.topLeftCorner(X.rows(), X.cols()) = X;
    Z.bottomRightCorner(Y.rows(), Y.cols()) = Y;
    return Z;
}

/// Parallel connection G1 + G2 (same inputs, outputs summed).
StateSpace parallel_ref(const StateSpace& s1, const StateSpace& s2) {
    MatrixXd B(s1.nx() + s2.nx(), s1.nu()), C(s1.ny(), s1.nx() + s2.nx());
    B << s1.B, s2.B;
    C << s1.C, s2.C;
    return StateSpace(blkdiag(s1.A, s2.A), B, C, s1.D + s2.D);
}

/// Block-diagonal append diag(G1, G2).
StateSpace append_ref(const StateSpace& s1, const StateSpace& s2) {
    return StateSpace(blkdiag(s1.A, s2.A), blkdiag(s1.B, s2.B), blkdiag(s1.C, s2.C), blkdiag(s1.D, s2.D));
}

/// Independent reference: sigma_max of C (sI - A)^{-1} B + D by a dense LU (no balancing,
/// no Hessenberg form).
double dense_sigma_max(const StateSpace& sys, double w) {
    cd s = sys.is_continuous() ? cd(0.0, w) : std::polar(1.0, w * sys.Ts);
    const Index n = sys.nx();
    MatrixXcd G = sys.D.cast<cd>();
    if (n > 0) {
        const MatrixXcd M = s * MatrixXcd::Identity(n, n) - sys.A.cast<cd>();
        G += sys.C.cast<cd>() * dense::PartialPivLU<MatrixXcd>(M).solve(sys.B.cast<cd>());
    }
    return dense::JacobiSVD<MatrixXcd>(G).singularValues()(0);
}

struct GridMax {
    double grid_max;  ///< largest value on the grid
    double refined;   ///< after golden-section refinement between the best point's neighbours
    std::vector<double> w, values;
};

/// Dense-grid maximum of sigma_max, refined by golden section on [w_{k-1}, w_{k+1}] around
/// the best grid point (independent of hinf_norm's own polishing).
GridMax grid_max(const StateSpace& sys, const std::vector<double>& w) {
    GridMax g;
    g.w = w;
    std::size_t best = 0;
    for (std::size_t k = 0; k < w.size(); ++k) {
        g.values.push_back(dense_sigma_max(sys, w[k]));
        if (g.values[k] > g.values[best]) best = k;
    }
    g.grid_max = g.values[best];
    double a = w[best == 0 ? 0 : best - 1], b = w[std::min(best + 1, w.size() - 1)];
    const double r = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - r * (b - a), x2 = a + r * (b - a);
    double f1 = dense_sigma_max(sys, x1), f2 = dense_sigma_max(sys, x2);
    for (int it = 0; it < 200 && b - a > 1e-9 * b; ++it) {
        if (f1 >= f2) {
            b = x2, x2 = x1, f2 = f1, x1 = b - r * (b - a), f1 = dense_sigma_max(sys, x1);
        } else {
            a = x1, x1 = x2, f1 = f2, x2 = a + r * (b - a), f2 = dense_sigma_max(sys, x2);
        }
    }
    g.refined = std::max({g.grid_max, f1, f2});
    return g;
}

/// A 2x2, 6-state model with three modes (3, 50 and 800 rad/s), mixed by a fixed random
/// orthogonal similarity so that A is dense (exercises the Hessenberg reduction).
StateSpace mimo_example(double d_scale) {
    MatrixXd A = MatrixXd::Zero(6, 6);
    const double wn[3] = {3.0, 50.0, 800.0}, z[3] = {0.05, 0.01, 0.2};
    for (int i = 0; i < 3; ++i) A.block(2 * i, 2 * i, 2, 2) = mat(2, 2, {0.0, wn[i], -wn[i], -2.0 * z[i] * wn[i]});
    std::mt19937 gen(12345);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    MatrixXd B(6, 2), C(2, 6), R(6, 6), D(2, 2);
    for (Index i = 0; i < B.size(); ++i) B.data()[i] = u(gen);
    for (Index i = 0; i < C.size(); ++i) C.data()[i] = u(gen) * 10.0;
    for (Index i = 0; i < R.size(); ++i) R.data()[i] = u(gen);
    for (Index i = 0; i < D.size(); ++i) D.data()[i] = u(gen) * d_scale;
    const MatrixXd Q = dense::householder_qr_q(R);
    return StateSpace(Q.transpose() * A * Q, Q.transpose() * B, C * Q, D);
}

}  // namespace

// ======================================================================================
// Frequency response
// ======================================================================================

TEST_CASE("logspace: end points exact, validation", "[analysis][freqresp]") {
    const auto w = logspace(-1.0, 7.0, 9);
    REQUIRE(w.size() == 9);
    CHECK(w.front() == 0.1);
    CHECK(w.back() == 1e7);
    for (std::size_t k = 0; k < w.size(); ++k)  // pow(10, integer) is within an ulp or two
        CHECK_THAT(w[k], Catch::Matchers::WithinRel(std::pow(10.0, static_cast<double>(k) - 1.0), 4 * kEps));
    CHECK_THROWS_AS(logspace(0.0, 1.0, 1), InvalidArgument);
    CHECK_THROWS_AS(logspace(std::nan(""), 1.0, 10), InvalidArgument);
    CHECK_THROWS_AS(logspace(0.0, kInf, 10), InvalidArgument);
    CHECK_THROWS_AS(logspace(0.0, 400.0, 10), InvalidArgument);
}

TEST_CASE("freqresp: first-order section against 1/(jw + a)", "[analysis][freqresp]") {
    const double a = 2.0;
    const StateSpace sys(mat(1, 1, {-a}), mat(1, 1, {1.0}), mat(1, 1, {1.0}), mat(1, 1, {0.0}));
    const auto w = logspace(-3.0, 5.0, 81);
    const auto G = freqresp(sys, w);
    REQUIRE(G.size() == w.size());
    for (std::size_t k = 0; k < w.size(); ++k) {
        const cd exact = 1.0 / cd(a, w[k]);
        // well conditioned (|jw + a| >= a): a few rounding errors in the solve and product.
        CHECK(std::abs(G[k](0, 0) - exact) <= 8 * kEps * std::abs(exact));
    }
}

TEST_CASE("freqresp: lightly damped second-order section against closed form", "[analysis][freqresp]") {
    const StateSpace sys = resonance(kK, kWn, kZeta);
    std::vector<double> w = logspace(0.0, 5.0, 200);
    w.push_back(kWn);                                               // on the natural frequency
    w.push_back(kWn * std::sqrt(1.0 - 2.0 * kZeta * kZeta));        // on the peak
    for (int i = -5; i <= 5; ++i) w.push_back(kWn * (1.0 + 1e-4 * i));  // across the resonance
    const FrequencyResponse fr(sys);
    const auto G = fr(w);
    for (std::size_t k = 0; k < w.size(); ++k) {
        const long double wl = w[k], wnl = kWn;
        const cld den(wnl * wnl - wl * wl, 2.0L * kZeta * wnl * wl);
        const cld exact = static_cast<long double>(kK) * wnl * wnl / den;
        const cd ex(static_cast<double>(exact.real()), static_cast<double>(exact.imag()));
        // Condition number of G at w: (wn^2 + w^2 + 2 zeta wn w) / |den|, about 1/(2 zeta) = 143
        // at the resonance. A backward-stable solve gives a relative error of a small multiple
        // of eps times that; 16 eps covers the 2x2 solve, the product and the balancing.
        const double cond = static_cast<double>((wnl * wnl + wl * wl + 2.0L * kZeta * wnl * wl) / std::abs(den));
        CHECK(std::abs(G[k](0, 0) - ex) <= 16 * kEps * cond * std::abs(ex));
        CHECK(G[k](0, 0) == fr.at(w[k])(0, 0));  // the vector and the single-point paths agree exactly
    }
}

TEST_CASE("freqresp: stiff block-diagonal model against closed form per channel", "[analysis][freqresp]") {
    // Poles at 0.1 and 1.2e7 rad/s together with the lightly damped resonance.
    const StateSpace sys = append_ref(append_ref(lowpass(0.1, 100.0), lowpass(1.2e7, 3.0)), resonance(kK, kWn, kZeta));
    const auto w = logspace(-3.0, 9.0, 121);
    const auto G = freqresp(sys, w);
    for (std::size_t k = 0; k < w.size(); ++k) {
        const cd g1 = 100.0 / (cd(0.0, w[k]) / 0.1 + 1.0);
        const cd g2 = 3.0 / (cd(0.0, w[k]) / 1.2e7 + 1.0);
        const cd g3 = kK * kWn * kWn / cd(kWn * kWn - w[k] * w[k], 2.0 * kZeta * kWn * w[k]);
        // The stiff range must not cost accuracy: each channel to a few eps times its own
        // conditioning (<= 150 for the resonance, ~1 for the low passes); the tolerance is
        // eps * 1e3 = 2e-13, far below the 3e-9 an absolute-tolerance method would lose.
        CHECK(std::abs(G[k](0, 0) - g1) <= 1e3 * kEps * std::abs(g1));
        CHECK(std::abs(G[k](1, 1) - g2) <= 1e3 * kEps * std::abs(g2));
        CHECK(std::abs(G[k](2, 2) - g3) <= 1e3 * kEps * std::abs(g3));
        // the off-diagonal entries are structurally zero; the orthogonal Hessenberg reduction
        // may mix the blocks by rounding only, so allow that relative to the largest entry
        CHECK(std::abs(G[k](0, 2)) <= 1e3 * kEps * G[k].cwiseAbs().maxCoeff());
    }
}

TEST_CASE("freqresp: dense MIMO model agrees with a dense LU reference", "[analysis][freqresp]") {
    const StateSpace sys = mimo_example(0.5);
    const auto w = logspace(-1.0, 4.0, 60);
    const auto G = freqresp(sys, w);
    for (std::size_t k = 0; k < w.size(); ++k) {
        const MatrixXcd M = cd(0.0, w[k]) * MatrixXcd::Identity(6, 6) - sys.A.cast<cd>();
        const MatrixXcd ref = sys.C.cast<cd>() * dense::PartialPivLU<MatrixXcd>(M).solve(sys.B.cast<cd>()) + sys.D.cast<cd>();
        // both are backward stable; the modes have damping >= 1 %, so conditioning <= ~100:
        // agreement to 1e-12 relative to the largest entry.
        CHECK((G[k] - ref).cwiseAbs().maxCoeff() <= 1e-12 * ref.cwiseAbs().maxCoeff());
    }
}

TEST_CASE("freqresp: discrete models against closed form", "[analysis][freqresp]") {
    const double Ts = 0.01, a = 0.9, b = 0.3;
    SECTION("first order 1/(z - a)") {
        const StateSpace sys(mat(1, 1, {a}), mat(1, 1, {1.0}), mat(1, 1, {1.0}), mat(1, 1, {0.0}), Ts);
        const auto w = logspace(-2.0, 3.0, 51);  // beyond Nyquist (314 rad/s) too: periodic
        const auto G = freqresp(sys, w);
        for (std::size_t k = 0; k < w.size(); ++k) {
            const cd exact = 1.0 / (std::polar(1.0, w[k] * Ts) - a);
            // |z - a| >= 1 - a = 0.1: condition <= ~20; a few eps.
            CHECK(std::abs(G[k](0, 0) - exact) <= 64 * kEps * std::abs(exact));
        }
    }
    SECTION("rotation: (z - a)/((z - a)^2 + b^2)") {
        const StateSpace sys(mat(2, 2, {a, -b, b, a}), mat(2, 1, {1.0, 0.0}), mat(1, 2, {1.0, 0.0}), mat(1, 1, {0.0}),
                             Ts);
        const auto w = logspace(-1.0, std::log10(kPi / Ts), 40);
        const auto G = freqresp(sys, w);
        for (std::size_t k = 0; k < w.size(); ++k) {
            const cd z = std::polar(1.0, w[k] * Ts);
            const cd exact = (z - a) / ((z - a) * (z - a) + b * b);
            // poles at 0.9 +- 0.3j, |p| = 0.95: condition <= ~40.
            CHECK(std::abs(G[k](0, 0) - exact) <= 256 * kEps * std::abs(exact));
        }
    }
}

TEST_CASE("freqresp: pole on the axis gives Inf, not a crash", "[analysis][freqresp]") {
    const StateSpace integ(mat(1, 1, {0.0}), mat(1, 1, {1.0}), mat(1, 1, {1.0}), mat(1, 1, {0.0}));
    const auto G = freqresp(integ, {0.0, 1.0});
    CHECK(std::isinf(G[0](0, 0).real()));
    CHECK(std::abs(G[1](0, 0) - cd(0.0, -1.0)) <= kEps);
    const MatrixXd S = sigma(integ, {0.0, 2.0});
    CHECK(std::isinf(S(0, 0)));
    CHECK_THAT(S(0, 1), Catch::Matchers::WithinRel(0.5, 4 * kEps));
    // an undamped oscillator evaluated exactly on its pole (wn = 1 is exact)
    const StateSpace osc(mat(2, 2, {0.0, 1.0, -1.0, 0.0}), mat(2, 1, {0.0, 1.0}), mat(1, 2, {1.0, 0.0}), mat(1, 1, {0.0}));
    CHECK(std::isinf(std::abs(FrequencyResponse(osc).at(1.0)(0, 0))));
}

TEST_CASE("freqresp: invalid frequencies throw InvalidArgument", "[analysis][freqresp]") {
    const StateSpace sys = lowpass(1.0, 1.0);
    CHECK_THROWS_AS(freqresp(sys, {1.0, std::nan("")}), InvalidArgument);
    CHECK_THROWS_AS(freqresp(sys, {kInf}), InvalidArgument);
    CHECK_THROWS_AS(freqresp(sys, {-1.0}), InvalidArgument);
    CHECK_THROWS_AS(sigma(sys, {std::nan("")}), InvalidArgument);
    CHECK_THROWS_AS(FrequencyResponse(sys).at(-2.0), InvalidArgument);
    CHECK_THROWS_AS(evalfr(sys, cd(std::nan(""), 0.0)), InvalidArgument);
}

TEST_CASE("evalfr, sigma and static gains", "[analysis][freqresp]") {
    const StateSpace sys = lowpass(1.0, 1.0);  // 1/(s + 1)
    CHECK(std::abs(evalfr(sys, cd(-3.0, 0.0))(0, 0) - cd(-0.5, 0.0)) <= 2 * kEps);
    const cd s(0.5, 2.0);
    CHECK(std::abs(evalfr(sys, s)(0, 0) - 1.0 / (s + 1.0)) <= 4 * kEps);

    const StateSpace mimo = mimo_example(0.3);
    const auto w = logspace(-1.0, 4.0, 30);
    const MatrixXd S = sigma(mimo, w);
    const auto G = freqresp(mimo, w);
    REQUIRE(S.rows() == 2);
    REQUIRE(S.cols() == 30);
    for (Index k = 0; k < S.cols(); ++k) {
        CHECK(S(0, k) >= S(1, k));  // descending
        const VectorXd ref = dense::JacobiSVD<MatrixXcd>(G[static_cast<std::size_t>(k)]).singularValues();
        CHECK_THAT(MatrixXd(S.col(k)), dobshape::test::IsNear(ref, 0.0, 4 * kEps * ref(0)));
    }

    const StateSpace gain = StateSpace::gain(mat(2, 1, {3.0, -4.0}));
    const auto Gg = freqresp(gain, {0.0, 10.0});
    CHECK(Gg[1](1, 0) == cd(-4.0, 0.0));
    CHECK(sigma(gain, {1.0})(0, 0) == 5.0);
}

// ======================================================================================
// H∞ norm
// ======================================================================================

TEST_CASE("hinf_norm: 1/(s+1) has norm 1 at w = 0", "[analysis][hinf]") {
    const auto r = hinf_norm(lowpass(1.0, 1.0));
    REQUIRE(r.ok);
    CHECK_THAT(r.norm, Catch::Matchers::WithinRel(1.0, 4 * kEps));  // G(0) = 1 is computed exactly-ish
    CHECK(r.peak_frequency == 0.0);
    CHECK(r.lower <= r.upper);
    CHECK(r.upper <= (1.0 + 2.0 * HinfNormOptions{}.rel_tol) * r.lower * (1.0 + 4 * kEps));
}

TEST_CASE("hinf_norm: the paper's lightly damped plant against closed form", "[analysis][hinf]") {
    const auto r = hinf_norm(resonance(kK, kWn, kZeta));
    REQUIRE(r.ok);
    const double peak = kK / (2.0 * kZeta * std::sqrt(1.0 - kZeta * kZeta));
    const double wpeak = kWn * std::sqrt(1.0 - 2.0 * kZeta * kZeta);
    // rel_tol is 1e-10; the golden-section polish makes the value accurate to rounding.
    CHECK_THAT(r.norm, Catch::Matchers::WithinRel(peak, 1e-9));
    // The peak is flat: a value accurate to delta locates the frequency only to about
    // zeta * sqrt(delta) relative, i.e. ~1e-9 for delta ~ 1e-13; 1e-7 leaves margin.
    CHECK_THAT(r.peak_frequency, Catch::Matchers::WithinRel(wpeak, 1e-7));
    CHECK(r.upper >= peak * (1.0 - 1e-12));
    CHECK(r.iterations < 10);
}

TEST_CASE("hinf_norm: MIMO model against a refined dense grid", "[analysis][hinf]") {
    for (double d_scale : {0.0, 0.5}) {
        CAPTURE(d_scale);
        const StateSpace sys = mimo_example(d_scale);
        const HinfNormOptions opts;
        const auto r = hinf_norm(sys, opts);
        REQUIRE(r.ok);
        const GridMax g = grid_max(sys, logspace(-2.0, 5.0, 3000));
        // norm >= every grid value: the grid values carry rounding of ~100 eps (conditioning of
        // the 1-20 % damped modes) -> 1e-12 relative.
        CHECK(r.norm >= g.grid_max * (1.0 - 1e-12));
        // within tol of the refined maximum (2 rel_tol is the certified gap; 1e-12 rounding)
        CHECK(std::abs(r.norm - g.refined) <= (2.0 * opts.rel_tol + 1e-12) * g.refined);
        CHECK(r.upper >= g.refined * (1.0 - 1e-12));
        CHECK_THAT(dense_sigma_max(sys, r.peak_frequency), Catch::Matchers::WithinRel(r.norm, 1e-12));
        // The Hamiltonian iteration alone (no golden-section polish) must already be within
        // its certified gap 2 rel_tol of the maximum.
        HinfNormOptions raw;
        raw.polish_peak = false;
        const auto r0 = hinf_norm(sys, raw);
        REQUIRE(r0.ok);
        CHECK(std::abs(r0.norm - g.refined) <= (2.0 * raw.rel_tol + 1e-12) * g.refined);
        CHECK(r0.upper >= g.refined * (1.0 - 1e-12));
    }
}

TEST_CASE("hinf_norm: stiff model (poles 0.1, 1.2e7 rad/s and the resonance)", "[analysis][hinf]") {
    const double peak = kK / (2.0 * kZeta * std::sqrt(1.0 - kZeta * kZeta));  // 1101.16
    SECTION("block diagonal, resonance dominates: closed form") {
        const StateSpace sys = append_ref(append_ref(lowpass(0.1, 100.0), lowpass(1.2e7, 50.0)), resonance(kK, kWn, kZeta));
        const auto r = hinf_norm(sys);
        REQUIRE(r.ok);
        CHECK_THAT(r.norm, Catch::Matchers::WithinRel(peak, 1e-9));  // as for the plant alone
        CHECK_THAT(r.peak_frequency, Catch::Matchers::WithinRel(kWn * std::sqrt(1.0 - 2.0 * kZeta * kZeta), 1e-7));
    }
    SECTION("block diagonal, slow mode dominates: DC gain") {
        const StateSpace sys = append_ref(append_ref(lowpass(0.1, 2000.0), lowpass(1.2e7, 50.0)), resonance(kK, kWn, kZeta));
        const auto r = hinf_norm(sys);
        REQUIRE(r.ok);
        // G(0) of the 0.1 rad/s low pass is 2000 up to a few roundings
        CHECK_THAT(r.norm, Catch::Matchers::WithinRel(2000.0, 1e-13));
        CHECK(r.peak_frequency == 0.0);
    }
    SECTION("parallel (one SISO channel) against a refined dense grid") {
        const StateSpace sys = parallel_ref(parallel_ref(lowpass(0.1, 300.0), lowpass(1.2e7, 50.0)), resonance(kK, kWn, kZeta));
        const HinfNormOptions opts;
        const auto r = hinf_norm(sys, opts);
        REQUIRE(r.ok);
        const GridMax g = grid_max(sys, logspace(-3.0, 9.0, 6000));
        CHECK(r.norm >= g.grid_max * (1.0 - 1e-12));  // grid rounding, conditioning ~150
        CHECK_THAT(r.norm, Catch::Matchers::WithinRel(g.refined, 1e-9));
    }
    SECTION("parallel, mixed by an orthogonal similarity (dense A with 1.2e7 entries)") {
        // The hard case for the imaginary-axis test: without the block structure the crossings
        // near 510 rad/s are computed with |Re| ~ 44 sqrt(eps)|lambda|. The iteration alone
        // (no polish) must still certify the norm.
        const StateSpace s0 = parallel_ref(parallel_ref(lowpass(0.1, 300.0), lowpass(1.2e7, 50.0)), resonance(kK, kWn, kZeta));
        std::mt19937 gen(7);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        MatrixXd R(4, 4);
        for (Index i = 0; i < R.size(); ++i) R.data()[i] = u(gen);
        const MatrixXd Q = dense::householder_qr_q(R);
        const StateSpace sys(Q.transpose() * s0.A * Q, Q.transpose() * s0.B, s0.C * Q, s0.D);
        HinfNormOptions raw;
        raw.polish_peak = false;
        const auto r = hinf_norm(sys, raw);
        REQUIRE(r.ok);
        const GridMax g = grid_max(sys, logspace(-3.0, 9.0, 6000));
        // Forming Q^T A Q perturbs A by eps*1.2e7 ~ 3e-9 absolute, i.e. the resonance's real
        // part (1.79) by ~1e-9 relative; both evaluations see the same rounded matrices, but
        // the dense-LU reference rounds differently from the Hessenberg path: 1e-9 + 2 rel_tol.
        CHECK(std::abs(r.norm - g.refined) <= (2.0 * raw.rel_tol + 1e-9) * g.refined);
        CHECK(r.upper >= g.refined * (1.0 - 1e-9));
        // and the transfer function is (up to that perturbation) the unmixed one's
        CHECK_THAT(r.norm, Catch::Matchers::WithinRel(hinf_norm(s0).norm, 1e-8));
    }
}

TEST_CASE("hinf_norm: D != 0", "[analysis][hinf]") {
    SECTION("(2s + 1)/(s + 1): sup is sigma(D) = 2 at infinity") {
        const StateSpace sys(mat(1, 1, {-1.0}), mat(1, 1, {1.0}), mat(1, 1, {-1.0}), mat(1, 1, {2.0}));
        const auto r = hinf_norm(sys);
        REQUIRE(r.ok);
        CHECK(r.norm == 2.0);
        CHECK(r.peak_frequency == kInf);
    }
    SECTION("(s + 3)/(s + 1): 3 at w = 0") {
        const StateSpace sys(mat(1, 1, {-1.0}), mat(1, 1, {1.0}), mat(1, 1, {2.0}), mat(1, 1, {1.0}));
        const auto r = hinf_norm(sys);
        REQUIRE(r.ok);
        CHECK_THAT(r.norm, Catch::Matchers::WithinRel(3.0, 4 * kEps));
        CHECK(r.peak_frequency == 0.0);
    }
    SECTION("resonance + 200 (interior peak, D enters the Hamiltonian)") {
        StateSpace sys = resonance(kK, kWn, kZeta);
        sys.D(0, 0) = 200.0;
        const auto r = hinf_norm(sys);
        REQUIRE(r.ok);
        const GridMax g = grid_max(sys, logspace(1.0, 4.0, 4000));
        CHECK(r.norm >= g.grid_max * (1.0 - 1e-12));
        CHECK_THAT(r.norm, Catch::Matchers::WithinRel(g.refined, 1e-9));
    }
}

TEST_CASE("hinf_norm: static gain, unstable models, options", "[analysis][hinf]") {
    const auto rg = hinf_norm(StateSpace::gain(mat(2, 2, {3.0, 0.0, 0.0, -4.0})));
    REQUIRE(rg.ok);
    CHECK_THAT(rg.norm, Catch::Matchers::WithinRel(4.0, 4 * kEps));

    const StateSpace unstable(mat(1, 1, {0.1}), mat(1, 1, {1.0}), mat(1, 1, {1.0}), mat(1, 1, {0.0}));
    const auto ru = hinf_norm(unstable);
    CHECK_FALSE(ru.ok);
    CHECK(ru.failure == "system is not stable (H∞ norm is infinite)");
    CHECK(ru.norm == kInf);
    const StateSpace integ(mat(1, 1, {0.0}), mat(1, 1, {1.0}), mat(1, 1, {1.0}), mat(1, 1, {0.0}));
    CHECK_FALSE(hinf_norm(integ).ok);  // a pole on the axis is not stable either
    const StateSpace dunstable(mat(1, 1, {1.0}), mat(1, 1, {1.0}), mat(1, 1, {1.0}), mat(1, 1, {0.0}), 0.1);
    CHECK_FALSE(hinf_norm(dunstable).ok);

    CHECK_THROWS_AS(hinf_norm(lowpass(1.0, 1.0), HinfNormOptions{0.0, 100}), InvalidArgument);
    CHECK_THROWS_AS(hinf_norm(lowpass(1.0, 1.0), HinfNormOptions{1e-10, 0}), InvalidArgument);

    // zero transfer function
    const StateSpace zero(mat(1, 1, {-1.0}), mat(1, 1, {0.0}), mat(1, 1, {1.0}), mat(1, 1, {0.0}));
    const auto rz = hinf_norm(zero);
    CHECK(rz.ok);
    CHECK(rz.norm == 0.0);
}

TEST_CASE("hinf_norm: discrete models", "[analysis][hinf]") {
    const double Ts = 1e-3;
    SECTION("1/(z - 0.9): 10 at w = 0") {
        const StateSpace sys(mat(1, 1, {0.9}), mat(1, 1, {1.0}), mat(1, 1, {1.0}), mat(1, 1, {0.0}), Ts);
        const auto r = hinf_norm(sys);
        REQUIRE(r.ok);
        // 1/(1 - 0.9): 0.1 carries a relative representation error of ~1e-15 and the bilinear
        // map a few more roundings
        CHECK_THAT(r.norm, Catch::Matchers::WithinRel(10.0, 1e-13));
        CHECK(std::abs(r.peak_frequency) <= 1e-6);
    }
    SECTION("1/(z + 0.5): 2 at Nyquist") {
        const StateSpace sys(mat(1, 1, {-0.5}), mat(1, 1, {1.0}), mat(1, 1, {1.0}), mat(1, 1, {0.0}), Ts);
        const auto r = hinf_norm(sys);
        REQUIRE(r.ok);
        CHECK_THAT(r.norm, Catch::Matchers::WithinRel(2.0, 1e-13));
        CHECK_THAT(r.peak_frequency, Catch::Matchers::WithinRel(kPi / Ts, 1e-6));
    }
    SECTION("sampled lightly damped resonance against a refined grid") {
        // exact discretization of the free modes (pole mapping), plus a second mode
        const double sr = -kZeta * kWn, si = kWn * std::sqrt(1.0 - kZeta * kZeta);
        const double er = std::exp(sr * Ts);
        const MatrixXd A1 = er * mat(2, 2, {std::cos(si * Ts), -std::sin(si * Ts), std::sin(si * Ts), std::cos(si * Ts)});
        const StateSpace sys(blkdiag(A1, mat(1, 1, {0.99})), mat(3, 1, {1.0, 0.0, 0.05}), mat(1, 3, {0.0, 1.0, 1.0}),
                             mat(1, 1, {0.1}), Ts);
        const auto r = hinf_norm(sys);
        REQUIRE(r.ok);
        const GridMax g = grid_max(sys, logspace(-1.0, std::log10(kPi / Ts), 5000));
        CHECK(r.norm >= g.grid_max * (1.0 - 1e-12));
        CHECK_THAT(r.norm, Catch::Matchers::WithinRel(g.refined, 1e-9));
        CHECK_THAT(r.peak_frequency, Catch::Matchers::WithinRel(si, 1e-2));
    }
}
