// mu.hpp: the mixed D–G scaling upper bound and the complex D bound (BFGS on the smoothed
// λ_max of the pencil), and the exact re-evaluation of an upper-bound certificate.
#include "robust/mu.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include "robust/mu_detail.hpp"

namespace dobshape {

using namespace mu_detail;

// ---------------------------------------------------------------------------------------
// Upper bound: minimize λ_max of the pencil (MᴴDM + j(GM − MᴴG), D) over D = LLᴴ, G.
// ---------------------------------------------------------------------------------------
namespace {

/// The rounding allowance of a certificate evaluated in scaled coordinates (see
/// certified_lambda): with M̃ = Lᴴ M L⁻ᴴ, G̃ = L⁻¹ G L⁻ᴴ (block diagonal L: every entry of M̃
/// is formed from one block row of Lᴴ, one block of M and one block column of L⁻ᴴ, so its
/// error is γ κ_i κ_j |M̃_ij| with κ_b = ‖L_b‖_F ‖L_b⁻¹‖_F, the conditioning *inside* a block
/// (1 for a scalar of size 1), never cond(D)); the Hermitian eigenproblem is backward stable
/// (c n eps ‖H‖). Returned: a bound on |λ_max(H) − λ_max(Ĥ)| to first order in eps, with a
/// safety factor 4 on the Higham constants γ_k = k eps.
inline double scaled_allowance(double n, double kappa, double mt, double gt, double hn, double fnorm) {
    const double g = 4.0 * (n + 2.0) * kEps * kappa * kappa;  // relative error of M̃, G̃ entries
    const double em = g * mt, eg = g * gt;
    const double form = 4.0 * n * kEps * (mt * mt + 2.0 * gt * mt);  // forming Ĥ from M̃, G̃
    const double eig = 4.0 * n * kEps * hn;                            // Hermitian eigensolver
    return 2.0 * mt * em + em * em + 2.0 * gt * em + 2.0 * eg * mt + 2.0 * eg * em + mt * mt * fnorm + form + eig;
}

template <class CM>
struct ScalingProblem {
    using RV = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, CM::MaxRowsAtCompileTime, 1>;
    using CV = Eigen::Matrix<cd, Eigen::Dynamic, 1, 0, CM::MaxRowsAtCompileTime, 1>;
    const CM& M;  // normalized (σ̄ = 1)
    const BlockStructure& s;
    bool use_g;
    std::vector<Index> off;
    Index n;
    Index nparam = 0;

    ScalingProblem(const CM& M_, const BlockStructure& s_, bool g) : M(M_), s(s_), use_g(g), off(offsets(s_)), n(s_.dim()) {
        for (const Block& b : s.blocks) {
            nparam += is_scalar_type(b.type) ? b.size * b.size : 1;
            if (use_g && b.type == BlockType::RealScalar) nparam += b.size * b.size;
        }
    }

    /// θ → (L, G̃): D = LLᴴ (block lower triangular, positive diagonal through exp) and the
    /// *scaled* G̃ = L⁻¹ G L⁻ᴴ, so that every parameter is of the size of the scaled problem
    /// whatever cond(D) is.
    void unpack(const VectorXd& th, CM& L, CM& Gt) const {
        L.setZero(n, n);
        Gt.setZero(n, n);
        Index k = 0;
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
            const Block& b = s.blocks[bi];
            const Index o = off[bi], r = b.size;
            if (is_scalar_type(b.type)) {
                // |log l| ≤ 150: D spans at most 1e±130, so the normalized certificate neither
                // underflows nor overflows (the search is flat beyond)
                for (Index a = 0; a < r; ++a) L(o + a, o + a) = std::exp(std::clamp(th(k++), -150.0, 150.0));
                for (Index a = 0; a < r; ++a)
                    for (Index c = 0; c < a; ++c) {
                        L(o + a, o + c) = cd(th(k), th(k + 1));
                        k += 2;
                    }
            } else {
                const double e = std::exp(std::clamp(th(k++), -150.0, 150.0));
                for (Index a = 0; a < r; ++a) L(o + a, o + a) = e;
            }
            if (use_g && b.type == BlockType::RealScalar) {
                for (Index a = 0; a < r; ++a) Gt(o + a, o + a) = th(k++);
                for (Index a = 0; a < r; ++a)
                    for (Index c = 0; c < a; ++c) {
                        Gt(o + a, o + c) = cd(th(k), th(k + 1));
                        Gt(o + c, o + a) = std::conj(Gt(o + a, o + c));
                        k += 2;
                    }
            }
        }
    }

