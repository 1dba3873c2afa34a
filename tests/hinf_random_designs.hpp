#pragma once
/// \file hinf_random_designs.hpp
/// \brief Seeded random loop-shaping designs and an independent brute-force lower bound of
///        the H∞ norm of Eq. (4), for the certified-H∞-norm tests (test_hinf_certified.cpp).
///
/// Each design: a random stable SISO plant (4–8 states, about half of the complex modes lightly
/// damped, natural frequencies log-uniform over 1e-1 .. 1e4 rad/s, a few real zeros of either
/// sign), random stable minimum-phase first/second-order weights W1, W2, gamma_factor uniform in
/// [1.05, 2]; then K∞ = ncfsyn(G, W1, W2) and T = robust_stability_tf(Gs, K∞, normalized_lcf).
///
/// The brute-force bound evaluates sigma_max(T(jw)) on a dense log grid (20 000 points over the
/// closed-loop pole magnitudes ± 3 decades), on points |Im p| + k |Re p| around every lightly
/// damped closed-loop pole, at w = 0 and w = ∞, refines the best local maxima by golden section,
/// and reports the largest value re-evaluated in long double by a dense LU of the realization
/// itself (no balancing, no Hessenberg form: independent of FrequencyResponse). A value so
/// obtained is attained, hence a lower bound of ||T||∞ up to long-double rounding.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "analysis/freqresp.hpp"
#include "lti/transfer_function.hpp"
#include "synthesis/loop_shaping.hpp"
#include "synthesis/ncf.hpp"
#include "verify/checks.hpp"

namespace dobshape::test {

struct RandomDesign {
    std::uint32_t seed = 0;
    double gamma_factor = 0.0;
    LoopShapingDesign d;
    StateSpace T;  ///< Eq. (4): robust_stability_tf(Gs, K∞, normalized_lcf(Gs))
};

/// sigma_max of T(jw) by a dense LU in complex<long double> on the realization as given
/// (w = +inf gives sigma_max(D)). Relative accuracy ~ 1e-19 times the conditioning of jwI - A.
/// (verify::sigma_max_long_double, the evaluator the design tool's own check uses.)
inline long double sigma_max_ld(const StateSpace& sys, double w) { return verify::sigma_max_long_double(sys, w); }

/// One seeded random design, or nullopt when ncfsyn rejects it (e.g. a weight that is not
/// minimal by chance; the caller draws the next seed).
inline std::optional<RandomDesign> random_design(std::uint32_t seed, double gamma_factor_override = 0.0) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    auto logu = [&](double lo, double hi) { return std::pow(10.0, lo + (hi - lo) * u01(rng)); };
    using cd = std::complex<double>;

    // --- plant
    const int nx = 4 + static_cast<int>(rng() % 5);  // 4..8
    const int npairs = static_cast<int>(rng() % static_cast<unsigned>(nx / 2 + 1));
    std::vector<cd> p, z;
    for (int i = 0; i < npairs; ++i) {
        const double wn = logu(-1.0, 4.0);
        const double zeta = u01(rng) < 0.5 ? logu(-3.0, std::log10(0.05)) : logu(std::log10(0.05), std::log10(0.9));
        const cd pole(-zeta * wn, wn * std::sqrt(1.0 - zeta * zeta));
        p.push_back(pole);
        p.push_back(std::conj(pole));
    }
    for (int i = 2 * npairs; i < nx; ++i) p.push_back(cd(-logu(-1.0, 4.0), 0.0));
    const int nz = static_cast<int>(rng() % 3);  // 0..2 real zeros
    for (int i = 0; i < nz; ++i) z.push_back(cd((u01(rng) < 0.75 ? -1.0 : 1.0) * logu(-1.0, 4.0), 0.0));
    // gain: DC gain log-uniform in [0.1, 100]
    cd dc(1.0, 0.0);
    for (const cd& pi : p) dc /= -pi;
    for (const cd& zi : z) dc *= -zi;
    const double k = logu(-1.0, 2.0) / std::abs(dc) * (u01(rng) < 0.5 ? 1.0 : -1.0);

