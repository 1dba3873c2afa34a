#include "robust/mu.hpp"

#include <algorithm>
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

struct ScalingProblem {
    const MatrixXcd& M;  // normalized (σ̄ = 1)
    const BlockStructure& s;
    bool use_g;
    std::vector<Index> off;
    Index n;
    Index nparam = 0;

    ScalingProblem(const MatrixXcd& M_, const BlockStructure& s_, bool g) : M(M_), s(s_), use_g(g), off(offsets(s_)), n(s_.dim()) {
        for (const Block& b : s.blocks) {
            nparam += is_scalar_type(b.type) ? b.size * b.size : 1;
            if (use_g && b.type == BlockType::RealScalar) nparam += b.size * b.size;
        }
    }

    void unpack(const VectorXd& th, MatrixXcd& L, MatrixXcd& G) const {
        L = MatrixXcd::Zero(n, n);
        G = MatrixXcd::Zero(n, n);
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
        MatrixXcd L, G;
        unpack(th, L, G);
        const MatrixXcd D = L * L.adjoint();
        MatrixXcd A = M.adjoint() * D * M;
        if (use_g) A += kJ * (G * M - M.adjoint() * G);
        const MatrixXcd Linv = L.triangularView<Eigen::Lower>().solve(MatrixXcd::Identity(n, n));
        MatrixXcd H = Linv * A * Linv.adjoint();
        H = 0.5 * (H + H.adjoint()).eval();
        lam_max = std::numeric_limits<double>::infinity();
        // a trial step of the line search may overflow exp(): reject it (the step is halved)
        if (!H.allFinite()) return lam_max;
        Eigen::SelfAdjointEigenSolver<MatrixXcd> es(H);
        if (es.info() != Eigen::Success) throw NumericalFailure("mu upper bound: Hermitian eigensolver failed");
        const VectorXd& lam = es.eigenvalues();
        lam_max = lam(n - 1);
        VectorXd w(n);
        for (Index i = 0; i < n; ++i) w(i) = std::exp((lam(i) - lam_max) / tau);
        const double sw = w.sum();
        w /= sw;
        const double f = lam_max + tau * std::log(sw);
        if (!grad) return f;
        const MatrixXcd V = Linv.adjoint() * es.eigenvectors();
        const MatrixXcd MV = M * V;
        grad->setZero(nparam);
        Index k = 0;
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
            const Block& b = s.blocks[bi];
            const Index o = off[bi], r = b.size;
            MatrixXcd P = MatrixXcd::Zero(r, r), Gam = MatrixXcd::Zero(r, r);
            for (Index i = 0; i < n; ++i) {
                if (w(i) < 1e-300) continue;
                const Eigen::VectorXcd p = MV.col(i).segment(o, r), q = V.col(i).segment(o, r);
                P += w(i) * (p * p.adjoint() - lam(i) * q * q.adjoint());
                if (use_g && b.type == BlockType::RealScalar) Gam += w(i) * kJ * (p * q.adjoint() - q * p.adjoint());
            }
            const MatrixXcd Y = 2.0 * P * L.block(o, o, r, r);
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
double pencil_rounding(const MatrixXcd& M, const MatrixXcd& L, const MatrixXcd& G) {
    const Index n = M.rows();
    const MatrixXcd Linv = L.triangularView<Eigen::Lower>().solve(MatrixXcd::Identity(n, n));
    const double li = Linv.norm(), mn = M.norm(), dn = (L * L.adjoint()).norm();
    return 4.0 * static_cast<double>(n) * kEps * li * li * (mn * mn * dn + 2.0 * G.norm() * mn);
}

/// Osborne balancing start: diagonal D on the finest groups the structure allows.
VectorXd osborne_start(const ScalingProblem& P) {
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
double minimize_scalings(const ScalingProblem& P, VectorXd& th, const MuOptions& o, double stop_lam, int& iters) {
    // the best point is judged by λ_max plus its rounding bound (a valid certificate), so the
    // search cannot drift into a numerically singular D that only looks better
    auto certified = [&P](const VectorXd& x, double lam) {
        MatrixXcd Lx, Gx;
        P.unpack(x, Lx, Gx);
        return lam + pencil_rounding(P.M, Lx, Gx);
    };
    double best_lam;
    P.eval(th, 1.0, nullptr, best_lam);
    best_lam = certified(th, best_lam);
    VectorXd best = th;
    const Index np = P.nparam;
    // temperatures relative to the current λ_max: real μ can lie decades below σ̄(M) (= 1 here)
    for (double rel : {0.3, 0.1, 3e-2, 1e-2, 3e-3, 1e-3, 1e-4, 1e-5}) {
        if (best_lam <= stop_lam) break;
        const double tau = rel * std::max(std::abs(best_lam), 1e-14);
        th = best;
        VectorXd g(np), gn(np);
        double lam;
        double f = P.eval(th, tau, &g, lam);
        MatrixXd Hi = MatrixXd::Identity(np, np);
        int stall = 0;
        for (int it = 0; it < o.max_bfgs_iterations; ++it) {
            ++iters;
            VectorXd p = -Hi * g;
            if (g.dot(p) >= 0.0) {
                Hi.setIdentity();
                p = -g;
            }
            const double gp = g.dot(p);
            double t = 1.0, fn = 0.0, lamn = 0.0;
            VectorXd thn;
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
            const VectorXd sv = thn - th, yv = gn - g;
            const double sy = sv.dot(yv);
            if (sy > 1e-14 * sv.norm() * yv.norm()) {
                const double rho = 1.0 / sy;
                const MatrixXd I = MatrixXd::Identity(np, np);
                Hi = (I - rho * sv * yv.transpose()) * Hi * (I - rho * yv * sv.transpose()) + rho * sv * sv.transpose();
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

MuUpperBound upper_impl(const MatrixXcd& M, const BlockStructure& s, bool use_g, const MuOptions& o,
                        const MuUpperBound* warm, double lower_known) {
    const Index n = s.dim();
    MuUpperBound r;
    const double sc = Eigen::JacobiSVD<MatrixXcd>(M).singularValues()(0);
    if (sc == 0.0) {
        r.D = MatrixXcd::Identity(n, n);
        r.G = MatrixXcd::Zero(n, n);
        return r;
    }
    const MatrixXcd Mn = M / sc;
    const ScalingProblem P(Mn, s, use_g);
    VectorXd th = osborne_start(P);
    double lam0;
    P.eval(th, 1.0, nullptr, lam0);
    if (warm && warm->D.rows() == n) {
        VectorXd tw;
        const MatrixXcd Gw = warm->G.rows() == n ? MatrixXcd(warm->G / sc) : MatrixXcd();
        if (P.pack(warm->D, Gw, tw)) {
            double lw;
            P.eval(tw, 1.0, nullptr, lw);
            if (lw < lam0) th = tw;
        }
    }
    const double lk = lower_known / sc;
    const double stop = lower_known > 0.0 ? lk * lk * (1.0 + o.gap_tol) * (1.0 + o.gap_tol) : -1e300;
    int iters = 0;
    double lam = minimize_scalings(P, th, o, stop, iters);
    // restarts (fresh BFGS metric, temperatures relative to the new λ_max) while they pay off
    for (int rs = 0; rs < 3 && lam > stop; ++rs) {
        const double before = lam;
        lam = minimize_scalings(P, th, o, stop, iters);
        if (!(lam < before - 1e-3 * std::abs(before))) break;
    }
    MatrixXcd L, G;
    P.unpack(th, L, G);
    // (D, G) and c (D, G) certify the same β: normalize so that max diag D = 1
    const double dmax = (L * L.adjoint()).diagonal().real().maxCoeff();
    r.D = L * L.adjoint() / dmax;
    r.G = sc * G / dmax;
    r.bound = sc * std::sqrt(std::max(lam, 0.0));
    r.lmi_max_eig = sc * sc * (lam - std::max(lam, 0.0));
    r.iterations = iters;
    return r;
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

struct LowerSearch {
    const MatrixXcd& M;
    const BlockStructure& s;
    std::vector<Index> off;
    Index n;
    MuLowerBound best;

    LowerSearch(const MatrixXcd& M_, const BlockStructure& s_) : M(M_), s(s_), off(offsets(s_)), n(s_.dim()) {}

    void accept(const MatrixXcd& Delta_unit, cd lam) {
        const double a = std::abs(lam);
        if (!(a > best.bound)) return;
        const MatrixXcd Delta = Delta_unit / lam;
        const double smin =
            Eigen::JacobiSVD<MatrixXcd>(MatrixXcd::Identity(n, n) - M * Delta).singularValues()(n - 1);
        best.bound = a;
        best.Delta = Delta;
        best.sigma_min = smin;
    }

    VectorXcd eig(const MatrixXcd& Delta) const {
        Eigen::ComplexEigenSolver<MatrixXcd> es(M * Delta, false);
        return es.eigenvalues();
    }

    static Index nearest(const VectorXcd& v, cd x) {
        Index k = 0;
        for (Index i = 1; i < v.size(); ++i)
            if (std::abs(v(i) - x) < std::abs(v(k) - x)) k = i;
        return k;
    }

    /// Real eigenvalues of M Δ(t) along t ∈ [t0, t1] (Δ(t) in the unit ball): sign changes of
    /// Im λ between tracked eigenvalues, then bisection.
    void crossings(const std::function<MatrixXcd(double)>& fam, double t0, double t1, int npts) {
        std::vector<double> ts(static_cast<std::size_t>(npts) + 1);
        std::vector<VectorXcd> ev(ts.size());
        for (int i = 0; i <= npts; ++i) {
            ts[static_cast<std::size_t>(i)] = t0 + (t1 - t0) * i / npts;
            ev[static_cast<std::size_t>(i)] = eig(fam(ts[static_cast<std::size_t>(i)]));
            const VectorXcd& e = ev[static_cast<std::size_t>(i)];
            for (Index k = 0; k < e.size(); ++k)  // exactly real (e.g. real M): accept directly
                if (std::abs(e(k).imag()) <= 1e-13 * std::abs(e(k))) accept(fam(ts[static_cast<std::size_t>(i)]), e(k).real());
        }
        for (std::size_t i = 0; i + 1 < ts.size(); ++i) {
            for (Index k = 0; k < ev[i].size(); ++k) {
                const cd la = ev[i](k);
                if (std::abs(la) <= best.bound) continue;
                const Index kb = nearest(ev[i + 1], la);
                const cd lb = ev[i + 1](kb);
                if ((la.imag() > 0.0) == (lb.imag() > 0.0)) continue;
                double a = ts[i], b = ts[i + 1];
                cd lam_a = la, lam_b = lb;
                for (int it = 0; it < 60 && b - a > 4.0 * kEps * std::max(1.0, std::abs(b)); ++it) {
                    const double m = 0.5 * (a + b);
                    const VectorXcd e = eig(fam(m));
                    const cd lm = e(nearest(e, 0.5 * (lam_a + lam_b)));
                    if ((lm.imag() > 0.0) == (lam_a.imag() > 0.0)) {
                        a = m;
                        lam_a = lm;
                    } else {
                        b = m;
                        lam_b = lm;
                    }
                }
                const cd lc = std::abs(lam_a.imag()) < std::abs(lam_b.imag()) ? lam_a : lam_b;
                const double tc = std::abs(lam_a.imag()) < std::abs(lam_b.imag()) ? a : b;
                // accept only a genuine real crossing (tracking may have jumped between branches)
                if (std::abs(lc.imag()) <= 1e-9 * std::abs(lc) && std::abs(lam_a - lam_b) <= 1e-6 * std::abs(lc))
                    accept(fam(tc), lc.real());
            }
        }
    }

    MatrixXcd random_delta(std::mt19937& rng) const {
        std::normal_distribution<double> N(0.0, 1.0);
        std::vector<double> v;
        MatrixXcd D = MatrixXcd::Zero(n, n);
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
            const Block& b = s.blocks[bi];
            const Index o = off[bi], r = b.size;
            if (b.type == BlockType::RealScalar) {
                D.block(o, o, r, r) = (N(rng) >= 0 ? 1.0 : -1.0) * MatrixXcd::Identity(r, r);
            } else if (b.type == BlockType::ComplexScalar) {
                const double ph = std::atan2(N(rng), N(rng));
                D.block(o, o, r, r) = std::polar(1.0, ph) * MatrixXcd::Identity(r, r);
            } else {
                MatrixXcd X(r, r);
                for (Index i = 0; i < r; ++i)
                    for (Index j = 0; j < r; ++j) X(i, j) = cd(N(rng), N(rng));
                D.block(o, o, r, r) = X / Eigen::JacobiSVD<MatrixXcd>(X).singularValues()(0);
            }
        }
        return D;
    }

    /// Power iteration on the alignment conditions (see the file comment of mu.hpp).
    MatrixXcd power_iteration(MatrixXcd Delta, int iters) const {
        for (int it = 0; it < iters; ++it) {
            const MatrixXcd E = M * Delta;
            Eigen::ComplexEigenSolver<MatrixXcd> er(E), el(E.adjoint());
            const VectorXcd& lr = er.eigenvalues();
            Index k = 0;
            for (Index i = 1; i < n; ++i)
                if (std::abs(lr(i)) > std::abs(lr(k))) k = i;
            const cd lam = lr(k);
            if (std::abs(lam) == 0.0) break;
            const Eigen::VectorXcd x = er.eigenvectors().col(k);
            const Eigen::VectorXcd y = el.eigenvectors().col(nearest(el.eigenvalues(), std::conj(lam)));
            const cd yx = y.dot(x);  // yᴴx
            if (std::abs(yx) < 1e-14 * x.norm() * y.norm()) break;
            const Eigen::VectorXcd z = M.adjoint() * y;
            const cd kap = std::polar(1.0, -std::arg(lam)) / yx;
            MatrixXcd Dn = Delta;
            for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
                const Block& b = s.blocks[bi];
                const Index o = off[bi], r = b.size;
                const Eigen::VectorXcd xb = x.segment(o, r), zb = z.segment(o, r);
                const cd sv = kap * zb.dot(xb);  // κ zbᴴ xb
                if (b.type == BlockType::RealScalar) {
                    if (sv.real() != 0.0) Dn.block(o, o, r, r) = (sv.real() > 0 ? 1.0 : -1.0) * MatrixXcd::Identity(r, r);
                } else if (b.type == BlockType::ComplexScalar) {
                    if (std::abs(sv) > 0.0) Dn.block(o, o, r, r) = (std::conj(sv) / std::abs(sv)) * MatrixXcd::Identity(r, r);
                } else {
                    const double nz = zb.norm(), nx = xb.norm();
                    if (nz > 0.0 && nx > 0.0)
                        Dn.block(o, o, r, r) = (std::conj(kap) / std::abs(kap)) * (zb * xb.adjoint()) / (nz * nx);
                }
            }
            Delta = Dn;
        }
        return Delta;
    }

    /// Certifies a unit-ball Δ0: all-complex structures by rotating Δ0; mixed ones by the phase
    /// of the complex blocks.
    void certify(const MatrixXcd& D0, int npts) {
        if (!s.has_real()) {
            const VectorXcd e = eig(D0);
            Index k = 0;
            for (Index i = 1; i < e.size(); ++i)
                if (std::abs(e(i)) > std::abs(e(k))) k = i;
            if (std::abs(e(k)) > 0.0) accept(D0, e(k));
            return;
        }
        MatrixXcd Dr = MatrixXcd::Zero(n, n), Dc = MatrixXcd::Zero(n, n);
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
            const Index o = off[bi], r = s.blocks[bi].size;
            (s.blocks[bi].type == BlockType::RealScalar ? Dr : Dc).block(o, o, r, r) = D0.block(o, o, r, r);
        }
        if (!s.has_complex()) {
            const VectorXcd e = eig(D0);
            for (Index k = 0; k < e.size(); ++k)
                if (std::abs(e(k).imag()) <= 1e-13 * std::abs(e(k))) accept(D0, e(k).real());
            return;
        }
        crossings([&](double ph) { return MatrixXcd(Dr + std::polar(1.0, ph) * Dc); }, 0.0, 2.0 * M_PI, npts);
    }

    /// Boundary of the box in the real parameters (i, j), the others fixed at base values.
    void pair_boundary(const MatrixXcd& base, std::size_t i, std::size_t j, int npts_edge) {
        const Index oi = off[i], ri = s.blocks[i].size, oj = off[j], rj = s.blocks[j].size;
        auto fam = [&](double t) {
            // t ∈ [0, 2]: (1, −1 + 2t) for t ≤ 1, (1 − 2(t − 1), 1) for t > 1; the other half is −Δ
            double a, b;
            if (t <= 1.0) {
                a = 1.0;
                b = -1.0 + 2.0 * t;
            } else {
                a = 1.0 - 2.0 * (t - 1.0);
                b = 1.0;
            }
            MatrixXcd D = base;
            D.block(oi, oi, ri, ri) = a * MatrixXcd::Identity(ri, ri);
            D.block(oj, oj, rj, rj) = b * MatrixXcd::Identity(rj, rj);
            return D;
        };
        crossings(fam, 0.0, 2.0, 2 * npts_edge);
    }
};

}  // namespace

MuLowerBound mu_lower(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o) {
    check_matrix(M, s, "mu_lower");
    LowerSearch L(M, s);
    std::mt19937 rng(o.seed);
    std::vector<std::size_t> real_blocks;
    for (std::size_t i = 0; i < s.blocks.size(); ++i)
        if (s.blocks[i].type == BlockType::RealScalar) real_blocks.push_back(i);
    for (int st = 0; st < std::max(1, o.power_starts); ++st) {
        const MatrixXcd D0 = L.power_iteration(L.random_delta(rng), o.power_iterations);
        L.certify(D0, o.boundary_points);
        if (real_blocks.size() == 1 && !s.has_complex()) break;  // μ = max |real eig of M| (certify found it)
        if (real_blocks.size() >= 2) {
            MatrixXcd base = D0;
            // two passes: the second starts from the best certificate so far (scaled to the unit ball)
            for (int pass = 0; pass < 2; ++pass) {
                for (std::size_t a = 0; a < real_blocks.size(); ++a)
                    for (std::size_t b = a + 1; b < real_blocks.size(); ++b)
                        L.pair_boundary(base, real_blocks[a], real_blocks[b], o.boundary_points);
                if (L.best.bound <= 0.0 || real_blocks.size() == 2) break;
                base = (L.best.Delta * L.best.bound).real().cast<cd>();
                if (s.has_complex()) base = L.best.Delta * L.best.bound;
            }
            if (real_blocks.size() == 2 && !s.has_complex()) break;  // exhaustive: no restarts needed
        }
    }
    if (L.best.Delta.size() == 0) L.best.Delta = MatrixXcd::Zero(s.dim(), s.dim());
    return L.best;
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
    const FrequencyResponse fr(M);
    MuSweep r;
    r.w = w;
    r.bounds.reserve(w.size() + 2);
    const MuBounds* prev = nullptr;
    for (double wk : w) {
        const MatrixXcd Mw = fr.at(wk);
        MuBounds b;
        b.lower = mu_lower(Mw, s, o);
        b.upper_complex = mu_upper_complex(Mw, s, o, prev ? &prev->upper_complex : nullptr);
        const MuUpperBound* warm = &b.upper_complex;
        MuUpperBound cand;
        if (prev) {
            // the better of the previous frequency's mixed certificate and this complex one
            try {
                const double a = mu_upper_from_certificate(Mw, s, prev->upper.D, prev->upper.G);
                if (a < b.upper_complex.bound) warm = &prev->upper;
            } catch (const InvalidArgument&) {
                // D numerically singular in double precision: start from the complex bound instead
            }
        }
        b.upper = mu_upper_mixed(Mw, s, o, warm, b.lower.bound);
        if (warm != &b.upper_complex && b.upper.bound > (1.0 + 1e-2) * b.lower.bound) {
            // a warm start can sit in a nearly singular D (the minimizer drifts between
            // frequencies); retry from this frequency's complex D and keep the better certificate
            MuUpperBound alt = mu_upper_mixed(Mw, s, o, &b.upper_complex, b.lower.bound);
            if (alt.bound < b.upper.bound) b.upper = std::move(alt);
        }
        r.bounds.push_back(std::move(b));
        prev = &r.bounds.back();
    }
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
        auto val = [&](double lw, MuBounds& out) {
            const MatrixXcd Mw = fr.at(std::exp(lw));
            out = mu_bounds(Mw, s, o);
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
