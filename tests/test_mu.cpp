// Tests of the structured singular value bounds (robust/mu.hpp) and the parametric
// uncertainty model (robust/uncertainty.hpp): cases with known μ, certificates, and the
// brute-force robust-stability margin of the paper's loop.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <limits>
#include <random>

#include "analysis/freqresp.hpp"
#include "design.hpp"
#include "lti/interconnect.hpp"
#include "mu_helpers.hpp"
#include "robust/mu.hpp"
#include "robust/uncertainty.hpp"
#include "synthesis/dob.hpp"

using namespace dobshape;
using cd = std::complex<double>;

namespace {

using test::random_complex;
using test::rank_one_mu;

double sigma_max(const MatrixXcd& M) { return Eigen::JacobiSVD<MatrixXcd>(M).singularValues()(0); }

/// Checks a lower-bound certificate: Δ in the structure, σ̄(Δ) = 1/bound, I − MΔ singular.
void check_lower_certificate(const MatrixXcd& M, const BlockStructure& s, const MuLowerBound& lb) {
    if (lb.bound == 0.0) return;
    const Index n = s.dim();
    Index o = 0;
    for (const Block& b : s.blocks) {
        const MatrixXcd blk = lb.Delta.block(o, o, b.size, b.size);
        MatrixXcd rest = lb.Delta;
        rest.block(o, o, b.size, b.size).setZero();
        // off-block entries are exact zeros by construction
        CHECK(rest.middleRows(o, b.size).norm() == 0.0);
        if (b.type != BlockType::ComplexFull) {
            // a scalar times I: the diagonal constant, off-diagonal zero (set exactly)
            CHECK((blk - blk(0, 0) * MatrixXcd::Identity(b.size, b.size)).norm() == 0.0);
            // real scalar: imaginary part zero up to the rounding of a real/real division
            if (b.type == BlockType::RealScalar) CHECK(std::abs(blk(0, 0).imag()) <= 1e-15 * std::abs(blk(0, 0)));
        }
        o += b.size;
    }
    // σ̄(Δ) = 1/bound: unit-ball Δ divided by the eigenvalue, relative rounding of an SVD
    CHECK(sigma_max(lb.Delta) * lb.bound == Approx(1.0).epsilon(1e-10));
    const double smin = Eigen::JacobiSVD<MatrixXcd>(MatrixXcd::Identity(n, n) - M * lb.Delta).singularValues()(n - 1);
    // det(I − MΔ) = 0 up to the accuracy of a bisected eigenvalue (~1e-12 relative) times ‖M‖‖Δ‖
    CHECK(smin <= 1e-9 * std::max(1.0, sigma_max(M) / lb.bound));
}

}  // namespace

TEST_CASE("parametric LFT of Eq. (11) equals the directly perturbed plant", "[mu]") {
    const SecondOrderUncertainty u{7.708, 510.5, 0.0035, 0.15, 0.05};
    const UncertainPlant up = second_order_parametric_lft(u);
    REQUIRE(up.ndelta() == 3);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (int trial = 0; trial < 20; ++trial) {
        VectorXd d(2);
        d << U(rng), U(rng);
        const StateSpace Gl = upper_lft(up.P, up.structure_matrix(d), up.ndelta());
        const StateSpace Gd = second_order_perturbed(u, d(0), d(1));
        for (double w : {1.0, 300.0, 450.0, 510.5, 560.0, 1e4}) {
            const cd a = evalfr(Gl, cd(0.0, w))(0, 0), b = evalfr(Gd, cd(0.0, w))(0, 0);
            // second-order systems with 0.35 % damping: resolvent conditioning ~ 1/ζ ≈ 300, so ~1e-13
            CHECK(std::abs(a - b) <= 1e-11 * std::abs(b));
        }
    }
    CHECK_THROWS_AS(second_order_parametric_lft({7.7, -1.0, 0.1, 0.1, 0.1}), InvalidArgument);
    CHECK_THROWS_AS(second_order_perturbed(u, std::nan(""), 0.0), InvalidArgument);
}