    /// Packs (D, G) (D Hermitian PD in the structure). Returns false if D is not PD.
    bool pack(const MatrixXcd& D, const MatrixXcd& G, VectorXd& th) const {
        th.resize(nparam);
        Index k = 0;
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
            const Block& b = s.blocks[bi];
            const Index o = off[bi], r = b.size;
            MatrixXcd Lb;
            if (is_scalar_type(b.type)) {
                Eigen::LLT<MatrixXcd> llt(D.block(o, o, r, r));
                if (llt.info() != Eigen::Success) return false;
                Lb = llt.matrixL();
                for (Index a = 0; a < r; ++a) th(k++) = std::log(Lb(a, a).real());
                for (Index a = 0; a < r; ++a)
                    for (Index c = 0; c < a; ++c) {
                        th(k++) = Lb(a, c).real();
                        th(k++) = Lb(a, c).imag();
                    }
            } else {
                const double d = D(o, o).real();
                if (!(d > 0.0)) return false;
                th(k++) = 0.5 * std::log(d);
            }
            if (use_g && b.type == BlockType::RealScalar) {
                MatrixXcd Gt = MatrixXcd::Zero(r, r);
                if (G.size()) {
                    const MatrixXcd Ti = Lb.triangularView<Eigen::Lower>().solve(MatrixXcd::Identity(r, r));
                    Gt = Ti * G.block(o, o, r, r) * Ti.adjoint();
                }
                for (Index a = 0; a < r; ++a) th(k++) = Gt(a, a).real();
                for (Index a = 0; a < r; ++a)
                    for (Index c = 0; c < a; ++c) {
                        th(k++) = Gt(a, c).real();
                        th(k++) = Gt(a, c).imag();
                    }
            }
        }
        return th.allFinite();
    }