    // --- weights: stable, minimum phase, first or second order (W2 sometimes static)
    auto weight = [&](bool allow_static) -> StateSpace {
        const double r = u01(rng);
        const double g = logu(-1.0, 1.0);
        if (allow_static && r < 0.25) return StateSpace::gain(MatrixXd::Constant(1, 1, g));
        if (r < 0.65) {
            // g (s + wz)/(s + wp), wz != wp
            const double wz = logu(-2.0, 4.0);
            double wp = logu(-2.0, 4.0);
            if (std::abs(std::log10(wp / wz)) < 0.1) wp = wz * 10.0;
            return to_ss(Zpk({cd(-wz, 0.0)}, {cd(-wp, 0.0)}, g * wp / wz));
        }
        // g (s^2 + 2 zz wz s + wz^2)/(s^2 + 2 zp wp s + wp^2)
        const double wz = logu(-2.0, 4.0);
        double wp = logu(-2.0, 4.0);
        if (std::abs(std::log10(wp / wz)) < 0.1) wp = wz * 10.0;
        const double zz = logu(-1.0, 0.0) * 0.99, zp = logu(-1.0, 0.0) * 0.99;
        const cd zr(-zz * wz, wz * std::sqrt(1.0 - zz * zz)), pr(-zp * wp, wp * std::sqrt(1.0 - zp * zp));
        return to_ss(Zpk({zr, std::conj(zr)}, {pr, std::conj(pr)}, g * (wp * wp) / (wz * wz)));
    };
    const StateSpace W1 = weight(false);
    const StateSpace W2 = weight(true);
    const double gf = gamma_factor_override > 0.0 ? gamma_factor_override : 1.05 + 0.95 * u01(rng);

    try {
        const StateSpace G = to_ss(Zpk(z, p, k));
        RandomDesign rd;
        rd.seed = seed;
        rd.gamma_factor = gf;
        rd.d = ncfsyn(G, W1, W2, LoopShapingOptions{gf});
        rd.T = robust_stability_tf(rd.d.Gs, rd.d.K_inf, normalized_lcf(rd.d.Gs, rd.d.margin));
        if (!rd.T.is_stable()) return std::nullopt;
        return rd;
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

struct BruteForcePeak {
    long double value = 0.0L;  ///< attained value (long double dense evaluation)
    double w = 0.0;            ///< where (rad/s; +inf for w = infinity)
};

/// Independent brute-force lower bound of ||sys||∞ (see the file comment).
inline BruteForcePeak brute_force_peak(const StateSpace& sys, std::size_t ngrid = 20000) {
    const FrequencyResponse fr(sys);
    const VectorXcd p = sys.poles();
    double pmin = std::numeric_limits<double>::infinity(), pmax = 0.0;
    std::vector<double> w;
    for (Index i = 0; i < p.size(); ++i) {
        const double a = std::abs(p(i));
        if (a > 0.0) pmin = std::min(pmin, a), pmax = std::max(pmax, a);
        const double re = std::abs(p(i).real()), im = std::abs(p(i).imag());
        if (im > 0.0 && re < 0.3 * im) {
            // around a lightly damped pole the peak is within a few |Re p| of |Im p|
            for (int kk = -80; kk <= 80; ++kk) {
                const double x = im + 0.125 * kk * re;
                if (x > 0.0) w.push_back(x);
            }
        }
    }
    if (!(pmax > 0.0)) pmin = pmax = 1.0;
    const std::vector<double> g = logspace(std::log10(pmin) - 3.0, std::log10(pmax) + 3.0, ngrid);
    w.insert(w.end(), g.begin(), g.end());
    w.push_back(0.0);
    std::sort(w.begin(), w.end());
    w.erase(std::unique(w.begin(), w.end()), w.end());
    std::vector<double> v(w.size());
    for (std::size_t k = 0; k < w.size(); ++k) v[k] = fr.sigma_max(w[k]);

    // local maxima, best first
    std::vector<std::size_t> loc;
    for (std::size_t k = 0; k < w.size(); ++k) {
        const bool left = k == 0 || v[k] >= v[k - 1], right = k + 1 == w.size() || v[k] >= v[k + 1];
        if (left && right) loc.push_back(k);
    }
    std::sort(loc.begin(), loc.end(), [&](std::size_t a, std::size_t b) { return v[a] > v[b]; });
    if (loc.size() > 12) loc.resize(12);

    BruteForcePeak best;
    best.value = sigma_max_ld(sys, std::numeric_limits<double>::infinity());
    best.w = std::numeric_limits<double>::infinity();
    auto consider = [&](double x) {
        const long double s = sigma_max_ld(sys, x);
        if (s > best.value) best.value = s, best.w = x;
    };
    consider(0.0);
    const double r = 0.5 * (std::sqrt(5.0) - 1.0);
    for (std::size_t k : loc) {
        consider(w[k]);
        double a = w[k == 0 ? 0 : k - 1], b = w[std::min(k + 1, w.size() - 1)];
        double x1 = b - r * (b - a), x2 = a + r * (b - a);
        double f1 = fr.sigma_max(x1), f2 = fr.sigma_max(x2);
        for (int it = 0; it < 200 && b - a > 1e-10 * b; ++it) {
            if (f1 >= f2) {
                b = x2, x2 = x1, f2 = f1, x1 = b - r * (b - a), f1 = fr.sigma_max(x1);
            } else {
                a = x1, x1 = x2, f1 = f2, x2 = a + r * (b - a), f2 = fr.sigma_max(x2);
            }
        }
        consider(f1 >= f2 ? x1 : x2);
    }
    return best;
}

}  // namespace dobshape::test