TEST_CASE("mu of a single full complex block is the largest singular value", "[mu]") {
    std::mt19937 rng(11);
    const BlockStructure s{{{BlockType::ComplexFull, 4}}};
    for (int t = 0; t < 5; ++t) {
        const MatrixXcd M = random_complex(4, rng);
        const MuBounds b = mu_bounds(M, s);
        const double sv = sigma_max(M);
        // D = d I commutes with nothing but scalars: the upper bound is σ̄ up to eigensolver rounding
        CHECK(b.upper.bound == Approx(sv).epsilon(1e-12));
        CHECK(b.upper_complex.bound == Approx(sv).epsilon(1e-12));
        // power iteration converges linearly in (σ2/σ1)²; 30 steps leave ~1e-6 for random matrices
        CHECK(b.lower.bound == Approx(sv).epsilon(1e-4));
        CHECK(b.lower.bound <= sv * (1.0 + 1e-12));
        check_lower_certificate(M, s, b.lower);
    }
}

TEST_CASE("mu of one repeated real scalar is the largest real eigenvalue magnitude", "[mu]") {
    std::mt19937 rng(5);
    const BlockStructure s{{{BlockType::RealScalar, 4}}};
    VectorXcd lam(4);
    lam << cd(3.0, 0.0), cd(-5.0, 0.0), cd(1.0, 6.0), cd(-2.0, -7.0);
    const MatrixXcd T = random_complex(4, rng);
    const MatrixXcd M = T * lam.asDiagonal() * T.inverse();
    const MuBounds b = mu_bounds(M, s);
    // lower: the real eigenvalue -5 of M, computed by a 4x4 eigensolver (cond(T) ~ 10)
    CHECK(b.lower.bound == Approx(5.0).epsilon(1e-10));
    check_lower_certificate(M, s, b.lower);
    // the D-G bound is lossless for one (repeated) real block; the optimization stops
    // at a relative gap of gap_tol = 1e-4 from the known lower bound
    CHECK(b.upper.bound >= b.lower.bound * (1.0 - 1e-12));
    CHECK(b.upper.bound <= 5.0 * (1.0 + 2e-4));
    // treating the scalar as complex costs: μ_C ≥ ρ(M) = |−2 − 7j|
    CHECK(b.upper_complex.bound >= std::abs(cd(-2.0, -7.0)) * (1.0 - 1e-12));
    // a matrix with no real eigenvalue has μ = 0 for a repeated real scalar
    VectorXcd l2(4);
    l2 << cd(1.0, 1.0), cd(1.0, -2.0), cd(-3.0, 0.5), cd(0.2, 4.0);
    const MatrixXcd M2 = T * l2.asDiagonal() * T.inverse();
    const MuBounds b2 = mu_bounds(M2, s);
    CHECK(b2.lower.bound == 0.0);
    CHECK(b2.upper.bound <= 1e-3 * sigma_max(M2));  // G drives the bound towards 0; 1e-3 of the scale
}

TEST_CASE("mu of a diagonal matrix is the largest admissible diagonal entry", "[mu]") {
    // real block with a real entry: |m|; real block with a non-real entry: 0; complex: |m|
    const BlockStructure s{{{BlockType::RealScalar, 1}, {BlockType::RealScalar, 1}, {BlockType::ComplexScalar, 1}}};
    MatrixXcd M = MatrixXcd::Zero(3, 3);
    M(0, 0) = 2.0;
    M(1, 1) = cd(0.0, 4.0);
    M(2, 2) = cd(1.2, -0.9);
    const MuBounds b = mu_bounds(M, s);
    CHECK(b.lower.bound == Approx(2.0).epsilon(1e-12));  // an exactly real eigenvalue of a diagonal MΔ
    check_lower_certificate(M, s, b.lower);
    // the upper-bound optimization stops within gap_tol (1e-4) of the lower bound
    CHECK(b.upper.bound == Approx(2.0).epsilon(2e-4));
    CHECK(b.upper_complex.bound == Approx(4.0).epsilon(1e-6));  // complex: max |m_ii| = 4 (D cannot help)
}