    /// max over the blocks of ‖L_b‖_F ‖L_b⁻¹‖_F (see scaled_allowance)
    double block_kappa(const CM& L, const CM& T) const {
        double k = 1.0;
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
            const Index o = off[bi], r = s.blocks[bi].size;
            k = std::max(k, L.block(o, o, r, r).norm() * T.block(o, o, r, r).norm());
        }
        return k;
    }

    /// Smoothed λ_max (temperature tau) and its gradient; the exact λ_max of the computed
    /// scaled matrix H = M̃ᴴM̃ + j(G̃M̃ − M̃ᴴG̃) in lam_max, and in lam_cert λ_max plus its rounding
    /// allowance (a valid bound on the λ_max of the exact pencil).
    double eval(const VectorXd& th, double tau, VectorXd* grad, double& lam_max, double* lam_cert = nullptr) const {
        CM L, Gt;
        unpack(th, L, Gt);
        const CM T = L.template triangularView<Eigen::Lower>().solve(CM::Identity(n, n));
        const CM Mt = L.adjoint() * M * T.adjoint();
        CM H = Mt.adjoint() * Mt;
        if (use_g) H += kJ * (Gt * Mt - Mt.adjoint() * Gt);
        H = 0.5 * (H + H.adjoint()).eval();
        lam_max = std::numeric_limits<double>::infinity();
        if (lam_cert) *lam_cert = lam_max;
        // a trial step of the line search may overflow exp(): reject it (the step is halved)
        if (!H.allFinite()) return lam_max;
        Eigen::SelfAdjointEigenSolver<CM> es(H, grad ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly);
        if (es.info() != Eigen::Success) throw NumericalFailure("mu upper bound: Hermitian eigensolver failed");
        const RV& lam = es.eigenvalues();
        lam_max = lam(n - 1);
        if (lam_cert) {
            const double kap = block_kappa(L, T);
            *lam_cert = lam_max + scaled_allowance(static_cast<double>(n), kap, Mt.norm(), Gt.norm(), H.norm(), 0.0);
        }
        RV w(n);
        double sw = 0.0;  // summed by hand: GCC flags a vectorized sum of a bounded vector
        for (Index i = 0; i < n; ++i) {
            w(i) = std::exp((lam(i) - lam_max) / tau);
            sw += w(i);
        }
        for (Index i = 0; i < n; ++i) w(i) /= sw;
        const double f = lam_max + tau * std::log(sw);
        if (!grad) return f;
        // dλ_i = 2 Re tr(dLᴴ X), X_b = L_b⁻ᴴ Σ w_i (p_b r_bᴴ − u_b s_bᴴ) with p = M̃u, g = G̃u,
        // r = p − j g, s = M̃ᴴ r (from dM̃ = E M̃ − M̃ E, E = dLᴴ L⁻ᴴ); and for G̃:
        // dλ_i = −2 Im tr(dG̃ p uᴴ)
        const CM& U = es.eigenvectors();
        const CM P = Mt * U;
        const CM R = use_g ? CM(P - kJ * (Gt * U)) : P;
        const CM S = Mt.adjoint() * R;
        grad->setZero(nparam);
        Index k = 0;
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
            const Block& b = s.blocks[bi];
            const Index o = off[bi], r = b.size;
            CM W = CM::Zero(r, r), Y = CM::Zero(r, r);
            for (Index i = 0; i < n; ++i) {
                if (w(i) < 1e-300) continue;
                const CV p = P.col(i).segment(o, r), u = U.col(i).segment(o, r);
                W += w(i) * (p * R.col(i).segment(o, r).adjoint() - u * S.col(i).segment(o, r).adjoint());
                if (use_g && b.type == BlockType::RealScalar) Y += w(i) * (p * u.adjoint());
            }
            const CM X = T.block(o, o, r, r).adjoint() * W;
            if (is_scalar_type(b.type)) {
                for (Index a = 0; a < r; ++a) (*grad)(k++) = 2.0 * X(a, a).real() * L(o + a, o + a).real();
                for (Index a = 0; a < r; ++a)
                    for (Index c = 0; c < a; ++c) {
                        (*grad)(k++) = 2.0 * X(a, c).real();
                        (*grad)(k++) = 2.0 * X(a, c).imag();
                    }
            } else {
                (*grad)(k++) = 2.0 * X.trace().real() * L(o, o).real();
            }
            if (use_g && b.type == BlockType::RealScalar) {
                for (Index a = 0; a < r; ++a) (*grad)(k++) = -2.0 * Y(a, a).imag();
                for (Index a = 0; a < r; ++a)
                    for (Index c = 0; c < a; ++c) {
                        (*grad)(k++) = -2.0 * (Y(c, a) + Y(a, c)).imag();
                        (*grad)(k++) = -2.0 * (Y(c, a) - Y(a, c)).real();
                    }
            }
        }
        return f;
    }
};

