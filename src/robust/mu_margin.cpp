// mu.hpp: the brute-force robust-stability margin for real parameters (rays in parameter space).
#include "robust/mu.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "robust/mu_detail.hpp"

namespace dobshape {

using namespace mu_detail;

// ---------------------------------------------------------------------------------------
// Brute force: rays in parameter space
// ---------------------------------------------------------------------------------------
RayMargin rs_margin_bruteforce(const std::function<double(const VectorXd&)>& abscissa, Index n_params, int n_rays,
                               double k_hi, int n_scan) {
    if (n_params != 1 && n_params != 2) throw InvalidArgument("rs_margin_bruteforce: one or two parameters");
    if (n_rays < 4 || !(k_hi > 0.0) || n_scan < 2) throw InvalidArgument("rs_margin_bruteforce: need n_rays >= 4, k_hi > 0, n_scan >= 2");
    RayMargin r;
    r.k_max = std::numeric_limits<double>::infinity();
    if (!(abscissa(VectorXd::Zero(n_params)) < 0.0)) throw NumericalFailure("rs_margin_bruteforce: nominal closed loop unstable");
    auto dir = [&](double th) {
        VectorXd u(n_params);
        if (n_params == 1) {
            u(0) = std::cos(th) >= 0.0 ? 1.0 : -1.0;
        } else {
            const double c = std::cos(th), sn = std::sin(th), m = std::max(std::abs(c), std::abs(sn));
            u << c / m, sn / m;
        }
        return u;
    };
    auto ray = [&](double th) {
        const VectorXd u = dir(th);
        double lo = 0.0;
        for (int j = 1; j <= n_scan; ++j) {
            const double k = k_hi * j / n_scan;
            ++r.evaluations;
            if (abscissa(k * u) >= 0.0) {
                double hi = k;
                for (int it = 0; it < 52 && hi - lo > 2.0 * kEps * hi; ++it) {
                    const double m = 0.5 * (lo + hi);
                    ++r.evaluations;
                    (abscissa(m * u) >= 0.0 ? hi : lo) = m;
                }
                return hi;
            }
            lo = k;
        }
        return std::numeric_limits<double>::infinity();
    };
    const int nr = n_params == 1 ? 2 : n_rays;
    std::vector<double> ks(static_cast<std::size_t>(nr));
    int ib = 0;
    for (int i = 0; i < nr; ++i) {
        ks[static_cast<std::size_t>(i)] = ray(2.0 * M_PI * i / nr);
        if (ks[static_cast<std::size_t>(i)] < ks[static_cast<std::size_t>(ib)]) ib = i;
    }
    double thb = 2.0 * M_PI * ib / nr, kb = ks[static_cast<std::size_t>(ib)];
    if (n_params == 2 && std::isfinite(kb)) {
        const double h = 2.0 * M_PI / nr, g = (std::sqrt(5.0) - 1.0) / 2.0;
        double a = thb - h, b = thb + h;
        double c = b - g * (b - a), d = a + g * (b - a), fc = ray(c), fd = ray(d);
        for (int it = 0; it < 40; ++it) {
            if (fc < kb) { kb = fc; thb = c; }
            if (fd < kb) { kb = fd; thb = d; }
            if (fc < fd) { b = d; d = c; fd = fc; c = b - g * (b - a); fc = ray(c); }
            else { a = c; c = d; fc = fd; d = a + g * (b - a); fd = ray(d); }
        }
    }
    r.k_max = kb;
    r.worst_delta = std::isfinite(kb) ? VectorXd(kb * dir(thb)) : VectorXd::Zero(n_params);
    return r;
}

}  // namespace dobshape
