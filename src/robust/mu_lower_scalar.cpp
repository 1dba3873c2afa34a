// mu.hpp: the lower bound for structures of scalar blocks of size one (real scalars, complex
// scalars, 1×1 full blocks) by elimination on the multilinear polynomial det(I − M diag(δ)):
// a search that covers the whole parameter space (to its grid resolution) for small problems.
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <vector>

#include "robust/mu_detail.hpp"

namespace dobshape::mu_detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Osborne balancing by powers of two: B = D M D⁻¹ with D diagonal, computed exactly (a power
/// of two scales without rounding). Diagonal Δ commutes with D, so det(I − BΔ) = det(I − MΔ)
/// and every principal minor of B equals that of M; balancing only makes their evaluation
/// accurate when the entries of M span many decades.
MatrixXcd balance_pow2(const MatrixXcd& M, VectorXd& d) {
    const Index n = M.rows();
    MatrixXcd B = M;
    d = VectorXd::Ones(n);
    for (int sweep = 0; sweep < 200; ++sweep) {
        bool changed = false;
        for (Index i = 0; i < n; ++i) {
            double c = 0.0, r = 0.0;
            for (Index j = 0; j < n; ++j)
                if (j != i) {
                    c += std::abs(B(j, i));
                    r += std::abs(B(i, j));
                }
            if (!(c > 0.0) || !(r > 0.0)) continue;
            // f = 2^e with c f ≈ r / f (LAPACK gebal's criterion: change only if it gains 5 %)
            const int e = static_cast<int>(std::lround(0.5 * std::log2(r / c)));
            if (e == 0) continue;
            const double f = std::ldexp(1.0, e);
            if ((c * f + r / f) >= 0.95 * (c + r)) continue;
            B.col(i) *= f;
            B.row(i) /= f;
            d(i) *= f;
            changed = true;
        }
        if (!changed) break;
    }
    return B;
}

/// p(δ) = det(I − B diag(δ)) = Σ_S c_S Π_{i∈S} δ_i with c_S = (−1)^|S| det(B[S, S]).
std::vector<cd> multilinear_coefficients(const MatrixXcd& B) {
    const Index n = B.rows();
    const unsigned ns = 1u << static_cast<unsigned>(n);
    std::vector<cd> c(ns);
    std::vector<Index> idx;
    for (unsigned S = 0; S < ns; ++S) {
        idx.clear();
        for (Index i = 0; i < n; ++i)
            if ((S >> i) & 1u) idx.push_back(i);
        const Index k = static_cast<Index>(idx.size());
        if (k == 0) {
            c[S] = 1.0;
            continue;
        }
        MatrixXcd A(k, k);
        for (Index a = 0; a < k; ++a)
            for (Index b = 0; b < k; ++b) A(a, b) = B(idx[static_cast<std::size_t>(a)], idx[static_cast<std::size_t>(b)]);
        c[S] = (k % 2 ? -1.0 : 1.0) * A.determinant();
    }
    return c;
}

enum class ElimKind {
    Complex,   ///< one complex δ_e eliminated: p = A + B δ_e, δ_e = −A/B
    RealPair,  ///< all real: two real δ_y, δ_z eliminated from the real quadratic Im(...) = 0
    RealOne,   ///< all real and B real: p is real, one real δ_e = −A/B
};

struct Elim {
    Index n = 0;
    ElimKind kind = ElimKind::Complex;
    std::vector<bool> is_real;
    Index e0 = -1, e1 = -1;  // eliminated indices (e1 only for RealPair)
    std::vector<Index> free_real, free_cplx;
    int dim() const { return static_cast<int>(free_real.size() + 2 * free_cplx.size()); }
};

struct Searcher {
    const Elim& E;
    const std::vector<cd>& c;
    long evaluations = 0;

    /// the coefficients of p in the eliminated variables, the free ones set to val:
    /// out[T] for T ⊆ {e0, e1} (bit 0: e0, bit 1: e1)
    void reduce(const std::vector<cd>& val, std::array<cd, 4>& out) const {
        out.fill(cd(0.0, 0.0));
        const unsigned ns = static_cast<unsigned>(c.size());
        const unsigned m0 = 1u << static_cast<unsigned>(E.e0);
        const unsigned m1 = E.e1 >= 0 ? 1u << static_cast<unsigned>(E.e1) : 0u;
        const unsigned emask = m0 | m1;
        for (unsigned S = 0; S < ns; ++S) {
            if (c[S] == cd(0.0, 0.0)) continue;
            cd t = c[S];
            const unsigned rest = S & ~emask;
            for (Index i = 0; i < E.n; ++i)
                if ((rest >> i) & 1u) t *= val[static_cast<std::size_t>(i)];
            out[((S & m0) ? 1u : 0u) | ((S & m1) ? 2u : 0u)] += t;
        }
    }

    /// k(val) = max |δ_i| over the free values and the eliminated ones that make p vanish
    /// (real where required); +inf where there is none. Writes the eliminated values into val.
    double objective(std::vector<cd>& val) {
        ++evaluations;
        double k = 0.0;
        for (Index i : E.free_real) k = std::max(k, std::abs(val[static_cast<std::size_t>(i)].real()));
        for (Index i : E.free_cplx) k = std::max(k, std::abs(val[static_cast<std::size_t>(i)]));
        std::array<cd, 4> r;
        reduce(val, r);
        const std::size_t e0 = static_cast<std::size_t>(E.e0);
        if (E.kind != ElimKind::RealPair) {
            const double sa = std::abs(r[0]), sb = std::abs(r[1]);
            if (!(sb > 1e-300) || !(sb > 1e-15 * sa)) return kInf;
            cd x = -r[0] / r[1];
            if (E.kind == ElimKind::RealOne) x = cd(x.real(), 0.0);
            val[e0] = x;
            return std::max(k, std::abs(x));
        }
        // p = a + b y + c z + d y z; z = −(a + b y)/(c + d y) is real iff
        // Im((a + b y) conj(c + d y)) = q2 y² + q1 y + q0 = 0
        const cd a = r[0], b = r[1], cz = r[2], d = r[3];
        const double q0 = (a * std::conj(cz)).imag(), q1 = (a * std::conj(d) + b * std::conj(cz)).imag(),
                     q2 = (b * std::conj(d)).imag();
        const double qs = std::abs(a) * std::abs(cz) + std::abs(a) * std::abs(d) + std::abs(b) * std::abs(cz) +
                          std::abs(b) * std::abs(d);
        if (!(qs > 0.0)) return kInf;
        double ys[2];
        int nr = 0;
        const double tiny = 1e-14 * qs;  // coefficients at the rounding level of their terms
        if (std::abs(q2) > tiny) {
            const double disc = q1 * q1 - 4.0 * q2 * q0;
            if (disc < 0.0) return kInf;
            const double sq = std::sqrt(disc);
            const double qq = -0.5 * (q1 + (q1 >= 0.0 ? sq : -sq));  // the stable pair of roots
            if (qq != 0.0) {
                ys[nr++] = qq / q2;
                ys[nr++] = q0 / qq;
            } else {
                ys[nr++] = 0.0;
            }
        } else if (std::abs(q1) > tiny) {
            ys[nr++] = -q0 / q1;
        } else {
            return kInf;  // degenerate here (the zero set is not a curve): left to the neighbours
        }
        double best = kInf;
        cd by = 0.0, bz = 0.0;
        for (int t = 0; t < nr; ++t) {
            const double y = ys[t];
            const cd den = cz + d * y;
            if (!(std::abs(den) > 1e-15 * (std::abs(cz) + std::abs(d) * std::abs(y)))) continue;
            const double z = (-(a + b * y) / den).real();
            const double kk = std::max({k, std::abs(y), std::abs(z)});
            if (kk < best) {
                best = kk;
                by = y;
                bz = z;
            }
        }
        val[e0] = by;
        val[static_cast<std::size_t>(E.e1)] = bz;
        return best;
    }

    /// RealPair: Newton steps on (Re p, Im p) = 0 in the two eliminated real values, the free
    /// ones fixed (a root of the quadratic near its double root carries a √eps error).
    void polish(std::vector<cd>& val) const {
        if (E.kind != ElimKind::RealPair) return;
        const std::size_t e0 = static_cast<std::size_t>(E.e0), e1 = static_cast<std::size_t>(E.e1);
        std::array<cd, 4> r;
        reduce(val, r);
        double y = val[e0].real(), z = val[e1].real();
        for (int it = 0; it < 3; ++it) {
            const cd p = r[0] + r[1] * y + r[2] * z + r[3] * y * z;
            const cd py = r[1] + r[3] * z, pz = r[2] + r[3] * y;
            const double det = py.real() * pz.imag() - pz.real() * py.imag();
            if (!(std::abs(det) > 0.0)) break;
            const double dy = (p.real() * pz.imag() - pz.real() * p.imag()) / det;
            const double dz = (py.real() * p.imag() - p.real() * py.imag()) / det;
            if (!std::isfinite(dy) || !std::isfinite(dz)) break;
            y -= dy;
            z -= dz;
        }
        val[e0] = y;
        val[e1] = z;
    }
};

/// ±1/0 direction patterns of dimension d (all but the zero vector)
std::vector<std::vector<int>> patterns(int d) {
    std::vector<std::vector<int>> out;
    int total = 1;
    for (int i = 0; i < d; ++i) total *= 3;
    for (int m = 0; m < total; ++m) {
        std::vector<int> v(static_cast<std::size_t>(d));
        int x = m;
        bool zero = true;
        for (int i = 0; i < d; ++i) {
            v[static_cast<std::size_t>(i)] = x % 3 - 1;
            zero = zero && v[static_cast<std::size_t>(i)] == 0;
            x /= 3;
        }
        if (!zero) out.push_back(v);
    }
    return out;
}


struct Cand {
    double k;             // ‖δ‖∞ of the zero of p found
    std::vector<cd> v;    // δ (all n entries)
};

/// ρ_R form for structures with a complex scalar e (Young–Newlin–Doyle: μ = max ρ_R(QM) over
/// Q with real q_i ∈ [−1, 1] and complex entries of modulus one). For Q = diag(u) fixed except
/// the entry of e, δ = t u with δ_e = w: p = A(t) + w B(t), A, B polynomials in t of degree
/// ≤ n − 1, and |w| = t ⇔ g(t) = |A(t)|² − t²|B(t)|² = 0. The smallest positive root t*(u)
/// gives the smallest destabilizing scaling of that direction, so μ = max_u 1/t*(u). The
/// maximum of a smooth function over a box (no ridge of the k form): grid over the real q
/// and the phases of the other complex scalars, then a projected pattern search.
struct RhoForm {
    const Elim& E;
    const std::vector<cd>& c;
    long evaluations = 0;

    /// u from the coordinates x (free reals: q ∈ [−1, 1]; free complex: phase); returns
    /// t* (+inf if none) and fills δ.
    double tstar(const std::vector<double>& x, std::vector<cd>& delta) {
        ++evaluations;
        const Index n = E.n;
        std::vector<cd> u(static_cast<std::size_t>(n), cd(0.0, 0.0));
        std::size_t gi = 0;
        for (Index i : E.free_real) u[static_cast<std::size_t>(i)] = x[gi++];
        for (Index i : E.free_cplx) u[static_cast<std::size_t>(i)] = std::polar(1.0, x[gi++]);
        std::vector<cd> a(static_cast<std::size_t>(n), cd(0.0, 0.0)), b(static_cast<std::size_t>(n), cd(0.0, 0.0));
        const unsigned me = 1u << static_cast<unsigned>(E.e0);
        for (unsigned S = 0; S < c.size(); ++S) {
            cd t = c[S];
            const unsigned rest = S & ~me;
            int deg = 0;
            for (Index i = 0; i < n; ++i)
                if ((rest >> i) & 1u) {
                    t *= u[static_cast<std::size_t>(i)];
                    ++deg;
                }
            ((S & me) ? b : a)[static_cast<std::size_t>(deg)] += t;
        }
        // g(t) = Σ Re(a_k conj a_l) t^(k+l) − Σ Re(b_k conj b_l) t^(k+l+2), degree ≤ 2n
        const Index dg = 2 * n;
        using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 2 * kScalarSearchMaxBlocks + 1, 1>;
        using SmallMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 2 * kScalarSearchMaxBlocks, 2 * kScalarSearchMaxBlocks>;
        SmallVec gc = SmallVec::Zero(dg + 1);
        double gs = 0.0;
        for (Index k = 0; k < n; ++k)
            for (Index l = 0; l < n; ++l) {
                const double aa = (a[static_cast<std::size_t>(k)] * std::conj(a[static_cast<std::size_t>(l)])).real();
                const double bb = (b[static_cast<std::size_t>(k)] * std::conj(b[static_cast<std::size_t>(l)])).real();
                gc(k + l) += aa;
                gc(k + l + 2) -= bb;
                gs = std::max({gs, std::abs(aa), std::abs(bb)});
            }
        Index d = dg;
        while (d > 0 && std::abs(gc(d)) <= 1e-14 * gs) --d;
        if (d < 1) return kInf;
        auto gv = [&](double t, double& dgv) {
            double v = 0.0;
            dgv = 0.0;
            for (Index k = d; k >= 0; --k) {
                dgv = dgv * t + v;
                v = v * t + gc(k);
            }
            return v;
        };
        SmallMat C = SmallMat::Zero(d, d);
        for (Index k = 0; k < d; ++k) C(0, k) = -gc(d - 1 - k) / gc(d);
        for (Index k = 1; k < d; ++k) C(k, k - 1) = 1.0;
        Eigen::EigenSolver<SmallMat> es(C, false);
        if (es.info() != Eigen::Success) return kInf;
        std::vector<double> roots;
        for (Index k = 0; k < d; ++k) {
            const cd z = es.eigenvalues()(k);
            // a real root may come out of the companion matrix with an imaginary part of
            // ~sqrt(eps) (double roots: tangency); Newton polishes it on the real axis
            if (!(z.real() > 0.0) || std::abs(z.imag()) > 1e-6 * std::abs(z)) continue;
            double t = z.real(), dgv;
            double v = gv(t, dgv);
            for (int it = 0; it < 3; ++it) {
                if (dgv == 0.0) break;
                const double tn = t - v / dgv;
                double dn;
                const double vn = gv(tn, dn);
                // keep a step only if it reduces |g| (at a double root g' ≈ 0 and a step is noise)
                if (!(tn > 0.0) || !(std::abs(vn) < std::abs(v))) break;
                t = tn;
                v = vn;
                dgv = dn;
            }
            double scale = 0.0;  // Σ |g_k| t^k: the rounding scale of g(t)
            for (Index j = d; j >= 0; --j) scale = scale * t + std::abs(gc(j));
            if (!(std::abs(v) <= 1e-10 * scale)) continue;  // not a root of g after all
            roots.push_back(t);
        }
        std::sort(roots.begin(), roots.end());
        for (double t : roots) {
            cd At = 0.0, Bt = 0.0;
            double As = 0.0, Bs = 0.0;  // Σ |coefficient| t^k: the rounding scale of A, B
            for (Index k = n - 1; k >= 0; --k) {
                At = At * t + a[static_cast<std::size_t>(k)];
                Bt = Bt * t + b[static_cast<std::size_t>(k)];
                As = As * t + std::abs(a[static_cast<std::size_t>(k)]);
                Bs = Bs * t + std::abs(b[static_cast<std::size_t>(k)]);
            }
            cd w;
            if (std::abs(Bt) > 1e-6 * Bs) {
                w = -At / Bt;
            } else if (std::abs(At) <= 1e-6 * As) {
                // A and B vanish together (p factors; the real and the other perturbations
                // destabilize without δ_e, a double root of g known to ~1e-8): δ_e = 0.
                // The certification below decides whether it is a zero of p.
                w = 0.0;
            } else {
                continue;  // B(t) = 0 alone: no finite δ_e
            }
            delta.assign(static_cast<std::size_t>(n), cd(0.0, 0.0));
            for (Index i = 0; i < n; ++i) delta[static_cast<std::size_t>(i)] = t * u[static_cast<std::size_t>(i)];
            delta[static_cast<std::size_t>(E.e0)] = w;
            return t;
        }
        return kInf;
    }

    std::vector<Cand> candidates(int g, int N, std::size_t keep) {
        const std::size_t nr = E.free_real.size();
        std::vector<Cand> top;
        std::vector<std::vector<double>> topx;
        auto coord = [&](std::size_t dim, int i) {
            return dim < nr ? -1.0 + 2.0 * i / (N - 1) : 2.0 * M_PI * i / N;
        };
        auto consider = [&](double t, const std::vector<double>& x, const std::vector<cd>& dl) {
            if (!(t < kInf)) return;
            if (top.size() == keep && !(t < top.back().k)) return;
            for (std::size_t j = 0; j < top.size(); ++j) {  // one per basin (within 3 grid steps)
                double dist = 0.0;
                for (std::size_t q = 0; q < x.size(); ++q) dist = std::max(dist, std::abs(x[q] - topx[j][q]));
                if (dist <= 6.5 * M_PI / N) {
                    if (t < top[j].k) {
                        top[j] = {t, dl};
                        topx[j] = x;
                    }
                    return;
                }
            }
            top.push_back({t, dl});
            topx.push_back(x);
            for (std::size_t j = top.size() - 1; j > 0 && top[j].k < top[j - 1].k; --j) {
                std::swap(top[j], top[j - 1]);
                std::swap(topx[j], topx[j - 1]);
            }
            if (top.size() > keep) {
                top.pop_back();
                topx.pop_back();
            }
        };
        std::vector<int> cnt(static_cast<std::size_t>(g), 0);
        std::vector<double> x(static_cast<std::size_t>(g));
        std::vector<cd> dl;
        while (true) {
            for (std::size_t q = 0; q < x.size(); ++q) x[q] = coord(q, cnt[q]);
            consider(tstar(x, dl), x, dl);
            std::size_t q = 0;
            while (q < cnt.size() && ++cnt[q] >= N) cnt[q++] = 0;
            if (q == cnt.size()) break;
        }
        // projected pattern search (q clamped to [−1, 1]) from each kept point: the ±1/0
        // lattice directions, steps from 2 grid steps down to 1e-11 (at a smooth maximum the
        // value is then accurate to ~1e-20; at a kink between two root branches to ~1e-11)
        const auto pat = patterns(g);
        for (std::size_t j = 0; j < top.size(); ++j) {
            for (double h = 4.0 / N; h > 1e-11; h *= 0.5)
                for (int moves = 0; moves < 200; ++moves) {
                    bool moved = false;
                    for (const auto& p : pat) {
                        std::vector<double> y = topx[j];
                        for (std::size_t q = 0; q < y.size(); ++q) {
                            y[q] += h * p[q];
                            if (q < nr) y[q] = std::clamp(y[q], -1.0, 1.0);
                        }
                        const double t = tstar(y, dl);
                        if (t < top[j].k) {
                            top[j] = {t, dl};
                            topx[j] = y;
                            moved = true;
                        }
                    }
                    if (!moved) break;
                }
        }
        std::sort(top.begin(), top.end(), [](const Cand& p, const Cand& q) { return p.k < q.k; });
        return top;
    }
};

}  // namespace