/// β² certified by (D, G) for M (structure already checked): the pencil is evaluated in the
/// coordinates of D itself, H = M̃ᴴ(I + F)M̃ + j(G̃M̃ − M̃ᴴG̃) ≤ β²(I + F) with L the block
/// Cholesky factor of D, T = L⁻¹, M̃ = Lᴴ M Tᴴ, G̃ = T G Tᴴ and F = T D Tᴴ − I (a congruence by
/// T, exact whatever T is), so the rounding allowance is that of the scaled problem
/// (scaled_allowance) and does not grow with cond(D). Returns +inf if D is not positive definite.
double certificate_beta2(const MatrixXcd& M, const BlockStructure& s, const MatrixXcd& D, const MatrixXcd& G) {
    const Index n = s.dim();
    const auto off = offsets(s);
    MatrixXcd L = MatrixXcd::Zero(n, n), T = MatrixXcd::Zero(n, n);
    double kap = 1.0;
    for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
        const Index o = off[bi], r = s.blocks[bi].size;
        Eigen::LLT<MatrixXcd> llt(0.5 * (D.block(o, o, r, r) + D.block(o, o, r, r).adjoint()));
        if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
        L.block(o, o, r, r) = llt.matrixL();
        T.block(o, o, r, r) = llt.matrixL().solve(MatrixXcd::Identity(r, r));
        if (!T.block(o, o, r, r).allFinite()) return std::numeric_limits<double>::infinity();
        kap = std::max(kap, L.block(o, o, r, r).norm() * T.block(o, o, r, r).norm());
    }
    const MatrixXcd Mt = L.adjoint() * M * T.adjoint();
    const MatrixXcd Gt = T * G * T.adjoint();
    // F: the computed T D Tᴴ − I plus the rounding of forming it (γ κ², entry by entry of a block)
    const double fn = (T * D * T.adjoint() - MatrixXcd::Identity(n, n)).norm() + 4.0 * (n + 2.0) * kEps * kap * kap;
    if (!(fn < 0.5) || !Mt.allFinite() || !Gt.allFinite()) return std::numeric_limits<double>::infinity();
    MatrixXcd H = Mt.adjoint() * Mt + kJ * (Gt * Mt - Mt.adjoint() * Gt);
    H = 0.5 * (H + H.adjoint()).eval();
    const double lam = Eigen::SelfAdjointEigenSolver<MatrixXcd>(H, Eigen::EigenvaluesOnly).eigenvalues()(n - 1);
    const double mt = Mt.norm();
    const double num = lam + scaled_allowance(static_cast<double>(n), kap, mt, Gt.norm(), H.norm(), fn);
    // H ≤ β²(I + F) holds if λ_max(Ĥ) + allowance ≤ β²(1 − ‖F‖)
    return num > 0.0 ? num / (1.0 - fn) : num / (1.0 + fn);
}

/// Osborne balancing start: diagonal D on the finest groups the structure allows.
template <class CM>
VectorXd osborne_start(const ScalingProblem<CM>& P) {
    // groups: each element of a scalar block, each full block as one group
    std::vector<std::pair<Index, Index>> grp;  // (offset, size)
    for (std::size_t bi = 0; bi < P.s.blocks.size(); ++bi) {
        const Block& b = P.s.blocks[bi];
        if (is_scalar_type(b.type))
            for (Index a = 0; a < b.size; ++a) grp.push_back({P.off[bi] + a, 1});
        else
            grp.push_back({P.off[bi], b.size});
    }
    const std::size_t ng = grp.size();
    MatrixXd m2(static_cast<Index>(ng), static_cast<Index>(ng));
    for (std::size_t i = 0; i < ng; ++i)
        for (std::size_t j = 0; j < ng; ++j)
            m2(static_cast<Index>(i), static_cast<Index>(j)) =
                P.M.block(grp[i].first, grp[j].first, grp[i].second, grp[j].second).squaredNorm();
    VectorXd d2 = VectorXd::Ones(static_cast<Index>(ng));  // d_i²
    for (int sweep = 0; sweep < 40; ++sweep) {
        for (Index i = 0; i < static_cast<Index>(ng); ++i) {
            double al = 0.0, be = 0.0;
            for (Index j = 0; j < static_cast<Index>(ng); ++j) {
                if (j == i) continue;
                al += m2(i, j) / d2(j);
                be += m2(j, i) * d2(j);
            }
            if (al > 1e-300 && be > 1e-300) d2(i) = std::clamp(std::sqrt(be / al), 1e-150, 1e150);
        }
        d2 /= d2(0);
    }
    MatrixXcd D = MatrixXcd::Zero(P.n, P.n);
    for (std::size_t g = 0; g < ng; ++g)
        for (Index a = 0; a < grp[g].second; ++a) D(grp[g].first + a, grp[g].first + a) = d2(static_cast<Index>(g));
    VectorXd th;
    P.pack(D, MatrixXcd(), th);
    return th;
}

