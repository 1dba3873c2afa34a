#include "lti/transfer_function.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "linalg/dense.hpp"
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

namespace {

/// Coefficients of the k-th derivative of c (highest power first); {0} when k > deg c.
Poly derivative(const Poly& c, std::size_t k) {
    const std::size_t n = c.size() - 1;
    if (k > n) return {0.0};
    Poly d(n - k + 1);
    for (std::size_t i = 0; i + k <= n; ++i) {
        double f = c[i];
        for (std::size_t j = 0; j < k; ++j) f *= static_cast<double>(n - i - j);
        d[i] = f;
    }
    return d;
}

using ld = long double;
using cl = std::complex<long double>;

/// Coefficients of the k-th derivative, in long double. Used with the evaluation below to
/// test and refine multiple roots: with the 64-bit significand of x86-64 their rounding is
/// about 2^-11 of the double data's, so the tests below are decided by the data; where long
/// double is double, the evaluation error is of the order of the allowance eta_test (n eps),
/// and the test decides less sharply near its threshold.
std::vector<ld> derivative_ld(const std::vector<ld>& c, std::size_t k) {
    const std::size_t n = c.size() - 1;
    if (k > n) return {0.0L};
    std::vector<ld> d(n - k + 1);
    for (std::size_t i = 0; i + k <= n; ++i) {
        ld f = c[i];
        for (std::size_t j = 0; j < k; ++j) f *= static_cast<ld>(n - i - j);
        d[i] = f;
    }
    return d;
}

cl horner_ld(const std::vector<ld>& c, cl s) {
    cl v = 0.0L;
    for (ld a : c) v = v * s + a;
    return v;
}

/// Clustered roots (the repeated poles of integral-action weights and double integrators).
/// An m-fold root r of a polynomial whose coefficients carry a relative error eta (the
/// rounding of decimal input such as 1.0025, or of a product of factors computed in floating
/// point, plus the backward error of the eigenvalue solver) is found as m roots on a circle of radius about
///     delta_m = (eta * sum_i |c_i| |r|^(n-i) / |p^(m)(r) / m!|)^(1/m)
/// around r: sqrt(eps) relative for a double root (4e-9 on 200/((10s + 1)(0.05s + 1)^2),
/// enough to move gamma_min by 9e-10), whatever the polishing: Newton on p converges only
/// linearly at a multiple root and stops in the noise. The m-fold root itself is well
/// determined by the data, as the simple root of p^(m-1). So:
///  1. group the computed roots into clusters whose radius is consistent with delta_m;
///  2. refine each cluster's mean by Newton on p^(m-1) (the mean alone is not enough: it was
///     measured 1.5e-9 off on the plant above, 1.2e-6 off on (s + 2)^3);
///  3. keep the m-fold root x only if the data are those of a polynomial with an m-fold root
///     at x up to their own error: |p^(k)(x)| <= eta B^(k)(|x|) for k = 0 .. m-1, where B
///     bounds the coefficient magnitudes (see is_multiple_root). This is a test of the data,
///     local to the cluster. Comparing instead the coefficients rebuilt from all the roots
///     (refined against unrefined) was tried and rejects correct refinements: the rebuilt
///     coefficients' error is dominated by the other roots, e.g. a simple root at relative
///     distance 0.08 of a double root carries 6e-14 whichever way the double root is taken,
///     and the split double root happens to compensate part of it.
/// Distinct roots closer than the data can resolve are thereby merged: for (s + 1)(s + 1 + d)
/// the test is p((x1 + x2)/2) = d^2/4 <= 2 eps B(1) = 8 eps, i.e. d <= 8e-8; their
/// coefficients then agree with those of the double root to the data's precision, and so does
/// the transfer function. Roots the data do resolve, e.g. d = 1e-6 or 1e-7, fail the test and
/// keep their computed values.
///
/// Clusters come from single linkage on the relative distance |r_i - r_j| / max(|r_i|, |r_j|):
/// the levels of the minimum spanning tree, largest first, so that a triple root is taken whole
/// before any of its pairs, and a double root next to a distinct root is still found once the
/// level drops below their distance.
struct ClusterRefiner {
    const Poly& c;        // the polynomial, trailing zeros removed
    std::vector<cd>& r;   // its roots, conjugate pairs exact; refined in place
    std::size_t n;        // degree

