#include "forensics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "lti/interconnect.hpp"
#include "lti/discretize.hpp"
#include "synthesis/ncf.hpp"
#include "synthesis/ncf_discrete.hpp"

namespace dobshape::paper::forensics {

double half_unit(double v, int sig) {
    if (!std::isfinite(v) || v == 0.0) throw InvalidArgument("half_unit: value must be finite and nonzero");
    if (sig < 1) throw InvalidArgument("half_unit: sig must be >= 1");
    const double e = std::floor(std::log10(std::abs(v)));
    return 0.5 * std::pow(10.0, e - sig + 1);
}

std::vector<PrintedCoefficient> printed_coefficients(const TransferFunction& w, int sig) {
    std::vector<PrintedCoefficient> out;
    const auto add = [&](const Poly& p, bool num) {
        const std::size_t deg = p.size() - 1;
        for (std::size_t i = 0; i < p.size(); ++i) {
            if (p[i] == 0.0) continue;
            if (!num && i == 0 && p[i] == 1.0) continue;  // monic s^n: printed without a coefficient, exact
            PrintedCoefficient c;
            c.numerator = num;
            c.index = i;
            c.value = p[i];
            c.half_unit = half_unit(p[i], sig);
            const std::size_t power = deg - i;
            c.label = std::string(num ? "num" : "den") + (power == 0 ? " s^0" : " s^" + std::to_string(power));
            out.push_back(c);
        }
    };
    add(w.num, true);
    add(w.den, false);
    return out;
}

TransferFunction with_coefficient(const TransferFunction& w, const PrintedCoefficient& c, double new_value) {
    Poly num = w.num, den = w.den;
    Poly& p = c.numerator ? num : den;
    if (c.index >= p.size()) throw InvalidArgument("with_coefficient: index out of range");
    p[c.index] = new_value;
    return TransferFunction(num, den, w.Ts);
}

namespace {
void require_stable_minimum_phase(const TransferFunction& w) {
    const Zpk z = to_zpk(w);
    for (const auto& p : z.p)
        if (!(p.real() < 0.0)) throw InvalidArgument("weight has a pole with Re >= 0");
    for (const auto& q : z.z)
        if (!(q.real() < 0.0)) throw InvalidArgument("weight has a zero with Re >= 0");
}
}  // namespace

//! [forensics_channel_eps]
double channel_eps_max(const TransferFunction& w1, const StateSpace& G) {
    require_stable_minimum_phase(w1);  // the loop-shaping method needs stable, minimum-phase weights
    // Eq. (12) with W2 = 1, as ncfsyn() forms it: G_s = W2 G W1; then Eq. (5).
    const StateSpace Gs = balance(series(to_ss(w1), G));
    return ncf_margin(Gs).eps_max;
}
//! [forensics_channel_eps]

double uniform01(std::uint64_t& state) {
    // splitmix64 (Steele, Lea, Flood 2014): fixed, portable sequence.
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
}

//! [forensics_monte_carlo]
Envelope monte_carlo(const TransferFunction& w1, const std::vector<PrintedCoefficient>& coeffs, const StateSpace& G,
                     std::size_t samples, std::uint64_t seed) {
    Envelope env;
    env.nominal = channel_eps_max(w1, G);
    env.samples = samples;
    env.lo = std::numeric_limits<double>::infinity();
    env.hi = -std::numeric_limits<double>::infinity();
    std::uint64_t state = seed;
    double sum = 0.0;
    for (std::size_t s = 0; s < samples; ++s) {
        Poly num = w1.num, den = w1.den;
        for (const auto& c : coeffs) {
            const double u = 2.0 * uniform01(state) - 1.0;  // uniform in [-1, 1)
            (c.numerator ? num : den)[c.index] = c.value + u * c.half_unit;
        }
        try {
            const double e = channel_eps_max(TransferFunction(num, den, w1.Ts), G);
            env.values.push_back(e);
            env.lo = std::min(env.lo, e);
            env.hi = std::max(env.hi, e);
            sum += e;
        } catch (const InvalidArgument&) {
            ++env.rejected;
        } catch (const NumericalFailure&) {
            ++env.rejected;
        }
    }
    if (env.values.empty()) throw NumericalFailure("monte_carlo: every sample was rejected");
    env.mean = sum / static_cast<double>(env.values.size());
    return env;
}
//! [forensics_monte_carlo]

std::vector<CoefficientEffect> interval_sweep(const TransferFunction& w1, const std::vector<PrintedCoefficient>& coeffs,
                                              const StateSpace& G) {
    std::vector<CoefficientEffect> out;
    for (const auto& c : coeffs) {
        CoefficientEffect e;
        e.c = c;
        e.eps_minus = channel_eps_max(with_coefficient(w1, c, c.value - c.half_unit), G);
        e.eps_plus = channel_eps_max(with_coefficient(w1, c, c.value + c.half_unit), G);
        out.push_back(e);
    }
    return out;
}

Corners directed_corners(const TransferFunction& w1, const std::vector<CoefficientEffect>& effects, const StateSpace& G) {
    Poly nu = w1.num, du = w1.den, nd = w1.num, dd = w1.den;
    for (const auto& e : effects) {
        const double up = e.eps_plus >= e.eps_minus ? e.c.value + e.c.half_unit : e.c.value - e.c.half_unit;
        const double down = e.eps_plus >= e.eps_minus ? e.c.value - e.c.half_unit : e.c.value + e.c.half_unit;
        (e.c.numerator ? nu : du)[e.c.index] = up;
        (e.c.numerator ? nd : dd)[e.c.index] = down;
    }
    Corners k;
    k.eps_up = channel_eps_max(TransferFunction(nu, du, w1.Ts), G);
    k.eps_down = channel_eps_max(TransferFunction(nd, dd, w1.Ts), G);
    return k;
}

VertexExtremes vertex_extremes(const TransferFunction& w1, const std::vector<PrintedCoefficient>& coeffs,
                               const StateSpace& G) {
    if (coeffs.size() > 16) throw InvalidArgument("vertex_extremes: more than 16 coefficients");
    VertexExtremes v;
    v.lo = std::numeric_limits<double>::infinity();
    v.hi = -std::numeric_limits<double>::infinity();
    const std::size_t n = std::size_t{1} << coeffs.size();
    for (std::size_t mask = 0; mask < n; ++mask) {
        Poly num = w1.num, den = w1.den;
        std::vector<double> vals(coeffs.size());
        for (std::size_t i = 0; i < coeffs.size(); ++i) {
            const auto& c = coeffs[i];
            vals[i] = c.value + (((mask >> i) & 1U) ? c.half_unit : -c.half_unit);
            (c.numerator ? num : den)[c.index] = vals[i];
        }
        ++v.vertices;
        try {
            const double e = channel_eps_max(TransferFunction(num, den, w1.Ts), G);
            v.lo = std::min(v.lo, e);
            if (e > v.hi) {
                v.hi = e;
                v.argmax = vals;
            }
        } catch (const InvalidArgument&) {
            ++v.rejected;
        } catch (const NumericalFailure&) {
            ++v.rejected;
        }
    }
    if (v.rejected == v.vertices) throw NumericalFailure("vertex_extremes: every vertex was rejected");
    return v;
}

std::vector<Misprint> misprint_scan(const TransferFunction& w1, const std::vector<PrintedCoefficient>& coeffs,
                                    const StateSpace& G) {
    std::vector<Misprint> out;
    for (const auto& c : coeffs) {
        const double sgn = c.value < 0.0 ? -1.0 : 1.0;
        const double k = std::floor(std::log10(std::abs(c.value)));
        const double scale = std::pow(10.0, k);
        const long m10 = std::lround(std::abs(c.value) / scale * 10.0);  // mantissa d1.d2 as d1d2
        const long d1 = m10 / 10, d2 = m10 % 10;
        std::vector<double> candidates;
        for (long a = 1; a <= 9; ++a)
            if (a != d1) candidates.push_back(sgn * static_cast<double>(a * 10 + d2) / 10.0 * scale);
        for (long b = 0; b <= 9; ++b)
            if (b != d2) candidates.push_back(sgn * static_cast<double>(d1 * 10 + b) / 10.0 * scale);
        candidates.push_back(c.value * 10.0);
        candidates.push_back(c.value / 10.0);
        for (double v : candidates) {
            try {
                out.push_back({c, v, channel_eps_max(with_coefficient(w1, c, v), G)});
            } catch (const InvalidArgument&) {
            } catch (const NumericalFailure&) {
            }
        }
    }
    return out;
}


DiscreteEps discrete_eps_max(const StateSpace& Gs, double rate_hz) {
    if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) throw InvalidArgument("discrete_eps_max: rate_hz must be finite and positive");
    if (!Gs.is_continuous()) throw InvalidArgument("discrete_eps_max: Gs must be continuous-time");
    const StateSpace Gd = c2d_zoh(Gs, 1.0 / rate_hz);
    const DiscreteNcfMargin m = discrete_ncf_margin(Gd);
    DiscreteEps d;
    d.rate_hz = rate_hz;
    d.eps_hankel = m.eps_max;
    d.eps_bilinear = eps_max_bilinear(Gd);
    d.eps_rho = 1.0 / std::sqrt(1.0 + m.rho_xz);
    d.dare_residual = std::max(m.dare_x.rel_residual, m.dare_z.rel_residual);
    d.normalization_error = m.normalization_error;
    return d;
}

}  // namespace dobshape::paper::forensics