/// BFGS on the smoothed objective at decreasing temperatures; returns the best exact λ_max.
template <class CM>
double minimize_scalings(const ScalingProblem<CM>& P, VectorXd& th, const MuOptions& o, double stop_lam, int& iters,
                         bool warm_started) {
    // the best point is judged by λ_max plus its rounding bound (a valid certificate), so the
    // search cannot drift into a numerically singular D that only looks better. The bound
    // cannot go below 0: once the certified λ_max is ≤ 0 the search stops (otherwise G grows
    // without limit on problems with μ = 0, e.g. an imaginary scalar with a real block)
    stop_lam = std::max(stop_lam, 0.0);
    double best_lam, lam_dummy;
    P.eval(th, 1.0, nullptr, lam_dummy, &best_lam);
    VectorXd best = th;
    const Index np = P.nparam;
    VectorXd g(np), gn(np), p(np), thn(np), sv(np), yv(np), hy(np);
    MatrixXd Hi(np, np);
    // temperatures relative to the current λ_max: real μ can lie decades below σ̄(M) (= 1 here)
    // a warm start (the neighbouring frequency's optimum) skips the coarse smoothing levels,
    // which would first move it away from the optimum
    const std::array<double, 8> temps{0.3, 0.1, 3e-2, 1e-2, 3e-3, 1e-3, 1e-4, 1e-5};
    for (std::size_t ti = warm_started ? 4 : 0; ti < temps.size(); ++ti) {
        const double rel = temps[ti];
        if (best_lam <= stop_lam) break;
        const double tau = rel * std::max(std::abs(best_lam), 1e-14);
        th = best;
        double lam;
        double f = P.eval(th, tau, &g, lam);
        Hi.setIdentity();
        int stall = 0;
        for (int it = 0; it < o.max_bfgs_iterations; ++it) {
            ++iters;
            p.noalias() = -Hi * g;
            if (g.dot(p) >= 0.0) {
                Hi.setIdentity();
                p = -g;
            }
            const double gp = g.dot(p);
            double t = 1.0, fn = 0.0, lamn = 0.0, certn = 0.0;
            bool ok = false;
            for (int ls = 0; ls < 40; ++ls) {
                thn = th + t * p;
                fn = P.eval(thn, tau, &gn, lamn, &certn);
                if (std::isfinite(fn) && fn <= f + 1e-4 * t * gp) {
                    ok = true;
                    break;
                }
                t *= 0.5;
            }
            if (!ok) break;
            sv = thn - th;
            yv = gn - g;
            const double sy = sv.dot(yv);
            if (sy > 1e-14 * sv.norm() * yv.norm()) {
                // H ← (I − ρ s yᵀ) H (I − ρ y sᵀ) + ρ s sᵀ, expanded as a rank-two update
                const double rho = 1.0 / sy;
                hy.noalias() = Hi * yv;
                const double yhy = yv.dot(hy);
                Hi.noalias() += (rho * rho * yhy + rho) * (sv * sv.transpose());
                Hi.noalias() -= rho * (hy * sv.transpose() + sv * hy.transpose());
            }
            const double df = f - fn;
            th = thn;
            f = fn;
            g = gn;
            if (certn < best_lam) {
                best_lam = certn;
                best = th;
            }
            if (best_lam <= stop_lam) break;
            // relative to the objective (λ_max is O(1) at the start but may be far below 1 at the end)
            const double fs = std::max(std::abs(f), 1e-300);
            stall = (df <= 1e-12 * fs) ? stall + 1 : 0;
            if (stall >= 3 || g.lpNorm<Eigen::Infinity>() < 1e-12 * fs) break;
        }
    }
    th = best;
    return best_lam;
}

