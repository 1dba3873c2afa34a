// Integral action in the loop-shaping weights and plants with poles on the imaginary axis
// (poles at s = 0): the textbook weight W1 = k (s + a)/s, double-integrator plants, MIMO and open-loop
// unstable plants. Accepted designs are checked for what the method promises (closed loop
// stable, certified Eq. (4) norm <= gamma, Q(0) = 1 with an integrator in K_DOB) and against
// references computed outside the project: closed forms, and GNU Octave's control package.
// Refused ones must name the cause.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "analysis/dob_analysis.hpp"
#include "analysis/freqresp.hpp"
#include "analysis/hinf_norm.hpp"
#include "lti/interconnect.hpp"
#include "lti/transfer_function.hpp"
#include "synthesis/dob.hpp"
#include "synthesis/loop_shaping.hpp"
#include "synthesis/ncf.hpp"
#include "verify/checks.hpp"

using namespace dobshape;
using cd = std::complex<double>;

namespace {

StateSpace tf(std::vector<double> num, std::vector<double> den) { return to_ss(TransferFunction(std::move(num), std::move(den))); }

/// [[a, b], [c, d]] of SISO models, minimal.
StateSpace tf2x2(const StateSpace& a, const StateSpace& b, const StateSpace& c, const StateSpace& d) {
    return minreal(vstack(hstack(a, b), hstack(c, d))).sys;
}

StateSpace diag2(const StateSpace& w) { return append(w, w); }

/// The properties the method promises for an accepted design (positive feedback u = K y):
/// the loop of G and K internally stable (closed-loop matrix assembled directly from the four
/// matrices of each model), the loop of G_s and K_inf too, and the certified upper bound of the
/// Eq. (4) norm at most gamma (1e-8: rounding of the Riccati solutions and of Eq. (14), the
/// tolerance of the design tool's own check).
void check_promises(const StateSpace& G, const LoopShapingDesign& d) {
    CHECK(verify::closed_loop_abscissa_direct(G, d.K) < 0.0);
    CHECK(verify::closed_loop_abscissa_direct(d.Gs, d.K_inf) < 0.0);
    const HinfNormResult h = hinf_norm(robust_stability_tf(d.Gs, d.K_inf, normalized_lcf(d.Gs, d.margin)));
    REQUIRE(h.ok);
    CHECK(h.upper <= d.gamma * (1.0 + 1e-8));
}

/// A reference point of K(jw): w and the entries row by row.
struct KPoint {
    double w;
    std::vector<cd> k;
};

/// max over the points of max_ij |K_ij(jw) - ref_ij| / max_ij |ref_ij|.
double k_response_error(const StateSpace& K, const std::vector<KPoint>& ref) {
    const FrequencyResponse fk(K);
    double worst = 0.0;
    for (const KPoint& p : ref) {
        const MatrixXcd h = fk.at(p.w);
        REQUIRE(static_cast<std::size_t>(h.size()) == p.k.size());
        double scale = 0.0, err = 0.0;
        for (Index i = 0; i < h.rows(); ++i)
            for (Index j = 0; j < h.cols(); ++j) {
                const cd r = p.k[static_cast<std::size_t>(i * h.cols() + j)];
                scale = std::max(scale, std::abs(r));
                err = std::max(err, std::abs(h(i, j) - r));
            }
        worst = std::max(worst, err / scale);
    }
    return worst;
}

// References: GNU Octave 7.3, control package 3.4.0, on the same plants and weights (Octave's
// own realizations; the script is tests/octave/integral_references.m, not part of the build):
// gamma_min = (1 + rho(XZ))^(1/2) with X, Z from Octave's care() (SLICOT SB02OD) for W2 G W1,
// and K = ncfsyn(G, W1, W2, factor) (SLICOT SB10ID, K = W1 Ks W2, positive feedback), K(jw) by
// freqresp. Printed with 17 digits.
// Tolerances: gamma_min to 1e-8 relative (two Riccati solvers on different realizations agree
// to ~1e-9 on the stiffest case here), K(jw) to 1e-7 of its largest entry (the central
// controllers at the same factor, rounding of gamma_min and of the Riccati solutions).

}  // namespace

