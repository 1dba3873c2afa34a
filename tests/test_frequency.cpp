// Tests of the frequency-domain analysis: frequency response against closed forms, balanced
// truncation / residualization and their error bounds, the Q-filter of Eqs. (9)/(10)/(8), and
// Proposition 2 on the paper's design and on random stable designs.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <limits>
#include <random>

#include "analysis/dob_analysis.hpp"
#include "analysis/freqresp.hpp"
#include "analysis/hinf_norm.hpp"
#include "analysis/reduction.hpp"
#include "linalg/dense.hpp"
#include "lti/gramians.hpp"
#include "synthesis/ncf.hpp"
#include "design.hpp"
#include "lti/interconnect.hpp"
#include "lti/transfer_function.hpp"
#include "synthesis/dob.hpp"
#include "synthesis/loop_shaping.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using cd = std::complex<double>;
using dobshape::test::kEps;

namespace {

/// A random stable model of order n (poles spread over two decades), m inputs, p outputs.
StateSpace random_stable(std::mt19937& rng, Index n, Index m, Index p) {
    std::uniform_real_distribution<double> u(-1.0, 1.0), lg(0.0, 2.0);
    MatrixXd A = MatrixXd::Zero(n, n);
    Index i = 0;
    while (i < n) {
        const double a = std::pow(10.0, lg(rng));
        if (i + 1 < n && u(rng) > 0.0) {  // a complex pair
            const double b = std::pow(10.0, lg(rng));
            A(i, i) = A(i + 1, i + 1) = -0.3 * a;
            A(i, i + 1) = b;
            A(i + 1, i) = -b;
            i += 2;
        } else {
            A(i, i) = -a;
            ++i;
        }
    }
    MatrixXd T = MatrixXd::NullaryExpr(n, n, [&] { return u(rng); }) + 2.0 * MatrixXd::Identity(n, n);
    const MatrixXd Ar = T * A * dense::PartialPivLU<MatrixXd>(T).inverse();
    return StateSpace(Ar, MatrixXd::NullaryExpr(n, m, [&] { return u(rng); }),
                      MatrixXd::NullaryExpr(p, n, [&] { return u(rng); }), MatrixXd::Zero(p, m));
}

double hinf(const StateSpace& s) {
    const HinfNormResult r = hinf_norm(s);
    REQUIRE(r.ok);
    return r.norm;
}

}  // namespace

TEST_CASE("frequency response of a second-order section matches the closed form", "[frequency]") {
    // G = k wn^2 / (s^2 + 2 zeta wn s + wn^2), the paper's plant (Eq. 11): lightly damped.
    const double k = 7.708, wn = 510.5, z = 0.0035;
    const StateSpace G = to_ss(TransferFunction({k * wn * wn}, {1.0, 2.0 * z * wn, wn * wn}));
    const FrequencyResponse fr(G);
    const std::vector<double> w = logspace(-1.0, 6.0, 500);
    double worst = 0.0;
    for (double x : w) {
        const cd exact = k * wn * wn / (cd(wn * wn - x * x, 2.0 * z * wn * x));
        worst = std::max(worst, std::abs(fr.at(x)(0, 0) - exact) / std::abs(exact));
    }
    // Relative error ~ eps x cond(jwI - A) <= eps / (2 zeta) ~ 3e-14 at resonance; 1e-12 leaves
    // room for the balancing and Hessenberg transformations.
    CHECK(worst < 1e-12);
    // At resonance |G| = k/(2 zeta) and the phase is -90 degrees exactly.
    const cd at = fr.at(wn)(0, 0);
    CHECK(std::abs(at) == Approx(k / (2.0 * z)).epsilon(1e-12));
    CHECK(std::arg(at) == Approx(-M_PI / 2.0).epsilon(1e-12));
}