template <class CM>
MuUpperBound upper_impl_t(const MatrixXcd& M, const BlockStructure& s, bool use_g, const MuOptions& o,
                          const MuUpperBound* warm, double lower_known) {
    const Index n = s.dim();
    MuUpperBound r;
    double sc = Eigen::JacobiSVD<CM>(CM(M)).singularValues()(0);
    if (sc == 0.0) {
        r.D = MatrixXcd::Identity(n, n);
        r.G = MatrixXcd::Zero(n, n);
        return r;
    }
    // normalize by σ̄ of the Osborne-balanced matrix (not σ̄(M), which can exceed μ by cond(D)
    // on a badly scaled M): λ_max is then O(1) at the start whatever the scaling of M
    VectorXd th;
    {
        const CM M1 = M / sc;
        const ScalingProblem<CM> P1(M1, s, use_g);
        th = osborne_start(P1);
        double l1;
        P1.eval(th, 1.0, nullptr, l1);
        if (std::isfinite(l1) && l1 > 0.0) sc *= std::sqrt(l1);
    }
    const CM Mn = M / sc;
    const ScalingProblem<CM> P(Mn, s, use_g);
    bool warm_used = false;
    double lam0;
    P.eval(th, 1.0, nullptr, lam0);
    if (warm && warm->D.rows() == n) {
        VectorXd tw;
        const MatrixXcd Gw = warm->G.rows() == n ? MatrixXcd(warm->G / sc) : MatrixXcd();
        if (P.pack(warm->D, Gw, tw)) {
            double lw;
            P.eval(tw, 1.0, nullptr, lw);
            if (lw < lam0) {
                th = tw;
                // near the optimum only if it is a certificate of the same kind (not G = 0 for a mixed bound)
                warm_used = !use_g || (Gw.size() > 0 && Gw.norm() > 0.0);
            }
        }
    }
    const VectorXd th_start = th;
    const double lk = lower_known / sc;
    const double stop = lower_known > 0.0 ? lk * lk * (1.0 + o.gap_tol) * (1.0 + o.gap_tol) : -1e300;
    int iters = 0;
    double lam = minimize_scalings(P, th, o, stop, iters, warm_used);
    // restarts (fresh BFGS metric, temperatures relative to the new λ_max) while they pay off
    for (int rs = 0; rs < 3 && lam > stop; ++rs) {
        const double before = lam;
        lam = minimize_scalings(P, th, o, stop, iters, warm_used);
        if (!(lam < before - 1e-3 * std::abs(before))) break;
    }
    auto certificate = [&](const VectorXd& x) {
        CM L, Gt;
        P.unpack(x, L, Gt);
        // (D, G) and c (D, G) certify the same β: normalize so that max diag D = 1
        const CM D = L * L.adjoint();
        const CM G = L * Gt * L.adjoint();
        const double dmax = D.diagonal().real().maxCoeff();
        r.D = MatrixXcd(D) / dmax;
        r.G = sc * MatrixXcd(G) / dmax;
        r.D = 0.5 * (r.D + r.D.adjoint()).eval();
        r.G = 0.5 * (r.G + r.G.adjoint()).eval();
        // the bound is the independent evaluation of the returned certificate (the same
        // routine as mu_upper_from_certificate), not the optimizer's value
        return certificate_beta2(M, s, r.D, r.G);
    };
    double b2 = certificate(th);
    // a D that the evaluation cannot factor (numerically singular): the start certificate
    if (!std::isfinite(b2)) b2 = certificate(th_start);
    if (!std::isfinite(b2)) throw NumericalFailure("mu upper bound: the scalings found do not give a finite certificate");
    r.bound = std::sqrt(std::max(b2, 0.0));
    {
        // the guard: the returned certificate is verified by the independent route of
        // mu_upper_certificate_check (at the bound, or for a bound 0 at 1e-12 σ̄(M) — the bound 0 is
        // then verified to that absolute resolution); a certificate that does not verify is
        // refused, never returned
        const double sm = Eigen::JacobiSVD<MatrixXcd>(M).singularValues()(0);
        const double beta = std::max(r.bound, 1e-12 * sm);
        const double v = mu_upper_certificate_check(M, s, r.D, r.G, beta);
        if (!(v <= 1.0))
            throw NumericalFailure("mu upper bound: the certificate of the bound " + std::to_string(r.bound) +
                                   " does not verify by the independent sigma-max test (excess " + std::to_string(v) +
                                   " allowances); refused");
    }
    r.lmi_max_eig = sc * sc * (lam - std::max(lam, 0.0));
    r.iterations = iters;
    return r;
}

}  // namespace

