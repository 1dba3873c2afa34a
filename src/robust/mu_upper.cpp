// mu.hpp: the mixed D–G scaling upper bound and the complex D bound (the method of centers on
// the generalized eigenvalue problem of the pencil), and the exact re-evaluation of an
// upper-bound certificate.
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
// Upper bound: minimize λ_max of the pencil (MᴴDM + j(GM − MᴴG), D) over D, G.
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

/// The scalings in the current frame of the method of centers: with the accumulated block
/// lower-triangular T (D_total = T D Tᴴ, G_total = T G Tᴴ in the frame of the normalized
/// matrix M0), the frame's matrix is M = Tᴴ M0 T⁻ᴴ, and the pencil of (D, G) in the frame is
/// congruent to that of (D_total, G_total) in M0's (so λ is the same). The frame is moved to the
/// current D after every centering (D = I again), so the Newton systems stay well conditioned
/// whatever cond(D_total) becomes.
///
/// Parameters x: per block b (offset o, size r, P_b the columns o..o+r of I), D_b = Σ x_k C_k
/// over a real basis C_k of the r×r Hermitian matrices (d I for a full block), and for a real
/// block G_b = Σ x_k C_k likewise. Every basis element's contribution to the LMI matrix
/// S(x) = tD − MᴴDM − j(GM − MᴴG) has the low-rank form U_b K_k U_bᴴ with U_b = [P_b, N_b],
/// N_b = Mᴴ P_b (n × 2r) and the 2r×2r
///     K_k = [[t C_k, 0], [0, −C_k]]   (D)      K_k = [[0, −j C_k], [j C_k, 0]]   (G),
/// so the Newton system's entries tr(S⁻¹S_k S⁻¹S_l) = tr(K_k Γ_bc K_l Γ_cb) come from one Gram
/// matrix Γ = Uᴴ S⁻¹ U (2n × 2n): a Newton step costs O(n³) whatever the number of parameters.
class CenterProblem {
public:
    struct Param {
        std::size_t block;
        bool is_g;
        MatrixXcd C;  // r × r Hermitian basis element
    };