TEST_CASE("first-order -3 dB point and integrator crossover are exact", "[frequency]") {
    const double a = 314.0;
    // 1/(s/a + 1): |G(ja)| = 1/sqrt(2) exactly; bisection to 1e-13 relative on log w.
    CHECK(minus3db_frequency(to_ss(TransferFunction({a}, {1.0, a}))) == Approx(a).epsilon(1e-10));
    // wc/s crosses 0 dB at wc.
    const double wc = 2.0 * M_PI * 100.0;
    const StateSpace L(MatrixXd::Zero(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Constant(1, 1, wc), MatrixXd::Zero(1, 1));
    CHECK(gain_crossover(L, 1.0, 1e6) == Approx(wc).epsilon(1e-10));
    CHECK(std::isnan(gain_crossover(L, 1e5, 1e6)));  // |L| < 1 throughout: no crossing
    CHECK_THROWS_AS(gain_crossover(L, 10.0, 1.0), InvalidArgument);
}

TEST_CASE("balanced truncation and residualization satisfy the Hankel error bounds", "[frequency][reduction]") {
    std::mt19937 rng(20240611);
    for (int trial = 0; trial < 4; ++trial) {
        const StateSpace G = random_stable(rng, 8, 2, 2);
        const VectorXd hsv = hankel_singular_values(G);
        for (Index r = 1; r < 8; ++r)
            for (auto method : {ReductionMethod::Truncation, ReductionMethod::Residualization}) {
                const ReductionResult red = balanced_reduction(G, r, method);
                REQUIRE(red.order == r);
                REQUIRE(red.sys.is_stable());
                const double err = hinf(parallel(G, negate(red.sys)));
                // sigma_{r+1} <= ||G - G_r||_inf <= 2 sum_{i>r} sigma_i; both norms to 1e-10
                // relative, the HSVs to ~n eps cond: 1e-8 relative slack.
                CHECK(err >= hsv(r) * (1.0 - 1e-8));
                CHECK(err <= red.error_bound * (1.0 + 1e-8));
                if (method == ReductionMethod::Residualization) {
                    // Residualization matches the DC gain (to the conditioning of A22: 1e-9).
                    const MatrixXd g0 = evalfr(G, 0.0).real(), r0 = evalfr(red.sys, 0.0).real();
                    CHECK((g0 - r0).norm() <= 1e-9 * g0.norm());
                }
            }
    }
}

TEST_CASE("minimal_realization removes exactly redundant states and reports tolerances", "[frequency][reduction]") {
    std::mt19937 rng(7);
    const StateSpace G = random_stable(rng, 4, 1, 1);
    // Add an uncontrollable mode and an exact pole/zero cancellation (same mode twice in parallel
    // with opposite signs): 4 + 1 + 2 states, minimal order 4.
    StateSpace unc(MatrixXd::Constant(1, 1, -3.0), MatrixXd::Zero(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1));
    const StateSpace m1(MatrixXd::Constant(1, 1, -5.0), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1));
    const StateSpace big = parallel(parallel(G, unc), parallel(m1, negate(m1)));
    const ReductionResult mr = minimal_realization(big);
    CHECK(mr.order == 4);
    CHECK(mr.tolerance == 1e-8);
    CHECK(mr.staircase_tolerance > 0.0);
    // The removed part is exactly zero in transfer function: the reduced model matches G to
    // the rounding of the Gramians (error bound reported, tiny).
    CHECK(hinf(parallel(G, negate(mr.sys))) <= 1e-9 * hinf(G));
    CHECK_THROWS_AS(minimal_realization(big, 0.0), InvalidArgument);
    CHECK_THROWS_AS(balanced_reduction(G, 5), InvalidArgument);
    const StateSpace unstable(MatrixXd::Constant(1, 1, 1.0), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1));
    CHECK_THROWS_AS(balanced_reduction(unstable, 1), NumericalFailure);
}

