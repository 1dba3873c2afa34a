// Tests of the reconstructed weight families (paper_repro/lib/reconstructed.hpp, consistency.hpp):
// the stated intent they impose by construction, and the identities of the consistency analysis,
// checked numerically.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "analysis/freqresp.hpp"
#include "case_study.hpp"
#include "consistency.hpp"
#include "core/error.hpp"
#include "linalg/dense.hpp"
#include "lti/abscissa.hpp"
#include "lti/interconnect.hpp"
#include "reconstructed.hpp"
#include "synthesis/loop_shaping.hpp"
#include "time_study.hpp"

using namespace dobshape;
using namespace dobshape::paper;

namespace {
ReconstructedParameters sample_params() {
    const double tp = 2.0 * std::numbers::pi;
    ReconstructedParameters p;
    p.wp = tp * 50.0;
    p.zeta_p = 0.707;
    p.zeta_z = 0.1;
    p.zeta_zx = 0.3;
    p.w1 = tp * 1.0;
    p.wc = tp * 100.0;
    p.wh = tp * 5000.0;
    return p;
}
}  // namespace

TEST_CASE("reconstructed weights impose the stated DC gain and crossover", "[reconstructed]") {
    const ReconstructedParameters p = sample_params();
    const TransferFunction g = plant_tf();
    // L_DOB(0) = g = 10^(3/20): polynomial evaluation, relative 1e-13 (a few roundings).
    const std::complex<double> zero(0.0, 0.0);
    CHECK(std::abs(recon_w_dob1(p)(zero) * g(zero)) == Approx(std::pow(10.0, 3.0 / 20.0)).epsilon(1e-13));
    // |L_x(j wc)| = 1 by the choice of a: relative 1e-12 (Horner at |s| ~ 6e2 on coefficients up to 1e15).
    const std::complex<double> jwc(0.0, p.wc);
    CHECK(std::abs(recon_w_x1(p)(jwc) * g(jwc)) == Approx(1.0).epsilon(1e-12));
    // The weights are proper, stable and minimum phase (poles and zeros in the open left half plane).
    for (const TransferFunction& w : {recon_w_dob1(p), recon_w_x1(p)}) {
        const Zpk z = to_zpk(w);
        for (const auto& r : z.p) CHECK(r.real() < 0.0);
        for (const auto& r : z.z) CHECK(r.real() < 0.0);
    }
}

TEST_CASE("cutoff_hz of a first-order low pass", "[reconstructed]") {
    // 1/(s/w0 + 1) with w0 = 2 pi 10 Hz: the -3 dB point is exactly 10 Hz; the log-log
    // interpolation on a 400-per-decade grid is accurate to ~1e-4 relative.
    const double w0 = 2.0 * std::numbers::pi * 10.0;
    CHECK(cutoff_hz(to_ss(TransferFunction({w0}, {1.0, w0}))) == Approx(10.0).epsilon(1e-3));
}

TEST_CASE("box_abscissa rejects a degenerate grid", "[reconstructed]") {
    const StateSpace k = StateSpace::gain(MatrixXd::Constant(1, 1, -0.1));
    CHECK_THROWS_AS(box_abscissa(k, nullptr, Fig3Reading::InnerLoop, 1, 3), InvalidArgument);
}

// ---------------------------------------------------------------------------------------------
// The consistency analysis (paper_repro/lib/consistency.hpp): the identities of its derivation on
// seeded random designs, the weight family, the reading-(b) controller with one copy of K_DOB.

namespace {
}  // namespace