TEST_CASE("integral weight W1 = (s + 2)/s on the disturbance process (S&P Sec. 9.4): Octave reference",
          "[synthesis][integral]") {
    // G = 200/((10 s + 1)(0.05 s + 1)^2), the disturbance process of Skogestad & Postlethwaite,
    // with the loop-shaping weight W1 = (s + 2)/s of their Glover-McFarlane example.
    const StateSpace G = tf({200.0}, {0.025, 1.0025, 10.1, 1.0});
    const StateSpace W1 = tf({1.0, 2.0}, {1.0, 0.0});
    const StateSpace one = StateSpace::gain(MatrixXd::Ones(1, 1));
    const LoopShapingDesign d = ncfsyn(G, W1, one);
    CHECK(std::abs(d.margin.gamma_min - 2.3387667449338663) <= 1e-8 * 2.3387667449338663);
    const std::vector<KPoint> ref = {
        {0.01, {{-0.56447843186790392, 85.394960069916237}}},
        {0.1, {{-0.56448337135404736, 8.5370957554419622}}},
        {1, {{-0.56498116978047075, 0.82969464210148391}}},
        {10, {{-0.62174319304458736, -0.1616241770036656}}},
        {100, {{-0.85930334127292529, 0.88795741932753147}}},
    };
    CHECK(k_response_error(d.K, ref) <= 1e-7);
    check_promises(G, d);
    // K carries the integrator of W1: |K(jw)| grows like 1/w toward w = 0
    CHECK(verify::poles_at_origin(W1, 1e3 * std::numeric_limits<double>::epsilon()) == 1);
    const double k6 = std::abs(evalfr(d.K, cd(0.0, 1e-6))(0, 0)), k7 = std::abs(evalfr(d.K, cd(0.0, 1e-7))(0, 0));
    CHECK(k7 / k6 == Approx(10.0).epsilon(1e-6));
}

TEST_CASE("double-integrator servo G = 1/s^2 with W1 = (2s + 1)/s: Octave reference", "[synthesis][integral]") {
    const StateSpace G = tf({1.0}, {1.0, 0.0, 0.0});
    const StateSpace W1 = tf({2.0, 1.0}, {1.0, 0.0});
    const LoopShapingDesign d = ncfsyn(G, W1, StateSpace::gain(MatrixXd::Ones(1, 1)));
    CHECK(std::abs(d.margin.gamma_min - 3.0960095633330256) <= 1e-8 * 3.0960095633330256);
    const std::vector<KPoint> ref = {
        {0.01, {{-1.0599925482060377, 31.022264071454028}}},
        {0.1, {{-1.0639302479381225, 2.9845563316591974}}},
        {1, {{-1.4369552040685785, -0.78483412066600811}}},
        {10, {{-4.0979743938043178, 1.9434177058789031}}},
        {100, {{-0.092331703666084286, 0.6817615941073778}}},
    };
    CHECK(k_response_error(d.K, ref) <= 1e-7);
    check_promises(G, d);
}

TEST_CASE("2x2 open-loop unstable plant with W1 = diag((s + 2)/s): Octave reference", "[synthesis][integral][mimo]") {
    const StateSpace G = tf2x2(tf({1.0}, {1.0, -1.0}), tf({2.0}, {1.0, 3.0}), tf({1.0}, {1.0, 2.0}), tf({1.0}, {1.0, 1.0}));
    const StateSpace W1 = diag2(tf({1.0, 2.0}, {1.0, 0.0}));
    const LoopShapingDesign d = ncfsyn(G, W1, StateSpace::gain(MatrixXd::Identity(2, 2)));
    CHECK(std::abs(d.margin.gamma_min - 3.7359361536787463) <= 1e-8 * 3.7359361536787463);
    const std::vector<KPoint> ref = {
        {0.01, {{-2.0251572674616449, 85.749330069829227}, {0.39462969417436816, 29.367711086174268},
                {0.24742075817354495, 34.5231829685939}, {-0.48717488973286116, 79.504336756441546}}},
        {0.1, {{-2.0240897980787462, 8.5727915256213407}, {0.39581862659733497, 2.961064351608707},
               {0.2482608452433796, 3.4643726630261567}, {-0.48705263012326688, 7.9564826597289109}}},
        {1, {{-1.9864119107637475, 0.75796730839834403}, {0.49289893075576163, 0.49930208030449652},
             {0.30813378226560406, 0.43176679497200998}, {-0.4804926073768101, 0.85089542754095127}}},
        {10, {{-2.5527357341333854, 1.2001655139475884}, {0.70570355827475095, -0.46042036129594588},
              {0.3094602387921227, -0.2113504518869895}, {-0.13566001144647749, 0.32063066239097815}}},
        {100, {{-0.092704889196790013, 0.53258581981165676}, {0.018916096872656992, -0.13029503755507882},
               {0.0082699050914426288, -0.057429305389422529}, {-0.0022103762233440303, 0.040336067689824215}}},
    };
    CHECK(k_response_error(d.K, ref) <= 1e-7);
    check_promises(G, d);
}

