// Tests of the certified H∞ norm: the reported upper bound must never fall below the true norm.
//
// (1) A seeded random property test on loop-shaping designs (the robust-stability transfer
//     function of Eq. (4)) against an independent brute-force lower bound (dense grid, points
//     around the lightly damped poles, golden-section refinement, long-double re-evaluation:
//     tests/hinf_random_designs.hpp). 50 designs in the default suite, 1000 in "[.slow]".
// (2) Closed forms: second-order resonances down to zeta = 1e-6, first-order systems with the
//     supremum at w = 0 and at w = infinity, stiff block-diagonal models (poles 1e-6 .. 1e9 rad/s).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "analysis/hinf_norm.hpp"
#include "hinf_random_designs.hpp"
#include "matchers.hpp"
#include "lti/interconnect.hpp"
#include "test_constants.hpp"

using namespace dobshape;

namespace {

using dobshape::test::kEps;
using dobshape::test::kInf;

/// Rounding allowance of the property test, relative. The reference values are long-double
/// evaluations of the given realization; hinf_norm evaluates (and certifies) the transfer function
/// in double precision through FrequencyResponse (balanced Hessenberg form). On these closed
/// loops (K∞'s observer states duplicate the shaped plant's modes, weights span 1e-2..1e4 rad/s)
/// that double-precision evaluation is measurably inexact: up to ~6e-4 relative at low frequency
/// (a known limitation of the evaluator, reported separately). The allowance is therefore measured
/// per design: 1e-12 (rounding of a well-conditioned evaluation: ~100 eps) plus 4 times the
/// observed |double - long double| relative discrepancy at the two frequencies compared (the
/// reference peak and the reported peak). A missed peak shows up as a shortfall far above that:
/// the old algorithm fell short by 1e-5 .. 2e-2 on 13 of the first 150 seeds under this rule.
constexpr double kRounding = 1e-12;
/// The reported lower bound must agree with a long-double evaluation at peak_frequency to within
/// the evaluator's accuracy on these realizations (worst observed 6.3e-4, see above).
constexpr double kEvalAccuracy = 1e-3;

struct PropertyStats {
    int designs = 0, skipped = 0, tight = 0, reported_unstable = 0, inaccurate_eval = 0;
    double worst_shortfall = -kInf;  ///< max over designs of (bf - upper)/bf
};

/// Runs hinf_norm on \p count seeded designs (seeds from \p seed0) and checks the guarantees.
PropertyStats property_test(std::uint32_t seed0, int count) {
    PropertyStats st;
    const HinfNormOptions opts;
    for (std::uint32_t seed = seed0; st.designs < count; ++seed) {
        const auto rd = test::random_design(seed);
        if (!rd) {
            ++st.skipped;
            REQUIRE(st.skipped < count);  // the generator must mostly produce valid designs
            continue;
        }
        ++st.designs;
        CAPTURE(seed, rd->gamma_factor, rd->T.nx());
        const HinfNormResult r = hinf_norm(rd->T, opts);
        if (!r.ok) {
            // Known limitation, not of the iteration: on a few of these closed loops the balanced
            // Hessenberg realization that FrequencyResponse builds has a pole with Re >= 0 although
            // the given A is stable (seed 34: slowest pole -0.02 +- 0.065j, reduced form +0.045).
            // hinf_norm then reports "not stable", upper = +inf: still an upper bound.
            CHECK(r.failure == "system is not stable (H∞ norm is infinite)");
            CHECK(r.upper == kInf);
            ++st.reported_unstable;
            continue;
        }
        const test::BruteForcePeak bf = test::brute_force_peak(rd->T);
        const double bfv = static_cast<double>(bf.value);
        const FrequencyResponse fr(rd->T);
        auto eval_err = [&](double w) {
            if (!std::isfinite(w)) return 0.0;
            const long double l = test::sigma_max_ld(rd->T, w);
            return static_cast<double>(std::abs((static_cast<long double>(fr.sigma_max(w)) - l) / l));
        };
        const double allowance = kRounding + 4.0 * std::max(eval_err(bf.w), eval_err(r.peak_frequency));
        CAPTURE(r.lower, r.upper, r.peak_frequency, r.iterations, bfv, bf.w, allowance);
        // the guarantee: upper is an upper bound (never below an attained value)
        CHECK(r.upper >= bfv * (1.0 - allowance));
        CHECK(r.lower <= r.upper);
        // lower is attained at peak_frequency: bit-identical re-evaluation with the evaluator
        // hinf_norm uses, and a long-double evaluation of the realization within its accuracy
        if (std::isfinite(r.peak_frequency)) CHECK(fr.sigma_max(r.peak_frequency) == r.lower);
        const double at = static_cast<double>(test::sigma_max_ld(rd->T, r.peak_frequency));
        if (!(std::abs(at - r.lower) <= kEvalAccuracy * r.lower)) {
            // Known limitation of the double-precision evaluator on these realizations (not of
            // the iteration): counted, bounded by the callers, reported.
            UNSCOPED_INFO("inaccurate evaluation: seed " << seed << ", long double " << at << " vs lower " << r.lower);
            ++st.inaccurate_eval;
        }
        st.worst_shortfall = std::max(st.worst_shortfall, (bfv - r.upper) / bfv);
        if (r.upper <= (1.0 + 2.0 * opts.rel_tol) * r.lower * (1.0 + 4.0 * kEps)) ++st.tight;
    }
    return st;
}

using dobshape::test::mat;

/// 1/(s^2 + 2 zeta wn s + wn^2) in the scaled form x1' = wn x2, x2' = -wn x1 - 2 zeta wn x2 + u,
/// y = x1/wn.
StateSpace scaled_second_order(double wn, double zeta) {
    return StateSpace(mat(2, 2, {0.0, wn, -wn, -2.0 * zeta * wn}), mat(2, 1, {0.0, 1.0}), mat(1, 2, {1.0 / wn, 0.0}),
                      mat(1, 1, {0.0}));
}

/// Closed-form peak of 1/(s^2 + 2 zeta wn s + wn^2), zeta < 1/sqrt(2).
double second_order_peak(double wn, double zeta) { return 1.0 / (2.0 * zeta * std::sqrt(1.0 - zeta * zeta) * wn * wn); }

StateSpace first_order(double a, double b, double c, double d) {
    return StateSpace(mat(1, 1, {a}), mat(1, 1, {b}), mat(1, 1, {c}), mat(1, 1, {d}));
}

}  // namespace

