// The allocation-free evaluation paths of FrequencyResponse (evaluate_siso, at_into) against
// at(): same arithmetic, so the results must be bit-identical.
#include <catch2/catch.hpp>

#include <complex>
#include <limits>
#include <vector>

#include "analysis/freqresp.hpp"
#include "design.hpp"

using namespace dobshape;

TEST_CASE("evaluate_siso and at_into are bit-identical to at()", "[freqresp]") {
    const auto& pd = paper::paper_design();
    const std::vector<double> w = logspace(-1.0, 6.0, 2000);
    const FrequencyResponse fr(pd.x.Gs);
    std::vector<std::complex<double>> g;
    fr.evaluate_siso(w, g);
    REQUIRE(g.size() == w.size());
    MatrixXcd G;
    std::size_t mismatches = 0;
    for (std::size_t k = 0; k < w.size(); ++k) {
        const MatrixXcd ref = fr.at(w[k]);
        fr.at_into(w[k], G);
        // exact equality: the same operations in the same order (no tolerance needed)
        if (g[k] != ref(0, 0) || G != ref) ++mismatches;
    }
    CHECK(mismatches == 0);
    // a MIMO model goes through at_into's general path and is rejected by evaluate_siso
    const FrequencyResponse full(pd.full.Gs);
    REQUIRE(full.nu() > 1);
    full.at_into(10.0, G);
    CHECK(G == full.at(10.0));
    CHECK_THROWS_AS(full.evaluate_siso(w, g), InvalidArgument);
    CHECK_THROWS_AS(fr.evaluate_siso({1.0, -1.0}, g), InvalidArgument);
    CHECK_THROWS_AS(fr.at_into(std::numeric_limits<double>::quiet_NaN(), G), InvalidArgument);
}

TEST_CASE("evaluate_siso gives +inf at a pole on the contour, and D for a static gain", "[freqresp]") {
    // integrator 1/s at w = 0
    const StateSpace integ(MatrixXd::Zero(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1));
    std::vector<std::complex<double>> g;
    FrequencyResponse(integ).evaluate_siso({0.0, 2.0}, g);
    CHECK(g[0].real() == std::numeric_limits<double>::infinity());
    CHECK(g[1] == FrequencyResponse(integ).at(2.0)(0, 0));
    const StateSpace gain(MatrixXd(0, 0), MatrixXd(0, 1), MatrixXd(1, 0), MatrixXd::Constant(1, 1, 3.0));
    FrequencyResponse(gain).evaluate_siso({0.0, 5.0}, g);
    CHECK(g[0] == std::complex<double>(3.0, 0.0));
    CHECK(g[1] == std::complex<double>(3.0, 0.0));
}
