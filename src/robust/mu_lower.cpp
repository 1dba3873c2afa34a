// mu.hpp: the certified lower bound (Young–Doyle power iteration, local certification, the
// exact two-real-block polynomial path and the exhaustive boundary scan).
#include "robust/mu.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "robust/mu_detail.hpp"

namespace dobshape {

using namespace mu_detail;

// ---------------------------------------------------------------------------------------
// Lower bound
// ---------------------------------------------------------------------------------------
namespace {

template <class CM>
struct LowerSearch {
    using CV = Eigen::Matrix<cd, Eigen::Dynamic, 1, 0, CM::MaxRowsAtCompileTime, 1>;
    const CM M;
    const BlockStructure& s;
    std::vector<Index> off;
    Index n;
    MuLowerBound best;

    LowerSearch(const MatrixXcd& M_, const BlockStructure& s_) : M(M_), s(s_), off(offsets(s_)), n(s_.dim()) {}

    /// Δ_unit in the structure with an eigenvalue lam of M Δ_unit: Δ = Δ_unit / lam makes
    /// I − MΔ singular, and μ ≥ |lam| / σ̄(Δ_unit).
    void accept(const CM& Du, cd lam) {
        const double nrm = Eigen::JacobiSVD<CM>(Du).singularValues()(0);
        if (!(nrm > 0.0)) return;
        const double a = std::abs(lam) / nrm;
        // an eigenvalue at the rounding level of M Δ certifies nothing (Δ / λ would be huge)
        if (!(a > best.bound) || !(a > 1e3 * kEps * M.norm())) return;
        const CM Delta = Du / lam;
        const double smin = Eigen::JacobiSVD<CM>(CM::Identity(n, n) - M * Delta).singularValues()(n - 1);
        if (!verified(smin, a)) return;
        best.bound = a;
        best.Delta = MatrixXcd(Delta);
        best.sigma_min = smin;
    }

    /// The independent check of every certificate before it is kept: I − MΔ singular to
    /// 1e-9 max(1, ‖M‖‖Δ‖) (σ_min, by an SVD; forming I − MΔ rounds at ~n eps ‖M‖‖Δ‖, and Δ
    /// comes from an eigenvalue real to 1e-10: room for both), ‖Δ‖ = 1/bound.
    bool verified(double smin, double bound) const {
        return bound > 0.0 && smin <= 1e-9 * std::max(1.0, M.norm() / bound);
    }

    CV eig(const CM& Delta) const {
        Eigen::ComplexEigenSolver<CM> es(M * Delta, false);
        return es.eigenvalues();
    }

    static Index nearest(const CV& v, cd x) {
        Index k = 0;
        for (Index i = 1; i < v.size(); ++i)
            if (std::abs(v(i) - x) < std::abs(v(k) - x)) k = i;
        return k;
    }

    /// Real eigenvalues of M Δ(t) along t ∈ [t0, t1] (Δ(t) in the unit ball): sign changes of
    /// Im λ between tracked eigenvalues on npts intervals, each refined by regula falsi with
    /// the Illinois modification (superlinear, keeps the bracket) on Im λ(t).
    template <class F>
    void crossings(const F& fam, double t0, double t1, int npts) {
        std::vector<double> ts(static_cast<std::size_t>(npts) + 1);
        std::vector<CV> ev(ts.size());
        for (int i = 0; i <= npts; ++i) {
            const std::size_t iu = static_cast<std::size_t>(i);
            ts[iu] = t0 + (t1 - t0) * i / npts;
            const CM Di = fam(ts[iu]);
            ev[iu] = eig(Di);
            for (Index k = 0; k < ev[iu].size(); ++k)  // exactly real (e.g. real M): accept directly
                if (std::abs(ev[iu](k).imag()) <= 1e-13 * std::abs(ev[iu](k))) accept(Di, ev[iu](k).real());
        }
        // eigenvalues at the rounding level of M Δ (a rank-deficient M) change the sign of
        // their imaginary part at random: not crossings worth refining
        const double noise = 1e3 * kEps * M.norm();
        struct Cand {
            std::size_t i;
            cd la, lb;
        };
        std::vector<Cand> cand;
        for (std::size_t i = 0; i + 1 < ts.size(); ++i)
            for (Index k = 0; k < ev[i].size(); ++k) {
                const cd la = ev[i](k);
                const cd lb = ev[i + 1](nearest(ev[i + 1], la));
                if (std::max(std::abs(la), std::abs(lb)) <= noise) continue;
                if ((la.imag() > 0.0) != (lb.imag() > 0.0)) cand.push_back({i, la, lb});
            }
        // largest first: a crossing cannot beat the best by much more than its end values
        std::sort(cand.begin(), cand.end(), [](const Cand& x, const Cand& y) {
            return std::max(std::abs(x.la), std::abs(x.lb)) > std::max(std::abs(y.la), std::abs(y.lb));
        });
        for (const Cand& c : cand) {
            {
                const std::size_t i = c.i;
                const cd la = c.la, lb = c.lb;
                if (2.0 * std::max(std::abs(la), std::abs(lb)) <= best.bound) continue;
                double a = ts[i], b = ts[i + 1], fa = la.imag(), fb = lb.imag();
                cd lam_a = la, lam_b = lb, lc = la;
                double tc = a;
                int side = 0;
                const double f0 = std::max(std::abs(fa), std::abs(fb));
                for (int it = 0; it < 60; ++it) {
                    double m = (a * fb - b * fa) / (fb - fa);
                    if (!(m > a && m < b)) m = 0.5 * (a + b);
                    const CV e = eig(fam(m));
                    const cd lm = e(nearest(e, lam_a + (lam_b - lam_a) * ((m - a) / (b - a))));
                    lc = lm;
                    tc = m;
                    if (std::abs(lm.imag()) <= 1e-15 * std::abs(lm) || std::abs(lm.imag()) <= 4.0 * kEps * noise) break;
                    // a tracked branch that does not approach the real axis (two eigenvalues
                    // exchanged between samples): give up on this candidate
                    if (it == 12 && std::abs(lm.imag()) > 1e-3 * f0) break;
                    if ((lm.imag() > 0.0) == (fa > 0.0)) {
                        a = m;
                        fa = lm.imag();
                        lam_a = lm;
                        if (side == -1) fb *= 0.5;  // Illinois: the retained end's value halved
                        side = -1;
                    } else {
                        b = m;
                        fb = lm.imag();
                        lam_b = lm;
                        if (side == 1) fa *= 0.5;
                        side = 1;
                    }
                    if (b - a <= 4.0 * kEps * std::max(1.0, std::abs(b))) break;
                }
                // any real eigenvalue of M Δ(t) with Δ(t) in the unit ball is a valid certificate;
                // accept it only if it is real to a few ulps relative to its size
                if (std::abs(lc.imag()) <= 1e-10 * std::abs(lc)) accept(fam(tc), lc.real());
            }
        }
    }