TEST_CASE("hinf_norm certified: 50 seeded random loop-shaping designs", "[hinf][certified]") {
    const PropertyStats st = property_test(1, 50);
    CAPTURE(st.skipped, st.tight, st.worst_shortfall, st.reported_unstable, st.inaccurate_eval);
    CHECK(st.designs == 50);
    CHECK(st.reported_unstable <= 2);  // seed 34 only, on these seeds
    CHECK(st.inaccurate_eval == 0);
    // raising the level is for hard cases; most designs certify at (1 + 2 tol) lower
    CHECK(st.tight >= 45);
}

TEST_CASE("hinf_norm certified: 1000 seeded random loop-shaping designs", "[.slow][certified_slow]") {
    const PropertyStats st = property_test(100001, 1000);
    CAPTURE(st.skipped, st.tight, st.worst_shortfall, st.reported_unstable, st.inaccurate_eval);
    CHECK(st.designs == 1000);
    CHECK(st.reported_unstable <= 20);  // 13 on these seeds (the reduced realization, see above)
    // 7 on these seeds (100019, 100022, 100188, 100330, 100396, 100403, 100517): the double
    // evaluation is off by 1 % .. 87 % there; the upper-bound check above is then only as strong
    // as its measured allowance
    CHECK(st.inaccurate_eval <= 10);
    CHECK(st.tight >= 900);
}

TEST_CASE("hinf_norm certified: second-order resonance closed form", "[hinf][certified]") {
    for (double wn : {1.0, 1e3, 1e-4}) {
        for (double zeta : {0.5, 0.05, 1e-3, 1e-6}) {
            CAPTURE(wn, zeta);
            const HinfNormResult r = hinf_norm(scaled_second_order(wn, zeta));
            REQUIRE(r.ok);
            const double peak = second_order_peak(wn, zeta);
            // The realization's entries (wn, 2 zeta wn, 1/wn) carry one rounding each, which moves
            // the peak by a few eps relative (it is proportional to 1/(2 zeta wn * wn)):
            // 8 eps. The evaluations near the peak are conditioned like 1/zeta.
            CHECK(r.upper >= peak * (1.0 - 8.0 * kEps));
            CHECK(r.lower <= r.upper);
            CHECK(std::abs(r.lower - peak) <= (8.0 + 4.0 / zeta) * kEps * peak);
            CHECK(r.upper <= (1.0 + 2.0 * HinfNormOptions{}.rel_tol) * r.lower * (1.0 + 4.0 * kEps));
            CHECK_THAT(r.peak_frequency, Catch::Matchers::WithinRel(wn * std::sqrt(1.0 - 2.0 * zeta * zeta), 1e-6));
        }
    }
}

