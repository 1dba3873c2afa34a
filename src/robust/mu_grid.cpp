// mu.hpp: the frequency grid of a μ sweep (log points plus points around lightly damped modes).
#include "robust/mu.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "analysis/freqresp.hpp"

namespace dobshape {

std::vector<double> mu_frequency_grid(const StateSpace& sys, double lo_exp, double hi_exp, std::size_t n_base,
                                      double damping_threshold, std::size_t n_mode) {
    std::vector<double> w = logspace(lo_exp, hi_exp, n_base);
    const double wlo = w.front(), whi = w.back();
    const VectorXcd p = sys.poles();
    for (Index i = 0; i < p.size(); ++i) {
        const double mag = std::abs(p(i));
        if (!(p(i).imag() > 0.0) || mag == 0.0) continue;
        if (-p(i).real() / mag >= damping_threshold) continue;
        const double c = p(i).imag(), h = std::max(std::abs(p(i).real()), 1e-9 * c);
        for (std::size_t k = 0; k < n_mode; ++k) {
            const double u = n_mode > 1 ? -1.0 + 2.0 * static_cast<double>(k) / static_cast<double>(n_mode - 1) : 0.0;
            const double wk = c + 30.0 * h * u * u * u;
            if (wk >= wlo && wk <= whi) w.push_back(wk);
        }
    }
    std::sort(w.begin(), w.end());
    w.erase(std::unique(w.begin(), w.end()), w.end());
    return w;
}

}  // namespace dobshape