    // ---- Young–Doyle power iteration -------------------------------------------------
    struct Power {
        CV b, z;                  // current vectors
        std::vector<double> q;    // one value per block (real blocks: q ∈ [−1, 1])
        double beta = 0.0;
        bool converged = false;
        int iterations = 0;
    };

    /// The structured Δ (unit ball) of the current (a, w) alignment.
    CM delta_of(const CV& a, const CV& w, const std::vector<double>& q) const {
        CM D = CM::Zero(n, n);
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
            const Block& bl = s.blocks[bi];
            const Index o = off[bi], r = bl.size;
            const auto ab = a.segment(o, r);
            const auto wb = w.segment(o, r);
            if (bl.type == BlockType::RealScalar) {
                for (Index i = 0; i < r; ++i) D(o + i, o + i) = q[bi];
            } else if (bl.type == BlockType::ComplexScalar) {
                const cd c = wb.dot(ab);  // wᴴa
                const cd th = std::abs(c) > 0.0 ? std::conj(c) / std::abs(c) : cd(1.0, 0.0);
                for (Index i = 0; i < r; ++i) D(o + i, o + i) = th;
            } else {
                const double na = ab.norm(), nw = wb.norm();
                if (na > 0.0 && nw > 0.0) D.block(o, o, r, r) = (wb * ab.adjoint()) / (na * nw);
            }
        }
        return D;
    }

    /// Young–Doyle power iteration for the alignment conditions of the mixed lower bound,
    ///   M b = β a,  Mᴴ z = β w,  b = Q a,  z = Qᴴ w,
    /// real blocks Q_i = q_i I with q_i = ±1 where Re(w_iᴴ a_i) ≷ 0 and Re(w_iᴴ a_i) = 0 for
    /// |q_i| < 1; complex scalars Q_i = θ_i I with θ_i w_iᴴ a_i ≥ 0; full blocks
    /// b_i = (|a_i|/|w_i|) w_i, z_i = (|w_i|/|a_i|) a_i. The phases of a and w are pinned by
    /// zᴴa > 0, bᴴw > 0 (at a fixed point β is then a real eigenvalue of MQ); the real
    /// values move by the projected step q_i ← sat(q_i + Re(w_iᴴa_i)/(|w_i||a_i|)).
    CM power_iteration(Power& P, int iters, CV* a_out = nullptr, CV* w_out = nullptr) const {
        CV a(n), w(n), bn(n), zn(n);
        double beta_prev = -1.0;
        for (int it = 0; it < iters; ++it) {
            ++P.iterations;
            a.noalias() = M * P.b;
            w.noalias() = M.adjoint() * P.z;
            const double na = a.norm(), nw = w.norm();
            if (!(na > 0.0) || !(nw > 0.0)) break;
            a /= na;
            w /= nw;
            const cd ca = P.z.dot(a), cw = P.b.dot(w);
            if (std::abs(ca) > 0.0) a *= std::conj(ca) / std::abs(ca);
            if (std::abs(cw) > 0.0) w *= std::conj(cw) / std::abs(cw);
            double dq = 0.0;
            for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
                const Block& bl = s.blocks[bi];
                const Index o = off[bi], r = bl.size;
                const auto ab = a.segment(o, r);
                const auto wb = w.segment(o, r);
                const double nab = ab.norm(), nwb = wb.norm();
                if (bl.type == BlockType::RealScalar) {
                    const double step = nab > 0.0 && nwb > 0.0 ? wb.dot(ab).real() / (nab * nwb) : 0.0;
                    const double qn = std::clamp(P.q[bi] + step, -1.0, 1.0);
                    dq = std::max(dq, std::abs(qn - P.q[bi]));
                    P.q[bi] = qn;
                    bn.segment(o, r) = qn * ab;
                    zn.segment(o, r) = qn * wb;
                } else if (bl.type == BlockType::ComplexScalar) {
                    const cd c = wb.dot(ab);
                    const cd th = std::abs(c) > 0.0 ? std::conj(c) / std::abs(c) : cd(1.0, 0.0);
                    bn.segment(o, r) = th * ab;
                    zn.segment(o, r) = std::conj(th) * wb;
                } else if (nab > 0.0 && nwb > 0.0) {
                    bn.segment(o, r) = (nab / nwb) * wb;
                    zn.segment(o, r) = (nwb / nab) * ab;
                } else {
                    bn.segment(o, r).setZero();
                    zn.segment(o, r).setZero();
                }
            }
            const double nb = bn.norm(), nz = zn.norm();
            if (!(nb > 0.0) || !(nz > 0.0)) break;
            P.b = bn / nb;
            P.z = zn / nz;
            P.beta = na;
            // converged: β stationary to ~1e3 eps and the real values no longer moving
            if (beta_prev >= 0.0 && std::abs(na - beta_prev) <= 1e-12 * na && dq <= 1e-10) {
                P.converged = true;
                break;
            }
            beta_prev = na;
        }
        if (a_out) *a_out = a;
        if (w_out) *w_out = w;
        return delta_of(a, w, P.q);
    }

