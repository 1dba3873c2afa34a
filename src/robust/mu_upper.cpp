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

    void unpack(const VectorXd& th, CM& L, CM& G) const {
        L.setZero(n, n);
        G.setZero(n, n);
        Index k = 0;
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
            const Block& b = s.blocks[bi];
            const Index o = off[bi], r = b.size;
            if (is_scalar_type(b.type)) {
                for (Index a = 0; a < r; ++a) L(o + a, o + a) = std::exp(th(k++));
                for (Index a = 0; a < r; ++a)
                    for (Index c = 0; c < a; ++c) {
                        L(o + a, o + c) = cd(th(k), th(k + 1));
                        k += 2;
                    }
            } else {
                const double e = std::exp(th(k++));
                for (Index a = 0; a < r; ++a) L(o + a, o + a) = e;
            }
            if (use_g && b.type == BlockType::RealScalar) {
                for (Index a = 0; a < r; ++a) G(o + a, o + a) = th(k++);
                for (Index a = 0; a < r; ++a)
                    for (Index c = 0; c < a; ++c) {
                        G(o + a, o + c) = cd(th(k), th(k + 1));
                        G(o + c, o + a) = std::conj(G(o + a, o + c));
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
            if (is_scalar_type(b.type)) {
                Eigen::LLT<MatrixXcd> llt(D.block(o, o, r, r));
                if (llt.info() != Eigen::Success) return false;
                const MatrixXcd Lb = llt.matrixL();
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
                for (Index a = 0; a < r; ++a) th(k++) = G.size() ? G(o + a, o + a).real() : 0.0;
                for (Index a = 0; a < r; ++a)
                    for (Index c = 0; c < a; ++c) {
                        th(k++) = G.size() ? G(o + a, o + c).real() : 0.0;
                        th(k++) = G.size() ? G(o + a, o + c).imag() : 0.0;
                    }
            }
        }
        return th.allFinite();
    }

    /// Smoothed λ_max (temperature tau) and its gradient; exact λ_max in lam_max.
    double eval(const VectorXd& th, double tau, VectorXd* grad, double& lam_max) const {
        CM L, G;
        unpack(th, L, G);
        const CM D = L * L.adjoint();
        CM A = M.adjoint() * D * M;
        if (use_g) A += kJ * (G * M - M.adjoint() * G);
        const CM Linv = L.template triangularView<Eigen::Lower>().solve(CM::Identity(n, n));
        CM H = Linv * A * Linv.adjoint();
        H = 0.5 * (H + H.adjoint()).eval();
        lam_max = std::numeric_limits<double>::infinity();
        // a trial step of the line search may overflow exp(): reject it (the step is halved)
        if (!H.allFinite()) return lam_max;
        Eigen::SelfAdjointEigenSolver<CM> es(H, grad ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly);
        if (es.info() != Eigen::Success) throw NumericalFailure("mu upper bound: Hermitian eigensolver failed");
        const RV& lam = es.eigenvalues();
        lam_max = lam(n - 1);
        RV w(n);
        double sw = 0.0;  // summed by hand: GCC flags a vectorized sum of a bounded vector
        for (Index i = 0; i < n; ++i) {
            w(i) = std::exp((lam(i) - lam_max) / tau);
            sw += w(i);
        }
        for (Index i = 0; i < n; ++i) w(i) /= sw;
        const double f = lam_max + tau * std::log(sw);
        if (!grad) return f;
        const CM V = Linv.adjoint() * es.eigenvectors();
        const CM MV = M * V;
        grad->setZero(nparam);
        Index k = 0;
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
            const Block& b = s.blocks[bi];
            const Index o = off[bi], r = b.size;
            CM P = CM::Zero(r, r), Gam = CM::Zero(r, r);
            for (Index i = 0; i < n; ++i) {
                if (w(i) < 1e-300) continue;
                const CV p = MV.col(i).segment(o, r), q = V.col(i).segment(o, r);
                P += w(i) * (p * p.adjoint() - lam(i) * q * q.adjoint());
                if (use_g && b.type == BlockType::RealScalar) Gam += w(i) * kJ * (p * q.adjoint() - q * p.adjoint());
            }
            const CM Y = 2.0 * P * L.block(o, o, r, r);
            if (is_scalar_type(b.type)) {
                for (Index a = 0; a < r; ++a) (*grad)(k++) = Y(a, a).real() * L(o + a, o + a).real();
                for (Index a = 0; a < r; ++a)
                    for (Index c = 0; c < a; ++c) {
                        (*grad)(k++) = Y(a, c).real();
                        (*grad)(k++) = Y(a, c).imag();
                    }
            } else {
                (*grad)(k++) = Y.trace().real() * L(o, o).real();
            }
            if (use_g && b.type == BlockType::RealScalar) {
                for (Index a = 0; a < r; ++a) (*grad)(k++) = Gam(a, a).real();
                for (Index a = 0; a < r; ++a)
                    for (Index c = 0; c < a; ++c) {
                        (*grad)(k++) = 2.0 * Gam(c, a).real();
                        (*grad)(k++) = -2.0 * Gam(c, a).imag();
                    }
            }
        }
        return f;
    }
};