TEST_CASE("rank-one mixed mu has a closed form", "[mu]") {
    std::mt19937 rng(3);
    std::normal_distribution<double> N(0.0, 1.0);
    const std::vector<BlockStructure> structures{
        {{{BlockType::RealScalar, 1}, {BlockType::RealScalar, 1}, {BlockType::RealScalar, 1}}},
        {{{BlockType::RealScalar, 1}, {BlockType::RealScalar, 1}, {BlockType::ComplexScalar, 1}}},
        {{{BlockType::RealScalar, 1}, {BlockType::ComplexScalar, 1}, {BlockType::ComplexScalar, 1}, {BlockType::RealScalar, 1}}}};
    for (const BlockStructure& s : structures)
        for (int t = 0; t < 4; ++t) {
            const Index n = s.dim();
            VectorXcd a(n), bb(n);
            for (Index i = 0; i < n; ++i) {
                a(i) = cd(N(rng), N(rng));
                bb(i) = cd(N(rng), N(rng));
            }
            const MatrixXcd M = a * bb.adjoint();
            const double mu = rank_one_mu(a, bb, s);
            const MuBounds b = mu_bounds(M, s);
            INFO("structure with " << s.blocks.size() << " blocks, trial " << t << ": mu = " << mu << ", lower "
                                   << b.lower.bound << ", upper " << b.upper.bound);
            // bounds must bracket the exact value (eigenvalue rounding: 1e-9 relative)
            CHECK(b.lower.bound <= mu * (1.0 + 1e-9));
            CHECK(b.upper.bound >= mu * (1.0 - 1e-9));
            // D-G scaling is lossless for rank one (Young 1994), but with three or more real
            // scalars the infimum is approached only as D becomes singular (a block's d → 0),
            // which the method of centers follows slowly: measured up to 4.8e-4 relative on these
            // and other seeded rank-one cases (SLICOT AB13MD on the same matrices: 4e-4 to 3e-2),
            // exact to 1e-12 where the infimum is attained; 1e-3
            CHECK(b.upper.bound <= mu * (1.0 + 1e-3));
            const MuUpperBound u = mu_upper_mixed(M, s);  // run to its end (no lower bound to stop at)
            CHECK(u.bound >= mu * (1.0 - 1e-9));
            CHECK(u.bound <= mu * (1.0 + 1e-3));
            check_lower_certificate(M, s, b.lower);
        }
}

TEST_CASE("random mixed problems: upper >= lower, certificates verify, complex >= mixed", "[mu]") {
    std::mt19937 rng(2024);
    const std::vector<BlockStructure> structures{
        {{{BlockType::RealScalar, 2}, {BlockType::RealScalar, 1}}},
        {{{BlockType::RealScalar, 2}, {BlockType::ComplexFull, 2}}},
        {{{BlockType::ComplexScalar, 2}, {BlockType::ComplexFull, 1}, {BlockType::RealScalar, 1}}},
        {{{BlockType::ComplexFull, 2}, {BlockType::ComplexFull, 2}}}};
    for (const BlockStructure& s : structures)
        for (int t = 0; t < 6; ++t) {
            const MatrixXcd M = random_complex(s.dim(), rng);
            const MuBounds b = mu_bounds(M, s);
            // both are eigenvalue computations of the size of M; 1e-10 relative rounding
            CHECK(b.upper.bound >= b.lower.bound * (1.0 - 1e-10));
            CHECK(b.upper_complex.bound >= b.upper.bound * (1.0 - 1e-10));
            CHECK(b.upper_complex.bound <= sigma_max(M) * (1.0 + 1e-10));
            // the returned (D, G) reproduce the bound when re-evaluated independently
            CHECK(mu_upper_from_certificate(M, s, b.upper.D, b.upper.G) == Approx(b.upper.bound).epsilon(1e-9));
            check_lower_certificate(M, s, b.lower);
        }
    CHECK_THROWS_AS(mu_upper_mixed(MatrixXcd::Identity(2, 2), BlockStructure{{{BlockType::RealScalar, 3}}}), InvalidArgument);
    CHECK_THROWS_AS(mu_lower(MatrixXcd::Identity(1, 1), BlockStructure{}), InvalidArgument);
}