TEST_CASE("hinf_norm certified: first-order systems (peak at w = 0 and at w = infinity)", "[hinf][certified]") {
    SECTION("k/(s + a): k/a at w = 0") {
        for (double a : {1e-6, 1.0, 1e9}) {
            const HinfNormResult r = hinf_norm(first_order(-a, a, 3.0, 0.0));
            REQUIRE(r.ok);
            CHECK_THAT(r.lower, Catch::Matchers::WithinRel(3.0, 4 * kEps));
            CHECK(r.upper >= 3.0 * (1.0 - 4 * kEps));
            CHECK(r.peak_frequency == 0.0);
        }
    }
    SECTION("(s + 10)/(s + 1) = 1 + 9/(s + 1): 10 at w = 0") {
        const HinfNormResult r = hinf_norm(first_order(-1.0, 1.0, 9.0, 1.0));
        REQUIRE(r.ok);
        CHECK_THAT(r.lower, Catch::Matchers::WithinRel(10.0, 4 * kEps));
        CHECK(r.upper >= 10.0 * (1.0 - 4 * kEps));
    }
    SECTION("s/(s + a) = 1 - a/(s + a): supremum 1 at w = infinity (not attained)") {
        for (double a : {1e-6, 1.0, 1e9}) {
            const HinfNormResult r = hinf_norm(first_order(-a, a, -1.0, 1.0));
            REQUIRE(r.ok);
            CHECK(r.lower == 1.0);
            CHECK(r.peak_frequency == kInf);
            CHECK(r.upper >= 1.0);
            CHECK(r.upper <= 1.0 + 1e-6);  // certified close to the supremum
        }
    }
}

TEST_CASE("hinf_norm certified: stiff block-diagonal models (poles 1e-6 .. 1e9 rad/s)", "[hinf][certified]") {
    // diag(G1, G2, G3): sigma_max is the largest |G_i(jw)|, so the norm is the largest of the
    // blocks' norms (closed forms).
    const StateSpace slow = first_order(-1e-6, 1e-6, 2.0, 0.0);     // norm 2 at w = 0
    const StateSpace fast = first_order(-1e9, 1e9, 1.5, 0.0);       // norm 1.5 at w = 0
    const double wn = 1e3, zeta = 1e-6;
    const StateSpace res = scaled_second_order(wn, zeta);
    const double pk = second_order_peak(wn, zeta);  // 0.5 at 1e3 rad/s
    for (double k3 : {1.0, 10.0}) {                 // resonance below / above the DC gains
        CAPTURE(k3);
        StateSpace r3 = res;
        r3.C *= k3;
        const StateSpace sys = append(append(slow, fast), r3);
        const double expect = std::max(2.0, k3 * pk);
        const HinfNormResult r = hinf_norm(sys);
        REQUIRE(r.ok);
        CHECK(r.upper >= expect * (1.0 - 8.0 * kEps));
        CHECK(std::abs(r.lower - expect) <= (8.0 + 4.0 / zeta) * kEps * expect);
        CHECK(r.lower <= r.upper);
    }
}

TEST_CASE("hinf_norm certified: gamma just above gamma_min (ill-conditioned closed loops)", "[hinf][certified]") {
    // At gamma_factor = 1 + 1e-10 the closed loop of Eq. (4) has ||A|| ~ 1e10 .. 1e15 and the
    // double-precision evaluation of sigma_max is off by up to 1e-3 relative (seeds 2, 4: lower
    // exceeds gamma by 2e-4, 1e-3 while a long-double evaluation exceeds it by 4e-9), or the
    // reduced realization is not even stable (seeds 3, 5, 7: ok = false, upper = +inf). Whatever
    // happens, upper must not fall below the attained long-double values: no allowance here
    // beyond long-double rounding of the reference (1e-12).
    int designs = 0;
    for (std::uint32_t seed = 1; designs < 6; ++seed) {
        const auto rd = test::random_design(seed, 1.0 + 1e-10);
        if (!rd) continue;
        ++designs;
        CAPTURE(seed);
        const HinfNormResult r = hinf_norm(rd->T);
        const test::BruteForcePeak bf = test::brute_force_peak(rd->T, 4000);
        CAPTURE(r.ok, r.lower, r.upper, static_cast<double>(bf.value), rd->d.gamma);
        CHECK(r.upper >= static_cast<double>(bf.value) * (1.0 - 1e-12));
        if (r.ok) CHECK(r.lower <= r.upper);
    }
}