    Power cold_start(std::mt19937& rng) const {
        std::normal_distribution<double> N(0.0, 1.0);
        Power P;
        P.b.resize(n);
        P.z.resize(n);
        for (Index i = 0; i < n; ++i) {
            P.b(i) = cd(N(rng), N(rng));
            P.z(i) = cd(N(rng), N(rng));
        }
        P.b.normalize();
        P.z.normalize();
        P.q.assign(s.blocks.size(), 0.0);
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi)
            if (s.blocks[bi].type == BlockType::RealScalar) P.q[bi] = N(rng) >= 0.0 ? 1.0 : -1.0;
        return P;
    }

    Power warm_start(const MuLowerBound& w) const {
        Power P;
        P.b = w.power_b;
        P.z = w.power_z;
        P.q.assign(s.blocks.size(), 0.0);
        const double sc = w.bound > 0.0 ? w.bound : 1.0;  // Δ = Δ_unit / λ: back to the unit ball
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi)
            if (s.blocks[bi].type == BlockType::RealScalar && w.Delta.rows() == n)
                P.q[bi] = std::clamp(w.Delta(off[bi], off[bi]).real() * sc, -1.0, 1.0);
        return P;
    }

    // ---- certification -----------------------------------------------------------------
    /// Local certification of a power-iteration Δ0: all-complex structures by rotating Δ0 by
    /// its eigenvalue; one real block alone by the real eigenvalues of M; otherwise a
    /// crossing search along each real parameter (the others fixed at Δ0, scaled to the
    /// boundary) and along the phase of the complex blocks, npts intervals each.
    void certify_local(const CM& D0, int npts) {
        if (!s.has_real()) {
            const CV e = eig(D0);
            Index k = 0;
            for (Index i = 1; i < e.size(); ++i)
                if (std::abs(e(i)) > std::abs(e(k))) k = i;
            if (std::abs(e(k)) > 0.0) accept(D0, e(k));
            return;
        }
        const CV e0 = eig(D0);
        for (Index k = 0; k < e0.size(); ++k)
            if (std::abs(e0(k).imag()) <= 1e-13 * std::abs(e0(k))) accept(D0, e0(k).real());
        std::vector<std::size_t> rb;
        for (std::size_t i = 0; i < s.blocks.size(); ++i)
            if (s.blocks[i].type == BlockType::RealScalar) rb.push_back(i);
        if (rb.size() == 1 && !s.has_complex()) return;  // μ = max |real eig of M|: found above
        double qm = 0.0;
        for (std::size_t i : rb) qm = std::max(qm, std::abs(D0(off[i], off[i]).real()));
        CM base = D0;
        if (qm > 0.0)
            for (std::size_t i : rb) base.block(off[i], off[i], s.blocks[i].size, s.blocks[i].size) /= qm;
        for (std::size_t j : rb) {
            const Index oj = off[j], rj = s.blocks[j].size;
            auto fam = [&](double t) {
                CM D = base;
                for (Index i = 0; i < rj; ++i) D(oj + i, oj + i) = t;
                return D;
            };
            crossings(fam, -1.0, 1.0, npts);
        }
        if (s.has_complex()) phase_scan(base, npts);
    }

    /// Δ(φ) = Δ_real + e^{jφ} Δ_complex, φ ∈ [0, 2π].
    void phase_scan(const CM& D0, int npts) {
        CM Dr = CM::Zero(n, n), Dc = CM::Zero(n, n);
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
            const Index o = off[bi], r = s.blocks[bi].size;
            (s.blocks[bi].type == BlockType::RealScalar ? Dr : Dc).block(o, o, r, r) = D0.block(o, o, r, r);
        }
        crossings([&](double ph) { return CM(Dr + std::polar(1.0, ph) * Dc); }, 0.0, 2.0 * M_PI, npts);
    }

    /// Boundary of the box in the real parameters (i, j), the others fixed at base values.
    void pair_boundary(const CM& base, std::size_t i, std::size_t j, int npts_edge) {
        const Index oi = off[i], ri = s.blocks[i].size, oj = off[j], rj = s.blocks[j].size;
        auto fam = [&](double t) {
            // t ∈ [0, 2]: (1, −1 + 2t) for t ≤ 1, (1 − 2(t − 1), 1) for t > 1; the other half is −Δ
            const double a = t <= 1.0 ? 1.0 : 1.0 - 2.0 * (t - 1.0);
            const double b = t <= 1.0 ? -1.0 + 2.0 * t : 1.0;
            CM D = base;
            for (Index k = 0; k < ri; ++k) D(oi + k, oi + k) = a;
            for (Index k = 0; k < rj; ++k) D(oj + k, oj + k) = b;
            return D;
        };
        crossings(fam, 0.0, 2.0, 2 * npts_edge);
    }

    /// Exact path for two real blocks, one of size 1, and nothing else (Fig. 9: δ1 I_2, δ2):
    /// p(x, y) = det(I − M diag(x I_r, y)) = A(x) + y B(x) is affine in y and of degree ≤ r in
    /// x, so a real root needs Im(A(x) conj(B(x))) = 0, a real polynomial of degree ≤ 2r in x,
    /// and then y = −A(x)/B(x). A and B are interpolated exactly at r + 1 points of the circle
    /// |x| = ρ = 1/‖M‖ (inverse DFT), the real roots found from the companion matrix and
    /// polished by Newton steps; μ = max over the real roots of 1/max(|x|, |y|).
    /// Returns false (use the scan instead) for another structure, a degenerate polynomial
    /// (e.g. real M, whose real roots form curves), no real root, or a root whose y is not
    /// real to 1e-8 (B(x) ≈ 0: tiny μ with one parameter ~1e5 times the other).
    bool two_real_exact() {
        if (s.blocks.size() != 2 || s.has_complex()) return false;
        std::size_t ib = 0, iy = 1;  // iy: the size-1 block
        if (s.blocks[1].size != 1) {
            if (s.blocks[0].size != 1) return false;
            std::swap(ib, iy);
        }
        const Index r = s.blocks[ib].size, ob = off[ib], oy = off[iy];
        const double mn = M.norm();
        if (!(mn > 0.0)) return false;
        const double rho = 1.0 / mn, eta = rho;
        const Index N = r + 1;
        auto p = [&](cd x, double y) {
            CM T = CM::Identity(n, n);
            CM D = CM::Zero(n, n);
            for (Index i = 0; i < r; ++i) D(ob + i, ob + i) = x;
            D(oy, oy) = y;
            T.noalias() -= M * D;
            return T.determinant();
        };
        // coefficients in ξ = x/ρ: A(ξ) = p(ρξ, 0), Bη(ξ) = p(ρξ, η) − p(ρξ, 0) = η B
        VectorXcd a = VectorXcd::Zero(N), b = VectorXcd::Zero(N);
        for (Index k = 0; k < N; ++k) {
            const cd wk = std::polar(1.0, 2.0 * M_PI * static_cast<double>(k) / static_cast<double>(N));
            const cd p0 = p(rho * wk, 0.0), p1 = p(rho * wk, eta);
            for (Index i = 0; i < N; ++i) {
                const cd e = std::polar(1.0, -2.0 * M_PI * static_cast<double>(i * k) / static_cast<double>(N));
                a(i) += p0 * e / static_cast<double>(N);
                b(i) += (p1 - p0) * e / static_cast<double>(N);
            }
        }
        VectorXd q = VectorXd::Zero(2 * r + 1);
        double cmax = 0.0;
        for (Index i = 0; i < N; ++i)
            for (Index j = 0; j < N; ++j) {
                const cd c = a(i) * std::conj(b(j));
                q(i + j) += c.imag();
                cmax = std::max(cmax, std::abs(c));
            }
        // a polynomial at the rounding level of its terms (real M): no isolated roots
        const double qmax = q.cwiseAbs().maxCoeff();
        if (!(qmax > 1e-10 * cmax)) return false;
        Index d = 2 * r;
        while (d > 0 && std::abs(q(d)) <= 1e-13 * qmax) --d;
        auto qv = [&](double x, double& dq) {
            double v = 0.0;
            dq = 0.0;
            for (Index k = d; k >= 0; --k) {
                dq = dq * x + v;
                v = v * x + q(k);
            }
            return v;
        };
        std::vector<double> roots;
        if (d >= 1) {
            MatrixXd C = MatrixXd::Zero(d, d);
            for (Index k = 0; k < d; ++k) C(0, k) = -q(d - 1 - k) / q(d);
            for (Index k = 1; k < d; ++k) C(k, k - 1) = 1.0;
            Eigen::EigenSolver<MatrixXd> es(C, false);
            if (es.info() != Eigen::Success) return false;
            for (Index k = 0; k < d; ++k) {
                const cd z = es.eigenvalues()(k);
                // a root whose imaginary part is not clearly nonzero: polish it on the real axis
                if (std::abs(z.imag()) > 1e-6 * (1.0 + std::abs(z))) continue;
                double x = z.real();
                for (int it = 0; it < 4; ++it) {
                    double dq;
                    const double v = qv(x, dq);
                    if (dq == 0.0) break;
                    x -= v / dq;
                }
                roots.push_back(x);
            }
        }
        // any doubt (a root whose y is not real to 1e-8, none at all) hands over to the scan
        bool clean = !roots.empty();
        for (double xi : roots) {
            cd A = 0.0, B = 0.0;
            double As = 0.0, Bs = 0.0;  // Σ |coefficient| |ξ|^k: the rounding scale of A, B
            for (Index k = N - 1; k >= 0; --k) {
                A = A * xi + a(k);
                B = B * xi + b(k);
                As = As * std::abs(xi) + std::abs(a(k));
                Bs = Bs * std::abs(xi) + std::abs(b(k));
            }
            // a real root of B itself (the structure of M can force one) is a root of
            // Im(A conj B) without a finite y: no solution, unless A vanishes there as well
            if (std::abs(B) <= 1e-9 * Bs) {
                if (std::abs(A) > 1e-9 * As) continue;
                clean = false;
                continue;
            }
            const cd y = -eta * A / B;
            if (!(std::abs(y.imag()) <= 1e-8 * std::abs(y) + 1e-300)) {
                clean = false;
                continue;
            }
            const double d1 = rho * xi, d2 = y.real(), sc = std::max(std::abs(d1), std::abs(d2));
            if (!(sc > 0.0) || !std::isfinite(sc)) continue;
            CM Du = CM::Zero(n, n);
            for (Index i = 0; i < r; ++i) Du(ob + i, ob + i) = d1 / sc;
            Du(oy, oy) = d2 / sc;
            // polish: secant on Im λ(t) of the eigenvalue of M Δ_u(t) nearest 1/sc, t the
            // parameter inside the box (the other one sits on its boundary), so that the
            // certificate is Δ_u/λ with λ a real eigenvalue to rounding
            const bool free_y = std::abs(d2) < std::abs(d1);
            auto set_t = [&](CM& D, double t) {
                if (free_y)
                    D(oy, oy) = t;
                else
                    for (Index i = 0; i < r; ++i) D(ob + i, ob + i) = t;
            };
            double t0 = free_y ? d2 / sc : d1 / sc;
            cd lam = cd(1.0 / sc, 0.0);
            auto im_at = [&](double t, cd& l) {
                CM D = Du;
                set_t(D, t);
                const CV e = eig(D);
                l = e(nearest(e, lam));
                return l.imag();
            };
            cd l0;
            double f0 = im_at(t0, l0);
            double t1 = t0 + 1e-7 * std::max(std::abs(t0), 1e-3);
            cd l1;
            double f1 = im_at(t1, l1);
            for (int it = 0; it < 4 && f1 != f0 && std::abs(f1) > 1e-15 * std::abs(l1); ++it) {
                const double t2 = t1 - f1 * (t1 - t0) / (f1 - f0);
                if (!(std::abs(t2) <= 1.0)) break;
                t0 = t1;
                f0 = f1;
                t1 = t2;
                f1 = im_at(t1, l1);
            }
            CM Dp = Du;
            set_t(Dp, t1);
            if (std::abs(l1.imag()) <= 1e-12 * std::abs(l1) && std::abs(l1 - lam) <= 1e-6 * std::abs(lam)) {
                // the polished certificate replaces an unpolished one it ties with (1e-9)
                const double nrm = Eigen::JacobiSVD<CM>(Dp).singularValues()(0);
                const double av = std::abs(l1.real()) / nrm;
                const CM Delta = Dp / cd(l1.real(), 0.0);
                const double smin = Eigen::JacobiSVD<CM>(CM::Identity(n, n) - M * Delta).singularValues()(n - 1);
                if (av > 1e3 * kEps * mn && verified(smin, av) && (av > best.bound || (av > best.bound * (1.0 - 1e-9) && smin < best.sigma_min))) {
                    best.bound = av;
                    best.Delta = MatrixXcd(Delta);
                    best.sigma_min = smin;
                }
            } else {
                accept(Du, cd(1.0 / sc, 0.0));
            }
        }
        return clean && best.bound > 0.0;
    }

    /// Rank-one M = a bᴴ (σ₂ ≤ 1e-13 σ₁): det(I − MΔ) = 1 − Σ δ_i c_i with c_i = b_iᴴ a_i for
    /// scalar blocks and |c_i| = ‖b_i‖‖a_i‖ for full blocks (Δ_i = δ_i b_i a_iᴴ/(‖b_i‖‖a_i‖)),
    /// so μ = max{t real : t ∈ Σ δ_i c_i, δ in the unit ball}, the support of a convex set:
    ///   μ = min_x  Σ_real |Re c_i + x Im c_i| + sqrt(1 + x²) Σ_complex |c_i|
    /// (Young 1994; Chen, Fan, Nett 1994). The minimizer gives δ: real δ_i = sign(Re c_i + x Im c_i),
    /// complex δ_i c_i = |c_i|(1 + jx)/sqrt(1 + x²); a real δ at a breakpoint of the piecewise-linear
    /// part, or the phase of the largest complex block, then cancels the imaginary part left by
    /// rounding. Certified like every other candidate (a real eigenvalue of MΔ_u). Returns false
    /// when M is not of rank one or the construction fails (the general search then runs).
    bool rank_one_exact() {
        Eigen::JacobiSVD<CM> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
        const auto& sv = svd.singularValues();
        if (!(sv(0) > 0.0) || (n > 1 && sv(1) > 1e-13 * sv(0))) return false;
        const CV a = sv(0) * svd.matrixU().col(0), b = svd.matrixV().col(0);
        const std::size_t nb = s.blocks.size();
        std::vector<cd> c(nb);
        for (std::size_t i = 0; i < nb; ++i) {
            const Index o = off[i], r = s.blocks[i].size;
            c[i] = s.blocks[i].type == BlockType::ComplexFull ? cd(b.segment(o, r).norm() * a.segment(o, r).norm(), 0.0)
                                                               : b.segment(o, r).dot(a.segment(o, r));
        }
        auto is_real = [&](std::size_t i) { return s.blocks[i].type == BlockType::RealScalar; };
        double csum = 0.0, cmax = 0.0;
        for (std::size_t i = 0; i < nb; ++i) {
            cmax = std::max(cmax, std::abs(c[i]));
            if (!is_real(i)) csum += std::abs(c[i]);
        }
        if (!(cmax > 0.0)) return false;
        auto phi = [&](double x) {
            double v = std::sqrt(1.0 + x * x) * csum;
            for (std::size_t i = 0; i < nb; ++i)
                if (is_real(i)) v += std::abs(c[i].real() + x * c[i].imag());
            return v;
        };
        // convex in x: golden section in ψ = atan x (unimodal on a bounded interval), then the
        // breakpoints (a piecewise-linear minimum sits at one)
        double lo = -0.5 * M_PI + 1e-12, hi = 0.5 * M_PI - 1e-12;
        const double gr = (std::sqrt(5.0) - 1.0) / 2.0;
        for (int it = 0; it < 120; ++it) {
            const double x1 = hi - gr * (hi - lo), x2 = lo + gr * (hi - lo);
            if (phi(std::tan(x1)) < phi(std::tan(x2))) hi = x2;
            else lo = x1;
        }
        double xs = std::tan(0.5 * (lo + hi)), fs = phi(xs);
        std::ptrdiff_t brk = -1;  // the real block whose breakpoint is the minimizer
        for (std::size_t i = 0; i < nb; ++i)
            if (is_real(i) && c[i].imag() != 0.0) {
                const double xb = -c[i].real() / c[i].imag();
                if (phi(xb) <= fs) {
                    fs = phi(xb);
                    xs = xb;
                    brk = static_cast<std::ptrdiff_t>(i);
                }
            }
        if (!s.has_complex() && brk < 0) {
            // all real and no breakpoint: every c_i is real (x = 0)
            xs = 0.0;
        }
        std::vector<cd> d(nb);
        cd sum = 0.0;
        for (std::size_t i = 0; i < nb; ++i) {
            if (is_real(i)) {
                const double v = c[i].real() + xs * c[i].imag();
                d[i] = v >= 0.0 ? 1.0 : -1.0;
            } else {
                d[i] = std::abs(c[i]) > 0.0 ? std::abs(c[i]) * cd(1.0, xs) / std::sqrt(1.0 + xs * xs) / c[i] : cd(1.0, 0.0);
            }
            if (static_cast<std::ptrdiff_t>(i) != brk) sum += d[i] * c[i];
        }
        if (brk >= 0) {
            const std::size_t k = static_cast<std::size_t>(brk);
            d[k] = std::clamp(-sum.imag() / c[k].imag(), -1.0, 1.0);
            sum += d[k] * c[k];
        }
        // the largest complex block's phase takes up what rounding left in Im Σ δ c
        std::ptrdiff_t kc = -1;
        for (std::size_t i = 0; i < nb; ++i)
            if (!is_real(i) && (kc < 0 || std::abs(c[i]) > std::abs(c[static_cast<std::size_t>(kc)]))) kc = static_cast<std::ptrdiff_t>(i);
        if (kc >= 0 && std::abs(c[static_cast<std::size_t>(kc)]) > 0.0) {
            const std::size_t k = static_cast<std::size_t>(kc);
            const cd rest = sum - d[k] * c[k];
            const double sa = -rest.imag() / std::abs(c[k]);
            if (std::abs(sa) <= 1.0) {
                d[k] = std::polar(std::abs(c[k]), std::asin(sa)) / c[k];
                sum = rest + d[k] * c[k];
            }
        }
        if (!(sum.real() > 0.0)) return false;
        CM Du = CM::Zero(n, n);
        for (std::size_t i = 0; i < nb; ++i) {
            const Index o = off[i], r = s.blocks[i].size;
            if (s.blocks[i].type == BlockType::ComplexFull) {
                const double na = a.segment(o, r).norm(), nbv = b.segment(o, r).norm();
                if (na > 0.0 && nbv > 0.0) Du.block(o, o, r, r) = d[i] * (b.segment(o, r) * a.segment(o, r).adjoint()) / (na * nbv);
            } else {
                for (Index k = 0; k < r; ++k) Du(o + k, o + k) = d[i];
            }
        }
        const CV e = eig(Du);
        const cd lam = e(nearest(e, sum));
        if (!(std::abs(lam.imag()) <= 1e-10 * std::abs(lam)) || !(std::abs(lam - sum) <= 1e-8 * std::abs(sum))) return false;
        const double before = best.bound;
        accept(Du, cd(lam.real(), 0.0));
        return best.bound > before;
    }

    /// Grid search over Q = diag(q_i I, e^{jφ_k} C_k) (Young, Newlin, Doyle: μ = max ρ_R(QM) over
    /// real q_i ∈ [−1, 1] and unit-modulus phases): with complex blocks, a crossing scan of the
    /// common phase φ for every point of a grid over the real values and the relative phases;
    /// without, a scan of one real value on each facet q_i = 1 of the box (Q and −Q give the
    /// same ρ_R, and the maximum is on the boundary) over a grid of the others. C_k is I for a
    /// complex scalar, and for a full block of size > 1 the direction of the block in \p D0
    /// (a heuristic: full blocks are not searched). ngrid points per grid dimension, nscan
    /// intervals per scan.
    void grid_search(const CM& D0, int ngrid, int nscan) {
        std::vector<std::size_t> rb, cb;
        for (std::size_t i = 0; i < s.blocks.size(); ++i)
            (s.blocks[i].type == BlockType::RealScalar ? rb : cb).push_back(i);
        CM Cdir = CM::Zero(n, n);  // unit complex directions
        for (std::size_t i : cb) {
            const Index o = off[i], r = s.blocks[i].size;
            if (s.blocks[i].type == BlockType::ComplexFull && r > 1) {
                const double nd = Eigen::JacobiSVD<CM>(CM(D0.block(o, o, r, r))).singularValues()(0);
                if (nd > 0.0) Cdir.block(o, o, r, r) = D0.block(o, o, r, r) / nd;
                else Cdir.block(o, o, r, r).setIdentity();
            } else {
                for (Index k = 0; k < r; ++k) Cdir(o + k, o + k) = 1.0;
            }
        }
        const std::size_t k = rb.size(), p = cb.size();
        std::vector<double> val;  // the grid coordinates, reals first then relative phases
        auto build = [&](double scan, std::size_t facet, std::size_t scan_real) {
            CM D = CM::Zero(n, n);
            std::size_t gi = 0;
            for (std::size_t a = 0; a < k; ++a) {
                double q;
                if (p == 0 && a == facet) q = 1.0;
                else if (p == 0 && a == scan_real) q = scan;
                else q = val[gi++];
                const Index o = off[rb[a]], r = s.blocks[rb[a]].size;
                for (Index t = 0; t < r; ++t) D(o + t, o + t) = q;
            }
            for (std::size_t a = 0; a < p; ++a) {
                const double ph = (p > 0 ? scan : 0.0) + (a == 0 ? 0.0 : val[gi++]);
                const Index o = off[cb[a]], r = s.blocks[cb[a]].size;
                D.block(o, o, r, r) = std::polar(1.0, ph) * Cdir.block(o, o, r, r);
            }
            return D;
        };
        const std::size_t gdim = p > 0 ? k + p - 1 : (k >= 2 ? k - 2 : 0);
        std::vector<int> cnt(gdim, 0);
        auto coord = [&](std::size_t dimi, int c) {
            const bool real_dim = dimi < (p > 0 ? k : k - 2);
            const double den = std::max(ngrid - 1, 1);
            return real_dim ? -1.0 + 2.0 * c / den : 2.0 * M_PI * c / std::max(ngrid, 1);
        };
        const std::size_t nfacets = p > 0 ? 1 : k;
        for (std::size_t f = 0; f < nfacets; ++f) {
            const std::size_t scan_real = p > 0 ? 0 : (f == 0 ? 1 : 0);
            std::fill(cnt.begin(), cnt.end(), 0);
            while (true) {
                val.assign(gdim, 0.0);
                for (std::size_t d = 0; d < gdim; ++d) val[d] = coord(d, cnt[d]);
                if (k == 0) {
                    // all complex: ρ(QM) is attained at a real eigenvalue after a common rotation
                    const CM D = build(0.0, 0, 0);
                    const CV e = eig(D);
                    Index im = 0;
                    for (Index i = 1; i < e.size(); ++i)
                        if (std::abs(e(i)) > std::abs(e(im))) im = i;
                    if (std::abs(e(im)) > 0.0) accept(D, e(im));
                } else if (p > 0) {
                    crossings([&](double ph) { return build(ph, 0, 0); }, 0.0, 2.0 * M_PI, nscan);
                } else {
                    crossings([&](double t) { return build(t, f, scan_real); }, -1.0, 1.0, nscan);
                }
                std::size_t d = 0;
                while (d < gdim && ++cnt[d] >= ngrid) cnt[d++] = 0;
                if (d == gdim) break;
            }
        }
    }

    /// The exhaustive search (fallback, and with MuOptions::exhaustive_lower the reference search). Two real blocks and nothing else: the
    /// whole boundary of the box (exhaustive up to the scan resolution). Otherwise grid_search()
    /// (the grid is complete for up to two grid dimensions, i.e. real values + complex phases
    /// ≤ 3, at full resolution; above, the grid is thinned to a budget of 2e5 eigenproblems
    /// (2e4 for the default fallback) and the search is a heuristic; beyond even 2 points per
    /// dimension only the local searches run), then coordinate-wise crossing searches from the best
    /// point (up to 12 passes while they gain, 2 in the default fallback). \p full: the resolution of MuOptions::boundary_points; otherwise a
    /// quarter of it (the default fallback).
    void exhaustive(const CM& D0, int npts, bool full) {
        std::vector<std::size_t> rb;
        for (std::size_t i = 0; i < s.blocks.size(); ++i)
            if (s.blocks[i].type == BlockType::RealScalar) rb.push_back(i);
        if (rb.size() == 2 && !s.has_complex()) {
            CM base = D0;
            for (std::size_t a = 0; a < rb.size(); ++a)
                for (std::size_t b = a + 1; b < rb.size(); ++b) pair_boundary(base, rb[a], rb[b], npts);
            return;
        }
        if (rb.size() == 1 && !s.has_complex()) {
            certify_local(D0, npts);  // one real block alone: the real eigenvalues of M, exact
            return;
        }
        // the former search first (phase of the complex blocks, box boundary in every pair of
        // real parameters, from D0); the grid below can only add to it
        if (s.has_complex()) phase_scan(D0, npts);
        for (std::size_t a = 0; a < rb.size(); ++a)
            for (std::size_t b = a + 1; b < rb.size(); ++b) pair_boundary(D0, rb[a], rb[b], npts);
        const std::size_t p = s.blocks.size() - rb.size();
        const std::size_t gdim = p > 0 ? rb.size() + p - 1 : rb.size() - 2;
        int ngrid = full ? npts : std::max(4, npts / 4);
        // eigenproblems allowed: 2e5 for the requested search, 2e4 for the default fallback
        const double budget = (full ? 2e5 : 2e4) / (2.0 * npts) / (p > 0 ? 1.0 : static_cast<double>(rb.size()));
        auto pts = [&](int g) { return std::pow(static_cast<double>(g), static_cast<double>(gdim)); };
        while (gdim > 0 && ngrid > 2 && pts(ngrid) > budget) --ngrid;
        if (pts(ngrid) <= budget) grid_search(D0, ngrid, 2 * npts);
        else if (s.has_complex()) phase_scan(D0, npts);  // too many dimensions for a grid: local searches only
        // coordinate-wise ascent on the set of real eigenvalues: passes while they gain
        for (int pass = 0; pass < (full ? 12 : 2) && best.bound > 0.0; ++pass) {
            const double before = best.bound;
            certify_local(CM(best.Delta * best.bound), npts);
            if (!(best.bound > before * (1.0 + 1e-13))) break;
        }
    }
};