TEST_CASE("brute-force margin of a scalar loop equals 1/mu", "[mu]") {
    // M(s) = 2/(s + 1) with one real δ: A(δ) = −1 + 2δ, unstable for δ ≥ 1/2, so k_max = 1/2,
    // and μ(M(jω)) = |M| when M is real (ω = 0) → μ_peak = 2.
    const StateSpace M(MatrixXd::Constant(1, 1, -1.0), MatrixXd::Constant(1, 1, 2.0), MatrixXd::Constant(1, 1, 1.0),
                       MatrixXd::Zero(1, 1));
    auto absc = [&](const VectorXd& d) { return closed_loop_a(M, d(0) * MatrixXd::Identity(1, 1))(0, 0); };
    const RayMargin r = rs_margin_bruteforce(absc, 1, 4, 5.0);
    CHECK(r.k_max == Approx(0.5).epsilon(1e-12));  // bisection to machine precision
    const BlockStructure s{{{BlockType::RealScalar, 1}}};
    const MuSweep sw = mu_sweep(M, s, std::vector<double>{0.0, 0.5, 1.0});
    CHECK(sw.peak_lower == Approx(2.0).epsilon(1e-12));
}

TEST_CASE("mu bounds bracket the brute-force margin of the paper's DOB loop", "[mu]") {
    const auto& cs = paper::case_study();
    const auto& pd = paper::paper_design();
    const paper::PlantParameters p0;
    const SecondOrderUncertainty u{p0.k, p0.wn, p0.zeta, paper::kWnVariation, paper::kZetaVariation};
    const UncertainPlant up = second_order_parametric_lft(u);
    const StateSpace C = dob_controller(cs.Gx, pd.x.K, &pd.dob.K, Fig3Reading::Classical);
    const StateSpace M = uncertain_closed_loop(up, C);
    const BlockStructure s{{{BlockType::RealScalar, 2}, {BlockType::RealScalar, 1}}};
    const MuSweep sw = mu_sweep(M, s, mu_frequency_grid(M, 1.0, 4.0, 60, 0.05, 60));
    auto absc = [&](const VectorXd& d) {
        const VectorXcd p = balance(dob_closed_loop(second_order_perturbed(u, d(0), d(1)), C)).poles();
        double m = -std::numeric_limits<double>::infinity();
        for (Index i = 0; i < p.size(); ++i) m = std::max(m, p(i).real());
        return m;
    };
    // range of the scan: 3/μ_lower_peak (only the range comes from μ; the search is independent)
    const RayMargin r = rs_margin_bruteforce(absc, 2, 48, 3.0 / sw.peak_lower, 150);
    REQUIRE(std::isfinite(r.k_max));
    const double ik = 1.0 / r.k_max;
    INFO("1/k_max = " << ik << ", mu lower peak " << sw.peak_lower << ", upper peak " << sw.peak_upper);
    // k_max bisected to machine precision; eigenvalue sign decisions ~1e-9 relative: 1e-6 margin
    CHECK(sw.peak_lower <= ik * (1.0 + 1e-6));
    CHECK(sw.peak_upper >= ik * (1.0 - 1e-6));
    // the lower bound is exhaustive for two real parameters: equal to 1/k_max up to the
    // grid/golden-section resolution of the peak frequency (1e-3 relative)
    CHECK(sw.peak_lower == Approx(ik).epsilon(1e-3));
    // the previous algorithm (exhaustive scan at every frequency, upper bound minimized
    // everywhere) gives the same peaks: lower to the refinement accuracy of the crossings
    // (1e-9), upper to the stopping gap of the optimization (both within gap_tol = 1e-4 of
    // the lower bound at the peak: 2e-4)
    MuOptions old;
    old.exhaustive_lower = true;
    old.upper_floor_rel = 0.0;
    const MuSweep so = mu_sweep(M, s, mu_frequency_grid(M, 1.0, 4.0, 60, 0.05, 60), old);
    INFO("exhaustive: lower peak " << so.peak_lower << ", upper peak " << so.peak_upper);
    CHECK(sw.peak_lower == Approx(so.peak_lower).epsilon(1e-9));
    CHECK(sw.peak_upper == Approx(so.peak_upper).epsilon(2e-4));
}