int scalar_search_dim(const MatrixXcd& M, const BlockStructure& s) {
    const Index n = s.dim();
    if (n > kScalarSearchMaxBlocks || static_cast<Index>(s.blocks.size()) != n) return -1;  // a block of size > 1
    Index nr = 0;
    for (const Block& b : s.blocks) nr += b.type == BlockType::RealScalar ? 1 : 0;
    const Index nc = n - nr;
    int g;
    if (nc > 0) g = static_cast<int>(nr + nc - 1);
    else if (nr < 2) return -1;  // one real scalar: the real eigenvalues of M (mu_lower.cpp)
    else {
        const bool real_m = M.imag().cwiseAbs().maxCoeff() <= 0.0;
        g = static_cast<int>(real_m ? nr - 1 : nr - 2);
    }
    return g <= kScalarSearchMaxDim ? g : -1;
}

ScalarSearchResult scalar_lower_search(const MatrixXcd& M, const BlockStructure& s, double mu_known, bool fine) {
    ScalarSearchResult res;
    const Index n = s.dim();
    const int g = scalar_search_dim(M, s);
    if (g < 0) return res;
    VectorXd dscale;
    const MatrixXcd B = balance_pow2(M, dscale);
    const std::vector<cd> c = multilinear_coefficients(B);

    Elim E;
    E.n = n;
    for (const Block& b : s.blocks) E.is_real.push_back(b.type == BlockType::RealScalar);
    std::vector<Index> reals, cplx;
    for (Index i = 0; i < n; ++i) (E.is_real[static_cast<std::size_t>(i)] ? reals : cplx).push_back(i);
    if (!cplx.empty()) {
        E.kind = ElimKind::Complex;
        E.e0 = cplx.back();
        cplx.pop_back();
    } else if (B.imag().cwiseAbs().maxCoeff() <= 0.0) {
        E.kind = ElimKind::RealOne;
        E.e0 = reals.back();
        reals.pop_back();
    } else {
        E.kind = ElimKind::RealPair;
        E.e1 = reals.back();
        reals.pop_back();
        E.e0 = reals.back();
        reals.pop_back();
    }
    E.free_real = reals;
    E.free_cplx = cplx;
    Searcher S{E, c};

    // The scale of the grid. With a certified lower bound μ_known > 0 every free value of a
    // minimizer lies in [−1/μ_known, 1/μ_known] (k_min ≤ 1/μ_known): x = s tan u, |u| ≤ π/4,
    // covers it with spacing between s and 2s per unit of u. Without one, s = 1/r with
    // r = max_S |c_S|^(1/|S|) (invariant under diagonal scaling; μ ≤ n r / ln 2 since
    // |p − 1| ≤ (1 + r k)^n − 1) and |u| ≤ 1.55 (|x| ≤ 48 s): a minimizer beyond is missed.
    double r = 0.0;
    for (unsigned m = 1; m < c.size(); ++m) {
        const int k = __builtin_popcount(m);
        if (std::abs(c[m]) > 0.0) r = std::max(r, std::pow(std::abs(c[m]), 1.0 / k));
    }
    if (!(r > 0.0)) {  // p ≡ 1: no destabilizing Δ at all, μ = 0 exactly
        res.complete = true;
        return res;
    }
    const bool hint = mu_known > 0.0;
    const double sc = hint ? 1.0 / mu_known : 1.0 / r;
    const double umax = hint ? 0.25 * M_PI : 1.55;
    // points per grid dimension (eigen-free evaluations of p, 2^n terms each)
    int N;
    if (g <= 1) N = fine ? 40001 : 4001;
    else if (g == 2) N = fine ? 801 : 201;
    else N = fine ? 101 : 41;
    res.grid_points = N;
    res.grid_dim = g;

    // grid coordinates: free reals first (one each), then the free complex ones (modulus, phase)
    std::vector<cd> val(static_cast<std::size_t>(n), cd(0.0, 0.0));
    auto set_point = [&](const std::vector<int>& cnt) {
        std::size_t gi = 0;
        for (Index i : E.free_real) {
            const double u = -umax + 2.0 * umax * cnt[gi++] / (N - 1);
            val[static_cast<std::size_t>(i)] = sc * std::tan(u);
        }
        for (Index i : E.free_cplx) {
            const double rho = sc * std::tan(umax * (cnt[gi] + 1) / N);
            const double ph = 2.0 * M_PI * cnt[gi + 1] / N;
            gi += 2;
            val[static_cast<std::size_t>(i)] = std::polar(rho, ph);
        }
    };
    constexpr std::size_t kKeep = 12;  // grid minima refined (the best few basins)
    std::vector<Cand> top;
    if (E.kind == ElimKind::Complex) {
        // the ρ_R form (RhoForm): smooth over the box, so a coarser grid suffices
        RhoForm R{E, c};
        N = g <= 1 ? (fine ? 4001 : 401) : g == 2 ? (fine ? 201 : 41) : (fine ? 41 : 13);
        res.grid_points = N;
        top = R.candidates(g, N, fine ? kKeep : 4);
        res.evaluations = R.evaluations;
    } else {
    auto consider = [&](double k, const std::vector<cd>& v) {
        if (!(k < kInf)) return;
        if (top.size() == kKeep && !(k < top.back().k)) return;
        // one candidate per basin: a point near a kept one (within 3 grid steps of the
        // normalized coordinates) replaces it only if better
        for (Cand& t : top) {
            double dist = 0.0;
            for (Index i = 0; i < n; ++i) dist = std::max(dist, std::abs(t.v[static_cast<std::size_t>(i)] - v[static_cast<std::size_t>(i)]));
            if (dist <= 6.0 * umax * sc / N * (1.0 + std::tan(umax) * std::tan(umax))) {
                if (k < t.k) {
                    t.k = k;
                    t.v = v;
                    std::sort(top.begin(), top.end(), [](const Cand& a, const Cand& b) { return a.k < b.k; });
                }
                return;
            }
        }
        top.push_back({k, v});
        std::sort(top.begin(), top.end(), [](const Cand& a, const Cand& b) { return a.k < b.k; });
        if (top.size() > kKeep) top.pop_back();
    };
    std::vector<int> cnt(static_cast<std::size_t>(g), 0);
    while (true) {
        set_point(cnt);
        const double k = S.objective(val);
        consider(k, val);
        std::size_t d = 0;
        while (d < cnt.size() && ++cnt[d] >= N) cnt[d++] = 0;
        if (d == cnt.size()) break;
    }
    // local refinement of each kept point: pattern search over ±1/0 combinations of the free
    // coordinates (real values; real and imaginary parts of the free complex ones), steps from
    // 5 % of k down to 1e-15 k (the minimum of a max of moduli sits on a ridge, hence the
    // diagonal moves)
    const auto pat = patterns(g);
    auto move = [&](std::vector<cd>& v, const std::vector<int>& p, double h) {
        std::size_t gi = 0;
        for (Index i : E.free_real) v[static_cast<std::size_t>(i)] += h * p[gi++];
        for (Index i : E.free_cplx) {
            v[static_cast<std::size_t>(i)] += cd(h * p[gi], h * p[gi + 1]);
            gi += 2;
        }
    };
    // A minimum on a ridge (|δ_i| = |δ_j|) oblique to every lattice direction stalls a pure
    // lattice search; the descent directions there form a cone of fixed angle, so each sweep
    // also tries 2·3^g random unit directions (seeded: the result is reproducible).
    std::mt19937 rng(12345);
    std::normal_distribution<double> gauss(0.0, 1.0);
    const std::size_t nrand = g > 1 ? 2 * (pat.size() + 1) : 0;
    auto rmove = [&](std::vector<cd>& v, double h) {
        std::vector<double> dir(static_cast<std::size_t>(g));
        double nn = 0.0;
        for (double& x : dir) {
            x = gauss(rng);
            nn += x * x;
        }
        nn = std::sqrt(nn);
        std::size_t gi = 0;
        for (Index i : E.free_real) v[static_cast<std::size_t>(i)] += h * dir[gi++] / nn;
        for (Index i : E.free_cplx) {
            v[static_cast<std::size_t>(i)] += cd(h * dir[gi], h * dir[gi + 1]) / nn;
            gi += 2;
        }
    };
    for (Cand& t : top) {
        for (double h = 0.05 * t.k; h > 1e-15 * t.k; h *= 0.5)
            for (int moves = 0; moves < 200; ++moves) {
                bool moved = false;
                for (std::size_t pi = 0; pi < pat.size() + nrand; ++pi) {
                    std::vector<cd> v = t.v;
                    if (pi < pat.size()) move(v, pat[pi], h);
                    else rmove(v, h);
                    const double k = S.objective(v);
                    if (k < t.k) {
                        t.k = k;
                        t.v = v;
                        moved = true;
                    }
                }
                if (!moved) break;
            }
    }
    std::sort(top.begin(), top.end(), [](const Cand& a, const Cand& b) { return a.k < b.k; });
    res.evaluations = S.evaluations;
    }

    // Certification, by an evaluation independent of the polynomial: Δ_u = diag(δ)/k has
    // σ̄(Δ_u) = 1, and λ, the eigenvalue of B Δ_u nearest 1/k, must be real to 1e-10 relative
    // (eigenvalue rounding ~n eps ‖B‖ plus the error of δ); then Δ = Δ_u / λ is in the
    // structure (λ real), bound = |λ|, and I − BΔ must be singular to 1e-9 max(1, ‖B‖‖Δ‖)
    // (the rounding of forming it, with room for the error of λ). B = D M D⁻¹ exactly, so
    // det(I − MΔ) = det(I − BΔ) (Δ diagonal); sigma_min is reported on M itself.
    const double bn = Eigen::JacobiSVD<MatrixXcd>(B).singularValues()(0);
    for (Cand& t : top) {
        S.polish(t.v);
        VectorXcd du(n);
        double k = 0.0;
        for (Index i = 0; i < n; ++i) {
            cd v = t.v[static_cast<std::size_t>(i)];
            if (E.is_real[static_cast<std::size_t>(i)]) v = cd(v.real(), 0.0);
            du(i) = v;
            k = std::max(k, std::abs(v));
        }
        if (!(k > 0.0) || !std::isfinite(k)) continue;
        du /= k;
        for (Index i = 0; i < n; ++i)  // the largest entry has modulus 1 exactly
            if (std::abs(du(i)) >= 1.0) du(i) /= std::abs(du(i));
        const MatrixXcd BD = B * du.asDiagonal();
        const VectorXcd ev = Eigen::ComplexEigenSolver<MatrixXcd>(BD, false).eigenvalues();
        Index kk = 0;
        for (Index i = 1; i < ev.size(); ++i)
            if (std::abs(ev(i) - 1.0 / k) < std::abs(ev(kk) - 1.0 / k)) kk = i;
        const cd lam = ev(kk);
        if (!(std::abs(lam - 1.0 / k) <= 1e-6 / k) || !(std::abs(lam.imag()) <= 1e-10 * std::abs(lam))) continue;
        const double l = lam.real();
        const double nu = du.cwiseAbs().maxCoeff();
        const double bound = std::abs(l) / nu;
        if (!(bound > res.bound)) continue;
        const MatrixXcd Delta = MatrixXcd((du / l).asDiagonal());
        const double smin_b = Eigen::JacobiSVD<MatrixXcd>(MatrixXcd::Identity(n, n) - B * Delta).singularValues()(n - 1);
        if (!(smin_b <= 1e-9 * std::max(1.0, bn / bound))) continue;
        res.bound = bound;
        res.Delta = Delta;
        res.sigma_min = Eigen::JacobiSVD<MatrixXcd>(MatrixXcd::Identity(n, n) - M * Delta).singularValues()(n - 1);
    }
    // complete: the best point of the search is the one certified (or the search found no
    // real zero of p at all); a best point that failed certification leaves a heuristic result.
    // 1e-7: the search's k at a double root of g is known to ~1e-8, the certified one exactly
    res.complete = top.empty() || (res.bound > 0.0 && res.bound >= (1.0 - 1e-7) / top.front().k);
    // the k form (all real) is global only up to one grid dimension (rr, rrr): with two or
    // three (rrrr, rrrrr, rrr of a real M) the refinement on the ridges of the ∞-norm falls
    // short of brute force by up to 4 % (default) / 9e-5 (exhaustive_lower) on seeded random
    // problems, so those results are reported heuristic
    if (E.kind != ElimKind::Complex && g > 1) res.complete = false;
    return res;
}

}  // namespace dobshape::mu_detail