    static constexpr double kEps = std::numeric_limits<double>::epsilon();

    /// eta of delta_m for the radius pre-filter: the eigenvalues of the balanced companion
    /// matrix have a backward error of a small multiple of n eps in the coefficients;
    /// 16 n eps covers it with margin. It enters delta_m through its m-th root only, so the
    /// margin costs little selectivity; the multiple-root test decides.
    double eta_spread() const { return 16.0 * static_cast<double>(n) * kEps; }

    /// eta of the multiple-root test: the data's own error. Typed coefficients are within
    /// eps/2 of the intended ones; coefficients multiplied out from n factors in floating point
    /// are within about n eps/2 of B (the error bound of the recursive product). Twice n eps/2
    /// allows for the second-order terms (the refined root is not exactly the intended one) and
    /// the long double evaluation.
    double eta_test() const { return static_cast<double>(n) * kEps; }

    /// Cluster radius allowed relative to delta_m: delta_m is a first-order estimate (the roots
    /// of p + dp near r solve (x - r)^m p^(m)(r)/m! = -dp(x) to first order); a factor 2 allows
    /// for the higher-order terms and for the mean being off the true centre.
    static constexpr double kRadiusOverSpread = 2.0;

    /// Largest cluster radius relative to |r| that is refined. An m-fold root from double
    /// coefficients spreads over about eps^(1/m) relative: 1e-8 for m = 2, 1e-5 for m = 3,
    /// 1e-3 for m = 5, 8e-3 for m = 7, 0.7 for the expanded (s + 1)^30. Beyond 1e-2 (m of 8 and
    /// more) the coefficients cannot tell an m-fold root from m distinct roots a few per cent
    /// apart, which real models do have: the multiple root would be a guess, not a finding.
    /// Such polynomials keep their computed roots and are left to the realization check of the
    /// spec parser, which refuses them and asks for zpk.
    static constexpr double kMaxRelativeRadius = 1e-2;

    /// delta_m at x (see above); infinity when p^(m)(x) vanishes (no m-fold root there).
    double spread(cd x, std::size_t m) const {
        double b = 0.0;
        const double ax = std::abs(x);
        for (double a : c) b = b * ax + std::abs(a);
        double fact = 1.0;
        for (std::size_t k = 2; k <= m; ++k) fact *= static_cast<double>(k);
        const double a = std::abs(horner(derivative(c, m), x)) / fact;
        if (!(a > 0.0)) return std::numeric_limits<double>::infinity();
        return std::pow(eta_spread() * b / a, 1.0 / static_cast<double>(m));
    }

    /// Newton on f = p^(m-1) (a simple root at an m-fold root of p) from x, in long double so
    /// that the iterate is limited by the data, not by the evaluation; real x stays real.
    cd refine(cd x0, std::size_t m) const {
        const std::vector<ld> cl_(c.begin(), c.end());
        const std::vector<ld> f = derivative_ld(cl_, m - 1), df = derivative_ld(cl_, m);
        cl x(x0.real(), x0.imag());
        ld last_step = std::numeric_limits<ld>::infinity();
        for (int it = 0; it < 30; ++it) {
            const cl d = horner_ld(df, x);
            if (d == cl(0.0L)) break;
            const cl step = horner_ld(f, x) / d;
            const ld a = std::abs(step);
            if (!std::isfinite(a)) break;
            // quadratic convergence: once a step does not shrink, the iterates are in the
            // rounding noise of f; the current iterate is as good as any later one
            if (!(a < last_step)) break;
            x -= step;
            last_step = a;
            if (a <= std::numeric_limits<ld>::epsilon() * std::abs(x)) break;
        }
        return cd(static_cast<double>(x.real()), static_cast<double>(x.imag()));
    }