TEST_CASE("DC identity Q(0) = -L(0)/(1 - L(0)) on seeded random designs", "[reconstructed][consistency]") {
    // Random lightly damped second-order plants and biproper lead/lag weights, designed at 1.1 gamma_min.
    // Q(0) from the state-space Q-filter (Eq. 10) against the closed form from L(0) = K(0) G(0), with
    // G(0) = k evaluated from the plant's coefficients (independent of the realization).
    std::mt19937 rng(20240615);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int designed = 0;
    for (int trial = 0; trial < 12; ++trial) {
        const double k = std::exp(std::log(0.1) + u(rng) * std::log(1e3)), wn = 50.0 + 2000.0 * u(rng),
                     zeta = 0.002 + 0.3 * u(rng);
        const TransferFunction g({k * wn * wn}, {1.0, 2.0 * zeta * wn, wn * wn});
        const double z = 5.0 + 500.0 * u(rng), p = 5.0 + 5000.0 * u(rng), c = std::exp(std::log(0.01) + u(rng) * std::log(1e4));
        const TransferFunction w({c, c * z}, {1.0, p});
        LoopShapingOptions opt;
        opt.gamma_factor = 1.1;
        LoopShapingDesign d;
        try {
            d = ncfsyn(to_ss(g), to_ss(w), to_ss(TransferFunction({1.0}, {1.0})), opt);
        } catch (const NumericalFailure&) {
            continue;  // refused designs are not the subject here
        }
        ++designed;
        const std::complex<double> zero(0.0, 0.0);
        const std::complex<double> l0 = evalfr(d.K, zero)(0, 0) * k;
        const std::complex<double> q0 = evalfr(q_filter(to_ss(g), d.K), zero)(0, 0);
        // relative 1e-10: two evaluations at s = 0 of models of order <= 8 with condition numbers up to ~1e4
        CHECK(std::abs(q0 + l0 / (1.0 - l0)) <= 1e-10 * (1.0 + std::abs(q0)));
        CHECK(std::abs(l0.imag()) <= 1e-12 * (1.0 + std::abs(l0)));  // real at DC
        CHECK(std::abs(q0) < 1.0);  // finite L(0): |Q(0)| != 1 ...
        if (spectral_abscissa(d.K) < 0.0) CHECK(l0.real() < 1.0);  // ... and a stable K needs L(0) < 1 for a stable loop
    }
    CHECK(designed >= 8);
}

TEST_CASE("family_w_dob1: 0 dB at the crossover, integral action gives Q(0) = 1 and S_DOB = 1 - Q", "[reconstructed][consistency]") {
    const TransferFunction g = plant_tf();
    for (double dc : {3.0, 20.0, std::numeric_limits<double>::infinity()}) {
        const DobWeightParams p{80.0, 5.0, dc, 0.1};
        const TransferFunction w = family_w_dob1(p);
        const std::complex<double> jwc(0.0, 2.0 * std::numbers::pi * 80.0);
        CHECK(std::abs(w(jwc) * g(jwc)) == Approx(1.0).epsilon(1e-12));  // Horner at |s| ~ 5e2
        const Zpk z = to_zpk(w);
        for (const auto& r : z.z) CHECK(r.real() < 0.0);  // minimum phase
    }
    // too small a DC gain for the corner ratio is refused
    CHECK_THROWS_AS(family_w_dob1({50.0, 2.0, 0.5, 0.1}), InvalidArgument);
    LoopShapingOptions opt;
    opt.gamma_factor = kGammaFactor;
    const StateSpace G = case_study().Gx;
    const LoopShapingDesign d =
        ncfsyn(G, to_ss(family_w_dob1({100.0, 10.0, std::numeric_limits<double>::infinity(), 0.1})), to_ss(w_dob2_tf()), opt);
    // integrator in K: Q(0) = 1 (1e-10: rounding of the DC evaluation of an order-8 model)
    CHECK(std::abs(evalfr(q_filter(G, d.K), {0.0, 0.0})(0, 0) - 1.0) < 1e-10);
    const std::vector<double> w = {0.3, 3.0, 30.0, 300.0, 3000.0};
    const auto S = freqresp(output_sensitivity(G, d.K), w);
    const auto Q = freqresp(q_filter(G, d.K), w);
    for (std::size_t i = 0; i < w.size(); ++i)
        CHECK(std::abs(S[i](0, 0) - (1.0 - Q[i](0, 0))) <= 1e-9 * std::abs(S[i](0, 0)));  // two realizations
}

