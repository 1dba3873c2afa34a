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

TEST_CASE("discrete eps_max of the shaped plant approaches the continuous Eq. (5) value", "[forensics][dare]") {
    const PaperDesign& pd = paper_design();
    const double ec = pd.x.margin.eps_max;
    const fx::DiscreteEps d40 = fx::discrete_eps_max(pd.x.Gs, kSampleRateHz);
    const fx::DiscreteEps d400 = fx::discrete_eps_max(pd.x.Gs, 10.0 * kSampleRateHz);
    const fx::DiscreteEps d4m = fx::discrete_eps_max(pd.x.Gs, 100.0 * kSampleRateHz);
    // three routes to the same number (Hankel norm, bilinear map + CAREs, rho(XZ)): rounding
    // times the conditioning of the sampled stiff plant, 1e-9 relative (observed ~1e-11)
    for (const fx::DiscreteEps* d : {&d40, &d400, &d4m}) {
        CHECK(d->eps_hankel == Approx(d->eps_bilinear).epsilon(1e-9));
        CHECK(d->eps_hankel == Approx(d->eps_rho).epsilon(1e-9));
    }
    // monotone approach, first order in Ts: ten times the rate, about a tenth of the deviation
    const double e1 = std::abs(d40.eps_hankel - ec), e2 = std::abs(d400.eps_hankel - ec), e3 = std::abs(d4m.eps_hankel - ec);
    CHECK(e2 < e1);
    CHECK(e3 < e2);
    CHECK(e1 / e2 == Approx(10.0).epsilon(0.2));  // higher-order terms in Ts: 20 %
    CHECK(e2 / e3 == Approx(10.0).epsilon(0.2));
    CHECK_THROWS_AS(fx::discrete_eps_max(pd.x.Gs, 0.0), InvalidArgument);
}