    /// The multiple-root test of step 3 for an m-fold root at x, the roots being trial (with the
    /// m copies of x in it). B_i = max(|c_i|, |c_0| A_i), A = prod(s + |r_j|): the coefficients
    /// of a product of factors are bounded by A, and so is their rounding error. For k <= m - 2
    /// the allowance is eta B^(k)(|x|); for k = m - 1, where x is Newton's root of p^(m-1) in
    /// long double, add the rounding of x to double, eps/2 |x| |p^(m)(x)|, taken as eps.
    bool is_multiple_root(cd x0, std::size_t m, const std::vector<cd>& trial) const {
        std::vector<ld> B{1.0L};
        for (const cd& v : trial) {
            const ld a = std::abs(cl(v.real(), v.imag()));
            B.push_back(0.0L);
            for (std::size_t i = B.size() - 1; i > 0; --i) B[i] += a * B[i - 1];
        }
        const std::vector<ld> cl_(c.begin(), c.end());
        for (std::size_t i = 0; i < B.size(); ++i) B[i] = std::max(std::abs(cl_[i]), std::abs(cl_[0]) * B[i]);
        const cl x(x0.real(), x0.imag());
        const ld ax = std::abs(x);
        for (std::size_t k = 0; k < m; ++k) {
            const ld v = std::abs(horner_ld(derivative_ld(cl_, k), x));
            ld allowed = static_cast<ld>(eta_test()) * std::abs(horner_ld(derivative_ld(B, k), cl(ax)));
            if (k + 1 == m) allowed += static_cast<ld>(kEps) * ax * std::abs(horner_ld(derivative_ld(cl_, m), x));
            if (!(v <= allowed)) return false;
        }
        return true;
    }

    /// Index of an exact conjugate of r[i] among the roots, other than those in taken
    /// (r[i] itself when real); r.size() when there is none.
    std::size_t mirror(std::size_t i, const std::vector<std::size_t>& taken = {}) const {
        if (r[i].imag() == 0.0) return i;
        for (std::size_t j = 0; j < r.size(); ++j)
            if (j != i && r[j] == std::conj(r[i]) && std::find(taken.begin(), taken.end(), j) == taken.end())
                return j;
        return r.size();
    }

    /// Tries cluster C; true if its m-fold root was accepted (then r is updated and mirrors
    /// holds the indices of the conjugate cluster that was updated with it).
    bool try_cluster(const std::vector<std::size_t>& C, std::vector<std::size_t>& mirrors) {
        const std::size_t m = C.size();
        cl sum = 0.0L;
        for (std::size_t i : C) sum += cl(r[i].real(), r[i].imag());
        cd mean(static_cast<double>(sum.real() / static_cast<ld>(m)), static_cast<double>(sum.imag() / static_cast<ld>(m)));
        double radius = 0.0;
        for (std::size_t i : C) radius = std::max(radius, std::abs(r[i] - mean));
        const double mag = std::abs(mean);
        if (!(mag > 0.0) || radius > kMaxRelativeRadius * mag) return false;
        // A cluster that reaches the real axis is a real m-fold root (the roots of a real
        // polynomial split symmetrically about it); it must then be closed under conjugation.
        // Otherwise it is a complex m-fold root in the upper half plane, refined together
        // with its mirror image; lower clusters are only handled as mirrors.
        const bool real_cluster = std::abs(mean.imag()) <= radius;
        mirrors.clear();
        if (real_cluster) {
            std::vector<std::size_t> taken;
            for (std::size_t i : C) {
                if (r[i].imag() == 0.0) continue;
                const std::size_t j = mirror(i, taken);
                if (std::find(C.begin(), C.end(), j) == C.end()) return false;
                taken.push_back(j);
            }
            mean = cd(mean.real(), 0.0);
        } else {
            if (mean.imag() < 0.0) return false;
            for (std::size_t i : C) {
                const std::size_t j = mirror(i, mirrors);
                if (j == r.size() || std::find(C.begin(), C.end(), j) != C.end()) return false;
                mirrors.push_back(j);
            }
        }
        const double delta = spread(mean, m);
        if (radius > kRadiusOverSpread * delta) return false;
        const cd x = refine(mean, m);
        if (!std::isfinite(x.real()) || !std::isfinite(x.imag())) return false;
        // the refined root must stay within the region the cluster's spread explains
        if (std::abs(x - mean) > kRadiusOverSpread * std::max(radius, delta)) return false;
        std::vector<cd> trial = r;
        for (std::size_t i : C) trial[i] = x;
        for (std::size_t j : mirrors) trial[j] = std::conj(x);
        if (!is_multiple_root(x, m, trial)) return false;
        r = std::move(trial);
        return true;
    }