MuUpperBound mu_detail::upper_impl(const MatrixXcd& M, const BlockStructure& s, bool use_g, const MuOptions& o,
                        const MuUpperBound* warm, double lower_known) {
    if (s.dim() <= kSmall) return upper_impl_t<SmallCMat>(M, s, use_g, o, warm, lower_known);
    return upper_impl_t<MatrixXcd>(M, s, use_g, o, warm, lower_known);
}

MuUpperBound mu_upper_mixed(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o, const MuUpperBound* warm,
                            double lower_known) {
    check_matrix(M, s, "mu_upper_mixed");
    return upper_impl(M, s, s.has_real(), o, warm, lower_known);
}

MuUpperBound mu_upper_complex(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o, const MuUpperBound* warm) {
    check_matrix(M, s, "mu_upper_complex");
    MuUpperBound r = upper_impl(M, s.complexified(), false, o, warm, 0.0);
    r.G = MatrixXcd::Zero(s.dim(), s.dim());
    return r;
}

double mu_upper_from_certificate(const MatrixXcd& M, const BlockStructure& s, const MatrixXcd& D, const MatrixXcd& G) {
    check_matrix(M, s, "mu_upper_from_certificate");
    const Index n = s.dim();
    if (D.rows() != n || D.cols() != n || G.rows() != n || G.cols() != n)
        throw InvalidArgument("mu_upper_from_certificate: D and G must be n x n");
    const double dn = D.norm(), gn = G.norm();
    // Structure checks at a few ulps of the norms (entries are set exactly by construction).
    const double tol = 64.0 * kEps * std::max(dn, gn);
    if ((D - D.adjoint()).norm() > tol || (G - G.adjoint()).norm() > tol)
        throw InvalidArgument("mu_upper_from_certificate: D and G must be Hermitian");
    const auto off = offsets(s);
    for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
        const Block& b = s.blocks[bi];
        const Index o = off[bi], r = b.size;
        MatrixXcd Dm = D, Gm = G;
        Dm.block(o, o, r, r).setZero();
        Gm.block(o, o, r, r).setZero();
        if (Dm.middleRows(o, r).norm() > tol || Gm.middleRows(o, r).norm() > tol)
            throw InvalidArgument("mu_upper_from_certificate: D, G must be block diagonal in the structure");
        if (b.type == BlockType::ComplexFull &&
            (D.block(o, o, r, r) - D(o, o) * MatrixXcd::Identity(r, r)).norm() > tol)
            throw InvalidArgument("mu_upper_from_certificate: D must be d I on a full block");
        if (b.type != BlockType::RealScalar && G.block(o, o, r, r).norm() > tol)
            throw InvalidArgument("mu_upper_from_certificate: G must vanish on complex blocks");
    }
    const double b2 = certificate_beta2(M, s, D, G);
    if (!std::isfinite(b2)) throw InvalidArgument("mu_upper_from_certificate: D is not positive definite");
    return std::sqrt(std::max(b2, 0.0));
}

