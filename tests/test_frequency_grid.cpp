// Tests of frequency_grid(): the grid resolves lightly damped peaks and notches that a plain
// log grid of the same size misses.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "analysis/freqresp.hpp"
#include "analysis/frequency_grid.hpp"
#include "lti/discretize.hpp"
#include "lti/transfer_function.hpp"

using namespace dobshape;

namespace {

double db(double x) { return 20.0 * std::log10(x); }

double max_abs_on(const StateSpace& G, const std::vector<double>& w) {
    double m = 0.0;
    for (const auto& x : freqresp(G, w)) m = std::max(m, std::abs(x(0, 0)));
    return m;
}

double min_abs_on(const StateSpace& G, const std::vector<double>& w) {
    double m = std::numeric_limits<double>::infinity();
    for (const auto& x : freqresp(G, w)) m = std::min(m, std::abs(x(0, 0)));
    return m;
}

StateSpace second_order(double k, double wn, double zeta) {
    return to_ss(TransferFunction({k * wn * wn}, {1.0, 2.0 * zeta * wn, wn * wn}));
}

}  // namespace

// Tolerance 0.1 dB (1.2 % in magnitude): well below what a figure shows (a pixel of Fig. 4(a)
// is ~0.3 dB), and the grid's spacing near the centre (0.07 half-bandwidths, 0.18 at one
// half-bandwidth from it) bounds the loss of a sampled resonance at 10 log10(1 + 0.09^2)
// ~ 0.04 dB: a margin of more than 2.
TEST_CASE("frequency_grid resolves the peak of a lightly damped second-order system within 0.1 dB", "[frequency_grid]") {
    const double k = 7.708, wn = 510.5;  // the plant of Eq. (11), with several dampings
    for (double zeta : {0.001, 0.0035, 0.01, 0.04}) {
        const StateSpace G = second_order(k, wn, zeta);
        const double peak = k / (2.0 * zeta * std::sqrt(1.0 - zeta * zeta));  // at wn sqrt(1 - 2 zeta^2)
        const std::vector<double> w = frequency_grid(G, -1.0, 6.0, 1400);
        const double got = max_abs_on(G, w);
        INFO("zeta = " << zeta << ": grid max " << db(got) << " dB, analytic " << db(peak) << " dB, " << w.size() << " points");
        CHECK(std::abs(db(got) - db(peak)) < 0.1);
        CHECK(got <= peak * (1.0 + 1e-12));  // a sample cannot exceed the true peak (rounding only)
    }
}

TEST_CASE("a plain log grid of the same size misses the paper plant's peak (the test above can fail)", "[frequency_grid]") {
    const double k = 7.708, wn = 510.5, zeta = 0.0035;
    const StateSpace G = second_order(k, wn, zeta);
    const double peak = k / (2.0 * zeta * std::sqrt(1.0 - zeta * zeta));
    const std::size_t n = frequency_grid(G, -1.0, 6.0, 1400).size();
    const double plain = max_abs_on(G, logspace(-1.0, 6.0, n));
    INFO("plain grid of " << n << " points: " << db(plain) << " dB vs " << db(peak) << " dB");
    CHECK(db(peak) - db(plain) > 1.0);
}

TEST_CASE("frequency_grid resolves a notch (lightly damped zeros) within 0.1 dB", "[frequency_grid]") {
    // (s^2 + 2 zz wn s + wn^2) / (s^2 + 2 zp wn s + wn^2): depth zz/zp at wn exactly
    const double wn = 3000.0, zz = 0.002, zp = 0.5;
    const StateSpace N = to_ss(TransferFunction({1.0, 2.0 * zz * wn, wn * wn}, {1.0, 2.0 * zp * wn, wn * wn}));
    const std::vector<double> w = frequency_grid(N, 0.0, 6.0, 600);
    const double depth = zz / zp;  // |N(j wn)|, the minimum to O(zz^2)
    INFO("grid min " << db(min_abs_on(N, w)) << " dB, analytic " << db(depth) << " dB");
    CHECK(std::abs(db(min_abs_on(N, w)) - db(depth)) < 0.1);
    // without the zeros the notch is missed (its poles are well damped)
    FrequencyGridOptions no_zeros;
    no_zeros.include_zeros = false;
    CHECK(db(min_abs_on(N, frequency_grid(N, 0.0, 6.0, 600, no_zeros))) - db(depth) > 1.0);
}

TEST_CASE("frequency_grid: several systems, discrete models, range and arguments", "[frequency_grid]") {
    const StateSpace G1 = second_order(1.0, 100.0, 0.002), G2 = second_order(1.0, 2000.0, 0.002);
    const std::vector<double> w = frequency_grid({&G1, &G2}, 0.0, 5.0, 200);
    CHECK(std::is_sorted(w.begin(), w.end()));
    CHECK(std::adjacent_find(w.begin(), w.end()) == w.end());
    CHECK(w.front() == Approx(1.0));
    CHECK(w.back() == Approx(1e5));
    CHECK(std::abs(db(max_abs_on(G1, w)) - db(1.0 / (2.0 * 0.002))) < 0.1);
    CHECK(std::abs(db(max_abs_on(G2, w)) - db(1.0 / (2.0 * 0.002))) < 0.1);
    // a root outside the range adds nothing
    const std::vector<double> w_lo = frequency_grid(G2, 0.0, 2.5, 200);
    CHECK(w_lo.size() == 200);
    // discrete: the ZOH image of the lightly damped plant is refined below Nyquist
    const double Ts = 1.0 / 40000.0;
    const StateSpace Gd = c2d_zoh(second_order(7.708, 510.5, 0.0035), Ts);
    const std::vector<double> wd = frequency_grid(Gd, 0.0, std::log10(0.99 * std::numbers::pi / Ts), 400);
    CHECK(std::abs(db(max_abs_on(Gd, wd)) - db(7.708 / (2.0 * 0.0035))) < 0.2);  // ZOH moves the peak by O(wn Ts)
    CHECK_THROWS_AS(frequency_grid(G1, 2.0, 1.0, 100), InvalidArgument);
    CHECK_THROWS_AS(frequency_grid(std::vector<const StateSpace*>{}, 0.0, 1.0, 100), InvalidArgument);
    CHECK_THROWS_AS(frequency_grid(std::vector<const StateSpace*>{nullptr}, 0.0, 1.0, 100), InvalidArgument);
    FrequencyGridOptions bad;
    bad.damping_threshold = 0.0;
    CHECK_THROWS_AS(frequency_grid(G1, 0.0, 1.0, 100, bad), InvalidArgument);
}