template <class CM>
MuLowerBound lower_impl(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o, const MuLowerBound* warm) {
    LowerSearch<CM> L(M, s);
    const Index n = s.dim();
    // rank one: the closed form, exact
    if (L.rank_one_exact()) {
        L.best.converged = true;
        L.best.exhaustive = true;
        return L.best;
    }
    using Power = typename LowerSearch<CM>::Power;
    using CV = typename LowerSearch<CM>::CV;
    std::mt19937 rng(o.seed);
    std::vector<Power> starts;
    if (warm && warm->power_b.size() == n && warm->power_z.size() == n) starts.push_back(L.warm_start(*warm));
    const int cold = warm && !starts.empty() ? std::max(1, o.power_starts - 1) : std::max(1, o.power_starts);
    for (int i = 0; i < cold; ++i) starts.push_back(L.cold_start(rng));
    double beta_best = 0.0;
    bool all_converged = true;
    const Power* keep = nullptr;
    CM D_last = CM::Zero(n, n);
    int iters = 0;
    for (Power& P : starts) {
        CV a, w;
        const CM D0 = L.power_iteration(P, o.power_iterations, &a, &w);
        iters += P.iterations;
        const double before = L.best.bound;
        // an iteration that did not converge is not certified locally: the fallback below
        // scans the whole boundary anyway
        if (P.converged || !s.has_real()) L.certify_local(D0, o.certify_points);
        if (L.best.bound > before || !keep) {
            keep = &P;
            D_last = D0;
        }
        if (P.converged) beta_best = std::max(beta_best, P.beta);
        all_converged = all_converged && P.converged;
    }
    // The power iteration's claim is verified by the certificate; if they disagree (no
    // convergence, or a β that no real eigenvalue confirms), fall back to the exhaustive scan.
    const bool agree = all_converged && L.best.bound > 0.0 && L.best.bound >= (1.0 - 1e-6) * beta_best;
    bool global = false;
    if (scalar_search_dim(M, s) >= 0) {
        // size-1 scalar blocks, small: the elimination search over the whole space, always
        // (a converged power iteration is only a local maximum of ρ_R)
        const ScalarSearchResult r = scalar_lower_search(M, s, L.best.bound, o.exhaustive_lower);
        if (r.bound > L.best.bound) {
            L.best.bound = r.bound;
            L.best.Delta = r.Delta;
            L.best.sigma_min = r.sigma_min;
        }
        // the search is global: the power iteration may tie with it (to the refinement's
        // accuracy, 1e-8 relative) but not beat it, or the search missed a point
        L.best.exhaustive = r.complete && r.bound >= L.best.bound * (1.0 - 1e-8);
        global = L.best.exhaustive;
    }
    if (!global) {
        bool exact = false;
        if (!agree) exact = L.two_real_exact();
        L.best.exact_polynomial = exact;
        L.best.fallback = o.exhaustive_lower || (!agree && !exact);
        if (L.best.fallback)
            L.exhaustive(L.best.bound > 0.0 ? CM(L.best.Delta * L.best.bound) : D_last, o.boundary_points, o.exhaustive_lower);
        // exact: the polynomial path (its roots are all the real zeros), or one real block alone
        // (μ = the largest real eigenvalue of M in modulus)
        const bool one_real = s.blocks.size() == 1 && s.has_real();
        L.best.exhaustive = L.best.exhaustive || exact || one_real;
    }
    L.best.converged = agree;
    L.best.iterations = iters;
    if (keep) {
        L.best.power_b = VectorXcd(keep->b);
        L.best.power_z = VectorXcd(keep->z);
    }
    if (L.best.Delta.size() == 0) L.best.Delta = MatrixXcd::Zero(n, n);
    return L.best;
}

}  // namespace

MuLowerBound mu_lower(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o, const MuLowerBound* warm) {
    check_matrix(M, s, "mu_lower");
    if (s.dim() <= kSmall) return lower_impl<SmallCMat>(M, s, o, warm);
    return lower_impl<MatrixXcd>(M, s, o, warm);
}

}  // namespace dobshape