// The independent check of a returned certificate (the guard of upper_impl): the
// Fan–Tits–Doyle condition in Young's σ̄ form, by another route than certificate_beta2
// (symmetric square root by an eigendecomposition instead of a Cholesky factor, a singular
// value instead of a Hermitian eigenvalue, G entering through (β²I + Ĝ²)^-½): with S = D^½
// (block by block), X̂ = S M S⁻¹ and Ĝ = S⁻¹ G S⁻¹,
//   MᴴDM + j(GM − MᴴG) ≤ β²D  ⟺  X̂ᴴX̂ + j(ĜX̂ − X̂ᴴĜ) ≤ β²I  ⟺  σ̄((X̂ − jĜ)(β²I + Ĝ²)^-½) ≤ 1
// (expand (X̂ − jĜ)ᴴ(X̂ − jĜ) = X̂ᴴX̂ + j(ĜX̂ − X̂ᴴĜ) + Ĝ²). Returns σ̄ − 1 relative to its
// rounding allowance: ≤ 1 means verified. The allowance: the entries of X̂, Ĝ carry a relative
// error ~ (n + 4) eps κ² with κ = √cond of a block of D (1 for scalars of size 1); the
// eigendecompositions and the SVD are backward stable (~ n eps of the norms involved);
// 64 covers the constants, the whole scaled by ‖X̂ − jĜ‖‖(β²I + Ĝ²)^-½‖ ≥ σ̄.
double mu_upper_certificate_check(const MatrixXcd& M, const BlockStructure& s, const MatrixXcd& D, const MatrixXcd& G,
                                  double beta) {
    check_matrix(M, s, "mu_upper_certificate_check");
    const Index n = s.dim();
    if (D.rows() != n || D.cols() != n || G.rows() != n || G.cols() != n)
        throw InvalidArgument("mu_upper_certificate_check: D and G must be n x n");
    if (!(beta > 0.0) || !std::isfinite(beta)) throw InvalidArgument("mu_upper_certificate_check: beta must be > 0 and finite");
    const auto off = offsets(s);
    MatrixXcd S = MatrixXcd::Zero(n, n), Si = MatrixXcd::Zero(n, n);
    double kap2 = 1.0;
    for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
        const Index o = off[bi], r = s.blocks[bi].size;
        Eigen::SelfAdjointEigenSolver<MatrixXcd> es(0.5 * (D.block(o, o, r, r) + D.block(o, o, r, r).adjoint()));
        const VectorXd& l = es.eigenvalues();
        if (es.info() != Eigen::Success || !(l(0) > 0.0)) return std::numeric_limits<double>::infinity();
        const MatrixXcd& V = es.eigenvectors();
        S.block(o, o, r, r) = V * l.cwiseSqrt().asDiagonal() * V.adjoint();
        Si.block(o, o, r, r) = V * l.cwiseSqrt().cwiseInverse().asDiagonal() * V.adjoint();
        kap2 = std::max(kap2, l(r - 1) / l(0));
    }
    const MatrixXcd X = S * M * Si;
    MatrixXcd Gh = Si * G * Si;
    Gh = 0.5 * (Gh + Gh.adjoint()).eval();
    Eigen::SelfAdjointEigenSolver<MatrixXcd> eg(Gh);
    if (eg.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
    const VectorXd w = (eg.eigenvalues().array().square() + beta * beta).rsqrt().matrix();
    const MatrixXcd R = eg.eigenvectors() * w.asDiagonal() * eg.eigenvectors().adjoint();  // (β²I + Ĝ²)^-½
    const MatrixXcd Y = (X - kJ * Gh) * R;
    if (!Y.allFinite()) return std::numeric_limits<double>::infinity();
    const double sv = Eigen::JacobiSVD<MatrixXcd>(Y).singularValues()(0);
    const double scale = (X - kJ * Gh).norm() * w.maxCoeff();
    const double allowance = 64.0 * (n + 4.0) * kEps * kap2 * std::max(scale, 1.0);
    return (sv - 1.0) / allowance;
}

}  // namespace dobshape
