// SLICOT SB10ID's example (tests/data/slicot, external test data): the continuous-time
// positive-feedback loop-shaping controller at FACTOR = 1 (the optimal controller, NK = 5 for
// n = 6) and its plant at FACTOR = 1.1. Controllers are compared by frequency response, not by
// matrices: state coordinates differ (ours come from a balanced G_s and an SVD of E).
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <limits>

#include "analysis/freqresp.hpp"
#include "analysis/hinf_norm.hpp"
#include "linalg/dense.hpp"
#include "lti/interconnect.hpp"
#include "slicot_data.hpp"
#include "synthesis/loop_shaping.hpp"
#include "synthesis/ncf.hpp"
#include "verify/checks.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using cd = std::complex<double>;

namespace {

using dobshape::test::kSlicotData;

struct Sb10idCase {
    StateSpace G;
    double factor = 0.0;
};

Sb10idCase read_sb10id() {
    const auto t = test::slicot::tokens_after_heading(kSlicotData + "SB10ID.dat");
    std::size_t pos = 0;
    const Index n = std::stol(t[pos++]), m = std::stol(t[pos++]), np = std::stol(t[pos++]);
    const MatrixXd A = test::slicot::read_rows(t, pos, n, n);
    const MatrixXd B = test::slicot::read_rows(t, pos, n, m);
    const MatrixXd C = test::slicot::read_rows(t, pos, np, n);
    const MatrixXd D = test::slicot::read_rows(t, pos, np, m);
    Sb10idCase c;
    c.G = StateSpace(A, B, C, D);
    c.factor = std::stod(t[pos++]);
    return c;
}

LoopShapingDesign design(const StateSpace& G, double factor) {
    LoopShapingOptions o;
    o.gamma_factor = factor;
    return ncfsyn(G, StateSpace::gain(MatrixXd::Identity(G.nu(), G.nu())),
                  StateSpace::gain(MatrixXd::Identity(G.ny(), G.ny())), o);
}

/// Properties every controller must have: closed loop of G and K stable (positive feedback,
/// assembled from the raw matrices), certified norm of Eq. (4) ≤ γ(1 + 1e-8) (the CLI's bound:
/// the certified upper bound carries its own rounding allowance, 1e-8 covers it).
void check_properties(const StateSpace& G, const LoopShapingDesign& d) {
    CHECK(verify::closed_loop_abscissa_direct(G, d.K) < 0.0);
    const LeftCoprimeFactors f = normalized_lcf(d.Gs, d.margin);
    const HinfNormResult h = hinf_norm(robust_stability_tf(d.Gs, d.K_inf, f));
    REQUIRE(h.ok);
    CAPTURE(h.lower, h.upper, d.gamma, d.margin.gamma_min);
    CHECK(h.upper <= d.gamma * (1.0 + 1e-8));
    CHECK(h.lower >= d.margin.gamma_min * (1.0 - 1e-10));  // no controller beats γ_min (Eq. 5)
}

}  // namespace

TEST_CASE("SB10ID example: the optimal controller (FACTOR = 1) matches SLICOT's printed one", "[slicot][optimal]") {
    const Sb10idCase c = read_sb10id();
    REQUIRE(c.factor == 1.0);
    const LoopShapingDesign d = design(c.G, c.factor);
    const StateSpace Kp = test::slicot::printed_controller(kSlicotData + "SB10ID.res");
    // SB10ID removes the singular part of the descriptor form: NK = 5 for n = 6.
    CHECK(Kp.nx() == 5);
    CHECK(d.controller_info.removed_order == 1);
    CHECK(d.K.nx() == Kp.nx());
    check_properties(c.G, d);
    // Frequency responses, entry by entry, on 0.01 .. 1000 rad/s (the plant's poles and zeros
    // lie within 0.1 .. 30 rad/s; the controller's within 0.5 .. 60) and at ω = ∞ (D).
    // Tolerance: the printed entries are rounded to 4 decimals, |error| ≤ 5e-5 each; the
    // first-order bound of printed_precision_bound() on the response error, times
    // (1 + 2·second-order factor) for the Neumann remainder, plus our own rounding (1e-10
    // relative: ‖E‖/σ of the kept part ~ 1e2 times the Riccati residuals ~1e-13).
    const Eigen::ArrayXd w = Eigen::ArrayXd::LinSpaced(201, -2.0, 3.0);
    double worst_ratio = 0.0;
    for (Index k = 0; k < w.size(); ++k) {
        const cd s(0.0, std::pow(10.0, w(k)));
        const MatrixXcd Ko = evalfr(d.K, s), Kr = evalfr(Kp, s);
        const auto b = test::slicot::printed_precision_bound(Kp, s, 5e-5);
        REQUIRE(b.second_order < 0.5);
        for (Index i = 0; i < Ko.rows(); ++i)
            for (Index j = 0; j < Ko.cols(); ++j) {
                const double tol = b.bound(i, j) * (1.0 + 2.0 * b.second_order) + 1e-10 * std::abs(Kr(i, j));
                const double err = std::abs(Ko(i, j) - Kr(i, j));
                worst_ratio = std::max(worst_ratio, err / tol);
            }
    }
    CAPTURE(worst_ratio);
    CHECK(worst_ratio <= 1.0);
    // At ω = ∞ only D counts: 5e-5 per printed entry.
    CHECK((d.K.D - Kp.D).cwiseAbs().maxCoeff() <= 5e-5 + 1e-10);
}