    CenterProblem(const MatrixXcd& M0, const BlockStructure& s, bool use_g)
        : s_(s), n_(s.dim()), off_(offsets(s)), M_(M0), T_(MatrixXcd::Identity(s.dim(), s.dim())) {
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
            const Block& b = s.blocks[bi];
            const Index r = b.size;
            if (!is_scalar_type(b.type)) {
                params_.push_back({bi, false, MatrixXcd::Identity(r, r)});
                continue;
            }
            auto hermitian_basis = [&](bool is_g) {
                for (Index a = 0; a < r; ++a) {
                    MatrixXcd C = MatrixXcd::Zero(r, r);
                    C(a, a) = 1.0;
                    params_.push_back({bi, is_g, C});
                }
                for (Index a = 0; a < r; ++a)
                    for (Index c = 0; c < a; ++c) {
                        MatrixXcd C = MatrixXcd::Zero(r, r);
                        C(a, c) = C(c, a) = 1.0;
                        params_.push_back({bi, is_g, C});
                        C(a, c) = kJ;
                        C(c, a) = -kJ;
                        params_.push_back({bi, is_g, C});
                    }
            };
            hermitian_basis(false);
            if (use_g && b.type == BlockType::RealScalar) hermitian_basis(true);
        }
        trace_.resize(static_cast<Index>(params_.size()));
        for (std::size_t k = 0; k < params_.size(); ++k)
            trace_(static_cast<Index>(k)) = params_[k].is_g ? 0.0 : params_[k].C.trace().real();
        // per block: its columns in U, whether it carries G; per parameter: its dQ (−log det Q_b)
        Index c = 0;
        for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
            uoff_.push_back(c);
            c += 2 * s.blocks[bi].size;
            has_g_.push_back(use_g && s.blocks[bi].type == BlockType::RealScalar);
        }
        for (const Param& p : params_) {
            const Index r = s.blocks[p.block].size;
            MatrixXcd dQ = MatrixXcd::Zero(2 * r, 2 * r);
            if (p.is_g) {
                dQ.topRightCorner(r, r) = p.C;
                dQ.bottomLeftCorner(r, r) = p.C;
            } else {
                dQ.topLeftCorner(r, r) = kGBound * p.C;
                dQ.bottomRightCorner(r, r) = kGBound * p.C;
            }
            dQ_.push_back(dQ);
        }
        // the terms of K_k (see newton_system): kind 0 is scaled by t at each call
        for (const Param& p : params_) {
            const Index r = s.blocks[p.block].size, o = uoff_[p.block];
            std::vector<Term> tk;
            for (Index a = 0; a < r; ++a)
                for (Index e = 0; e < r; ++e) {
                    const cd v = p.C(a, e);
                    if (v == 0.0) continue;
                    if (p.is_g) {
                        tk.push_back({o + a, o + r + e, -kJ * v, 1});
                        tk.push_back({o + r + a, o + e, kJ * v, 1});
                    } else {
                        tk.push_back({o + a, o + e, v, 0});
                        tk.push_back({o + r + a, o + r + e, -v, 1});
                    }
                }
            terms_.push_back(tk);
        }
        work_.terms.resize(params_.size());
        work_.Zd.resize(params_.size());
        work_.Zq.resize(params_.size());
        work_.Dinv.resize(s.blocks.size());
        work_.Qinv.resize(s.blocks.size());
        x_ = pack(MatrixXcd::Identity(n_, n_), MatrixXcd::Zero(n_, n_));
    }

    Index n() const { return n_; }
    Index nparam() const { return static_cast<Index>(params_.size()); }
    const VectorXd& x() const { return x_; }
    void set_x(const VectorXd& x) { x_ = x; }

    /// x → (D, G) in the current frame.
    void unpack(const VectorXd& x, MatrixXcd& D, MatrixXcd& G) const {
        D.setZero(n_, n_);
        G.setZero(n_, n_);
        for (std::size_t k = 0; k < params_.size(); ++k) {
            const Param& p = params_[k];
            const Index o = off_[p.block], r = s_.blocks[p.block].size;
            (p.is_g ? G : D).block(o, o, r, r) += x(static_cast<Index>(k)) * p.C;
        }
    }
    /// (D, G) (block diagonal, Hermitian, in the structure) → x: the coefficients in the basis.
    VectorXd pack(const MatrixXcd& D, const MatrixXcd& G) const {
        VectorXd x(nparam());
        for (std::size_t k = 0; k < params_.size(); ++k) {
            const Param& p = params_[k];
            const Index o = off_[p.block], r = s_.blocks[p.block].size;
            const MatrixXcd& X = p.is_g ? G : D;
            // the basis is orthogonal in the trace inner product: the coefficient is ⟨C, X⟩/⟨C, C⟩
            x(static_cast<Index>(k)) = (p.C.adjoint() * X.block(o, o, r, r)).trace().real() / p.C.squaredNorm();
        }
        return x;
    }

    /// A = MᴴDM + j(GM − MᴴG) of the frame.
    MatrixXcd lmi_a(const MatrixXcd& D, const MatrixXcd& G) const {
        MatrixXcd A = M_.adjoint() * D * M_;
        if (G.size() && G.norm() > 0.0) A += kJ * (G * M_ - M_.adjoint() * G);
        return 0.5 * (A + A.adjoint());
    }

    /// λ_max of the pencil (A, D) at x (+inf if D is not positive definite).
    double lambda(const VectorXd& x) const {
        MatrixXcd D, G;
        unpack(x, D, G);
        const Eigen::LLT<MatrixXcd> ld(D);
        if (ld.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
        MatrixXcd H = lmi_a(D, G);
        ld.matrixL().solveInPlace(H);
        H = ld.matrixL().solve(H.adjoint()).eval();  // L⁻¹ A L⁻ᴴ (A Hermitian)
        H = 0.5 * (H + H.adjoint()).eval();
        if (!H.allFinite()) return std::numeric_limits<double>::infinity();
        return Eigen::SelfAdjointEigenSolver<MatrixXcd>(H, Eigen::EigenvaluesOnly).eigenvalues()(n_ - 1);
    }

    /// The barrier of {x : tD − A ≻ 0, D ≻ 0, Q_b ≻ 0 on every real block}:
    /// −log det S − log det D − Σ_b log det Q_b (+inf outside), Q_b = [[ρ D_b, G_b], [G_b, ρ D_b]]
    /// (Q_b ≻ 0 ⟺ ‖D_b^-½ G_b D_b^-½‖ < ρ: Young's scaled G is bounded, in every frame alike).
    double barrier(const VectorXd& x, double t) const {
        MatrixXcd D, G;
        unpack(x, D, G);
        const Eigen::LLT<MatrixXcd> ls(t * D - lmi_a(D, G)), ld(D);
        if (ls.info() != Eigen::Success || ld.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
        double v = 0.0;
        for (Index i = 0; i < n_; ++i) v -= 2.0 * (std::log(ls.matrixLLT()(i, i).real()) + std::log(ld.matrixLLT()(i, i).real()));
        for (std::size_t bi = 0; bi < s_.blocks.size(); ++bi) {
            if (!has_g_[bi]) continue;
            const Eigen::LLT<MatrixXcd> lq(g_bound(D, G, bi));
            if (lq.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
            for (Index i = 0; i < lq.matrixLLT().rows(); ++i) v -= 2.0 * std::log(lq.matrixLLT()(i, i).real());
        }
        return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
    }

    /// Gradient and Hessian of barrier() at (x, t). Returns false if x is not strictly feasible.
    bool newton_system(const VectorXd& x, double t, VectorXd& g, MatrixXd& H) const {
        // (the work matrices are members: they keep their size from call to call, so a call
        // allocates nothing once the first has run — on the 3×3 Fig. 9 problem the
        // allocations would otherwise cost more than the arithmetic)
        Work& w = work_;
        unpack(x, w.D, w.G);
        w.S.noalias() = t * w.D - lmi_a(w.D, w.G);
        w.ls.compute(w.S);
        if (w.ls.info() != Eigen::Success) return false;
        // Ũ = L_S⁻¹ U, U = [P_1, N_1, P_2, N_2, ...], Γ = ŨᴴŨ
        w.U.setZero(n_, 2 * n_);
        for (std::size_t bi = 0; bi < s_.blocks.size(); ++bi) {
            const Index o = off_[bi], r = s_.blocks[bi].size, c = uoff_[bi];
            w.U.block(o, c, r, r).setIdentity();
            w.U.middleCols(c + r, r) = M_.adjoint().middleCols(o, r);
        }
        w.ls.matrixL().solveInPlace(w.U);
        w.Gam.noalias() = w.U.adjoint() * w.U;
        const Index np = nparam();
        g.resize(np);
        H.resize(np, np);
        // K_k = [[tC, 0], [0, −C]] (D) or [[0, −jC], [jC, 0]] (G) is a sum of a few terms
        // α e_i e_jᴴ (two for a diagonal C, four otherwise), so
        //   g_k = −Re tr(K_k Γ_bb) = −Re Σ α Γ(j, i),
        //   H_kl = Re tr(K_k Γ_bc K_l Γ_cb) = Re Σ_(i,j,α)∈k Σ_(p,q,β)∈l α β Γ(j, p) Γ(q, i)
        // (indices into U's columns): at most 16 products per pair whatever the block size
        for (std::size_t k = 0; k < params_.size(); ++k) {
            std::vector<Term>& tk = w.terms[k];
            tk.clear();
            for (const Term& e : terms_[k]) tk.push_back({e.i, e.j, e.kind == 0 ? t * e.a : e.a, 0});
            cd gk = 0.0;
            for (const Term& e : tk) gk += e.a * w.Gam(e.j, e.i);
            g(static_cast<Index>(k)) = -gk.real();
        }
        for (std::size_t k = 0; k < params_.size(); ++k)
            for (std::size_t l = 0; l <= k; ++l) {
                double h = 0.0;
                for (const Term& e : w.terms[k])
                    for (const Term& f : w.terms[l]) h += (e.a * f.a * w.Gam(e.j, f.i) * w.Gam(f.j, e.i)).real();
                H(static_cast<Index>(k), static_cast<Index>(l)) = H(static_cast<Index>(l), static_cast<Index>(k)) = h;
            }
        // −log det D, block by block: the gradient −tr(D_b⁻¹C_k), the Hessian tr(D_b⁻¹C_k D_b⁻¹C_l);
        // −log det Q_b of every real block: dQ = [[ρC, 0], [0, ρC]] (D) or [[0, C], [C, 0]] (G)
        for (std::size_t bi = 0; bi < s_.blocks.size(); ++bi) {
            const Index o = off_[bi], r = s_.blocks[bi].size;
            w.ld.compute(w.D.block(o, o, r, r));
            if (w.ld.info() != Eigen::Success) return false;
            w.Dinv[bi] = w.ld.solve(MatrixXcd::Identity(r, r));
            if (has_g_[bi]) {
                w.lq.compute(g_bound(w.D, w.G, bi));
                if (w.lq.info() != Eigen::Success) return false;
                w.Qinv[bi] = w.lq.solve(MatrixXcd::Identity(2 * r, 2 * r));
            }
        }
        for (std::size_t k = 0; k < params_.size(); ++k) {
            const Param& p = params_[k];
            if (!p.is_g) {
                w.Zd[k].noalias() = w.Dinv[p.block] * p.C;
                g(static_cast<Index>(k)) -= w.Zd[k].trace().real();
            }
            if (has_g_[p.block]) {
                w.Zq[k].noalias() = w.Qinv[p.block] * dQ_[k];
                g(static_cast<Index>(k)) -= w.Zq[k].trace().real();
            }
            for (std::size_t l = 0; l <= k; ++l) {
                if (params_[l].block != p.block) continue;
                double h = 0.0;
                if (!p.is_g && !params_[l].is_g) h += (w.Zd[k].cwiseProduct(w.Zd[l].transpose())).sum().real();
                if (has_g_[p.block]) h += (w.Zq[k].cwiseProduct(w.Zq[l].transpose())).sum().real();
                H(static_cast<Index>(k), static_cast<Index>(l)) += h;
                if (l != k) H(static_cast<Index>(l), static_cast<Index>(k)) += h;
            }
        }
        return g.allFinite() && H.allFinite();
    }

    /// Moves the frame to the current D (D = I afterwards; the pencil's λ is unchanged).
    /// Returns false if D is not positive definite.
    bool reframe() {
        MatrixXcd D, G;
        unpack(x_, D, G);
        MatrixXcd L = MatrixXcd::Zero(n_, n_);
        for (std::size_t bi = 0; bi < s_.blocks.size(); ++bi) {
            const Index o = off_[bi], r = s_.blocks[bi].size;
            const Eigen::LLT<MatrixXcd> ld(D.block(o, o, r, r));
            if (ld.info() != Eigen::Success) return false;
            L.block(o, o, r, r) = ld.matrixL();
        }
        const MatrixXcd Li = L.triangularView<Eigen::Lower>().solve(MatrixXcd::Identity(n_, n_));
        const MatrixXcd Mn = L.adjoint() * M_ * Li.adjoint();
        MatrixXcd Gn = Li * G * Li.adjoint();
        Gn = 0.5 * (Gn + Gn.adjoint()).eval();
        if (!Mn.allFinite() || !Gn.allFinite()) return false;
        M_ = Mn;
        T_ = T_ * L;
        x_ = pack(MatrixXcd::Identity(n_, n_), Gn);
        return true;
    }

    /// The predictor of center_scalings: with Dk the last level's change of D (block
    /// diagonal, positive definite, in the frame before the last reframe), tries D = Dk^s in
    /// the current frame, s = 1, 2, 4, ... (G = D^½ G̃ D^½ keeps Young's scaled G̃ of the frame,
    /// then (D, G) scaled to tr D = n), and moves x to the best point while λ keeps falling.
    /// Returns the λ of the point moved to (lam if none is better).
    double extrapolate(const MatrixXcd& Dk, double lam) {
        MatrixXcd D0, G0;
        unpack(x_, D0, G0);
        std::vector<Eigen::SelfAdjointEigenSolver<MatrixXcd>> es;
        for (std::size_t bi = 0; bi < s_.blocks.size(); ++bi) {
            const Index o = off_[bi], r = s_.blocks[bi].size;
            es.emplace_back(Dk.block(o, o, r, r));
            if (es.back().info() != Eigen::Success || !(es.back().eigenvalues()(0) > 0.0)) return lam;
        }
        double best = lam;
        VectorXd xb;
        for (double sp = 1.0; sp <= 64.0; sp *= 2.0) {
            MatrixXcd D = MatrixXcd::Zero(n_, n_), Dh = MatrixXcd::Zero(n_, n_);
            for (std::size_t bi = 0; bi < s_.blocks.size(); ++bi) {
                const Index o = off_[bi], r = s_.blocks[bi].size;
                const VectorXd& ev = es[bi].eigenvalues();
                const MatrixXcd& V = es[bi].eigenvectors();
                D.block(o, o, r, r) = V * ev.array().pow(sp).matrix().asDiagonal() * V.adjoint();
                Dh.block(o, o, r, r) = V * ev.array().pow(0.5 * sp).matrix().asDiagonal() * V.adjoint();
            }
            const double c = static_cast<double>(n_) / D.trace().real();
            if (!std::isfinite(c) || !(c > 0.0)) break;
            const VectorXd xs = pack(c * D, c * (Dh * G0 * Dh));
            const double ls = lambda(xs);
            if (!(ls < best)) break;
            best = ls;
            xb = xs;
        }
        if (xb.size()) x_ = xb;
        return best;
    }

    /// Starts from (D, G) given in the current frame (M0's before any reframe) (D positive definite in the structure).
    bool start_from(const MatrixXcd& D, const MatrixXcd& G) {
        x_ = pack(D, G);
        return reframe();
    }

    /// Q_b ≻ 0 on every real block at x (the bound on Young's scaled G, see kGBound).
    bool g_feasible(const VectorXd& x) const {
        MatrixXcd D, G;
        unpack(x, D, G);
        for (std::size_t bi = 0; bi < s_.blocks.size(); ++bi)
            if (has_g_[bi] && Eigen::LLT<MatrixXcd>(g_bound(D, G, bi)).info() != Eigen::Success) return false;
        return true;
    }

    /// (D_total, G_total) of x in M0's frame.
    void scalings(const VectorXd& x, MatrixXcd& D, MatrixXcd& G) const {
        MatrixXcd Dc, Gc;
        unpack(x, Dc, Gc);
        D = T_ * Dc * T_.adjoint();
        G = T_ * Gc * T_.adjoint();
    }

    /// The linear constraint of the normalization tr D = n: its coefficients.
    const VectorXd& trace_coefficients() const { return trace_; }

private:
    /// Young's scaled G (D^-½ G D^-½ of a real block) is bounded by ρ: where the set
    /// {λ < t} holds a ray of growing G (the bound still decreasing or flat along it; μ = 0
    /// problems, real blocks whose G may grow without limit) its centre would run out along the
    /// ray, losing digits in MᴴDM + j(GM − MᴴG). ρ is far above the G that matters at σ̄(M̃) ~ 1
    /// (the limit G → ∞ of a block is reached to ~1/ρ² relative).
    static constexpr double kGBound = 1e3;
    MatrixXcd g_bound(const MatrixXcd& D, const MatrixXcd& G, std::size_t bi) const {
        const Index o = off_[bi], r = s_.blocks[bi].size;
        MatrixXcd Q(2 * r, 2 * r);
        Q.topLeftCorner(r, r) = kGBound * D.block(o, o, r, r);
        Q.bottomRightCorner(r, r) = kGBound * D.block(o, o, r, r);
        Q.topRightCorner(r, r) = G.block(o, o, r, r);
        Q.bottomLeftCorner(r, r) = G.block(o, o, r, r);
        return Q;
    }

    const BlockStructure& s_;
    Index n_;
    std::vector<Index> off_;
    std::vector<Param> params_;
    VectorXd trace_;
    std::vector<Index> uoff_;     // block → its first column in U
    std::vector<bool> has_g_;     // block → real (carries G and Q_b)
    std::vector<MatrixXcd> dQ_;   // parameter → its term in Q_b
    struct Term {
        Index i, j;  // columns of U
        cd a;
        int kind;    // 0: a is multiplied by t
    };
    std::vector<std::vector<Term>> terms_;  // parameter → the terms of its K_k
    struct Work {
        MatrixXcd D, G, S, U, Gam;
        Eigen::LLT<MatrixXcd> ls, ld, lq;
        std::vector<MatrixXcd> Zd, Zq, Dinv, Qinv;
        std::vector<std::vector<Term>> terms;
    };
    mutable Work work_;
    MatrixXcd M_;  // the frame's matrix
    MatrixXcd T_;  // accumulated frame change
    VectorXd x_;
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
MatrixXcd osborne_start(const MatrixXcd& M, const BlockStructure& s) {
    const auto off = offsets(s);
    // groups: each element of a scalar block, each full block as one group
    std::vector<std::pair<Index, Index>> grp;  // (offset, size)
    for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
        const Block& b = s.blocks[bi];
        if (is_scalar_type(b.type))
            for (Index a = 0; a < b.size; ++a) grp.push_back({off[bi] + a, 1});
        else
            grp.push_back({off[bi], b.size});
    }
    const Index ng = static_cast<Index>(grp.size());
    MatrixXd m2(ng, ng);
    for (Index i = 0; i < ng; ++i)
        for (Index j = 0; j < ng; ++j) {
            const auto& gi = grp[static_cast<std::size_t>(i)];
            const auto& gj = grp[static_cast<std::size_t>(j)];
            m2(i, j) = M.block(gi.first, gj.first, gi.second, gj.second).squaredNorm();
        }
    VectorXd d2 = VectorXd::Ones(ng);  // d_i²
    for (int sweep = 0; sweep < 40; ++sweep) {
        for (Index i = 0; i < ng; ++i) {
            double al = 0.0, be = 0.0;
            for (Index j = 0; j < ng; ++j) {
                if (j == i) continue;
                al += m2(i, j) / d2(j);
                be += m2(j, i) * d2(j);
            }
            if (al > 1e-300 && be > 1e-300) d2(i) = std::clamp(std::sqrt(be / al), 1e-150, 1e150);
        }
        d2 /= d2(0);
    }
    MatrixXcd D = MatrixXcd::Zero(s.dim(), s.dim());
    for (Index g = 0; g < ng; ++g) {
        const auto& gg = grp[static_cast<std::size_t>(g)];
        for (Index a = 0; a < gg.second; ++a) D(gg.first + a, gg.first + a) = d2(g);
    }
    return D;
}

/// The method of centers (Boyd and El Ghaoui 1993) for the generalized eigenvalue problem
/// λ* = min λ_max(MᴴDM + j(GM − MᴴG), D) over the scalings: with t above the current λ, x
/// moves to the analytic centre of {x : tD − A(x) ≻ 0, D ≻ 0} (damped Newton on the barrier,
/// tr D = n fixed), and t moves to λ(x) + θ (t − λ(x)). The barrier is self-concordant, so the
/// centring needs a few Newton steps per level; λ − λ* contracts geometrically (about 20
/// levels from the Osborne start to 1e-9 relative on random 4×4..10×10 mixed problems).
/// Returns the smallest λ met; (D, G) its scalings in the frame of P's matrix.
double center_scalings(CenterProblem& P, const MatrixXcd& M, const BlockStructure& s, const MuOptions& o, double stop_lam,
                       int& iters, MatrixXcd& D, MatrixXcd& G) {
    // the bound cannot go below 0: once λ ≤ 0 the search stops (otherwise G grows on problems
    // with μ = 0, e.g. an imaginary scalar with a real block)
    stop_lam = std::max(stop_lam, 0.0);
    constexpr double kTheta = 0.25;  // t's step towards λ(x): the new level keeps x strictly inside
    constexpr double kTol = 1e-9;   // relative gap t − λ at which λ is final (β to ~5e-10)
    // λ of the iterate steers the method; the best point is judged by its certificate (λ of
    // the pencil in D's own coordinates plus its rounding allowance, certificate_beta2), so the
    // search cannot end on a point that only looks better in rounding (G very large)
    double lam = P.lambda(P.x());
    if (!std::isfinite(lam)) return lam;
    P.scalings(P.x(), D, G);
    double best = certificate_beta2(M, s, D, G);
    double t = lam + std::max(1e-2 * std::abs(lam), 1e-14);
    const Index np = P.nparam();
    VectorXd g(np), rhs(np + 1), x = P.x(), xn(np);
    MatrixXd H(np, np), K(np + 1, np + 1);
    const VectorXd& a = P.trace_coefficients();
    for (int outer = 0; outer < o.max_scaling_iterations && best > stop_lam; ++outer) {
        x = P.x();
        double f0 = std::numeric_limits<double>::infinity();  // the barrier at x (t is new)
        for (int it = 0; it < 50; ++it) {
            ++iters;
            if (!P.newton_system(x, t, g, H)) break;
            // Newton step on the barrier with tr D fixed: [H a; aᵀ 0] [dx; ν] = [−g; 0]
            K.setZero();
            K.topLeftCorner(np, np) = H;
            K.topRightCorner(np, 1) = a;
            K.bottomLeftCorner(1, np) = a.transpose();
            rhs.head(np) = -g;
            rhs(np) = 0.0;
            const VectorXd dx = K.partialPivLu().solve(rhs).head(np);
            const double dec = -g.dot(dx);  // the Newton decrement squared
            if (!(dec > 1e-14) || !dx.allFinite()) break;
            // the damped step 1/(1 + δ) of a self-concordant barrier, then backtracking (Armijo)
            double st = dec > 0.25 ? 1.0 / (1.0 + std::sqrt(dec)) : 1.0;
            if (!std::isfinite(f0)) f0 = P.barrier(x, t);
            bool ok = false;
            double f1 = f0;
            for (int ls = 0; ls < 40; ++ls) {
                xn = x + st * dx;
                f1 = P.barrier(xn, t);
                if (f1 <= f0 - 1e-4 * st * dec) {
                    ok = true;
                    break;
                }
                st *= 0.5;
            }
            if (!ok) break;
            x = xn;
            f0 = f1;
            if (dec < 0.2) break;  // near the centre: enough to move t
        }
        const double l = P.lambda(x);
        if (!(l < t)) break;  // no strictly feasible progress
        P.set_x(x);
        {
            MatrixXcd Dk, Gk;
            P.scalings(x, Dk, Gk);
            const double ck = certificate_beta2(M, s, Dk, Gk);
            if (ck < best) {
                best = ck;
                D = Dk;
                G = Gk;
            }
        }
        if (t - l <= kTol * std::max(std::abs(l), 1e-14)) break;
        t = l + kTheta * (t - l);
        MatrixXcd Dk, Gk;
        P.unpack(x, Dk, Gk);  // this level's change of D, in the frame it started from
        if (!P.reframe()) break;
        // predictor: where the optimum lies at a very ill-conditioned D (μ far below σ̄(M), a
        // block whose d tends to 0), the centres walk there by a bounded factor per level; so
        // the level's change of D is repeated (Dk^s in the new frame, s = 1, 2, 4, ..., Young's
        // scaled G kept) while λ falls, and the next centring starts from the best such point
        const double lp = P.extrapolate(Dk, l);
        if (lp < l) t = lp + (t - l);
    }
    return best;
}

MuUpperBound upper_impl_general(const MatrixXcd& M, const BlockStructure& s, bool use_g, const MuOptions& o,
                                const MuUpperBound* warm, double lower_known) {
    const Index n = s.dim();
    MuUpperBound r;
    const double smax = Eigen::JacobiSVD<MatrixXcd>(M).singularValues()(0);
    if (smax == 0.0) {
        r.D = MatrixXcd::Identity(n, n);
        r.G = MatrixXcd::Zero(n, n);
        return r;
    }
    // normalize by σ̄ of the Osborne-balanced matrix D0^½ M D0^-½ (D0 is diagonal; not σ̄(M),
    // which can exceed μ by cond(D) on a badly scaled M): λ is then O(1) at the start whatever
    // the scaling of M
    const MatrixXcd D0 = osborne_start(M / smax, s);
    double sc = smax;
    {
        const VectorXd dh = D0.diagonal().real().cwiseSqrt();
        const double sb = Eigen::JacobiSVD<MatrixXcd>(dh.asDiagonal() * M * dh.cwiseInverse().asDiagonal()).singularValues()(0);
        if (std::isfinite(sb) && sb > 0.0) sc = sb;
    }
    const MatrixXcd Mn = M / sc;
    CenterProblem P(Mn, s, use_g);
    MatrixXcd Ds = D0, Gs = MatrixXcd::Zero(n, n);
    if (warm && warm->D.rows() == n) {
        const MatrixXcd Gw = (use_g && warm->G.rows() == n) ? MatrixXcd(warm->G / sc) : MatrixXcd::Zero(n, n);
        // a warm certificate is used if it is a valid start in this structure and starts lower
        const VectorXd xw = P.pack(warm->D, Gw);
        const double lw = P.lambda(xw), l0 = P.lambda(P.pack(D0, Gs));
        if (std::isfinite(lw) && lw < l0 && P.g_feasible(xw)) {
            Ds = warm->D;
            Gs = Gw;
        }
    }
    if (!P.start_from(Ds, Gs) && !P.start_from(D0, MatrixXcd::Zero(n, n)))
        throw NumericalFailure("mu upper bound: no positive definite starting scaling");
    const double lk = lower_known / sc;
    const double stop = lower_known > 0.0 ? lk * lk * (1.0 + o.gap_tol) * (1.0 + o.gap_tol) : -1e300;
    int iters = 0;
    MatrixXcd Db, Gb;
    const double lam = center_scalings(P, Mn, s, o, stop, iters, Db, Gb);
    if (!std::isfinite(lam)) throw NumericalFailure("mu upper bound: the starting scalings give no finite bound");
    auto certificate = [&](const MatrixXcd& D, const MatrixXcd& G) {
        // (D, G) and c (D, G) certify the same β: normalize so that max diag D = 1
        const double dmax = D.diagonal().real().maxCoeff();
        r.D = D / dmax;
        r.G = sc * G / dmax;
        r.D = 0.5 * (r.D + r.D.adjoint()).eval();
        r.G = 0.5 * (r.G + r.G.adjoint()).eval();
        // the bound is the independent evaluation of the returned certificate (the same
        // routine as mu_upper_from_certificate), not the optimizer's value
        return certificate_beta2(M, s, r.D, r.G);
    };
    double b2 = certificate(Db, Gb);
    // a D that the evaluation cannot factor (numerically singular): the start certificate
    if (!std::isfinite(b2)) b2 = certificate(D0, MatrixXcd::Zero(n, n));
    if (!std::isfinite(b2)) throw NumericalFailure("mu upper bound: the scalings found do not give a finite certificate");
    r.bound = std::sqrt(std::max(b2, 0.0));
    {
        // the guard: the returned certificate is verified by the independent route of
        // mu_upper_certificate_check (at the bound, or for a bound 0 at 1e-12 σ̄(M) — the bound 0 is
        // then verified to that absolute resolution); a certificate that does not verify is
        // refused, never returned
        const double beta = std::max(r.bound, 1e-12 * smax);
        const double v = mu_upper_certificate_check(M, s, r.D, r.G, beta);
        if (!(v <= 1.0))
            throw NumericalFailure("mu upper bound: the certificate of the bound " + std::to_string(r.bound) +
                                   " does not verify by the independent sigma-max test (excess " + std::to_string(v) +
                                   " allowances); refused");
    }
    r.lmi_max_eig = sc * sc * std::min(lam, 0.0);
    r.iterations = iters;
    return r;
}

}  // namespace

MuUpperBound mu_detail::upper_impl(const MatrixXcd& M, const BlockStructure& s, bool use_g, const MuOptions& o,
                        const MuUpperBound* warm, double lower_known) {
    return upper_impl_general(M, s, use_g, o, warm, lower_known);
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