TEST_CASE("integrator in the output weight W2 = (s + 3)/s: Octave reference", "[synthesis][integral]") {
    const StateSpace G = tf({10.0}, {0.1, 1.1, 1.0});  // 10/((s + 1)(0.1 s + 1))
    const StateSpace W1 = StateSpace::gain(MatrixXd::Constant(1, 1, 2.0));
    const StateSpace W2 = tf({1.0, 3.0}, {1.0, 0.0});
    LoopShapingOptions o;
    o.gamma_factor = 1.5;
    const LoopShapingDesign d = ncfsyn(G, W1, W2, o);
    CHECK(std::abs(d.margin.gamma_min - 2.0726377147647321) <= 1e-8 * 2.0726377147647321);
    const std::vector<KPoint> ref = {
        {0.01, {{-1.063576012717423, 240.83476029151026}}},
        {0.1, {{-1.0636016779527313, 24.080543365084292}}},
        {1, {{-1.0661673302039127, 2.378820493310676}}},
        {10, {{-1.3015747019435957, 0.040737133541840387}}},
        {100, {{-0.25731579194573667, 0.7424100846968319}}},
    };
    CHECK(k_response_error(d.K, ref) <= 1e-7);
    check_promises(G, d);
}

TEST_CASE("2x2 unstable plant with an integrator, W1 = diag((s + 1)/s), W2 = diag(10/(s + 10)): Octave reference",
          "[synthesis][integral][mimo]") {
    const StateSpace G =
        tf2x2(tf({1.0}, {1.0, 0.0}), tf({1.0}, {1.0, 2.0}), tf({-1.0}, {1.0, 1.0}), tf({2.0}, {1.0, -0.5}));
    const StateSpace W1 = diag2(tf({1.0, 1.0}, {1.0, 0.0}));
    const StateSpace W2 = diag2(tf({10.0}, {1.0, 10.0}));
    LoopShapingOptions o;
    o.gamma_factor = 1.2;
    const LoopShapingDesign d = ncfsyn(G, W1, W2, o);
    CHECK(std::abs(d.margin.gamma_min - 2.0520982276520812) <= 1e-8 * 2.0520982276520812);
    const std::vector<KPoint> ref = {
        {0.01, {{-1.0442721847154461, 48.471594732849624}, {0.10370482166317439, -6.8260293055262782},
                {-0.14905733655935685, 6.3868726774968305}, {-1.114199444352199, 45.911827123518947}}},
        {0.1, {{-1.0455082208834574, 4.8791627129357549}, {0.10577859158883371, -0.654241211568938},
               {-0.1556369391390863, 0.58601350053553625}, {-1.116507315617443, 4.6026768198346559}}},
        {1, {{-0.94810642363765107, 0.92142496171452848}, {0.3147045385609355, 0.10471652653947819},
             {-0.53450483195434684, -0.071352743279020636}, {-1.126342627864934, 0.73700827638979238}}},
        {10, {{0.12638886881028641, 0.29694101935811978}, {0.016461289066588045, -0.25221972265400788},
              {0.00081407864849907148, 0.25590330814767592}, {-0.16968204986058477, 0.68751609650169476}}},
        {100, {{0.004710625641891837, 0.00062312181316751111}, {-0.0048846108294580718, -0.00097417491810843711},
               {0.0049593862223439606, 0.00095832596805637681}, {0.016214339922240945, 0.0035916232002326026}}},
    };
    CHECK(k_response_error(d.K, ref) <= 1e-7);
    check_promises(G, d);
}