TEST_CASE("SB10ID's plant at FACTOR = 1.1 and just above 1: properties and continuity", "[slicot][optimal]") {
    const Sb10idCase c = read_sb10id();
    const LoopShapingDesign d11 = design(c.G, 1.1);  // E well conditioned: Eq. (14) as printed
    CHECK(d11.controller_info.removed_order == 0);
    CHECK(d11.K.nx() == 6);
    check_properties(c.G, d11);
    // γ_min by a second route: the Hankel norm of [Ñ M̃] (Eq. 5, left side); both are double
    // computations on a well-conditioned 6-state plant: 1e-10.
    CHECK(std::abs(1.0 / eps_max_hankel(normalized_lcf(d11.Gs, d11.margin)) - d11.margin.gamma_min) <=
          1e-10 * d11.margin.gamma_min);
    // Every factor in 1 + 1e-12 .. 1 + 1e-6 against a second route: the descriptor form of
    // Eq. (14) evaluated pointwise, D_cp + C_cp (sE − A_cp)⁻¹ B_cp with E = (1 − γ²)I + ZX, which
    // needs no inverse of the nearly singular E (formed here from d.Gs, X, Z, γ). Allowance:
    // 1e-10 relative (the conversion's rounding, measured ~1e-14, times the conditioning of
    // the pencil at these frequencies), plus ω/dropped_pole_bound where states were removed
    // (the neglected fast poles).
    for (double f : {1.0 + 1e-12, 1.0 + 1e-10, 1.0 + 1e-8, 1.0 + 1e-6, 1.1}) {
        CAPTURE(f);
        const LoopShapingDesign d = design(c.G, f);
        check_properties(c.G, d);
        const MatrixXd &X = d.margin.X, &Z = d.margin.Z, &A = d.Gs.A, &B = d.Gs.B, &C = d.Gs.C, &D = d.Gs.D;
        const double g2 = d.gamma * d.gamma;
        const MatrixXd F = -dense::LLT<MatrixXd>(d.margin.S).solve(D.transpose() * C + B.transpose() * X);
        const MatrixXd E = (1.0 - g2) * MatrixXd::Identity(A.rows(), A.rows()) + Z * X;
        const MatrixXcd Ec = E.cast<cd>(), Acp = (E * (A + B * F) + g2 * Z * C.transpose() * (C + D * F)).cast<cd>();
        const MatrixXcd Bcp = (g2 * Z * C.transpose()).cast<cd>(), Ccp = (B.transpose() * X).cast<cd>();
        double worst = 0.0;
        for (double lw = -2.0; lw <= 3.0; lw += 0.05) {
            const double w = std::pow(10.0, lw);
            const cd s(0.0, w);
            const MatrixXcd Kd = -D.transpose().cast<cd>() + Ccp * dense::PartialPivLU<MatrixXcd>(s * Ec - Acp).solve(Bcp);
            const double allow = 1e-10 + (d.controller_info.removed_order > 0 ? w / d.controller_info.dropped_pole_bound : 0.0);
            worst = std::max(worst, (evalfr(d.K_inf, s) - Kd).norm() / Kd.norm() / allow);
        }
        CAPTURE(worst, d.controller_info.removed_order, d.controller_info.e_min_rel, d.controller_info.dropped_pole_bound);
        CHECK(worst <= 1.0);
    }
}