TEST_CASE("default lower bound (power iteration, exact two-parameter path, scan fallback) agrees with the exhaustive scan on the paper's loop", "[mu]") {
    const auto& cs = paper::case_study();
    const auto& pd = paper::paper_design();
    const paper::PlantParameters p0;
    const UncertainPlant up = second_order_parametric_lft({p0.k, p0.wn, p0.zeta, paper::kWnVariation, paper::kZetaVariation});
    const StateSpace M = uncertain_closed_loop(up, dob_controller(cs.Gx, pd.x.K, &pd.dob.K, Fig3Reading::Classical));
    const BlockStructure s{{{BlockType::RealScalar, 2}, {BlockType::RealScalar, 1}}};
    const FrequencyResponse fr(M);
    MuOptions ex;
    ex.exhaustive_lower = true;
    const MuLowerBound* prev = nullptr;
    MuLowerBound last;
    int exact = 0;
    for (double w : {30.0, 300.0, 470.0, 481.6, 495.0, 700.0, 2000.0, 5e4}) {
        const MatrixXcd Mw = fr.at(w);
        const MuLowerBound a = mu_lower(Mw, s, MuOptions{}, prev);
        const MuLowerBound b = mu_lower(Mw, s, ex);
        INFO("w = " << w << ": default " << a.bound << " (converged " << a.converged << ", fallback " << a.fallback
                    << "), exhaustive " << b.bound);
        check_lower_certificate(Mw, s, a);
        check_lower_certificate(Mw, s, b);
        // polynomial roots polished by a secant on Im λ, or crossings refined by regula falsi:
        // both ~1e-13 apart on this loop; 1e-9 leaves room for the eigenvalue conditioning
        CHECK(a.bound == Approx(b.bound).epsilon(1e-9));
        exact += a.exact_polynomial ? 1 : 0;
        last = a;
        prev = &last;
    }
    CHECK(exact > 0);  // the exact two-parameter path is the one exercised here
}

TEST_CASE("exact two-real-parameter lower bound equals the exhaustive scan on random problems", "[mu]") {
    std::mt19937 rng(99);
    const BlockStructure s{{{BlockType::RealScalar, 2}, {BlockType::RealScalar, 1}}};
    MuOptions ex;
    ex.exhaustive_lower = true;
    int exact = 0;
    for (int t = 0; t < 20; ++t) {
        const MatrixXcd M = random_complex(3, rng);
        const MuLowerBound a = mu_lower(M, s), b = mu_lower(M, s, ex);
        INFO("trial " << t << ": default " << a.bound << " (exact " << a.exact_polynomial << "), exhaustive " << b.bound);
        check_lower_certificate(M, s, a);
        // polynomial roots polished by Newton vs crossings refined by regula falsi: 1e-9 relative
        CHECK(a.bound == Approx(b.bound).epsilon(1e-9));
        exact += a.exact_polynomial ? 1 : 0;
    }
    CHECK(exact > 0);
}
