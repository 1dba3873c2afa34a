#include "analysis/low_frequency_match.hpp"

#include <cmath>
#include <vector>

#include "analysis/freqresp.hpp"
#include "core/error.hpp"

namespace dobshape {

FrequencyMatch low_frequency_match(const StateSpace& Gc, const StateSpace& Gd, double w_max, std::size_t n) {
    if (!Gc.is_continuous()) throw InvalidArgument("low_frequency_match: Gc must be continuous");
    if (Gd.is_continuous()) throw InvalidArgument("low_frequency_match: Gd must be discrete");
    if (Gc.nu() != Gd.nu() || Gc.ny() != Gd.ny()) throw InvalidArgument("low_frequency_match: the models' sizes differ");
    if (!std::isfinite(w_max) || w_max <= 0.0 || w_max >= M_PI / Gd.Ts)
        throw InvalidArgument("low_frequency_match: w_max must be in (0, pi/Ts)");
    if (n < 2) throw InvalidArgument("low_frequency_match: need at least 2 frequencies");
    const std::vector<double> w = logspace(std::log10(w_max) - 3.0, std::log10(w_max), n);
    const std::vector<MatrixXcd> hc = freqresp(Gc, w), hd = freqresp(Gd, w);
    FrequencyMatch m;
    for (std::size_t i = 0; i < w.size(); ++i) {
        const double ref = hc[i].cwiseAbs().maxCoeff();
        const double err = (hc[i] - hd[i]).cwiseAbs().maxCoeff() / (ref > 0.0 ? ref : 1.0);
        if (!(err <= m.max_rel_error)) {
            m.max_rel_error = err;
            m.at_rad_s = w[i];
        }
    }
    return m;
}

}  // namespace dobshape
