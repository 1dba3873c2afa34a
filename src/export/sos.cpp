#include "export/sos.hpp"

#include "linalg/dense.hpp"
#include "verify/checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "analysis/freqresp.hpp"
#include "lti/interconnect.hpp"

namespace dobshape::firmware {

namespace {

using cd = std::complex<double>;
constexpr double kEps = std::numeric_limits<double>::epsilon();
// Unit roundoff of IEEE single precision (round to nearest): 2^-24.
constexpr double kUnitFloat = 5.9604644775390625e-08;

std::vector<cd> to_vec(const VectorXcd& v) {
    std::vector<cd> r;
    for (Index i = 0; i < v.size(); ++i) r.push_back(v[i]);
    return r;
}

/// Roots whose imaginary part is rounding noise of their magnitude are made real; complex
/// ones get their exact conjugate (eigenvalues of real matrices come in pairs up to rounding).
std::vector<cd> clean_roots(std::vector<cd> r) {
    std::vector<cd> out;
    std::vector<bool> used(r.size(), false);
    for (std::size_t i = 0; i < r.size(); ++i) {
        if (used[i]) continue;
        used[i] = true;
        // 1e3 eps relative: eigenvalue rounding of a well-scaled balanced realization
        if (std::abs(r[i].imag()) <= 1e3 * kEps * std::abs(r[i])) {
            out.emplace_back(r[i].real(), 0.0);
            continue;
        }
        std::size_t best = r.size();
        double bestd = std::numeric_limits<double>::infinity();
        for (std::size_t j = i + 1; j < r.size(); ++j)
            if (!used[j] && std::abs(r[j] - std::conj(r[i])) < bestd) {
                bestd = std::abs(r[j] - std::conj(r[i]));
                best = j;
            }
        if (best == r.size()) {  // no partner: treat as real (cannot happen for real data)
            out.emplace_back(r[i].real(), 0.0);
            continue;
        }
        used[best] = true;
        const cd m(0.5 * (r[i].real() + r[best].real()), 0.5 * (std::abs(r[i].imag()) + std::abs(r[best].imag())));
        out.push_back(m);
        out.push_back(std::conj(m));
    }
    return out;
}

cd prod_diff(cd s, const std::vector<cd>& r) {
    cd p = 1.0;
    for (const cd& x : r) p *= s - x;
    return p;
}

/// Biquad coefficients of monic (z − r1)(z − r2) → [1, −(r1 + r2), r1 r2] (r2 absent: first order).
void monic(const std::vector<cd>& g, double& c1, double& c2) {
    if (g.empty()) {
        c1 = c2 = 0.0;
    } else if (g.size() == 1) {
        c1 = -g[0].real();
        c2 = 0.0;
    } else {
        c1 = -(g[0] + g[1]).real();
        c2 = (g[0] * g[1]).real();
    }
}

/// Groups of one or two roots: conjugate pairs, then real roots two by two (sorted).
std::vector<std::vector<cd>> groups(const std::vector<cd>& r) {
    std::vector<std::vector<cd>> gs;
    std::vector<cd> reals;
    for (const cd& x : r) {
        if (x.imag() > 0.0) gs.push_back({x, std::conj(x)});
        else if (x.imag() == 0.0) reals.push_back(x);
    }
    std::sort(reals.begin(), reals.end(), [](cd a, cd b) { return a.real() < b.real(); });
    for (std::size_t i = 0; i + 1 < reals.size(); i += 2) gs.push_back({reals[i], reals[i + 1]});
    if (reals.size() % 2 == 1) gs.push_back({reals.back()});
    return gs;
}

double dist(const std::vector<cd>& a, const std::vector<cd>& b) {
    double d = std::numeric_limits<double>::infinity();
    for (const cd& x : a)
        for (const cd& y : b) d = std::min(d, std::abs(x - y));
    return d;
}

/// |c| if rounding c to float changes it, else 0 (the rounding error is at most u |c|).
double inexact(double c) { return static_cast<double>(static_cast<float>(c)) == c ? 0.0 : std::abs(c); }

cd section_num(const Biquad& q, cd zi) { return q.b0 + zi * (q.b1 + zi * q.b2); }
cd section_den(const Biquad& q, cd zi) { return 1.0 + zi * (q.a1 + zi * q.a2); }

/// Folds one frequency point (exact response H, first-order bound, measured error) into the
/// running maxima of a QuantizationReport; relative figures skip points where H = 0.
void accumulate(QuantizationReport& r, double w, cd H, double bound, double err) {
    r.bound_abs = std::max(r.bound_abs, bound);
    r.measured_abs = std::max(r.measured_abs, err);
    r.peak = std::max(r.peak, std::abs(H));
    if (std::abs(H) > 0.0) {
        if (bound / std::abs(H) > r.bound_rel) {
            r.bound_rel = bound / std::abs(H);
            r.at_rad_s = w;
        }
        r.measured_rel = std::max(r.measured_rel, err / std::abs(H));
    }
    ++r.points;
}

}  // namespace

namespace {

Zpk zpk_of_minimal(const StateSpace& m) {
    if (m.nx() == 0) return Zpk({}, {}, m.D(0, 0), m.Ts);
    std::vector<cd> p = clean_roots(to_vec(m.poles()));
    std::vector<cd> z = clean_roots(to_vec(transmission_zeros(m)));
    // the evaluation point: on the imaginary axis (unit circle), as far as possible in relative
    // terms from every root, among log-spaced candidates spanning the roots' magnitudes
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    for (const auto* rs : {&p, &z})
        for (const cd& x : *rs) {
            const double a = m.is_continuous() ? std::abs(x) : std::abs(std::log(x));
            if (a > 0.0 && std::isfinite(a)) {
                lo = std::min(lo, a);
                hi = std::max(hi, a);
            }
        }
    if (!(hi > 0.0)) lo = hi = 1.0;
    double wmax_allowed = m.is_continuous() ? std::numeric_limits<double>::infinity() : 0.9 * std::numbers::pi / m.Ts;
    cd best_s = 0.0;
    double best_score = -1.0;
    for (int i = 0; i <= 40; ++i) {
        const double w = std::min(lo * 0.1 * std::pow(100.0 * hi / lo, i / 40.0), wmax_allowed);
        const cd s = m.is_continuous() ? cd(0.0, w) : std::exp(cd(0.0, w * m.Ts));
        double score = std::numeric_limits<double>::infinity();
        for (const auto* rs : {&p, &z})
            for (const cd& x : *rs) score = std::min(score, std::abs(s - x) / std::max(std::abs(s), 1e-300));
        if (score > best_score) {
            best_score = score;
            best_s = s;
        }
    }
    const cd g = evalfr(m, best_s)(0, 0);
    const cd k = g * prod_diff(best_s, p) / prod_diff(best_s, z);
    return Zpk(z, p, k.real(), m.Ts);
}

}  // namespace

Zpk siso_zpk(const StateSpace& G) {
    if (G.nu() != 1 || G.ny() != 1) throw InvalidArgument("siso_zpk: the model must be SISO");
    // minreal() checked against G itself: a wrongly removed mode is caught and the model kept
    const StateSpace m = G.nx() ? verify::reduce_checked(G).sys : G;
    const Zpk z = zpk_of_minimal(m);
    if (!m.is_continuous() || m.nx() == 0) return z;
    // The zeros of a model whose feedthrough D is at rounding level of its response (a
    // residualized strictly proper filter, D ~ 1e-20 against a peak of 1) are ill-determined:
    // roots near 1e10 and wrong finite ones (seen: the paper's Q_x residualized above
    // 20 kHz, sections 900 % off). The zpk is therefore compared with the model it came from;
    // when it disagrees and D is negligible (<= 1e-12 of the peak response: below the accuracy
    // to which the response itself is known), the zeros of the strictly proper model are used.
    const std::vector<double> w = verify::probe_frequencies({&m});
    const FrequencyResponse fr(m);
    double peak = 0.0;
    std::vector<cd> h(w.size());
    for (std::size_t k = 0; k < w.size(); ++k) h[k] = fr.at(w[k])(0, 0), peak = std::max(peak, std::abs(h[k]));
    auto mismatch = [&](const Zpk& c) {
        double worst = 0.0;
        for (std::size_t k = 0; k < w.size(); ++k)
            if (std::isfinite(std::abs(h[k])))
                worst = std::max(worst, std::abs(c(cd(0.0, w[k])) - h[k]) / (1e-6 * std::abs(h[k]) + 1e-9 * peak));
        return worst;
    };
    const double r0 = mismatch(z);
    if (r0 <= 1.0 || !(std::abs(m.D(0, 0)) <= 1e-12 * peak) || m.D(0, 0) == 0.0) return z;
    const StateSpace m0(m.A, m.B, m.C, MatrixXd::Zero(1, 1), m.Ts);
    const Zpk z0 = zpk_of_minimal(m0);
    return mismatch(z0) < r0 ? z0 : z;
}

Zpk tustin_zpk(const Zpk& G, double Ts, double prewarp_rad_s) {
    if (G.Ts != 0.0) throw InvalidArgument("tustin_zpk: the zpk must be continuous");
    if (!(Ts > 0.0) || !std::isfinite(Ts)) throw InvalidArgument("tustin_zpk: Ts must be finite and > 0");
    if (!(prewarp_rad_s >= 0.0) || prewarp_rad_s * Ts >= std::numbers::pi)
        throw InvalidArgument("tustin_zpk: prewarp frequency must be in [0, pi/Ts)");
    const double c = prewarp_rad_s > 0.0 ? prewarp_rad_s / std::tan(0.5 * prewarp_rad_s * Ts) : 2.0 / Ts;
    std::vector<cd> z, p;
    cd k = G.k;
    for (const cd& x : G.z) {
        z.push_back((c + x) / (c - x));
        k *= c - x;
    }
    for (const cd& x : G.p) {
        if (x == cd(c, 0.0)) throw NumericalFailure("tustin_zpk: a pole at s = c maps to z = infinity");
        p.push_back((c + x) / (c - x));
        k /= c - x;
    }
    while (z.size() < p.size()) z.emplace_back(-1.0, 0.0);
    return Zpk(clean_roots(z), clean_roots(p), k.real(), Ts);
}

Sos zpk_to_sos(const Zpk& G) {
    if (G.Ts == 0.0) throw InvalidArgument("zpk_to_sos: the zpk must be discrete");
    if (G.z.size() > G.p.size())
        throw InvalidArgument("zpk_to_sos: more zeros than poles (got " + std::to_string(G.z.size()) + " and " +
                              std::to_string(G.p.size()) + "): not causal");
    auto pg = groups(G.p), zg = groups(G.z);
    // poles nearest the unit circle first: they get the zeros nearest to them
    std::sort(pg.begin(), pg.end(), [](const auto& a, const auto& b) {
        return std::abs(a.front()) > std::abs(b.front());
    });
    Sos s;
    s.Ts = G.Ts;
    s.gain = G.k;
    std::vector<bool> used(zg.size(), false);
    std::vector<std::size_t> zero_of(pg.size(), zg.size());  // zero group of each pole group (none: zg.size())
    // pass 1: zero groups of the same size as the pole group; pass 2 (fewer zeros than poles,
    // a strictly proper filter): a leftover single real zero goes to the nearest pole pair
    for (int pass = 0; pass < 2; ++pass)
        for (std::size_t k = 0; k < pg.size(); ++k) {
            if (zero_of[k] < zg.size()) continue;
            const auto& pp = pg[k];
            std::size_t best = zg.size();
            double bd = std::numeric_limits<double>::infinity();
            for (std::size_t i = 0; i < zg.size(); ++i) {
                const bool fits = pass == 0 ? zg[i].size() == pp.size() : zg[i].size() < pp.size();
                if (!used[i] && fits && dist(zg[i], pp) < bd) {
                    bd = dist(zg[i], pp);
                    best = i;
                }
            }
            if (best < zg.size()) {
                used[best] = true;
                zero_of[k] = best;
            }
        }
    for (std::size_t k = 0; k < pg.size(); ++k) {
        Biquad q;
        monic(pg[k], q.a1, q.a2);
        const auto& pp = pg[k];
        for (const cd& x : pp) q.poles_at_one += x == cd(1.0, 0.0) ? 1 : 0;
        if (q.poles_at_one == 1) {
            // (1 − z⁻¹)(1 − r z⁻¹) = 1 − t z⁻¹ + (t − 1) z⁻² with t = 1 + r rounded once: the
            // pole at 1 stays exact, the partner moves by that rounding
            const double t = pp.size() == 2 ? 1.0 + (pp[0] == cd(1.0, 0.0) ? pp[1] : pp[0]).real() : 1.0;
            q.a1 = -t;
            q.a2 = pp.size() == 2 ? t - 1.0 : 0.0;
        }
        // numerator N(z) / z^m of a section with m poles and j finite zeros (N monic of degree
        // j): in powers of z^-1 it is z^-(m - j) (1 + c1 z^-1 + ...), i.e. the coefficients
        // shifted by the m - j zeros at infinity (delays)
        const std::size_t m = pg[k].size();
        const std::vector<cd> none;
        const std::vector<cd>& zz = zero_of[k] < zg.size() ? zg[zero_of[k]] : none;
        double c1 = 0.0, c2 = 0.0;
        monic(zz, c1, c2);
        double b[3] = {1.0, c1, c2};
        for (std::size_t shift = m - zz.size(); shift > 0; --shift) b[2] = b[1], b[1] = b[0], b[0] = 0.0;
        q.b0 = b[0], q.b1 = b[1], q.b2 = b[2];
        s.sections.push_back(q);
    }
    // every zero group is placed: a pair needs a pole pair, and with n_z <= n_p there are as
    // many pole pairs as zero pairs or more (one single at most on each side); guard anyway
    for (std::size_t i = 0; i < zg.size(); ++i)
        if (!used[i]) throw NumericalFailure("zpk_to_sos: could not pair the zeros with the poles");
    return s;
}

bool integrator_exact(const Biquad& q) {
    const long double a1 = q.a1, a2 = q.a2;
    if (q.poles_at_one == 0) return true;
    if (q.poles_at_one == 1) return 1.0L + a1 + a2 == 0.0L;
    return 1.0L + a1 + a2 == 0.0L && a1 + 2.0L * a2 == 0.0L;
}

Sos round_to_float(const Sos& s) {
    auto f = [](double v) { return static_cast<double>(static_cast<float>(v)); };
    Sos r = s;
    r.gain = f(s.gain);
    for (Biquad& q : r.sections) {
        q.b0 = f(q.b0);
        q.b1 = f(q.b1);
        q.b2 = f(q.b2);
        if (q.poles_at_one == 1 && q.a2 != 0.0) {
            // keep the pole at z = 1: round t = −a1, then a2 = t − 1 in float (Sterbenz)
            const float t = static_cast<float>(-q.a1);
            q.a1 = -static_cast<double>(t);
            q.a2 = static_cast<double>(t - 1.0f);
        } else {
            q.a1 = f(q.a1);  // −1 and 0 (a lone integrator), −2 and 1 (two) are exact in float
            q.a2 = f(q.a2);
        }
    }
    return r;
}

StateSpace round_to_float(const StateSpace& G) {
    auto f = [](const MatrixXd& M) {
        return M.unaryExpr([](double v) { return static_cast<double>(static_cast<float>(v)); }).eval();
    };
    return StateSpace(f(G.A), f(G.B), f(G.C), f(G.D), G.Ts);
}

std::complex<double> evaluate(const Sos& s, double w) {
    const cd zi = std::exp(cd(0.0, -w * s.Ts));
    cd h = s.gain;
    for (const Biquad& q : s.sections) h *= section_num(q, zi) / section_den(q, zi);
    return h;
}

QuantizationReport quantization(const Sos& s, const std::vector<double>& w) {
    QuantizationReport r;
    const Sos sf = round_to_float(s);
    for (double wk : w) {
        const cd zi = std::exp(cd(0.0, -wk * s.Ts));
        std::vector<cd> hk;
        std::vector<double> dk;
        for (const Biquad& q : s.sections) {
            const cd A = section_den(q, zi);
            const cd H = section_num(q, zi) / A;
            hk.push_back(H);
            // denominator: a pole kept at z = 1 has δa2 = −δa1 (δA = δa1 z⁻¹ (1 − z⁻¹)), two of
            // them are exact; otherwise each coefficient on its own
            const double den = q.poles_at_one == 2   ? 0.0
                               : q.poles_at_one == 1 ? inexact(q.a1) * std::abs(1.0 - zi)
                                                     : inexact(q.a1) + inexact(q.a2);
            dk.push_back(kUnitFloat * (inexact(q.b0) + inexact(q.b1) + inexact(q.b2) + std::abs(H) * den) / std::abs(A));
        }
        cd H = s.gain;
        for (const cd& h : hk) H *= h;
        double bound = kUnitFloat * std::abs(H) * (inexact(s.gain) > 0.0 ? 1.0 : 0.0);
        for (std::size_t k = 0; k < hk.size(); ++k) {
            double others = std::abs(s.gain);
            for (std::size_t j = 0; j < hk.size(); ++j)
                if (j != k) others *= std::abs(hk[j]);
            bound += others * dk[k];
        }
        const double err = std::abs(evaluate(sf, wk) - H);
        accumulate(r, wk, H, bound, err);
    }
    return r;
}

QuantizationReport quantization(const StateSpace& Gd, const std::vector<double>& w) {
    if (Gd.nu() != 1 || Gd.ny() != 1 || Gd.is_continuous())
        throw InvalidArgument("quantization: needs a discrete SISO model");
    QuantizationReport r;
    const StateSpace Gf = round_to_float(Gd);
    const FrequencyResponse fr(Gd), frf(Gf);
    const Index n = Gd.nx();
    // entries float represents exactly are not changed by the rounding
    auto mask = [](const MatrixXd& M) { return M.unaryExpr([](double v) { return inexact(v); }).eval(); };
    const MatrixXd absA = mask(Gd.A), absB = mask(Gd.B), absC = mask(Gd.C);
    for (double wk : w) {
        const cd z = std::exp(cd(0.0, wk * Gd.Ts));
        const cd H = fr.at(wk)(0, 0);
        double bound = kUnitFloat * inexact(Gd.D(0, 0));
        if (n > 0) {
            const MatrixXcd M = z * MatrixXcd::Identity(n, n) - Gd.A.cast<cd>();
            const dense::PartialPivLU<MatrixXcd> lu(M), lut(M.transpose());
            const Eigen::VectorXd v = lu.solve(Gd.B.cast<cd>()).cwiseAbs();
            const Eigen::RowVectorXd wr = lut.solve(Gd.C.transpose().cast<cd>()).cwiseAbs().transpose();
            bound += kUnitFloat * ((wr * absA * v)(0, 0) + (absC * v)(0, 0) + (wr * absB)(0, 0));
        }
        const double err = std::abs(frf.at(wk)(0, 0) - H);
        accumulate(r, wk, H, bound, err);
    }
    return r;
}

std::vector<double> nyquist_grid(double Ts, std::size_t n) {
    if (!(Ts > 0.0)) throw InvalidArgument("nyquist_grid: Ts must be > 0");
    const double wn = std::numbers::pi / Ts;
    return logspace(std::log10(1e-4 * wn), std::log10(0.999 * wn), n);
}

}  // namespace dobshape::firmware