TEST_CASE("Q-filter of the paper's design: Eq. (9) equals Eq. (10), Eq. (8) recovers K_DOB", "[frequency][dob]") {
    const auto& pd = paper::paper_design();
    const auto& cs = paper::case_study();
    const StateSpace& K = pd.dob.K;
    const QFilterAnalysis qa = analyze_q_filter(cs.Gx, K);
    // Structure: relative degree = that of K_DOB (first nonzero Markov parameter) + 2 of G_x.
    int rk = 0;
    {
        const StateSpace Kb = balance(K);
        if (std::abs(Kb.D(0, 0)) > 1e3 * kEps) rk = 0;
        else {
            MatrixXd v = Kb.B;
            rk = 1;
            while (rk <= Kb.nx() && (Kb.C * v).norm() <= 1e-10 * Kb.C.norm() * v.norm()) {
                v = Kb.A * v;
                ++rk;
            }
        }
    }
    CHECK(qa.relative_degree == rk + 2);
    CHECK(qa.relative_degree_pz == qa.relative_degree);
    CHECK(qa.reduced.order <= qa.minimal.order);
    CHECK(qa.minimal.order <= qa.Q.nx());
    const std::vector<double> w = logspace(-1.0, 5.0, 300);
    const std::vector<cd> q9 = q_eq9_pointwise(cs.Gx, K, w);
    const FrequencyResponse fq(qa.Q), fg(cs.Gx), fk(K);
    for (std::size_t i = 0; i < w.size(); ++i) {
        const cd q10 = fq.at(w[i])(0, 0), kg = fk.at(w[i])(0, 0) * fg.at(w[i])(0, 0);
        // Both are rational functions of the same K(jw), G(jw): agreement to eps x the
        // conditioning of 1 - KG, x 1/(2 zeta) for evaluating the resonant plant through a
        // realization, times 1e3 for the factor and Hessenberg evaluations.
        const double tol =
            1e3 * kEps * (1.0 + std::abs(kg)) / std::abs(1.0 - kg) / (2.0 * paper::PlantParameters{}.zeta);
        CHECK(std::abs(q9[i] - q10) <= tol * std::abs(q10));
        const cd k8 = k_dob_from_q(MatrixXcd::Constant(1, 1, q10), fg.at(w[i]))(0, 0);
        CHECK(std::abs(k8 - fk.at(w[i])(0, 0)) <= tol * std::abs(fk.at(w[i])(0, 0)));
    }
    CHECK_THROWS_AS(analyze_q_filter(cs.G, pd.full.K), InvalidArgument);
}

TEST_CASE("Proposition 2 holds on the paper's DOB design", "[frequency][prop2]") {
    const auto& pd = paper::paper_design();
    const std::vector<double> w = logspace(-1.0, 5.0, 400);
    const Prop2Result p = proposition2(paper::plant_tf(), pd.dob.K, w);
    REQUIRE(std::isfinite(p.four_block_hinf));
    // H-inf norms to 1e-10 each; the Q side carries den(A) rounding: 1e-8 (see gen_fig5).
    CHECK(p.rel_diff <= 1e-8);
    CHECK(p.grid_max_rel_diff <= 1e-8);
    CHECK(p.dropped_markov_rel <= 1e-10);
    // The two-block norm is the achieved Eq. (4) norm of K_DOB on G_x: at least gamma_min of G_x.
    CHECK(p.two_block_hinf >= ncf_margin(to_ss(paper::plant_tf())).gamma_min * (1.0 - 1e-8));
}

TEST_CASE("Proposition 2 holds on random stable loop-shaping designs", "[frequency][prop2]") {
    std::mt19937 rng(99);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int trial = 0; trial < 5; ++trial) {
        const double wn = std::pow(10.0, 1.0 + 2.0 * u(rng)), zeta = 0.01 + 0.5 * u(rng), k = 0.5 + 5.0 * u(rng);
        const TransferFunction G({k * wn * wn}, {1.0, 2.0 * zeta * wn, wn * wn});
        // Lead-lag weight (s + a)/(s + b) * c, stable and minimum phase.
        const double a = wn * (0.1 + u(rng)), b = wn * (1.0 + 5.0 * u(rng)), c = 0.5 + 2.0 * u(rng);
        const StateSpace W1 = to_ss(TransferFunction({c, c * a}, {1.0, b}));
        const StateSpace W2 = StateSpace::gain(MatrixXd::Ones(1, 1));
        const LoopShapingDesign d = ncfsyn(to_ss(G), W1, W2);
        const std::vector<double> w = logspace(std::log10(wn) - 3.0, std::log10(wn) + 3.0, 200);
        const Prop2Result p = proposition2(G, d.K, w);
        REQUIRE(std::isfinite(p.four_block_hinf));
        CHECK(p.rel_diff <= 1e-8);
        CHECK(p.grid_max_rel_diff <= 1e-8);
        // Any stabilizing K has ||Eq. (4)||_inf >= gamma_min of its plant (Eq. 5).
        CHECK(p.two_block_hinf >= ncf_margin(to_ss(G)).gamma_min * (1.0 - 1e-8));
    }
}