TEST_CASE("closed forms: an integrator has eps_max = 1/sqrt(2), a double integrator sin(pi/8)", "[synthesis][integral]") {
    // G_s = k/s (G = 1/(s + 1), W1 = k (s + 1)/s: the weight's zero cancels the stable plant pole,
    // a hidden stable mode, still stabilizable). With A = 0, B = 1, C = k the Riccati equations
    // (6) are -X^2 + k^2 = 0 and -k^2 Z^2 + 1 = 0: X = k, Z = 1/k, XZ = 1, gamma_min = sqrt(2)
    // whatever k. Eq. (14): F = -k, L = 2 - gamma^2, H = gamma^2 / L, so
    // K_inf = k H / (s + k (1 - H)) and K = W1 K_inf.
    const double k = 3.0;
    const StateSpace G = tf({1.0}, {1.0, 1.0});
    const StateSpace W1 = tf({k, k}, {1.0, 0.0});
    const LoopShapingDesign d = ncfsyn(G, W1, StateSpace::gain(MatrixXd::Ones(1, 1)));
    CHECK(std::abs(d.margin.gamma_min - std::sqrt(2.0)) <= 1e-12);
    const double g2 = d.gamma * d.gamma, H = g2 / (2.0 - g2);
    for (double w : {1e-3, 0.1, 1.0, 3.0, 10.0, 1e3}) {
        const cd s(0.0, w);
        const cd kref = k * (s + 1.0) / s * (k * H / (s + k * (1.0 - H)));
        // 1e-10: a two-state controller from two scalar Riccati solutions, rounding only
        CHECK(std::abs(evalfr(d.K, s)(0, 0) - kref) <= 1e-10 * std::abs(kref));
    }
    check_promises(G, d);

    // G = 1/s^2 (poles on the axis, no weights): the LQR-type solutions are
    // X = Z = [[sqrt 2, 1], [1, sqrt 2]] in the (position, velocity) coordinates, rho(XZ) =
    // 3 + 2 sqrt 2, gamma_min = sqrt(4 + 2 sqrt 2) = 1/sin(pi/8).
    const StateSpace G2 = tf({1.0}, {1.0, 0.0, 0.0});
    const StateSpace one = StateSpace::gain(MatrixXd::Ones(1, 1));
    const LoopShapingDesign d2 = ncfsyn(G2, one, one);
    CHECK(std::abs(d2.margin.eps_max - std::sin(M_PI / 8.0)) <= 1e-12);
    check_promises(G2, d2);
}

TEST_CASE("Q-filter with an integrator in K_DOB: Q(0) = 1 exactly, Eq. (9) = Eq. (10) there",
          "[synthesis][integral][dob]") {
    const StateSpace G = tf({200.0}, {0.025, 1.0025, 10.1, 1.0});
    const LoopShapingDesign d = ncfsyn(G, tf({1.0, 2.0}, {1.0, 0.0}), StateSpace::gain(MatrixXd::Ones(1, 1)));
    const StateSpace Q = q_filter(G, d.K);  // Eq. (10)
    REQUIRE(Q.is_stable());
    // 1 - Q = (1 - K G)^-1 vanishes at s = 0: Q(0) = 1 exactly. The computed value must equal 1
    // to the rounding bound of evaluating the realization at 0 (no looser tolerance).
    const double q0 = std::abs(evalfr(Q, cd(0.0, 0.0))(0, 0) - 1.0);
    CHECK(q0 <= verify::evaluation_rounding_bound(Q, {0.0})[0]);
    const QFilterAnalysis a = analyze_q_filter(G, d.K);
    CHECK(std::abs(a.dc_gain_db) <= 20.0 / std::log(10.0) * verify::evaluation_rounding_bound(a.Q, {0.0})[0]);
    // Eq. (9) pointwise: at w = 0, where K is infinite, in its limit form K(K - G^-1)^-1 -> 1
    const std::vector<double> w = {0.0, 1e-4, 1e-2, 1.0, 10.0, 1e3};
    const std::vector<cd> q9 = q_eq9_pointwise(G, d.K, w);
    CHECK(q9[0] == cd(1.0, 0.0));
    for (std::size_t i = 1; i < w.size(); ++i) {
        const cd q = evalfr(Q, cd(0.0, w[i]))(0, 0);
        CHECK(std::abs(q9[i] - q) <= 1e-9 * std::abs(q) + verify::evaluation_rounding_bound(Q, {w[i]})[0]);
    }
    // and the low-frequency gain of 1 - Q falls like |s|: integral action
    const double s1 = std::abs(1.0 - evalfr(Q, cd(0.0, 1e-3))(0, 0)), s2 = std::abs(1.0 - evalfr(Q, cd(0.0, 1e-4))(0, 0));
    CHECK(s1 / s2 == Approx(10.0).epsilon(1e-3));
}

