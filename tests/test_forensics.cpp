// Tests of the forensics helpers (paper_repro/lib/forensics.hpp).
#include <catch2/catch.hpp>

#include <cmath>

#include "case_study.hpp"
#include "design.hpp"
#include "forensics.hpp"
#include "core/error.hpp"

using namespace dobshape;
using namespace dobshape::paper;
namespace fx = dobshape::paper::forensics;

TEST_CASE("half_unit of a 2-significant-digit coefficient", "[forensics]") {
    // Exact decimal results up to one rounding of pow/multiply: relative 1e-15.
    CHECK(fx::half_unit(4.5e5, 2) == Approx(0.05e5).epsilon(1e-15));
    CHECK(fx::half_unit(1.1e11, 2) == Approx(0.05e11).epsilon(1e-15));
    CHECK(fx::half_unit(0.0035, 2) == Approx(0.00005).epsilon(1e-15));
    CHECK(fx::half_unit(510.5, 4) == Approx(0.05).epsilon(1e-15));
    CHECK_THROWS_AS(fx::half_unit(0.0, 2), InvalidArgument);
    CHECK_THROWS_AS(fx::half_unit(1.0, 0), InvalidArgument);
}

TEST_CASE("printed coefficients of the weights of Eq. (13)", "[forensics]") {
    // W_DOB1: 3 + 3 printed coefficients; W_x1: 4 + 4 (the monic s^4 is exact).
    CHECK(fx::printed_coefficients(w_dob1_tf()).size() == 6);
    const auto cx = fx::printed_coefficients(w_x1_tf());
    REQUIRE(cx.size() == 8);
    for (const auto& c : cx) CHECK(!(c.numerator == false && c.index == 0));
}

TEST_CASE("uniform01 is deterministic and in the half-open unit interval", "[forensics]") {
    std::uint64_t a = 42, b = 42;
    for (int i = 0; i < 1000; ++i) {
        const double u = fx::uniform01(a);
        CHECK(u == fx::uniform01(b));
        CHECK(u >= 0.0);
        CHECK(u < 1.0);
    }
}

TEST_CASE("channel_eps_max matches the design's margin and the envelope is bracketed", "[forensics]") {
    const CaseStudy& cs = case_study();
    // Same construction as ncfsyn (balanced series, then Eq. 5): equal up to rounding, 1e-12.
    CHECK(fx::channel_eps_max(w_x1_tf(), cs.Gx) == Approx(paper_design().x.margin.eps_max).epsilon(1e-12));
    const auto coeffs = fx::printed_coefficients(w_dob1_tf());
    const auto sweep = fx::interval_sweep(w_dob1_tf(), coeffs, cs.Gx);
    const auto corners = fx::directed_corners(w_dob1_tf(), sweep, cs.Gx);
    const auto vx = fx::vertex_extremes(w_dob1_tf(), coeffs, cs.Gx);
    CHECK(vx.vertices == 64);
    // Both directed corners are vertices of the box, so the enumeration bounds them exactly.
    CHECK(vx.hi >= corners.eps_up);
    CHECK(vx.lo <= corners.eps_down);
    REQUIRE(vx.argmax.size() == coeffs.size());
    for (std::size_t i = 0; i < coeffs.size(); ++i)
        CHECK(std::abs(std::abs(vx.argmax[i] - coeffs[i].value) - coeffs[i].half_unit) <= 1e-12 * std::abs(coeffs[i].value));
    const auto env = fx::monte_carlo(w_dob1_tf(), coeffs, cs.Gx, 20, 7);
    CHECK(env.values.size() + env.rejected == 20);
    CHECK(env.lo <= env.hi);
}