/// A bound on the rounding error of λ_max(L⁻¹(MᴴDM + j(GM − MᴴG))L⁻ᴴ), D = LLᴴ: the Hermitian
/// eigenproblem is backward stable, the forming of H costs ~ n eps ‖L⁻¹‖² (‖M‖²‖D‖ + 2‖G‖‖M‖).
/// Added to λ_max so a certificate stays valid when D is ill conditioned (tiny real μ).
template <class CM>
double pencil_rounding(const CM& M, const CM& L, const CM& G) {
    const Index n = M.rows();
    const CM Linv = L.template triangularView<Eigen::Lower>().solve(CM::Identity(n, n));
    const double li = Linv.norm(), mn = M.norm(), dn = (L * L.adjoint()).norm();
    return 4.0 * static_cast<double>(n) * kEps * li * li * (mn * mn * dn + 2.0 * G.norm() * mn);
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
            if (al > 1e-300 && be > 1e-300) d2(i) = std::clamp(std::sqrt(be / al), 1e-12, 1e12);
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
    // search cannot drift into a numerically singular D that only looks better
    auto certified = [&P](const VectorXd& x, double lam) {
        CM Lx, Gx;
        P.unpack(x, Lx, Gx);
        return lam + pencil_rounding<CM>(P.M, Lx, Gx);
    };
    double best_lam;
    P.eval(th, 1.0, nullptr, best_lam);
    best_lam = certified(th, best_lam);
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
            double t = 1.0, fn = 0.0, lamn = 0.0;
            bool ok = false;
            for (int ls = 0; ls < 40; ++ls) {
                thn = th + t * p;
                fn = P.eval(thn, tau, &gn, lamn);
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
            if (lamn < best_lam) {
                const double cl = certified(th, lamn);
                if (cl < best_lam) {
                    best_lam = cl;
                    best = th;
                }
            }
            if (best_lam <= stop_lam) break;
            stall = (df <= 1e-12 * std::max(1.0, std::abs(f))) ? stall + 1 : 0;
            if (stall >= 3 || g.lpNorm<Eigen::Infinity>() < 1e-12) break;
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
    const double sc = Eigen::JacobiSVD<CM>(CM(M)).singularValues()(0);
    if (sc == 0.0) {
        r.D = MatrixXcd::Identity(n, n);
        r.G = MatrixXcd::Zero(n, n);
        return r;
    }
    const CM Mn = M / sc;
    const ScalingProblem<CM> P(Mn, s, use_g);
    VectorXd th = osborne_start(P);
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
    CM L, G;
    P.unpack(th, L, G);
    // (D, G) and c (D, G) certify the same β: normalize so that max diag D = 1
    const CM D = L * L.adjoint();
    const double dmax = D.diagonal().real().maxCoeff();
    r.D = MatrixXcd(D) / dmax;
    r.G = sc * MatrixXcd(G) / dmax;
    r.bound = sc * std::sqrt(std::max(lam, 0.0));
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
    Eigen::LLT<MatrixXcd> llt(0.5 * (D + D.adjoint()));
    if (llt.info() != Eigen::Success) throw InvalidArgument("mu_upper_from_certificate: D is not positive definite");
    const MatrixXcd A = M.adjoint() * D * M + kJ * (G * M - M.adjoint() * G);
    const MatrixXcd Linv = llt.matrixL().solve(MatrixXcd::Identity(n, n));
    MatrixXcd H = Linv * A * Linv.adjoint();
    H = 0.5 * (H + H.adjoint()).eval();
    const double lam = Eigen::SelfAdjointEigenSolver<MatrixXcd>(H, Eigen::EigenvaluesOnly).eigenvalues()(n - 1);
    const MatrixXcd L = llt.matrixL();
    return std::sqrt(std::max(lam + pencil_rounding(M, L, G), 0.0));
}

}  // namespace dobshape
