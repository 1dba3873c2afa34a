// Tests of the hypothesis helpers (paper_repro/lib/hypotheses.hpp): the printed Eq. (15) Q in
// the classical DOB against Eq. (15) evaluated directly, reading (b) closed by two routes, the
// coefficient comparison on the printed Q itself, the integrating W_DOB1 variants, and the
// disturbance recalibration against the project's own bisection (slow).
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <numbers>

#include "analysis/freqresp.hpp"
#include "case_study.hpp"
#include "core/error.hpp"
#include "design.hpp"
#include "hypotheses.hpp"
#include "lti/abscissa.hpp"
#include "synthesis/dob.hpp"
#include "synthesis/loop_shaping.hpp"
#include "time_study.hpp"

using namespace dobshape;
using namespace dobshape::paper;
namespace hy = dobshape::paper::hypotheses;
using cd = std::complex<double>;

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;

}  // namespace

TEST_CASE("printed-Q classical DOB equals Eq. (15) evaluated directly", "[hypotheses]") {
    const StateSpace C = hy::printed_q_classical_controller();
    const TransferFunction q = q_printed_tf(), g = plant_tf();
    const FrequencyResponse fc(C), fk(paper_design().x.K);
    const FrequencyResponse fs(hy::sensitivity_of_controller(C));
    // u = (1 - Q)^-1 (K_x (y - r) - Q G^-1 y): r -> u is -K_x/(1 - Q), y -> u is (K_x - Q/G)/(1 - Q);
    // S = (1 - Q)/(1 - G K_x). Polynomials of degree <= 6 evaluated by Horner against a zpk-built
    // realization: rounding times the conditioning of 1 - Q near s = 0 and of the plant's
    // 0.35 %-damped mode; 1e-8 relative leaves a wide margin over the ~1e-12 observed.
    for (const double fz : {0.1, 1.0, 10.0, 50.0, 81.2, 300.0, 3000.0}) {
        const cd s(0.0, kTwoPi * fz);
        const cd qs = q(s), gs = g(s), kx = fk.at(kTwoPi * fz)(0, 0);
        const MatrixXcd h = fc.at(kTwoPi * fz);
        const cd ur = -kx / (1.0 - qs), uy = (kx - qs / gs) / (1.0 - qs);
        CHECK(std::abs(h(0, 0) - ur) <= 1e-8 * std::abs(ur));
        CHECK(std::abs(h(0, 1) - uy) <= 1e-8 * std::abs(uy));
        const cd sref = (1.0 - qs) / (1.0 - gs * kx);
        CHECK(std::abs(fs.at(kTwoPi * fz)(0, 0) - sref) <= 1e-8 * std::abs(sref));
    }
    // the nominal loop is stable (the classical DOB keeps the poles of the K_x loop and of Q)
    CHECK(spectral_abscissa(dob_closed_loop(case_study().Gx, C)) < 0.0);
}

TEST_CASE("reading (b) with an integrating K_DOB: one copy, an asymptotically stable loop", "[hypotheses]") {
    const CaseStudy& cs = case_study();
    const PaperDesign& pd = paper_design();
    LoopShapingOptions opt;
    opt.gamma_factor = kGammaFactor;
    const auto variants = hy::integral_w_dob1_variants();
    const LoopShapingDesign d = ncfsyn(cs.Gx, to_ss(variants.front().w), cs.Wdob2, opt);
    const StateSpace C = dob_controller(cs.Gx, pd.x.K, &d.K, Fig3Reading::Classical);
    CHECK(C.nx() == cs.Gx.nx() + pd.x.K.nx() + d.K.nx());
    CHECK(spectral_abscissa(dob_closed_loop(cs.Gx, C)) < 0.0);
}

TEST_CASE("the coefficient comparison returns 0 half-units on the printed Q itself", "[hypotheses]") {
    const hy::CoefficientMatch m = hy::q_coefficients_against_printed(to_ss(q_printed_tf()));
    REQUIRE(m.formed);
    // poly() of the eigenvalues of a 4-state realization: ~1e-13 relative per coefficient,
    // i.e. ~1e-11 half-units (a half-unit is 1/100 of the coefficient or more)
    CHECK(m.worst_half_units < 1e-8);
    REQUIRE(m.den4.size() == 5);
    CHECK(m.den4[4] == Approx(3.1e11).epsilon(1e-12));
    CHECK(m.num4[3] == Approx(4.9e8).epsilon(1e-10));
    // a Q of lower order cannot be compared
    CHECK_FALSE(hy::q_coefficients_against_printed(to_ss(TransferFunction({1.0}, {1.0, 1.0}))).formed);
}

TEST_CASE("integrating W_DOB1 variants: a pole at s = 0, the printed weight otherwise", "[hypotheses]") {
    const TransferFunction w = w_dob1_tf();
    const auto vs = hy::integral_w_dob1_variants();
    REQUIRE(vs.size() == 5);
    for (const auto& v : vs) CHECK(v.w.den.back() == 0.0);
    // the primary change touches exactly one printed coefficient
    CHECK(vs[0].w.num == w.num);
    CHECK(vs[0].w.den[0] == w.den[0]);
    CHECK(vs[0].w.den[1] == w.den[1]);
    // the PI variants are W (s + a)/s at every frequency (exact products of 2-digit numbers: 1e-14)
    for (std::size_t i = 2; i < vs.size(); ++i) {
        const double a = i == 2 ? 1.0 : (i == 3 ? 10.0 : 100.0);
        for (const double wk : {0.3, 7.0, 505.0, 1e5}) {
            const cd s(0.0, wk);
            const cd ref = w(s) * (s + a) / s;
            CHECK(std::abs(vs[i].w(s) - ref) <= 1e-14 * std::abs(ref) * 10.0);
        }
    }
}

TEST_CASE("calibrate_corner: the corner gives the target error and a bisection brackets it", "[hypotheses][.slow]") {
    const double t_ss = fig7_setup().t_steady;
    const double fc = fig7_setup().corner_hz;
    // the regula falsi stops at 1e-9 relative in the error (calibrate_corner's default)
    CHECK(nodob_error_for_corner(fc, t_ss, kDisturbanceSeed, 2) == Approx(kNoDobClaim).epsilon(1e-9));
    // a second route: 30 bisection steps in log f on a bracket of ±10 % around fc; the slope
    // d log e / d log f is O(1), so both roots agree to ~1e-9 relative: 1e-7 leaves room
    double a = std::log(0.9 * fc), b = std::log(1.1 * fc);
    const double ea = nodob_error_for_corner(std::exp(a), t_ss) - kNoDobClaim;
    REQUIRE((ea <= 0.0) != (nodob_error_for_corner(std::exp(b), t_ss) - kNoDobClaim <= 0.0));
    for (int it = 0; it < 30; ++it) {
        const double mid = 0.5 * (a + b);
        ((nodob_error_for_corner(std::exp(mid), t_ss) - kNoDobClaim <= 0.0) == (ea <= 0.0) ? a : b) = mid;
    }
    CHECK(fc == Approx(std::exp(0.5 * (a + b))).epsilon(1e-7));
}
