#include "verify/checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "analysis/freqresp.hpp"
#include "linalg/dense.hpp"
#include "lti/interconnect.hpp"

namespace dobshape::verify {

namespace {

using cd = std::complex<double>;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = std::numeric_limits<double>::epsilon();

std::string fmt(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.6g", v);
    return b;
}

/// Largest entry magnitude of a complex matrix; +inf if any entry is not finite.
double maxabs(const MatrixXcd& M) {
    double m = 0.0;
    for (Index i = 0; i < M.rows(); ++i)
        for (Index k = 0; k < M.cols(); ++k) {
            const double a = std::abs(M(i, k));
            if (!std::isfinite(a)) return kInf;
            m = std::max(m, a);
        }
    return m;
}

/// Horner value of p at s and the running rounding bound sum |a_i| |s|^i (times the caller's
/// factor): |fl(p(s)) - p(s)| <= 4 n eps sum |a_i||s|^i for complex Horner (Higham, Accuracy
/// and Stability, Sec. 5.1, with a factor 2 for complex multiply-adds).
std::pair<cd, double> horner(const Poly& a, cd s) {
    cd v = 0.0;
    double m = 0.0;
    const double as = std::abs(s);
    for (double c : a) {
        v = v * s + c;
        m = m * as + std::abs(c);
    }
    return {v, 4.0 * static_cast<double>(a.size()) * kEps * m};
}

/// The frequency at which a root r of a transfer function is nearest to the contour: |r|
/// (continuous) or |arg r| / Ts (discrete, the nearest point of the unit circle).
std::vector<double> root_frequencies(const std::vector<cd>& roots, double Ts) {
    std::vector<double> w;
    const double nyq = Ts > 0.0 ? std::acos(-1.0) / Ts : kInf;
    for (const cd& r : roots) {
        const double x = Ts > 0.0 ? std::abs(std::arg(r)) / Ts : std::abs(r);
        if (std::isfinite(x) && x >= 0.0 && (Ts == 0.0 || (x > 0.0 && x <= nyq))) w.push_back(x);
    }
    return w;
}

template <class Eval>
Mismatch realization_mismatch(const StateSpace& ss, const std::vector<cd>& extra_roots, double rel, Eval&& eval) {
    std::vector<double> w = probe_frequencies({&ss});
    for (double x : root_frequencies(extra_roots, ss.Ts)) w.push_back(x);
    std::sort(w.begin(), w.end());
    w.erase(std::unique(w.begin(), w.end()), w.end());
    const FrequencyResponse fr(ss);
    const std::vector<double> bss = evaluation_rounding_bound(ss, w);
    std::vector<cd> hs(w.size()), gs(w.size());
    std::vector<double> bs(w.size());
    Mismatch m;
    for (std::size_t k = 0; k < w.size(); ++k) {
        // reference value and its own rounding bound, at s = j w or z = e^{j w Ts}
        const auto [h, bound] = eval(ss.is_continuous() ? cd(0.0, w[k]) : std::polar(1.0, w[k] * ss.Ts));
        hs[k] = h, bs[k] = bound, gs[k] = fr.at(w[k])(0, 0);
        if (std::isfinite(std::abs(h)) && std::isfinite(bound)) m.peak = std::max(m.peak, std::abs(h));
    }
    for (std::size_t k = 0; k < w.size(); ++k) {
        // the reference cannot be evaluated here (a pole on the axis, overflow): no information
        if (!std::isfinite(std::abs(hs[k])) || !std::isfinite(bs[k])) continue;
        const double err = std::abs(gs[k] - hs[k]);
        // rel of the local value, 1e-9 of the peak (a state-space evaluation is accurate
        // relative to the response's overall scale, not to its value next to a zero), and the
        // rounding bounds of both evaluations
        const double allow = rel * std::abs(hs[k]) + 1e-9 * m.peak + bs[k] + bss[k];
        const double r = !std::isfinite(err) ? kInf : (allow > 0.0 ? err / allow : (err > 0.0 ? kInf : 0.0));
        if (r > m.ratio) m.ratio = r, m.at_rad_s = w[k], m.max_abs_error = err;
    }
    return m;
}

}  // namespace

void Report::add(std::string name, std::string what, double measured, std::string relation, double bound) {
    Check c;
    c.name = std::move(name);
    c.what = std::move(what);
    c.measured = measured;
    c.bound = bound;
    c.relation = std::move(relation);
    c.passed = c.relation == "<" ? (measured < bound) : (measured <= bound);  // NaN compares false: fails
    checks.push_back(std::move(c));
}

bool Report::all_passed() const { return first_failure() == nullptr; }

const Check* Report::first_failure() const {
    for (const Check& c : checks)
        if (!c.passed) return &c;
    return nullptr;
}

nlohmann::json json_number(double v) {
    if (std::isfinite(v)) return v;
    return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
}

nlohmann::json Report::to_json() const {
    nlohmann::json j = nlohmann::json::object();
    for (const Check& c : checks)
        j[c.name] = {{"passed", c.passed}, {"measured", json_number(c.measured)}, {"relation", c.relation},
                     {"bound", json_number(c.bound)}, {"what", c.what}};
    j["all_passed"] = all_passed();
    return j;
}

void require(const Report& r, const std::string& context) {
    if (const Check* c = r.first_failure())
        throw NumericalFailure(context + ": verification failed, " + c->name + " (" + c->what + "): measured " +
                               fmt(c->measured) + ", required " + c->relation + " " + fmt(c->bound) +
                               "; the result is not printed");
}

std::vector<double> probe_frequencies(const std::vector<const StateSpace*>& models, std::size_t grid_points) {
    // A discrete model's pole p is placed where a continuous one would be, at s = ln(p) / Ts
    // (the point of the circle e^{j w Ts} nearest to p is w = |arg p| / Ts = |Im s|), and every
    // frequency is kept in (0, pi/Ts]: beyond Nyquist the response repeats, and w = 0 is left out.
    double Ts = -1.0;
    for (const StateSpace* m : models) {
        if (m == nullptr || m->nx() == 0) continue;
        if (Ts < 0.0) Ts = m->Ts;
        else if (m->Ts != Ts) throw InvalidArgument("probe_frequencies: the models have different sample times");
    }
    const bool discrete = Ts > 0.0;
    const double nyq = discrete ? std::acos(-1.0) / Ts : kInf;
    std::vector<double> w;
    if (!discrete) w.push_back(0.0);
    double lo = kInf, hi = 0.0;
    for (const StateSpace* m : models) {
        if (m == nullptr || m->nx() == 0) continue;
        const VectorXcd pz = m->poles();
        for (Index i = 0; i < pz.size(); ++i) {
            if (discrete && pz[i] == cd(0.0, 0.0)) continue;  // a deadbeat pole: no frequency of its own
            const cd p = discrete ? std::log(pz[i]) / Ts : pz[i];
            const double a = std::abs(p);
            if (!std::isfinite(a)) continue;
            if (a > 0.0) {
                lo = std::min(lo, a);
                hi = std::max(hi, a);
                w.push_back(a);
            }
            const double im = std::abs(p.imag()), re = std::abs(p.real());
            if (im > 0.0) {
                // a lightly damped pair: its peak is near Im p, its half-power points at Im p ± |Re p|
                w.push_back(im);
                for (double k : {0.5, 1.0, 2.0}) {
                    w.push_back(im + k * re);
                    if (im > k * re) w.push_back(im - k * re);
                }
            }
        }
    }
    if (!(hi > 0.0)) lo = 1.0, hi = 1.0;
    if (discrete) {
        hi = std::min(hi, nyq);
        lo = std::min(lo, hi);
    }
    // ± 2 decades around the poles, clipped to what logspace() accepts (and to Nyquist).
    const double elo = std::max(-280.0, std::floor(std::log10(lo)) - 2.0);
    double ehi = std::min(280.0, std::ceil(std::log10(hi)) + 2.0);
    if (discrete) ehi = std::min(ehi, std::log10(nyq));
    if (grid_points >= 2) {
        const std::vector<double> g = logspace(elo, std::max(ehi, elo + 1.0), grid_points);
        w.insert(w.end(), g.begin(), g.end());
    }
    if (discrete) {
        w.push_back(nyq);
        w.erase(std::remove_if(w.begin(), w.end(), [&](double x) { return !(x > 0.0 && x <= nyq); }), w.end());
    }
    std::sort(w.begin(), w.end());
    w.erase(std::unique(w.begin(), w.end()), w.end());
    return w;
}

Index poles_at_origin(const StateSpace& G, double rel_tol) {
    if (G.nx() == 0) return 0;
    const StateSpace b = balance(G);
    const double tol = rel_tol * b.A.norm();
    const VectorXcd p = b.poles();
    Index m = 0;
    for (Index i = 0; i < p.size(); ++i) m += std::abs(p[i]) <= tol ? 1 : 0;
    return m;
}

Mismatch response_mismatch(const StateSpace& a, const StateSpace& b, const std::vector<double>& w, double rel,
                           double abs_frac) {
    const FrequencyResponse fa(a), fb(b);
    std::vector<MatrixXcd> hb;
    hb.reserve(w.size());
    Mismatch m;
    for (double wk : w) {
        hb.push_back(fb.at(wk));
        const double v = maxabs(hb.back());
        if (std::isfinite(v)) m.peak = std::max(m.peak, v);
    }
    for (std::size_t k = 0; k < w.size(); ++k) {
        const MatrixXcd ha = fa.at(w[k]);
        const double va = maxabs(ha), vb = maxabs(hb[k]);
        double r = 0.0, err = 0.0;
        if (!std::isfinite(va) || !std::isfinite(vb)) {
            if (std::isfinite(va) != std::isfinite(vb)) r = kInf, err = kInf;
        } else {
            err = maxabs(ha - hb[k]);
            const double allow = rel * vb + abs_frac * m.peak;
            r = allow > 0.0 ? err / allow : (err > 0.0 ? kInf : 0.0);
        }
        if (!(r <= m.ratio)) m.ratio = r, m.at_rad_s = w[k], m.max_abs_error = err;
    }
    return m;
}

double closed_loop_abscissa_direct(const StateSpace& G, const StateSpace& K) {
    if (G.Ts != K.Ts || K.nu() != G.ny() || K.ny() != G.nu())
        throw InvalidArgument("closed_loop_abscissa_direct: K must be nu x ny of G with the same sample time");
    const Index n = G.nx(), nk = K.nx(), ny = G.ny();
    // y = C x + D u, u = Ck xk + Dk y  =>  (I - D Dk) y = C x + D Ck xk.
    const MatrixXd E = MatrixXd::Identity(ny, ny) - G.D * K.D;
    const dense::FullPivLU<MatrixXd> lu(E);
    if (!lu.isInvertible() || lu.rcond() < 1e3 * kEps) return kInf;
    MatrixXd Cy(ny, n + nk);
    Cy << G.C, G.D * K.C;
    Cy = lu.solve(Cy);  // y = Cy [x; xk]
    MatrixXd Cu = K.D * Cy;  // u = Cu [x; xk]
    Cu.rightCols(nk) += K.C;
    MatrixXd A = MatrixXd::Zero(n + nk, n + nk);
    A.topLeftCorner(n, n) = G.A;
    A.bottomRightCorner(nk, nk) = K.A;
    A.topRows(n) += G.B * Cu;
    A.bottomRows(nk) += K.B * Cy;
    if (A.size() == 0) return -kInf;
    if (!A.allFinite()) return kInf;
    // Balancing (an exact power-of-two similarity) makes the eigenvalues of a stiff loop accurate.
    const StateSpace bal = balance(StateSpace(A, MatrixXd::Zero(n + nk, 0), MatrixXd::Zero(0, n + nk),
                                              MatrixXd::Zero(0, 0), G.Ts));
    const VectorXcd p = dense::EigenSolver<MatrixXd>(bal.A, false).eigenvalues();
    double m = -kInf;
    for (Index i = 0; i < p.size(); ++i) m = std::max(m, G.is_continuous() ? p[i].real() : std::abs(p[i]));
    return m;
}

std::vector<double> evaluation_rounding_bound(const StateSpace& sys, const std::vector<double>& w) {
    std::vector<double> out(w.size(), 0.0);
    const StateSpace b = balance(sys);
    const Index n = b.nx();
    const double dn = b.D.norm();
    if (n == 0) {
        for (double& o : out) o = 10.0 * kEps * dn;
        return out;
    }
    const double an = b.A.norm(), bn = b.B.norm(), cn = b.C.norm();
    const MatrixXcd A = b.A.cast<cd>(), B = b.B.cast<cd>(), Ct = b.C.transpose().cast<cd>();
    for (std::size_t k = 0; k < w.size(); ++k) {
        const cd s = b.is_continuous() ? cd(0.0, w[k]) : std::exp(cd(0.0, w[k] * b.Ts));
        const MatrixXcd M = s * MatrixXcd::Identity(n, n) - A;
        const dense::PartialPivLU<MatrixXcd> lu(M);
        const MatrixXcd x = lu.solve(B);
        const MatrixXcd y = lu.solve_transposed(Ct);  // y = (sI - A)^-T C^T
        const double xn = x.norm(), yn = y.norm();
        out[k] = std::isfinite(xn) && std::isfinite(yn)
                     ? 10.0 * static_cast<double>(n) * kEps * (an * xn * yn + bn * yn + cn * xn + dn)
                     : kInf;
    }
    return out;
}

long double sigma_max_long_double(const StateSpace& sys, double w) {
    using cl = std::complex<long double>;
    using MXl = Eigen::Matrix<cl, Eigen::Dynamic, Eigen::Dynamic>;
    const Index n = sys.nx();
    MXl G = sys.D.cast<long double>().cast<cl>();
    if (n > 0 && (std::isfinite(w) || !sys.is_continuous())) {
        // s = j w, or z = e^{j w Ts} (cos/sin in long double) for a discrete model
        const long double th = static_cast<long double>(w) * static_cast<long double>(sys.Ts);
        const cl s = sys.is_continuous() ? cl(0.0L, static_cast<long double>(w)) : cl(std::cos(th), std::sin(th));
        MXl M = -sys.A.cast<long double>().cast<cl>();
        for (Index i = 0; i < n; ++i) M(i, i) += s;
        const MXl X = dense::PartialPivLU<MXl>(M).solve(MXl(sys.B.cast<long double>().cast<cl>()));
        G += sys.C.cast<long double>().cast<cl>() * X;
    }
    if (G.size() == 0) return 0.0L;
    if (G.cols() == 1 || G.rows() == 1) return std::sqrt(G.cwiseAbs2().sum());
    return dense::JacobiSVD<MXl>(G).singularValues()(0);
}

CheckedReduction reduce_checked(const StateSpace& sys) {
    CheckedReduction out;
    out.full_order = sys.nx();
    const StateSpace full = balance(sys);
    const StateSpace red = sys.nx() ? minreal(full).sys : full;
    out.reduced_order = red.nx();
    if (red.nx() == full.nx()) {
        out.sys = full;
        out.reduction_kept = true;
        return out;
    }
    out.mismatch = response_mismatch(red, full, probe_frequencies({&full}), 1e-8, 1e-10);
    const bool stability_kept = !full.is_stable() || red.is_stable();  // |z| < 1 for a discrete model
    out.reduction_kept = out.mismatch.ratio <= 1.0 && stability_kept;
    out.sys = out.reduction_kept ? red : full;
    return out;
}

Mismatch tf_realization_mismatch(const TransferFunction& tf, const StateSpace& ss, double rel) {
    std::vector<cd> extra;
    for (const Poly* p : {&tf.num, &tf.den})
        if (p->size() > 1)
            for (const cd& r : roots(*p)) extra.push_back(r);
    return realization_mismatch(ss, extra, rel, [&](cd s) -> std::pair<cd, double> {
        const auto [n, bn] = horner(tf.num, s);
        const auto [d, bd] = horner(tf.den, s);
        const cd h = n / d;
        const double an = std::abs(n), ad = std::abs(d);
        // first-order propagation of the two rounding bounds to the ratio
        const double b = std::abs(h) * ((an > 0.0 ? bn / an : 0.0) + bd / ad) + (an > 0.0 ? 0.0 : bn / ad);
        return {h, b};
    });
}

Mismatch zpk_realization_mismatch(const Zpk& zpk, const StateSpace& ss, double rel) {
    std::vector<cd> extra(zpk.z.begin(), zpk.z.end());
    extra.insert(extra.end(), zpk.p.begin(), zpk.p.end());
    return realization_mismatch(ss, extra, rel, [&](cd s) -> std::pair<cd, double> {
        const cd h = zpk(s);
        // each factor (s - r) and each multiply/divide rounds: about (2 (nz + np) + 1) eps relative
        return {h, 2.0 * static_cast<double>(zpk.z.size() + zpk.p.size() + 1) * kEps * std::abs(h)};
    });
}

}  // namespace dobshape::verify