TEST_CASE("dob_controller, reading (b): one copy of K_DOB, the transfer function of (1 - K_DOB G) u_x + K_DOB y",
          "[reconstructed][consistency]") {
    const CaseStudy& cs = case_study();
    const StateSpace& Kx = x_channel(XWeight::Printed).design.K;
    LoopShapingOptions opt;
    opt.gamma_factor = kGammaFactor;
    const LoopShapingDesign d = ncfsyn(cs.Gx, cs.Wdob1, cs.Wdob2, opt);  // the printed weights: no integrator
    const StateSpace C = dob_controller(cs.Gx, Kx, &d.K, Fig3Reading::Classical);
    CHECK(C.nx() == Kx.nx() + cs.Gx.nx() + d.K.nx());
    // independent route: the law evaluated from the three factors' own frequency responses,
    // u = (1 - K G) K_x (y - r) + K y, i.e. the columns [-(1 - K G) K_x, (1 - K G) K_x + K]
    const std::vector<double> w = {1.0, 30.0, 500.0, 510.5, 2e3, 5e4};
    const auto R = freqresp(C, w), Rk = freqresp(d.K, w), Rg = freqresp(cs.Gx, w), Rx = freqresp(Kx, w);
    for (std::size_t i = 0; i < w.size(); ++i) {
        const std::complex<double> k = Rk[i](0, 0), g = Rg[i](0, 0), kx = Rx[i](0, 0);
        const std::complex<double> ur = -(1.0 - k * g) * kx, uy = (1.0 - k * g) * kx + k;
        // relative 1e-8: products of responses of realizations with poles from 0.1 to 1.2e7 rad/s
        CHECK(std::abs(R[i](0, 0) - ur) <= 1e-8 * std::abs(ur));
        CHECK(std::abs(R[i](0, 1) - uy) <= 1e-8 * std::abs(uy));
    }
}

TEST_CASE("an integral-action design of the family: closed loop stable by two routes, and why reading (b) needs one copy",
          "[reconstructed][consistency]") {
    const CaseStudy& cs = case_study();
    const XChannel& xc = x_channel(XWeight::Integral);
    const LoopShapingDesign d = family_dob_design({60.0, 10.0, std::numeric_limits<double>::infinity(), 0.1});
    const StateSpace C = dob_controller(cs.Gx, xc.design.K, &d.K, Fig3Reading::Classical);
    // Route 1: eigenvalues of the loop of G and C.
    const VectorXcd p1 = dob_closed_loop(cs.Gx, C).poles();
    // Route 2: S_b = S_DOB S_x, so the closed-loop poles are those of the two channel loops.
    const VectorXcd pa = output_sensitivity(cs.Gx, d.K).poles(), pb = output_sensitivity(cs.Gx, xc.design.K).poles();
    REQUIRE(p1.size() == pa.size() + pb.size());
    double worst = -1.0;
    for (Index i = 0; i < p1.size(); ++i) {
        CHECK(p1[i].real() < 0.0);
        double best = std::numeric_limits<double>::infinity();
        for (const VectorXcd* v : {&pa, &pb})
            for (Index j = 0; j < v->size(); ++j) best = std::min(best, std::abs(p1[i] - (*v)[j]) / std::max(1.0, std::abs(p1[i])));
        worst = std::max(worst, best);
    }
    CHECK(worst < 1e-6);  // pole sets agree: eigenvalues of different realizations, ~1e-9 relative measured
    CHECK(spectral_abscissa(output_sensitivity(cs.Gx, d.K)) < 0.0);
    CHECK(spectral_abscissa(output_sensitivity(cs.Gx, xc.design.K)) < 0.0);
    // the same controller at 40 kHz: every eigenvalue of the sampled-data loop inside the unit circle
    const SampledDataLoop loop(cs.Gx, discrete_controller(C).K);
    const VectorXcd ev = dense::eigenvalues(loop.closed_loop().A);
    for (Index i = 0; i < ev.size(); ++i) CHECK(std::abs(ev[i]) < 1.0);
    // why one copy: the expanded form (1 - K_DOB G) u_x + K_DOB y holds two copies of K_DOB; their
    // sum is unobservable, and with the integrator it is a closed-loop pole at s = 0
    MatrixXd E(1, 2), Py(1, 2);
    E << -1.0, 1.0;
    Py << 0.0, 1.0;
    const StateSpace ux = series(StateSpace::gain(E), xc.design.K);
    const StateSpace one_minus_KG = parallel(StateSpace::gain(MatrixXd::Identity(1, 1)), negate(series(cs.Gx, d.K)));
    const StateSpace C2 = parallel(series(ux, one_minus_KG), series(StateSpace::gain(Py), d.K));
    const VectorXcd p2 = dob_closed_loop(cs.Gx, C2).poles();
    double nearest0 = std::numeric_limits<double>::infinity();
    for (Index i = 0; i < p2.size(); ++i) nearest0 = std::min(nearest0, std::abs(p2[i]));
    CHECK(nearest0 < 1e-6);
}

