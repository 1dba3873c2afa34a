#include "robust/mu.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <numeric>
#include <random>
#include <string>

#include "analysis/freqresp.hpp"

namespace dobshape {

using cd = std::complex<double>;
namespace {
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr cd kJ(0.0, 1.0);
bool is_scalar_type(BlockType t) { return t != BlockType::ComplexFull; }
std::vector<Index> offsets(const BlockStructure& s) {
    std::vector<Index> o;
    Index a = 0;
    for (const Block& b : s.blocks) {
        o.push_back(a);
        a += b.size;
    }
    return o;
}
void check_matrix(const MatrixXcd& M, const BlockStructure& s, const char* who) {
    s.validate();
    if (M.rows() != s.dim() || M.cols() != s.dim())
        throw InvalidArgument(std::string(who) + ": M must be " + std::to_string(s.dim()) + "x" + std::to_string(s.dim()));
    if (!M.allFinite()) throw InvalidArgument(std::string(who) + ": M has non-finite entries");
}
}  // namespace

Index BlockStructure::dim() const {
    Index n = 0;
    for (const Block& b : blocks) n += b.size;
    return n;
}
bool BlockStructure::has_real() const {
    return std::any_of(blocks.begin(), blocks.end(), [](const Block& b) { return b.type == BlockType::RealScalar; });
}
bool BlockStructure::has_complex() const {
    return std::any_of(blocks.begin(), blocks.end(), [](const Block& b) { return b.type != BlockType::RealScalar; });
}
BlockStructure BlockStructure::complexified() const {
    BlockStructure c = *this;
    for (Block& b : c.blocks)
        if (b.type == BlockType::RealScalar) b.type = BlockType::ComplexScalar;
    return c;
}
void BlockStructure::validate() const {
    if (blocks.empty()) throw InvalidArgument("BlockStructure: no blocks");
    for (const Block& b : blocks)
        if (b.size < 1) throw InvalidArgument("BlockStructure: block size must be >= 1");
}

// ---------------------------------------------------------------------------------------
// Upper bound: minimize λ_max of the pencil (MᴴDM + j(GM − MᴴG), D) over D = LLᴴ, G.
// ---------------------------------------------------------------------------------------
namespace {

/// The upper-bound machinery is written once for a complex matrix type CM: MatrixXcd in
/// general, and a dynamic matrix with a small compile-time maximum size (no heap
/// allocation in the inner loop) when dim ≤ kSmall — the Fig. 9 problem is 3×3.
constexpr Index kSmall = 4;
using SmallCMat = Eigen::Matrix<cd, Eigen::Dynamic, Eigen::Dynamic, 0, kSmall, kSmall>;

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

MuUpperBound upper_impl(const MatrixXcd& M, const BlockStructure& s, bool use_g, const MuOptions& o,
                        const MuUpperBound* warm, double lower_known) {
    if (s.dim() <= kSmall) return upper_impl_t<SmallCMat>(M, s, use_g, o, warm, lower_known);
    return upper_impl_t<MatrixXcd>(M, s, use_g, o, warm, lower_known);
}

}  // namespace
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
        best.bound = a;
        best.Delta = MatrixXcd(Delta);
        best.sigma_min = smin;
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
                if (av > 1e3 * kEps * mn && (av > best.bound || (av > best.bound * (1.0 - 1e-9) && smin < best.sigma_min))) {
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

    /// The exhaustive search (fallback and ground truth): the whole boundary of the box in
    /// every pair of real parameters (exhaustive for two real blocks, up to the scan
    /// resolution), then the phase of the complex blocks; two passes from the best so far.
    void exhaustive(const CM& D0, int npts) {
        std::vector<std::size_t> rb;
        for (std::size_t i = 0; i < s.blocks.size(); ++i)
            if (s.blocks[i].type == BlockType::RealScalar) rb.push_back(i);
        if (rb.size() < 2) {
            certify_local(D0, npts);  // one real block: exact (real eigenvalues of M), or a phase scan
            return;
        }
        if (s.has_complex()) phase_scan(D0, npts);
        CM base = D0;
        for (int pass = 0; pass < 2; ++pass) {
            for (std::size_t a = 0; a < rb.size(); ++a)
                for (std::size_t b = a + 1; b < rb.size(); ++b) pair_boundary(base, rb[a], rb[b], npts);
            if (best.bound <= 0.0 || (rb.size() == 2 && !s.has_complex())) break;
            base = CM(best.Delta * best.bound);
            if (!s.has_complex()) base = base.real().template cast<cd>();
            if (s.has_complex()) phase_scan(base, npts);
        }
    }
};

template <class CM>
MuLowerBound lower_impl(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o, const MuLowerBound* warm) {
    LowerSearch<CM> L(M, s);
    using Power = typename LowerSearch<CM>::Power;
    using CV = typename LowerSearch<CM>::CV;
    const Index n = s.dim();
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
    bool exact = false;
    if (!agree) exact = L.two_real_exact();
    L.best.exact_polynomial = exact;
    L.best.fallback = o.exhaustive_lower || (!agree && !exact);
    if (L.best.fallback) L.exhaustive(L.best.bound > 0.0 ? CM(L.best.Delta * L.best.bound) : D_last, o.boundary_points);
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

MuBounds mu_bounds(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o) {
    MuBounds b;
    b.lower = mu_lower(M, s, o);
    b.upper_complex = mu_upper_complex(M, s, o);
    b.upper = mu_upper_mixed(M, s, o, &b.upper_complex, b.lower.bound);
    return b;
}

// ---------------------------------------------------------------------------------------
// Frequency grid and sweep
// ---------------------------------------------------------------------------------------
std::vector<double> mu_frequency_grid(const StateSpace& sys, double lo_exp, double hi_exp, std::size_t n_base,
                                      double damping_threshold, std::size_t n_mode) {
    std::vector<double> w = logspace(lo_exp, hi_exp, n_base);
    const double wlo = w.front(), whi = w.back();
    const VectorXcd p = sys.poles();
    for (Index i = 0; i < p.size(); ++i) {
        const double mag = std::abs(p(i));
        if (!(p(i).imag() > 0.0) || mag == 0.0) continue;
        if (-p(i).real() / mag >= damping_threshold) continue;
        const double c = p(i).imag(), h = std::max(std::abs(p(i).real()), 1e-9 * c);
        for (std::size_t k = 0; k < n_mode; ++k) {
            const double u = n_mode > 1 ? -1.0 + 2.0 * static_cast<double>(k) / static_cast<double>(n_mode - 1) : 0.0;
            const double wk = c + 30.0 * h * u * u * u;
            if (wk >= wlo && wk <= whi) w.push_back(wk);
        }
    }
    std::sort(w.begin(), w.end());
    w.erase(std::unique(w.begin(), w.end()), w.end());
    return w;
}

MuSweep mu_sweep(const StateSpace& M, const BlockStructure& s, const std::vector<double>& w, const MuOptions& o) {
    if (w.empty()) throw InvalidArgument("mu_sweep: empty frequency grid");
    if (M.nu() != s.dim() || M.ny() != s.dim()) throw InvalidArgument("mu_sweep: M must be square of the structure's size");
    s.validate();
    const FrequencyResponse fr(M);
    MuSweep r;
    r.w = w;
    r.bounds.resize(w.size());
    std::vector<MatrixXcd> Mw(w.size());
    // pass 1: lower bounds, each power iteration warm-started from the previous frequency
    double floor = 0.0;
    for (std::size_t k = 0; k < w.size(); ++k) {
        Mw[k] = fr.at(w[k]);
        r.bounds[k].lower = mu_lower(Mw[k], s, o, k > 0 ? &r.bounds[k - 1].lower : nullptr);
        floor = std::max(floor, r.bounds[k].lower.bound);
    }
    const double peak_lower = floor;
    floor *= o.upper_floor_rel;
    // pass 2: upper bounds, warm-started from the previous frequency's certificates
    // the complex D bound stops at the gap to a lower bound of the complexified problem
    // (power iteration, certified by rotating Δ), warm-started along the sweep as well
    const BlockStructure sc = s.complexified();
    MuLowerBound lc_prev;
    auto upper_at = [&](const MatrixXcd& Mk, MuBounds& b, const MuBounds* prev) {
        // stop once upper − lower ≤ gap_tol · (the sweep's peak lower bound): relative gap
        // gap_tol at the peak, the same absolute accuracy elsewhere
        const double target = std::max((b.lower.bound + o.gap_tol * peak_lower) / (1.0 + o.gap_tol), floor);
        const MuLowerBound lc = mu_lower(Mk, sc, o, lc_prev.power_b.size() ? &lc_prev : nullptr);
        lc_prev = lc;
        b.upper_complex = upper_impl(Mk, sc, false, o, prev ? &prev->upper_complex : nullptr, std::max(lc.bound, floor));
        b.upper_complex.G = MatrixXcd::Zero(s.dim(), s.dim());
        const MuUpperBound* warm = &b.upper_complex;
        if (prev) {
            // the better of the previous frequency's mixed certificate and this complex one
            try {
                const double a = mu_upper_from_certificate(Mk, s, prev->upper.D, prev->upper.G);
                if (a < b.upper_complex.bound) warm = &prev->upper;
            } catch (const InvalidArgument&) {
                // D numerically singular in double precision: start from the complex bound instead
            }
        }
        b.upper = mu_upper_mixed(Mk, s, o, warm, target);
        if (warm != &b.upper_complex && b.upper.bound > (1.0 + 1e-2) * target) {
            // a warm start can sit in a nearly singular D (the minimizer drifts between
            // frequencies); retry from this frequency's complex D and keep the better certificate
            MuUpperBound alt = mu_upper_mixed(Mk, s, o, &b.upper_complex, target);
            if (alt.bound < b.upper.bound) b.upper = std::move(alt);
        }
    };
    for (std::size_t k = 0; k < w.size(); ++k) upper_at(Mw[k], r.bounds[k], k > 0 ? &r.bounds[k - 1] : nullptr);
    // golden-section refinement of the two peaks between the neighbours of the best grid points
    auto refine = [&](bool upper) {
        std::size_t ib = 0;
        for (std::size_t i = 1; i < r.w.size(); ++i) {
            const double vi = upper ? r.bounds[i].upper.bound : r.bounds[i].lower.bound;
            const double vb = upper ? r.bounds[ib].upper.bound : r.bounds[ib].lower.bound;
            if (vi > vb) ib = i;
        }
        const double a0 = std::log(r.w[ib > 0 ? ib - 1 : ib]), b0 = std::log(r.w[std::min(ib + 1, r.w.size() - 1)]);
        if (!(b0 > a0) || r.w[ib] == 0.0) return;
        const MuBounds neighbour = r.bounds[ib];
        auto val = [&](double lw, MuBounds& out) {
            const MatrixXcd Mk = fr.at(std::exp(lw));
            out.lower = mu_lower(Mk, s, o, &neighbour.lower);
            upper_at(Mk, out, &neighbour);
            return upper ? out.upper.bound : out.lower.bound;
        };
        const double g = (std::sqrt(5.0) - 1.0) / 2.0;
        double a = a0, b = b0;
        MuBounds bc, bd, bestb = r.bounds[ib];
        double bestv = upper ? bestb.upper.bound : bestb.lower.bound, bestw = r.w[ib];
        double c = b - g * (b - a), d = a + g * (b - a);
        double fc = val(c, bc), fd = val(d, bd);
        for (int it = 0; it < 30; ++it) {
            if (fc > bestv) { bestv = fc; bestb = bc; bestw = std::exp(c); }
            if (fd > bestv) { bestv = fd; bestb = bd; bestw = std::exp(d); }
            if (fc > fd) {
                b = d; d = c; fd = fc; bd = bc;
                c = b - g * (b - a); fc = val(c, bc);
            } else {
                a = c; c = d; fc = fd; bc = bd;
                d = a + g * (b - a); fd = val(d, bd);
            }
        }
        if (bestw != r.w[ib]) {
            r.w.push_back(bestw);
            r.bounds.push_back(bestb);
        }
    };
    refine(true);
    refine(false);
    std::vector<std::size_t> idx(r.w.size());
    std::iota(idx.begin(), idx.end(), std::size_t{0});
    std::sort(idx.begin(), idx.end(), [&](std::size_t x, std::size_t y) { return r.w[x] < r.w[y]; });
    std::vector<double> ws;
    std::vector<MuBounds> bs;
    for (std::size_t i : idx) {
        ws.push_back(r.w[i]);
        bs.push_back(r.bounds[i]);
    }
    r.w = std::move(ws);
    r.bounds = std::move(bs);
    for (std::size_t i = 0; i < r.w.size(); ++i) {
        if (r.bounds[i].upper.bound > r.peak_upper) { r.peak_upper = r.bounds[i].upper.bound; r.w_peak_upper = r.w[i]; }
        if (r.bounds[i].lower.bound > r.peak_lower) { r.peak_lower = r.bounds[i].lower.bound; r.w_peak_lower = r.w[i]; }
        r.peak_upper_complex = std::max(r.peak_upper_complex, r.bounds[i].upper_complex.bound);
    }
    return r;
}

// ---------------------------------------------------------------------------------------
// Brute force: rays in parameter space
// ---------------------------------------------------------------------------------------
RayMargin rs_margin_bruteforce(const std::function<double(const VectorXd&)>& abscissa, Index n_params, int n_rays,
                               double k_hi, int n_scan) {
    if (n_params != 1 && n_params != 2) throw InvalidArgument("rs_margin_bruteforce: one or two parameters");
    if (n_rays < 4 || !(k_hi > 0.0) || n_scan < 2) throw InvalidArgument("rs_margin_bruteforce: need n_rays >= 4, k_hi > 0, n_scan >= 2");
    RayMargin r;
    r.k_max = std::numeric_limits<double>::infinity();
    if (!(abscissa(VectorXd::Zero(n_params)) < 0.0)) throw NumericalFailure("rs_margin_bruteforce: nominal closed loop unstable");
    auto dir = [&](double th) {
        VectorXd u(n_params);
        if (n_params == 1) {
            u(0) = std::cos(th) >= 0.0 ? 1.0 : -1.0;
        } else {
            const double c = std::cos(th), sn = std::sin(th), m = std::max(std::abs(c), std::abs(sn));
            u << c / m, sn / m;
        }
        return u;
    };
    auto ray = [&](double th) {
        const VectorXd u = dir(th);
        double lo = 0.0;
        for (int j = 1; j <= n_scan; ++j) {
            const double k = k_hi * j / n_scan;
            ++r.evaluations;
            if (abscissa(k * u) >= 0.0) {
                double hi = k;
                for (int it = 0; it < 52 && hi - lo > 2.0 * kEps * hi; ++it) {
                    const double m = 0.5 * (lo + hi);
                    ++r.evaluations;
                    (abscissa(m * u) >= 0.0 ? hi : lo) = m;
                }
                return hi;
            }
            lo = k;
        }
        return std::numeric_limits<double>::infinity();
    };
    const int nr = n_params == 1 ? 2 : n_rays;
    std::vector<double> ks(static_cast<std::size_t>(nr));
    int ib = 0;
    for (int i = 0; i < nr; ++i) {
        ks[static_cast<std::size_t>(i)] = ray(2.0 * M_PI * i / nr);
        if (ks[static_cast<std::size_t>(i)] < ks[static_cast<std::size_t>(ib)]) ib = i;
    }
    double thb = 2.0 * M_PI * ib / nr, kb = ks[static_cast<std::size_t>(ib)];
    if (n_params == 2 && std::isfinite(kb)) {
        const double h = 2.0 * M_PI / nr, g = (std::sqrt(5.0) - 1.0) / 2.0;
        double a = thb - h, b = thb + h;
        double c = b - g * (b - a), d = a + g * (b - a), fc = ray(c), fd = ray(d);
        for (int it = 0; it < 40; ++it) {
            if (fc < kb) { kb = fc; thb = c; }
            if (fd < kb) { kb = fd; thb = d; }
            if (fc < fd) { b = d; d = c; fd = fc; c = b - g * (b - a); fc = ray(c); }
            else { a = c; c = d; fc = fd; d = a + g * (b - a); fd = ray(d); }
        }
    }
    r.k_max = kb;
    r.worst_delta = std::isfinite(kb) ? VectorXd(kb * dir(thb)) : VectorXd::Zero(n_params);
    return r;
}

}  // namespace dobshape
