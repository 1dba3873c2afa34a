// Tests of the NCF margin (Eqs. 5-6), the McFarlane-Glover controller (Eq. 14), the
// closed loops of Eq. (4), and the DOB interconnections of Fig. 3.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <limits>
#include <random>

#include "analysis/freqresp.hpp"
#include "analysis/hinf_norm.hpp"
#include "design.hpp"
#include "linalg/dense.hpp"
#include "lti/abscissa.hpp"
#include "lti/interconnect.hpp"
#include "lti/transfer_function.hpp"
#include "synthesis/dob.hpp"
#include "synthesis/loop_shaping.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using cd = std::complex<double>;
using dobshape::test::kEps;

namespace {

/// Largest singular value on a dense log grid, refined by golden section around the best point.
double grid_peak(const StateSpace& s, double lo, double hi, int n) {
    auto sv = [&](double w) { return dense::JacobiSVD<MatrixXcd>(evalfr(s, cd(0.0, w))).singularValues()(0); };
    double best = 0.0, wb = 0.0;
    for (int i = 0; i <= n; ++i) {
        const double w = std::pow(10.0, lo + (hi - lo) * i / n);
        const double v = sv(w);
        if (v > best) {
            best = v;
            wb = w;
        }
    }
    const double r = std::pow(10.0, (hi - lo) / n);
    double a = std::log(wb / r), b = std::log(wb * r);
    const double g = (std::sqrt(5.0) - 1.0) / 2.0;
    for (int it = 0; it < 80; ++it) {
        const double c = b - g * (b - a), d = a + g * (b - a);
        if (sv(std::exp(c)) > sv(std::exp(d))) b = d; else a = c;
    }
    return std::max(best, sv(std::exp(0.5 * (a + b))));
}

StateSpace ss1(double a, double b, double c, double d) {
    return StateSpace(MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, b), MatrixXd::Constant(1, 1, c),
                      MatrixXd::Constant(1, 1, d));
}

}  // namespace

TEST_CASE("gamma_min of scalar plants solved by hand (Eq. 6)", "[synthesis]") {
    // G = 1/s: both Riccati equations read 1 - X^2 = 0, so X = Z = 1 and gamma_min = sqrt(2).
    // G = 1/(s+1): -2Z - Z^2 + 1 = 0, Z = X = sqrt(2) - 1, gamma_min = sqrt(1 + (sqrt2 - 1)^2).
    // G = 1 + 1/(s+1) (D = 1): R = S = 2, A~ = -1.5, Z^2 + 6Z - 1 = 0, Z = X = sqrt(10) - 3.
    struct Case {
        StateSpace g;
        double x;
    };
    const Case cases[] = {{ss1(0, 1, 1, 0), 1.0}, {ss1(-1, 1, 1, 0), std::sqrt(2.0) - 1.0},
                          {ss1(-1, 1, 1, 1), std::sqrt(10.0) - 3.0}};
    for (const auto& c : cases) {
        const NcfMargin m = ncf_margin(c.g);
        // scalar Riccati equations: a few eps of relative error
        CHECK(std::abs(m.X(0, 0) - c.x) <= 16 * kEps * c.x);
        CHECK(std::abs(m.Z(0, 0) - c.x) <= 16 * kEps * c.x);
        const double g = std::sqrt(1.0 + c.x * c.x);
        CHECK(std::abs(m.gamma_min - g) <= 16 * kEps * g);
        CHECK(std::abs(m.eps_max * m.gamma_min - 1.0) <= 4 * kEps);
        // the Hankel route (Eq. 5, left side) agrees: both O(1)-conditioned here
        CHECK(std::abs(eps_max_hankel(normalized_lcf(c.g)) - m.eps_max) <= 1e-12);
    }
}

TEST_CASE("normalized left coprime factors are co-inner and factor G", "[synthesis]") {
    const StateSpace g = to_ss(TransferFunction({2.0, 1.0}, {1.0, 0.3, 4.0}));
    const LeftCoprimeFactors f = normalized_lcf(g);
    for (double w : {0.01, 1.0, 2.0, 30.0, 1e4}) {
        const cd s(0.0, w);
        const MatrixXcd M = evalfr(f.M, s), N = evalfr(f.N, s), G = evalfr(g, s);
        // M M* + N N* = I and M^-1 N = G; the factors are O(1): 1e-12 absolute
        CHECK(std::abs((M * M.adjoint() + N * N.adjoint())(0, 0) - 1.0) <= 1e-12);
        CHECK(std::abs((dense::PartialPivLU<MatrixXcd>(M).inverse() * N)(0, 0) - G(0, 0)) <= 1e-12 * std::abs(G(0, 0)));
    }
    CHECK(f.M.is_stable());
}