TEST_CASE("maximal_subsets keeps the sets not contained in another", "[reconstructed][consistency]") {
    std::vector<DesignScore> v(4);
    const auto set = [](DesignScore& d, std::initializer_list<int> os) {
        d.ok = true;
        for (int o : os) d.met[static_cast<std::size_t>(o)] = true;
    };
    set(v[0], {kEpsMax, kQdc});
    set(v[1], {kEpsMax});           // contained in v[0]
    set(v[2], {kTrack, kRobust});
    set(v[3], {kEpsMax, kQdc, kQcut});  // contains v[0]
    const std::vector<unsigned> m = maximal_subsets(v);
    REQUIRE(m.size() == 2);
    CHECK(m[0] == ((1u << kEpsMax) | (1u << kQdc) | (1u << kQcut)));
    CHECK(m[1] == ((1u << kTrack) | (1u << kRobust)));
}

TEST_CASE("the reconstructed design with integral action meets what its selection requires", "[.slow][reconstructed]") {
    const IntegralReconstruction& r = integral_reconstruction();
    CHECK(r.score.ok);
    CHECK(r.score.met[kRobust]);
    CHECK(r.score.met[kSbelow6]);
    CHECK(r.score.met[kQdc]);
    const StateSpace C = dob_controller(case_study().Gx, r.x->design.K, &r.dob.K, Fig3Reading::Classical);
    CHECK(box_abscissa_controller(C, 21, 11) < 0.0);  // a denser grid of the box than the selection's
}

TEST_CASE("the full consistency grid keeps the default grid's conclusions", "[.slow][consistency]") {
    // 2520 designs (several minutes): the forensics rows of gen_consistency, recomputed on the full grid.
    const ConsistencySweep sw = consistency_sweep(SweepSize::Full);
    int ok = 0;
    double best_track = std::numeric_limits<double>::infinity(), best_q0_at_3db = -std::numeric_limits<double>::infinity();
    int min_order = 1000;
    for (const DesignScore& d : sw.designs) {
        if (!d.ok) continue;
        ++ok;
        best_track = std::min(best_track, d.track_nm);
        if (d.met[kLdobDc]) best_q0_at_3db = std::max(best_q0_at_3db, d.q_dc_db);
        min_order = std::min(min_order, d.q_order);
    }
    INFO("designs ok " << ok << ", best tracking " << best_track << " nm, best Q(0) at 3 dB " << best_q0_at_3db
                       << " dB, smallest Q order " << min_order);
    CHECK(ok > 1000);
    CHECK(best_track > 1.0);           // consist_track_best
    CHECK(best_q0_at_3db < -0.5);      // consist_q0_with_ldob_3db
    CHECK(min_order != 4);             // consist_q_order
}