    void run() {
        const std::size_t N = r.size();
        if (N < 2) return;
        auto rel = [&](std::size_t i, std::size_t j) {
            const double s = std::max(std::abs(r[i]), std::abs(r[j]));
            return s > 0.0 ? std::abs(r[i] - r[j]) / s : 0.0;
        };
        // minimum spanning tree (Prim, dense): its edges are the single-linkage merges
        struct Edge {
            std::size_t a, b;
            double w;
        };
        std::vector<Edge> mst;
        {
            std::vector<bool> in(N, false);
            std::vector<double> best(N, std::numeric_limits<double>::infinity());
            std::vector<std::size_t> from(N, 0);
            in[0] = true;
            for (std::size_t j = 1; j < N; ++j) best[j] = rel(0, j);
            for (std::size_t k = 1; k < N; ++k) {
                std::size_t pick = N;
                for (std::size_t j = 0; j < N; ++j)
                    if (!in[j] && (pick == N || best[j] < best[pick])) pick = j;
                in[pick] = true;
                mst.push_back({from[pick], pick, best[pick]});
                for (std::size_t j = 0; j < N; ++j)
                    if (!in[j] && rel(pick, j) < best[j]) {
                        best[j] = rel(pick, j);
                        from[j] = pick;
                    }
            }
        }
        // a cluster of relative radius at most kMaxRelativeRadius has diameter at most twice it
        std::vector<double> levels;
        for (const Edge& e : mst)
            if (e.w <= 2.0 * kMaxRelativeRadius) levels.push_back(e.w);
        std::sort(levels.begin(), levels.end(), std::greater<>());
        levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
        std::vector<bool> done(N, false);  // refined, or the mirror of a refined cluster
        std::vector<std::vector<std::size_t>> tried;
        for (double level : levels) {
            // components of the MST edges with weight <= level
            std::vector<std::size_t> parent(N);
            for (std::size_t i = 0; i < N; ++i) parent[i] = i;
            auto find = [&](std::size_t i) {
                while (parent[i] != i) i = parent[i] = parent[parent[i]];
                return i;
            };
            for (const Edge& e : mst)
                if (e.w <= level) parent[find(e.a)] = find(e.b);
            std::vector<std::vector<std::size_t>> comps(N);
            for (std::size_t i = 0; i < N; ++i) comps[find(i)].push_back(i);
            for (const auto& C : comps) {
                if (C.size() < 2) continue;
                bool any_done = false;
                for (std::size_t i : C) any_done = any_done || done[i];
                if (any_done) continue;  // a part of a cluster already refined
                if (std::find(tried.begin(), tried.end(), C) != tried.end()) continue;
                tried.push_back(C);
                std::vector<std::size_t> mirrors;
                if (try_cluster(C, mirrors)) {
                    for (std::size_t i : C) done[i] = true;
                    for (std::size_t j : mirrors) done[j] = true;
                }
            }
        }
    }
};

}  // namespace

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
        dense::EigenSolver<MatrixXd> es(bal, false);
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
        r = make_conjugate_exact(r);
        ClusterRefiner{c, r, static_cast<std::size_t>(n)}.run();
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