TEST_CASE("weights: poles anywhere accepted, zeros on or right of the axis refused with the zero named",
          "[synthesis][integral]") {
    const StateSpace G = tf({1.0}, {1.0, 1.0});
    const StateSpace one = StateSpace::gain(MatrixXd::Ones(1, 1));
    // a zero at s = 0 (derivative action) is not minimum phase
    CHECK_THROWS_WITH(ncfsyn(G, tf({1.0, 0.0}, {1.0, 1.0}), one),
                      "ncfsyn: weight W1 is not minimum phase: a zero at s = 0 (the method needs the weights' finite "
                      "zeros in the open left half-plane; its poles may lie anywhere, e.g. an integrator)");
    CHECK_THROWS_WITH(ncfsyn(G, one, tf({1.0, -2.0}, {1.0, 1.0})), Catch::StartsWith("ncfsyn: weight W2 is not minimum phase: a zero at s = 2 "));
    // an oscillator weight (poles +-2j: rejection of a 2 rad/s sinusoid) and an unstable one are
    // accepted: G_s is stabilizable and detectable, K carries the poles, the loop is stable
    const LoopShapingDesign dosc = ncfsyn(G, tf({1.0, 1.0, 4.0}, {1.0, 0.0, 4.0}), one);
    check_promises(G, dosc);
    const LoopShapingDesign dun = ncfsyn(G, tf({1.0, 1.0}, {1.0, -1.0}), one);
    check_promises(G, dun);
    CHECK_FALSE(dun.K.is_stable());
}

TEST_CASE("refusals name the cause: a weight pole cancelled by a plant zero, an unstabilizable plant",
          "[synthesis][integral]") {
    const StateSpace one = StateSpace::gain(MatrixXd::Ones(1, 1));
    const StateSpace integ = tf({1.0, 2.0}, {1.0, 0.0});
    const StateSpace Gz = tf({1.0, 0.0}, {1.0, 2.0, 1.0});  // s/(s + 1)^2: a zero at s = 0
    // W1 = (s + 2)/s, then G: the integrator's mode does not reach the output (not detectable)
    CHECK_THROWS_WITH(ncfsyn(Gz, integ, one),
                      "ncfsyn: W2 G W1 is not detectable: the pole of W1 at s = 0 (an integrator) cancels the plant's "
                      "zero at s = 0, so that mode of the shaped plant does not reach the output and no controller "
                      "stabilizes it (remove that pole from W1, or move it)");
    // G, then W2 = (s + 2)/s: the input does not reach it (not stabilizable)
    CHECK_THROWS_WITH(ncfsyn(Gz, one, integ),
                      "ncfsyn: W2 G W1 is not stabilizable: the pole of W2 at s = 0 (an integrator) cancels the "
                      "plant's zero at s = 0, so the input does not reach that mode of the shaped plant and no "
                      "controller stabilizes it (remove that pole from W2, or move it)");
    CHECK_THROWS_AS(ncfsyn(Gz, integ, one), NumericalFailure);
    // an oscillator weight against plant zeros at +-2j
    const StateSpace Gosc = tf({1.0, 0.0, 4.0}, {1.0, 3.0, 3.0, 1.0});
    CHECK_THROWS_WITH(ncfsyn(Gosc, tf({1.0, 1.0, 4.0}, {1.0, 0.0, 4.0}), one),
                      Catch::StartsWith("ncfsyn: W2 G W1 is not detectable: the pole of W1 at s = 0 +- 2j cancels the "
                                        "plant's zero at s = 0 +- 2j"));
    const StateSpace zero = StateSpace::gain(MatrixXd::Zero(1, 1));
    // MIMO: W1 = diag((s + 2)/s) against a plant with a transmission zero at s = 0 in channel 1
    const StateSpace Gm = tf2x2(tf({1.0, 0.0}, {1.0, 1.0}), zero, zero, tf({1.0}, {1.0, 1.0}));
    CHECK_THROWS_WITH(ncfsyn(Gm, diag2(integ), StateSpace::gain(MatrixXd::Identity(2, 2))),
                      Catch::StartsWith("ncfsyn: W2 G W1 is not detectable: the pole of W1 at s = 0 (an integrator) "
                                        "cancels the plant's zero at s = 0"));
    // the plant's own realization: an unstable mode the input cannot reach
    MatrixXd A(2, 2);
    A << 1, 0, 0, -1;
    const StateSpace bad(A, (MatrixXd(2, 1) << 0, 1).finished(), (MatrixXd(1, 2) << 1, 1).finished(), MatrixXd::Zero(1, 1));
    CHECK_THROWS_WITH(ncfsyn(bad, integ, one),
                      "ncfsyn: the plant is not stabilizable: its mode at s = 1 is not reached by the input (PBH), "
                      "so no controller stabilizes it");
    // a plant zero at s = 0 with an integral weight on the *other* side of a plant pole at 0 is
    // fine: G = 1/s has no zero, and W1 = (s + 2)/s gives a double integrator in G_s
    const StateSpace Gi = tf({1.0}, {1.0, 0.0});
    check_promises(Gi, ncfsyn(Gi, integ, one));
}