TEST_CASE("McFarlane-Glover on a random MIMO plant with D != 0", "[synthesis]") {
    std::mt19937 rng(20261212);
    std::normal_distribution<double> nd;
    const Index n = 6, m = 2, p = 3;
    MatrixXd A(n, n), B(n, m), C(p, n), D(p, m);
    for (Index i = 0; i < n; ++i)
        for (Index j = 0; j < n; ++j) A(i, j) = nd(rng);
    A -= (dense::eigenvalues(A).real().maxCoeff() + 0.5) * MatrixXd::Identity(n, n);
    for (Index i = 0; i < B.size(); ++i) B.data()[i] = nd(rng);
    for (Index i = 0; i < C.size(); ++i) C.data()[i] = nd(rng);
    for (Index i = 0; i < D.size(); ++i) D.data()[i] = 0.3 * nd(rng);
    const StateSpace g(A, B, C, D);
    const StateSpace I2 = StateSpace::gain(MatrixXd::Identity(m, m)), I3 = StateSpace::gain(MatrixXd::Identity(p, p));
    const LoopShapingDesign d = ncfsyn(g, I2, I3);
    // Riccati residuals at rounding level for an O(1) problem
    CHECK(d.margin.care_x.rel_residual <= 1e3 * kEps);
    CHECK(d.margin.care_z.rel_residual <= 1e3 * kEps);
    CHECK(std::abs(d.gamma - 1.1 * d.margin.gamma_min) <= 4 * kEps * d.gamma);
    // positive feedback u = K y stabilizes the loop
    CHECK(spectral_abscissa(output_sensitivity(d.Gs, d.K_inf)) < 0.0);
    const LeftCoprimeFactors f = normalized_lcf(d.Gs, d.margin);
    const HinfNormResult h = hinf_norm(robust_stability_tf(d.Gs, d.K_inf, f));
    REQUIRE(h.ok);
    // achieved norm <= gamma (Eq. 4); 1e-8 relative covers the norm's tolerance
    CHECK(h.norm <= d.gamma * (1.0 + 1e-8));
    CHECK(h.norm >= d.margin.gamma_min * (1.0 - 1e-8));  // no controller beats gamma_min
    // Eq. (4) and the four-block have the same norm ([M N] co-inner)
    const HinfNormResult h4 = hinf_norm(four_block(d.Gs, d.K_inf));
    REQUIRE(h4.ok);
    CHECK(std::abs(h.norm - h4.norm) <= 1e-8 * h.norm);
    CHECK(std::abs(eps_max_hankel(f) - d.margin.eps_max) <= 1e-10);
}

TEST_CASE("the paper's design: margins, stability and achieved norms", "[synthesis][paper]") {
    const auto& pd = paper::paper_design();
    for (const LoopShapingDesign* d : {&pd.dob, &pd.x, &pd.full}) {
        // the shaped plants span 0.1 .. 1.2e7 rad/s: residual 1e-10 relative still certifies
        // the solution to far below the printed three digits
        CHECK(d->margin.care_x.rel_residual <= 1e-10);
        CHECK(d->margin.care_z.rel_residual <= 1e-10);
        CHECK(spectral_abscissa(output_sensitivity(d->Gs, d->K_inf)) < 0.0);
        CHECK(spectral_abscissa(output_sensitivity(d == &pd.full ? paper::case_study().G : paper::case_study().Gx, d->K)) < 0.0);
        const LeftCoprimeFactors f = normalized_lcf(d->Gs, d->margin);
        const StateSpace T = robust_stability_tf(d->Gs, d->K_inf, f);
        const HinfNormResult h = hinf_norm(T);
        REQUIRE(h.ok);
        CHECK(h.norm <= d->gamma * (1.0 + 1e-8));
        // The H-inf norm must not miss the peak of this lightly damped, stiff loop: it must
        // be at least a dense-grid maximum refined by golden section (grid values are exact
        // evaluations, so the norm can only exceed them up to its own 1e-10 tolerance).
        CHECK(h.norm >= grid_peak(T, -3, 8, 4000) * (1.0 - 1e-9));
        // Hankel route: Gramians of factors whose time constants span 8 decades (0.1 ..
        // 1.2e7 rad/s) carry relative errors ~ eps * 1e8 ~ 2e-8; 1e-7 allows five times that.
        CHECK(std::abs(eps_max_hankel(f) - d->margin.eps_max) <= 1e-7);
    }
    // block-diagonal G_s: eps_max is the smaller of the channels' (Eq. 12)
    CHECK(std::abs(pd.full.margin.eps_max - std::min(pd.dob.margin.eps_max, pd.x.margin.eps_max)) <= 1e-10);
}

