#include "lti/transfer_function.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "lti/interconnect.hpp"

namespace dobshape {

namespace {

using cd = std::complex<double>;

void check_finite(const Poly& c, const char* what) {
    if (c.empty()) throw InvalidArgument(std::string("transfer function: ") + what + " is empty");
    for (double v : c)
        if (!std::isfinite(v))
            throw InvalidArgument(std::string("transfer function: ") + what + " has a non-finite coefficient");
}

cd horner(const Poly& c, cd s) {
    cd v = 0.0;
    for (double a : c) v = v * s + a;
    return v;
}

cd horner_derivative(const Poly& c, cd s) {
    cd v = 0.0;
    const std::size_t n = c.size() - 1;
    for (std::size_t i = 0; i < n; ++i) v = v * s + c[i] * static_cast<double>(n - i);
    return v;
}

/// Pairs complex roots with their conjugates (exactly), returns real roots with zero imaginary part.
std::vector<cd> make_conjugate_exact(std::vector<cd> r) {
    const double eps = std::numeric_limits<double>::epsilon();
    std::vector<cd> out;
    std::vector<bool> used(r.size(), false);
    for (std::size_t i = 0; i < r.size(); ++i) {
        if (used[i]) continue;
        used[i] = true;
        const double scale = std::abs(r[i]);
        // A root whose imaginary part is at rounding level of its magnitude is real.
        if (std::abs(r[i].imag()) <= 1e3 * eps * scale) {
            out.emplace_back(r[i].real(), 0.0);
            continue;
        }
        // find the best conjugate partner
        std::size_t best = r.size();
        double bestd = std::numeric_limits<double>::infinity();
        for (std::size_t j = i + 1; j < r.size(); ++j) {
            if (used[j]) continue;
            const double d = std::abs(r[j] - std::conj(r[i]));
            if (d < bestd) {
                bestd = d;
                best = j;
            }
        }
        if (best == r.size()) {
            out.emplace_back(r[i].real(), 0.0);
            continue;
        }
        used[best] = true;
        const cd m = 0.5 * (r[i] + std::conj(r[best]));
        const cd upper(m.real(), std::abs(m.imag()));
        out.push_back(upper);
        out.push_back(std::conj(upper));
    }
    return out;
}

}  // namespace

TransferFunction::TransferFunction(Poly num_, Poly den_, double Ts_) : num(std::move(num_)), den(std::move(den_)), Ts(Ts_) {
    check_finite(num, "numerator");
    check_finite(den, "denominator");
    if (!(Ts >= 0.0) || !std::isfinite(Ts)) throw InvalidArgument("transfer function: sample time must be finite and >= 0");
    if (den.front() == 0.0)
        throw InvalidArgument("transfer function: leading coefficient of the denominator is zero");
    // strip leading zeros of the numerator (a zero numerator becomes {0})
    auto nz = std::find_if(num.begin(), num.end(), [](double v) { return v != 0.0; });
    if (nz == num.end()) {
        num = {0.0};
    } else {
        num.erase(num.begin(), nz);
    }
    if (num.size() > den.size())
        throw InvalidArgument("transfer function: improper (numerator degree " + std::to_string(num.size() - 1) +
                              " > denominator degree " + std::to_string(den.size() - 1) + ")");
}

std::complex<double> TransferFunction::operator()(std::complex<double> s) const { return horner(num, s) / horner(den, s); }

Zpk::Zpk(std::vector<std::complex<double>> z_, std::vector<std::complex<double>> p_, double k_, double Ts_)
    : z(std::move(z_)), p(std::move(p_)), k(k_), Ts(Ts_) {
    if (!std::isfinite(k)) throw InvalidArgument("zpk: gain is not finite");
    if (!(Ts >= 0.0) || !std::isfinite(Ts)) throw InvalidArgument("zpk: sample time must be finite and >= 0");
    auto check = [](const std::vector<cd>& r, const char* what) {
        for (const auto& v : r)
            if (!std::isfinite(v.real()) || !std::isfinite(v.imag()))
                throw InvalidArgument(std::string("zpk: ") + what + " contain a non-finite value");
        // conjugate symmetry: every complex root has a partner
        std::vector<bool> used(r.size(), false);
        for (std::size_t i = 0; i < r.size(); ++i) {
            if (used[i] || r[i].imag() == 0.0) continue;
            bool found = false;
            for (std::size_t j = 0; j < r.size() && !found; ++j) {
                if (j == i || used[j]) continue;
                if (std::abs(r[j] - std::conj(r[i])) <= 1e-9 * std::abs(r[i])) {
                    used[i] = used[j] = true;
                    found = true;
                }
            }
            if (!found)
                throw InvalidArgument(std::string("zpk: ") + what +
                                      " must come in complex-conjugate pairs (a real system)");
        }
    };
    check(z, "zeros");
    check(p, "poles");
    if (z.size() > p.size()) throw InvalidArgument("zpk: improper (more zeros than poles)");
    z = make_conjugate_exact(z);
    p = make_conjugate_exact(p);
}

std::complex<double> Zpk::operator()(std::complex<double> s) const {
    cd v = k;
    for (const auto& zi : z) v *= (s - zi);
    for (const auto& pi : p) v /= (s - pi);
    return v;
}

std::vector<std::complex<double>> roots(const Poly& c_in) {
    check_finite(c_in, "polynomial");
    if (c_in.front() == 0.0) throw InvalidArgument("roots: leading coefficient is zero");
    Poly c = c_in;
    // trailing zeros are roots at the origin
    std::size_t zeros_at_origin = 0;
    while (c.size() > 1 && c.back() == 0.0) {
        c.pop_back();
        ++zeros_at_origin;
    }
    const Index n = static_cast<Index>(c.size()) - 1;
    std::vector<cd> r;
    if (n >= 1) {
        MatrixXd comp = MatrixXd::Zero(n, n);
        for (Index j = 0; j < n; ++j) comp(0, j) = -c[static_cast<std::size_t>(j + 1)] / c[0];
        for (Index i = 1; i < n; ++i) comp(i, i - 1) = 1.0;
        // Companion matrices of stiff polynomials are badly scaled; balance before eigen-work.
        const MatrixXd bal = balance(StateSpace(comp, MatrixXd(n, 0), MatrixXd(0, n), MatrixXd(0, 0))).A;
        Eigen::EigenSolver<MatrixXd> es(bal, false);
        if (es.info() != Eigen::Success) throw NumericalFailure("roots: eigenvalue iteration did not converge");
        for (Index i = 0; i < n; ++i) {
            cd x = es.eigenvalues()[i];
            // Newton polish on the original polynomial: a few steps, keep the best iterate.
            cd best = x;
            double bestv = std::abs(horner(c, x));
            for (int it = 0; it < 5; ++it) {
                const cd dp = horner_derivative(c, x);
                if (dp == 0.0) break;
                x -= horner(c, x) / dp;
                const double v = std::abs(horner(c, x));
                if (!(v < bestv)) break;
                best = x;
                bestv = v;
            }
            r.push_back(best);
        }
    }
    for (std::size_t i = 0; i < zeros_at_origin; ++i) r.emplace_back(0.0, 0.0);
    return make_conjugate_exact(r);
}

Poly poly(const std::vector<std::complex<double>>& r) {
    std::vector<cd> c{1.0};
    for (const auto& ri : r) {
        std::vector<cd> next(c.size() + 1, 0.0);
        for (std::size_t i = 0; i < c.size(); ++i) {
            next[i] += c[i];
            next[i + 1] -= c[i] * ri;
        }
        c = std::move(next);
    }
    Poly out(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) out[i] = c[i].real();
    return out;
}

Zpk to_zpk(const TransferFunction& tf) {
    if (tf.num.size() == 1 && tf.num[0] == 0.0) return Zpk({}, roots(tf.den), 0.0, tf.Ts);
    return Zpk(roots(tf.num), roots(tf.den), tf.num.front() / tf.den.front(), tf.Ts);
}

TransferFunction to_tf(const Zpk& zpk) {
    Poly num = poly(zpk.z);
    for (double& v : num) v *= zpk.k;
    return TransferFunction(num, poly(zpk.p), zpk.Ts);
}

namespace {

/// One section: monic numerator and denominator of degree <= 2 (numerator degree <= denominator).
struct Section {
    std::vector<cd> z, p;
};

/// Realizes prod(s - z)/prod(s - p) for one section of order 1 or 2, frequency-scaled:
/// with w0 the geometric mean of |p| (or 1 when zero), realize H(w0 t) in t in controllable
/// form and map back by A = w0 A_t, B = w0 B_t. The polynomials in t are well scaled.
StateSpace realize_section(const Section& sec, double Ts) {
    const std::size_t n = sec.p.size();
    double w0 = 1.0;
    {
        double logsum = 0.0;
        std::size_t cnt = 0;
        for (const auto& pi : sec.p)
            if (std::abs(pi) > 0.0) {
                logsum += std::log(std::abs(pi));
                ++cnt;
            }
        if (cnt > 0) w0 = std::exp(logsum / static_cast<double>(cnt));
    }
    if (Ts > 0.0) w0 = 1.0;  // discrete sections: no frequency scaling in z
    // scaled roots
    std::vector<cd> zt, pt;
    for (const auto& v : sec.z) zt.push_back(v / w0);
    for (const auto& v : sec.p) pt.push_back(v / w0);
    Poly den = poly(pt);  // monic, size n+1
    Poly num = poly(zt);  // monic, size m+1
    // H(s) = prod(s - z)/prod(s - p) = w0^(m-n) * prod(t - zt)/prod(t - pt)
    const double g = std::pow(w0, static_cast<double>(sec.z.size()) - static_cast<double>(n));
    Poly nn(n + 1, 0.0);
    for (std::size_t i = 0; i < num.size(); ++i) nn[n + 1 - num.size() + i] = g * num[i];
    // controllable canonical form in t
    const Index N = static_cast<Index>(n);
    MatrixXd A = MatrixXd::Zero(N, N), B = MatrixXd::Zero(N, 1), C(1, N), D(1, 1);
    D(0, 0) = nn[0];
    for (Index j = 0; j < N; ++j) {
        A(0, j) = -den[static_cast<std::size_t>(j + 1)];
        C(0, j) = nn[static_cast<std::size_t>(j + 1)] - nn[0] * den[static_cast<std::size_t>(j + 1)];
    }
    for (Index i = 1; i < N; ++i) A(i, i - 1) = 1.0;
    B(0, 0) = 1.0;
    if (Ts == 0.0) {
        A *= w0;
        B *= w0;
    }
    return StateSpace(A, B, C, D, Ts);
}

}  // namespace

StateSpace to_ss(const Zpk& zpk) {
    if (zpk.p.empty()) return StateSpace::gain(MatrixXd::Constant(1, 1, zpk.k), zpk.Ts);
    // Group poles: complex pairs, then real poles paired by magnitude; a last odd one alone.
    std::vector<cd> preal, pcplx, zreal, zcplx;
    for (const auto& v : zpk.p) (v.imag() == 0.0 ? preal : pcplx).push_back(v);
    for (const auto& v : zpk.z) (v.imag() == 0.0 ? zreal : zcplx).push_back(v);
    auto bymag = [](const cd& a, const cd& b) { return std::abs(a) < std::abs(b); };
    std::sort(preal.begin(), preal.end(), bymag);
    std::sort(zreal.begin(), zreal.end(), bymag);
    std::vector<Section> secs;
    for (std::size_t i = 0; i < pcplx.size(); ++i)
        if (pcplx[i].imag() > 0) secs.push_back({{}, {pcplx[i], std::conj(pcplx[i])}});
    // complex zero pairs need second-order sections; if there are more of them than complex
    // pole pairs, real poles are paired into second-order sections.
    std::size_t zc_pairs = 0;
    for (const auto& v : zcplx)
        if (v.imag() > 0) ++zc_pairs;
    std::size_t second_order_needed = zc_pairs > secs.size() ? zc_pairs - secs.size() : 0;
    std::size_t i = 0;
    while (i < preal.size()) {
        if (second_order_needed > 0 && i + 1 < preal.size()) {
            secs.push_back({{}, {preal[i], preal[i + 1]}});
            i += 2;
            --second_order_needed;
        } else {
            secs.push_back({{}, {preal[i]}});
            ++i;
        }
    }
    // assign complex zero pairs to the free second-order section closest in frequency
    for (const auto& v : zcplx) {
        if (v.imag() <= 0) continue;
        std::size_t best = secs.size();
        double bestd = std::numeric_limits<double>::infinity();
        for (std::size_t s = 0; s < secs.size(); ++s) {
            if (secs[s].p.size() != 2 || !secs[s].z.empty()) continue;
            double pm = std::sqrt(std::abs(secs[s].p[0] * secs[s].p[1]));
            const double d = std::abs(std::log((std::abs(v) + 1e-300) / (pm + 1e-300)));
            if (d < bestd) {
                bestd = d;
                best = s;
            }
        }
        if (best == secs.size()) throw NumericalFailure("to_ss: cannot place a complex zero pair in a section");
        secs[best].z = {v, std::conj(v)};
    }
    // real zeros: to the section with free capacity closest in frequency
    for (const auto& v : zreal) {
        std::size_t best = secs.size();
        double bestd = std::numeric_limits<double>::infinity();
        for (std::size_t s = 0; s < secs.size(); ++s) {
            if (secs[s].z.size() >= secs[s].p.size()) continue;
            double pm = 1.0;
            for (const auto& pp : secs[s].p) pm *= std::abs(pp);
            pm = std::pow(pm, 1.0 / static_cast<double>(secs[s].p.size()));
            const double d = std::abs(std::log((std::abs(v) + 1e-300) / (pm + 1e-300)));
            if (d < bestd) {
                bestd = d;
                best = s;
            }
        }
        if (best == secs.size()) throw NumericalFailure("to_ss: cannot place a real zero in a section");
        secs[best].z.push_back(v);
    }
    StateSpace sys = StateSpace::gain(MatrixXd::Constant(1, 1, zpk.k), zpk.Ts);
    for (const auto& s : secs) sys = series(sys, realize_section(s, zpk.Ts));
    return balance(sys);
}

StateSpace to_ss(const TransferFunction& tf) { return to_ss(to_zpk(tf)); }

}  // namespace dobshape