TEST_CASE("bad input and numerical failure are reported, not returned", "[synthesis]") {
    const StateSpace g = to_ss(TransferFunction({1.0}, {1.0, 1.0}));
    const StateSpace one = StateSpace::gain(MatrixXd::Ones(1, 1));
    LoopShapingOptions o;
    o.gamma_factor = 0.9;
    CHECK_THROWS_WITH(ncfsyn(g, one, one, o), Catch::Contains("gamma_factor must be >= 1"));
    o.gamma_factor = std::nan("");
    CHECK_THROWS_AS(ncfsyn(g, one, one, o), InvalidArgument);
    // an unstable weight is not refused for its poles (tests/test_integral.cpp): the method needs
    // W2 G W1 stabilizable and detectable, not stable weights
    const StateSpace nmp = to_ss(TransferFunction({1.0, -1.0}, {1.0, 2.0}));
    CHECK_THROWS_WITH(ncfsyn(g, nmp, one), Catch::Contains("minimum phase"));
    const StateSpace two = StateSpace::gain(MatrixXd::Identity(2, 2));
    CHECK_THROWS_AS(ncfsyn(g, two, one), InvalidArgument);
    // an unstable mode that the input cannot reach: no stabilizing Riccati solution (named
    // before the Riccati solves: "the plant is not stabilizable")
    MatrixXd A(2, 2);
    A << 1, 0, 0, -1;
    const StateSpace bad(A, (MatrixXd(2, 1) << 0, 1).finished(), (MatrixXd(1, 2) << 1, 1).finished(), MatrixXd::Zero(1, 1));
    CHECK_THROWS_AS(ncfsyn(bad, one, one), NumericalFailure);
    // gamma below gamma_min
    const NcfMargin m = ncf_margin(g);
    CHECK_THROWS_AS(mcfarlane_glover(g, m, 0.99 * m.gamma_min), InvalidArgument);
    CHECK_THROWS_AS(ncf_margin(StateSpace::gain(MatrixXd::Ones(1, 1))), InvalidArgument);
}

TEST_CASE("DOB readings of Fig. 3: classical sensitivity is the product of the channels'", "[synthesis][dob]") {
    const auto& cs = paper::case_study();
    const auto& pd = paper::paper_design();
    const StateSpace Sa = dob_output_sensitivity(cs.Gx, pd.x.K, &pd.dob.K, Fig3Reading::InnerLoop);
    const StateSpace Sb = dob_output_sensitivity(cs.Gx, pd.x.K, &pd.dob.K, Fig3Reading::Classical);
    const StateSpace S0 = dob_output_sensitivity(cs.Gx, pd.x.K, nullptr, Fig3Reading::InnerLoop);
    const StateSpace Sdob = output_sensitivity(cs.Gx, pd.dob.K);
    const StateSpace Q = q_filter(cs.Gx, pd.dob.K);
    for (double w : {1.0, 50.0, 314.0, 510.0, 3000.0}) {
        const cd s(0.0, w);
        const cd g = evalfr(cs.Gx, s)(0, 0), kx = evalfr(pd.x.K, s)(0, 0), kd = evalfr(pd.dob.K, s)(0, 0);
        const cd sa = 1.0 / (1.0 - g * kx - g * kd), sb = 1.0 / ((1.0 - g * kd) * (1.0 - g * kx));
        // loop gains reach ~1e5 at low frequency: 1e-9 relative is rounding of that size
        CHECK(std::abs(evalfr(Sa, s)(0, 0) - sa) <= 1e-9 * std::abs(sa));
        CHECK(std::abs(evalfr(Sb, s)(0, 0) - sb) <= 1e-9 * std::abs(sb));
        CHECK(std::abs(evalfr(S0, s)(0, 0) - 1.0 / (1.0 - g * kx)) <= 1e-9 / std::abs(1.0 - g * kx));
        CHECK(std::abs(evalfr(Sb, s)(0, 0) - evalfr(S0, s)(0, 0) * evalfr(Sdob, s)(0, 0)) <= 1e-9 * std::abs(sb));
        // Eq. (10) vs Eq. (8): K_DOB recovered from Q
        const cd q = evalfr(Q, s)(0, 0);
        CHECK(std::abs(q - (-kd * g / (1.0 - kd * g))) <= 1e-9 * std::abs(q));
        const cd kback = k_dob_from_q(MatrixXcd::Constant(1, 1, q), MatrixXcd::Constant(1, 1, g))(0, 0);
        CHECK(std::abs(kback - kd) <= 1e-8 * std::abs(kd));
    }
}
