#include "synthesis/loop_shaping.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "analysis/hinf_norm.hpp"
#include "core/numeric.hpp"
#include "linalg/dense.hpp"
#include "lti/interconnect.hpp"

namespace dobshape {

namespace {

using cd = std::complex<double>;

/// s = re, or s = re +- im j; a value at rounding level of 1 prints as 0.
std::string fmt_s(cd l) {
    auto f = [](double v) {
        char b[40];
        std::snprintf(b, sizeof b, "%.6g", std::abs(v) < 1e-12 ? 0.0 : v);
        return std::string(b);
    };
    if (std::abs(l.imag()) < 1e-12 * std::max(1.0, std::abs(l))) return "s = " + f(l.real());
    return "s = " + f(l.real()) + " +- " + f(std::abs(l.imag())) + "j";
}

/// Checks that a weight is continuous, square, minimum phase (finite zeros in the open left
/// half-plane) and minimal. Its poles are not restricted: integral action (a pole at s = 0) and
/// other poles on or right of the imaginary axis are allowed, because the method needs only
/// W2 G W1 stabilizable and detectable (check_shaped_plant()); K = W1 K_inf W2 then carries the
/// weights' poles and the loop of G and K has exactly the states of the loop of G_s and K_inf.
/// A strictly proper weight is allowed (W_x1 of Eq. 13 is one).
void check_weight(const StateSpace& W, const char* name) {
    const std::string n = name;
    if (!W.is_continuous()) throw InvalidArgument("ncfsyn: weight " + n + " must be continuous-time");
    if (W.nu() != W.ny()) throw InvalidArgument("ncfsyn: weight " + n + " must be square");
    const VectorXcd z = transmission_zeros(W);
    for (Index i = 0; i < z.size(); ++i)
        if (!(z[i].real() < 0.0))
            throw InvalidArgument("ncfsyn: weight " + n + " is not minimum phase: a zero at " + fmt_s(z[i]) +
                                  " (the method needs the weights' finite zeros in the open left half-plane; "
                                  "its poles may lie anywhere, e.g. an integrator)");
    const MinrealResult m = minreal(W);
    if (m.sys.nx() != W.nx())
        throw InvalidArgument("ncfsyn: weight " + n + " is not minimal (" +
                              std::to_string(W.nx() - m.sys.nx()) + " uncontrollable/unobservable state(s))");
}

/// The controller of the descriptor form (E, A_cp, B_cp, C_cp, D_cp) of Eq. (14) when E has k
/// near-singular directions, of which the k_drop smallest are treated as exactly singular.
/// std::nullopt when the slow/fast split has no gap (the caller falls back). See the comment.
std::optional<StateSpace> descriptor_controller(const MatrixXd& E, const MatrixXd& Acp, const MatrixXd& Bcp,
                                                const MatrixXd& Ccp, const MatrixXd& Dcp, Index k, Index k_drop,
                                                McFarlaneGloverInfo* info) {
    // Near-singular or singular E (γ within ~1e-4 of γ_min, or equal). With E = U Σ Vᵀ and
    // x = V ξ, the rows Uᵀ(·) of the descriptor form read
    //   Σ₁ ξ̇₁ = A₁₁ ξ₁ + A₁₂ ξ₂ + B₁ y,   Σ₂ ξ̇₂ = A₂₁ ξ₁ + A₂₂ ξ₂ + B₂ y,   u = C₁ξ₁ + C₂ξ₂ + D y,
    // Σ₂ holding the k smallest σ_i (k = the eigenvalues of E ≤ 1e-4·γ² in magnitude). Why not Eq. (14) there: E⁻¹ puts entries ~1/σ_min into every
    // row of A_K, and the rounding of those (eps/σ_min relative to the slow dynamics) spoils the
    // slow modes (measured on SB10ID's plant: 3e-7 relative response error at γ = (1 + 1e-8)γ_min,
    // and a certified norm above γ). Instead the slow and fast parts are decoupled exactly
    // (Chang's transformation of a singularly perturbed system): η = ξ₂ + L ξ₁ and
    // ξ₁ = ζ + N Σ₂ η with
    //   L = A₂₂⁻¹(A₂₁ + Σ₂ L Σ₁⁻¹(A₁₁ − A₁₂ L)),   N = Σ₁⁻¹(A₁₂ + A_s N Σ₂) A_f⁻¹,
    //   A_s = A₁₁ − A₁₂ L,  A_f = A₂₂ + Σ₂ L Σ₁⁻¹ A₁₂,  B_f = B₂ + Σ₂ L Σ₁⁻¹ B₁,
    // (fixed-point iterations contracting by ~‖Σ₂‖·‖Σ₁⁻¹‖·‖A₂₂⁻¹‖·‖A‖, small when the gap
    // σ_r/σ_{r+1} is large), giving two uncoupled parts:
    //   slow  Σ₁ ζ̇ = A_s ζ + (B₁ − Σ₁ N B_f) y,   fast  Σ₂ η̇ = A_f η + B_f y,
    //   u = (C₁ − C₂L) ζ + ((C₁ − C₂L) N Σ₂ + C₂) η + D y.
    // The fast directions of E whose eigenvalues are ≤ 1e-10·γ² (the k_drop smallest σ; at
    // γ = γ_min they are 0 up to rounding: the optimal controller) are eliminated as algebraic
    // states (Σ = 0 there: SLICOT SB10JD's treatment); what that neglects is a pole beyond
    // dropped_pole_bound. The other fast directions stay, as a block of their own.
    // Both parts are scaled as SB10JD does (state Σ^{1/2}ξ), and returned as one block-diagonal
    // model. Exact for the kept parts: D + C(sI − A)⁻¹B = D_cp + C_cp(sE − A_cp)⁻¹B_cp.
    const Index n = E.rows(), r = n - k;
    const double eps = std::numeric_limits<double>::epsilon();
    // A₂₂ (and A_f) singular to √eps relative to ‖A_cp‖ (SLICOT SB10JD's tolerance): an
    // infinite eigenvalue of index > 1, the controller would be improper.
    const double tau_imp = std::sqrt(eps);
    const dense::JacobiSVD<MatrixXd> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const VectorXd sv = svd.singularValues();
    // The split must be a clear one: the slow σ at least 1e3 above the fast ones (else the
    // fixed-point iterations below cannot contract).
    if (r > 0 && !(sv(r - 1) > 1e3 * sv(r))) return std::nullopt;
    // (Dropping by σ ≤ 1e-10‖E‖ as well was tried and is wrong: on the paper's x-axis G_s, at
    // factor 1 + 1e-6, σ = 4e-13‖E‖ belongs to a pole at moderate frequency, 3e-2 off.)
    const Index kept_fast = k - k_drop;
    const MatrixXd& U = svd.matrixU();
    const MatrixXd& V = svd.matrixV();
    const MatrixXd At = U.transpose() * Acp * V;
    const MatrixXd Bt = U.transpose() * Bcp;
    const MatrixXd Ct = Ccp * V;
    const double acp_norm = std::max(At.norm(), std::numeric_limits<double>::min());
    const MatrixXd A11 = At.topLeftCorner(r, r), A12 = At.topRightCorner(r, k), A21 = At.bottomLeftCorner(k, r),
                   A22 = At.bottomRightCorner(k, k);
    const MatrixXd B1 = Bt.topRows(r), B2 = Bt.bottomRows(k), C1 = Ct.leftCols(r), C2 = Ct.rightCols(k);
    const VectorXd S1 = sv.head(r), S2 = sv.tail(k);
    const VectorXd S1i = S1.cwiseInverse();
    const dense::FullPivLU<MatrixXd> lu22(A22);
    // A₂₂ singular to √eps relative to ‖A_cp‖: an impulsive part (or a small-σ direction that
    // is not a fast mode); no split, the caller falls back or refuses. Whether the split is a
    // separation of time scales shows in the iterations below, which must contract.
    if (!(dense::JacobiSVD<MatrixXd>(A22).singularValues()(k - 1) > tau_imp * acp_norm)) return std::nullopt;
    // Fixed-point iterations; converged when the update is at rounding level (8 eps), 60 steps
    // at most (a contraction of 0.5 gets there in ~55). No convergence: the gap is too small
    // for the decoupling, report it.
    auto iterate = [&](auto step, MatrixXd X0) -> std::optional<MatrixXd> {
        double d_prev = std::numeric_limits<double>::infinity();
        for (int it = 0; it < 60; ++it) {
            MatrixXd X1 = step(X0);
            if (!X1.allFinite()) return std::nullopt;
            const double d = (X1 - X0).norm(), sc = std::max(X1.norm(), std::numeric_limits<double>::min());
            X0 = std::move(X1);
            if (d <= 8.0 * eps * sc) return X0;
            if (it > 0 && !(d < 0.9 * d_prev)) return std::nullopt;  // not contracting
            d_prev = d;
        }
        return std::nullopt;  // no contraction: no usable gap
    };
    const std::optional<MatrixXd> Lo = iterate(
        [&](const MatrixXd& Lj) {
            return MatrixXd(lu22.solve(A21 + S2.asDiagonal() * Lj * S1i.asDiagonal() * (A11 - A12 * Lj)));
        },
        MatrixXd(lu22.solve(A21)));
    if (!Lo) return std::nullopt;
    const MatrixXd& L = *Lo;
    const MatrixXd As = A11 - A12 * L;
    const MatrixXd Af = A22 + S2.asDiagonal() * L * S1i.asDiagonal() * A12;
    const MatrixXd Bf = B2 + S2.asDiagonal() * L * S1i.asDiagonal() * B1;
    const dense::FullPivLU<MatrixXd> luft(Af.transpose());  // N A_f = R  ⇔  A_fᵀ Nᵀ = Rᵀ
    if (!(dense::JacobiSVD<MatrixXd>(Af).singularValues()(k - 1) > tau_imp * acp_norm)) return std::nullopt;
    const std::optional<MatrixXd> No = iterate(
        [&](const MatrixXd& Nj) {
            const MatrixXd rhs = S1i.asDiagonal() * (A12 + As * Nj * S2.asDiagonal());  // N A_f = rhs
            return MatrixXd(luft.solve(rhs.transpose()).transpose());
        },
        MatrixXd(luft.solve((S1i.asDiagonal() * A12).transpose()).transpose()));
    if (!No) return std::nullopt;
    const MatrixXd& Nm = *No;
    const MatrixXd Cs = C1 - C2 * L;
    const MatrixXd Bs = B1 - S1.asDiagonal() * Nm * Bf;
    const MatrixXd Cf = Cs * Nm * S2.asDiagonal() + C2;
    // Fast part: eliminate its σ ≤ √eps‖E‖ (the last k_drop) as algebraic states.
    const Index q = kept_fast;
    MatrixXd Dh = Dcp;
    MatrixXd Afk = Af.topLeftCorner(q, q), Bfk = Bf.topRows(q), Cfk = Cf.leftCols(q);
    if (k_drop > 0) {
        const MatrixXd Att = Af.bottomRightCorner(k_drop, k_drop);
        const dense::FullPivLU<MatrixXd> lut(Att);
        if (!(dense::JacobiSVD<MatrixXd>(Att).singularValues()(k_drop - 1) > tau_imp * acp_norm)) return std::nullopt;
        const MatrixXd Atm = Af.bottomLeftCorner(k_drop, q), Amt = Af.topRightCorner(q, k_drop);
        const MatrixXd Bt2 = Bf.bottomRows(k_drop), Ct2 = Cf.rightCols(k_drop);
        const MatrixXd Xa = lut.solve(Atm), Xb = lut.solve(Bt2);  // η_t = −A_tt⁻¹(A_tm η_m + B_t y)
        // Lower bound on the dropped poles (the pencil s Σ_t − A_tt is singular only for
        // |s| ≥ σ_min(A_tt)/σ_max(Σ_t)).
        if (info) {
            const double st = S2(q);
            info->dropped_pole_bound = st > 0.0 ? dense::JacobiSVD<MatrixXd>(Att).singularValues()(k_drop - 1) / st
                                                : std::numeric_limits<double>::infinity();
        }
        Afk -= Amt * Xa;
        Bfk -= Amt * Xb;
        Cfk -= Ct2 * Xa;
        Dh -= Ct2 * Xb;
    }
    const VectorXd s1h = S1.cwiseSqrt().cwiseInverse(), s2h = S2.head(q).cwiseSqrt().cwiseInverse();
    const Index nk = r + q;
    MatrixXd Ak = MatrixXd::Zero(nk, nk), Bk(nk, Bcp.cols()), Ck(Ccp.rows(), nk);
    Ak.topLeftCorner(r, r) = s1h.asDiagonal() * As * s1h.asDiagonal();
    Ak.bottomRightCorner(q, q) = s2h.asDiagonal() * Afk * s2h.asDiagonal();
    Bk.topRows(r) = s1h.asDiagonal() * Bs;
    Bk.bottomRows(q) = s2h.asDiagonal() * Bfk;
    Ck.leftCols(r) = Cs * s1h.asDiagonal();
    Ck.rightCols(q) = Cfk * s2h.asDiagonal();
    if (!Ak.allFinite() || !Bk.allFinite() || !Ck.allFinite() || !Dh.allFinite()) return std::nullopt;
    // Independent check of the result: its response against the descriptor form evaluated
    // directly, D_cp + C_cp (sE − A_cp)⁻¹ B_cp (no inverse of E), at s = jω for ω = 0.1, 1, 10
    // times the pencil's rate ‖A_cp‖/‖E‖. Allowed: 1e-6 relative (far above the conversion's
    // rounding, ~1e-12 measured, far below a wrong decoupling) plus ω/dropped_pole_bound
    // where states were eliminated. A mismatch: no result from this route.
    {
        const double w0 = acp_norm / std::max(sv(0), std::numeric_limits<double>::min());
        const double pole_bound = info ? info->dropped_pole_bound : std::numeric_limits<double>::infinity();
        for (double f : {0.1, 1.0, 10.0}) {
            const cd sj(0.0, f * w0);
            const MatrixXcd Kd = Dcp.cast<cd>() + Ccp.cast<cd>() * dense::PartialPivLU<MatrixXcd>(sj * E.cast<cd>() - Acp.cast<cd>()).solve(Bcp.cast<cd>());
            const MatrixXcd Kr = Dh.cast<cd>() + Ck.cast<cd>() * dense::PartialPivLU<MatrixXcd>(sj * MatrixXcd::Identity(nk, nk) - Ak.cast<cd>()).solve(Bk.cast<cd>());
            const double allow = 1e-6 + (k_drop > 0 ? f * w0 / pole_bound : 0.0);
            if (!Kd.allFinite() || !Kr.allFinite() || !((Kr - Kd).norm() <= allow * Kd.norm())) return std::nullopt;
        }
    }
    // Positive feedback u = K∞ y, as Eq. (14).
    return StateSpace(Ak, Bk, Ck, Dh);
}

using numeric::kEps;  // machine epsilon (core/numeric.hpp)

/// Re λ ≥ −100√eps |λ|: on or right of the imaginary axis to the relative accuracy of λ itself
/// (a hidden mode merely near 0, e.g. −3e-8 in a stiff realization, is not called unstable).
bool clearly_closed_rhp(cd l) { return l.real() >= -100.0 * std::sqrt(kEps) * std::abs(l); }

/// The poles of a weight on or right of the imaginary axis: Re p ≥ −1e3 n eps max(1, ‖A‖), the
/// rounding level of a weight's own small realization (an integrator computed as ±1e-16 is one).
std::vector<cd> axis_or_rhp_poles(const StateSpace& W) {
    std::vector<cd> out;
    const VectorXcd p = W.poles();
    const double tol = 1e3 * static_cast<double>(std::max<Index>(W.nx(), 1)) * kEps * std::max(1.0, W.A.norm());
    for (Index i = 0; i < p.size(); ++i)
        if (p[i].real() >= -tol) out.push_back(std::abs(p[i]) <= tol ? cd(0.0, 0.0) : p[i]);
    return out;
}

/// 1e-6 (1 + |b|): how close a computed eigenvalue of a hidden block (an exactly cancelled
/// integrator: ~1e-16; a cancelled Jordan pair: ~1e-8) or a computed zero is to the pole it
/// belongs to.
bool near(cd a, cd b) { return std::abs(a - b) <= 1e-6 * (1.0 + std::abs(b)); }

/// PBH on the balanced realization: σ_min([A − λI; C]) / ‖[A; C]‖ (observability, obs = true) or
/// σ_min([A − λI, B]) / ‖[A B]‖ (controllability).
double pbh(const StateSpace& G, cd l, bool obs) {
    const StateSpace b = balance(G);
    const Index n = b.nx();
    const MatrixXcd Al = b.A.cast<cd>() - l * MatrixXcd::Identity(n, n);
    MatrixXcd M = obs ? MatrixXcd(n + b.ny(), n) : MatrixXcd(n, n + b.nu());
    if (obs) M << Al, b.C.cast<cd>();
    else M << Al, b.B.cast<cd>();
    const double scale = obs ? std::sqrt(b.A.squaredNorm() + b.C.squaredNorm()) : std::sqrt(b.A.squaredNorm() + b.B.squaredNorm());
    const VectorXd sv = dense::JacobiSVD<MatrixXcd>(M).singularValues();
    return sv(sv.size() - 1) / std::max(scale, 1e-300);
}

/// The rank tolerance of a PBH decision: 1e3 n eps, minreal()'s.
double pbh_tol(const StateSpace& G) { return 1e3 * static_cast<double>(std::max<Index>(G.nx(), 1)) * kEps; }

/// A transmission zero of the (square) plant near λ, if any.
std::optional<cd> plant_zero_near(const StateSpace& G, cd l) {
    if (G.nu() != G.ny()) return std::nullopt;
    const VectorXcd z = transmission_zeros(G);
    std::optional<cd> best;
    for (Index i = 0; i < z.size(); ++i)
        if (near(z[i], l) && (!best || std::abs(z[i] - l) < std::abs(*best - l))) best = z[i];
    return best;
}

/// The hidden modes of Gs that are not the plant's own hidden modes (each plant mode accounts
/// for one Gs mode near it). A plant "hidden mode" that is not an eigenvalue of the plant is an
/// artefact of a staircase split at rounding level (stiff realizations) and accounts for none.
std::vector<cd> new_hidden_modes(const VectorXcd& gs_modes, const VectorXcd& plant_modes, const VectorXcd& plant_eig) {
    std::vector<cd> out(gs_modes.data(), gs_modes.data() + gs_modes.size());
    for (Index i = 0; i < plant_modes.size(); ++i) {
        bool eigenvalue = false;
        for (Index k = 0; k < plant_eig.size(); ++k) eigenvalue = eigenvalue || near(plant_eig[k], plant_modes[i]);
        if (!eigenvalue) continue;
        for (std::size_t k = 0; k < out.size(); ++k)
            if (near(out[k], plant_modes[i])) {
                out.erase(out.begin() + static_cast<std::ptrdiff_t>(k));
                break;
            }
    }
    return out;
}

/// The method needs G_s = W2 G W1 stabilizable and detectable (the Riccati equations of Eq. (6)
/// have stabilizing solutions iff it is). With minimal, minimum-phase weights G_s can fail only
/// in two ways: the plant's own realization has a hidden mode on or right of the axis, or a pole
/// of a weight on or right of the axis is cancelled by a plant zero (a pole of W1 by a zero of
/// the plant that follows it: unobservable in G_s, not detectable; a pole of W2 by a zero of the
/// plant before it: uncontrollable, not stabilizable). Both are checked before the Riccati
/// solves, so that the refusal names the cause, and each only when three routes agree, so that a
/// stiff realization is not refused by a rounding-level rank decision: the staircase of
/// minreal() finds the hidden mode (uncontrollable_modes / unobservable_modes), the PBH test at
/// the pole (σ_min at rounding level, 1e3 n eps) confirms it, and the mode is an eigenvalue of
/// the plant (its own hidden mode, clearly on or right of the axis) or a transmission zero of a
/// square plant sits at the weight's pole. Anything else, including near-cancellations, is left
/// to the Riccati solver, which refuses with its own reason (PBH, imaginary-axis eigenvalues,
/// or an unverifiable solution).
void check_shaped_plant(const StateSpace& G, const StateSpace& W1, const StateSpace& W2, const StateSpace& Gs) {
    const VectorXcd pu = uncontrollable_modes(G), po = unobservable_modes(G);
    const VectorXcd eig = G.poles();
    auto is_eigenvalue = [&](cd l) {
        for (Index i = 0; i < eig.size(); ++i)
            if (near(eig[i], l)) return true;
        return false;
    };
    for (bool obs : {false, true}) {
        const VectorXcd& hidden = obs ? po : pu;
        for (Index i = 0; i < hidden.size(); ++i)
            if (clearly_closed_rhp(hidden[i]) && is_eigenvalue(hidden[i]) && pbh(G, hidden[i], obs) <= pbh_tol(G))
                throw NumericalFailure(std::string("ncfsyn: the plant is not ") + (obs ? "detectable" : "stabilizable") +
                                       ": its mode at " + fmt_s(hidden[i]) +
                                       (obs ? " is not seen by the output" : " is not reached by the input") +
                                       " (PBH), so no controller stabilizes it");
    }
    for (bool obs : {true, false}) {
        // obs: poles of W1 that the output does not see; else poles of W2 the input does not reach
        const StateSpace& W = obs ? W1 : W2;
        const std::vector<cd> candidates = axis_or_rhp_poles(W);
        if (candidates.empty()) continue;
        const std::vector<cd> hidden = new_hidden_modes(obs ? unobservable_modes(Gs) : uncontrollable_modes(Gs), obs ? po : pu, eig);
        for (const cd& p : candidates) {
            bool found = false;
            for (const cd& l : hidden) found = found || near(l, p);
            if (!found || !(pbh(Gs, p, obs) <= pbh_tol(Gs))) continue;
            const std::optional<cd> z = plant_zero_near(G, p);
            if (G.nu() == G.ny() && !z) continue;
            const std::string wn = obs ? "W1" : "W2";
            throw NumericalFailure(
                "ncfsyn: W2 G W1 is not " + std::string(obs ? "detectable" : "stabilizable") + ": the pole of " + wn +
                " at " + fmt_s(p) + (p == cd(0.0, 0.0) ? " (an integrator)" : "") + " cancels " +
                (z ? "the plant's zero at " + fmt_s(*z) : "a zero of the plant at " + fmt_s(p) + " in the weight's direction") +
                (obs ? ", so that mode of the shaped plant does not reach the output"
                     : ", so the input does not reach that mode of the shaped plant") +
                " and no controller stabilizes it (remove that pole from " + wn + ", or move it)");
        }
    }
}

}  // namespace

//! [mcfarlane_glover]
StateSpace mcfarlane_glover(const StateSpace& Gs, const NcfMargin& m, double gamma, McFarlaneGloverInfo* info,
                            bool drop_near_singular) {
    if (!std::isfinite(gamma)) throw InvalidArgument("mcfarlane_glover: gamma is not finite");
    // γ = γ_min (factor 1, the optimal controller) is allowed; below γ_min no controller exists.
    if (gamma < m.gamma_min)
        throw InvalidArgument("mcfarlane_glover: gamma = " + std::to_string(gamma) + " is below gamma_min = " +
                              std::to_string(m.gamma_min) + " (no controller achieves it)");
    const MatrixXd& A = Gs.A;
    const MatrixXd& B = Gs.B;
    const MatrixXd& C = Gs.C;
    const MatrixXd& D = Gs.D;
    const Index n = Gs.nx();
    const double g2 = gamma * gamma;
    const dense::LLT<MatrixXd> Sl(m.S);
    const MatrixXd F = -Sl.solve(D.transpose() * C + B.transpose() * m.X);  // F = −S⁻¹(DᵀC + BᵀX)
    // Descriptor form of Eq. (14) (McFarlane & Glover 1992; the form SLICOT SB10ID uses): with
    // E = Lᵀ = (1 − γ²)I + ZX,
    //   E ẋ = (E (A + BF) + γ² Z Cᵀ (C + DF)) x + γ² Z Cᵀ y,   u = Bᵀ X x − Dᵀ y.
    // For E invertible, E⁻¹ of it is Eq. (14) (H = γ² L⁻ᵀ Z Cᵀ). At γ = γ_min, E is singular
    // (its eigenvalues are 1 − γ² + λ_i(ZX), and γ_min² = 1 + max λ_i): the optimal controller
    // is the regular part of the pencil, of order n − k.
    const MatrixXd E = (1.0 - g2) * MatrixXd::Identity(n, n) + m.Z * m.X;
    const MatrixXd Acp = E * (A + B * F) + g2 * m.Z * C.transpose() * (C + D * F);
    const MatrixXd Bcp = g2 * m.Z * C.transpose();
    const MatrixXd Ccp = B.transpose() * m.X;
    const MatrixXd Dcp = -D.transpose();
    // How close E is to singular: its eigenvalues 1 − γ² + λ_i(ZX) relative to γ² (they lie in
    // [1 − γ², γ_min² − γ²]; the largest tends to 0 as γ → γ_min, ≈ −2(f − 1)γ² at factor f).
    // Not its singular values: on stiff plants E is far from normal (the paper's x-axis G_s:
    // σ from 4.8e3 down to 2.6e-4 at factor 1.1, eigenvalues all in [−2.3, −0.57]).
    const dense::EigenSolver<MatrixXd> es(E, false);
    VectorXd e_rel = es.eigenvalues().cwiseAbs() / g2;
    std::sort(e_rel.data(), e_rel.data() + e_rel.size());
    // tau_near: below it Eq. (14)'s E⁻¹ costs more than ~eps·1e4 of the slow dynamics' accuracy
    // (measured: 1e-9 relative response error at 1.6e-6, 3e-7 at 1.6e-8 on SB10ID's plant),
    // so the decoupled form below is used. tau_drop: a kept fast block of relative size δ makes
    // every closed loop stiff by 1/δ, and the certified H∞ norm of Eq. (4) then loses about
    // 1e-4·eps/δ (measured: 5e-8 at δ = 1.6e-12, 4e-9 at 1.6e-10, against the 1e-8 allowed);
    // dropping it instead changes the response by ~ω/ω_fast with ω_fast ≳ 1/δ times the
    // controller's rates (2e-9 at 1000 rad/s on SB10ID's plant at δ = 1e-10). 1e-10 keeps
    // both below ~5e-9; below it (and at γ = γ_min, δ ~ eps) the fast part is algebraic.
    const double tau_drop = 1e-10, tau_near = 1e-4;
    // Near-singular also means small against E's own spread: when γ ≈ 1 (a plant of tiny gain,
    // γ_min = 1 + 4e-5 seen) every eigenvalue of E is below 1e-4·γ², and only those 1e3 below
    // the largest are the singular part.
    const double e_top = e_rel.size() ? e_rel(e_rel.size() - 1) : 0.0;
    Index k = 0, k_drop = 0;
    for (Index i = 0; i < e_rel.size(); ++i) {
        if (e_rel(i) <= std::min(tau_near, 1e-3 * e_top)) ++k;
        if (e_rel(i) <= tau_drop) ++k_drop;
    }
    if (info) {
        info->e_min_rel = e_rel.size() ? e_rel(0) : 0.0;
        info->removed_order = 0;
    }
    auto regular = [&]() {
        // Eq. (14) as printed, H = γ²(Lᵀ)⁻¹ZCᵀ; positive feedback u = K∞ y.
        const dense::FullPivLU<MatrixXd> lu(E);
        const MatrixXd H = g2 * lu.solve(m.Z * C.transpose());
        return StateSpace(A + B * F + H * (C + D * F), H, Ccp, Dcp);
    };
    if (k == 0) return regular();
    if (drop_near_singular) k_drop = k;
    if (info) info->kept_fast = k - k_drop;
    if (std::optional<StateSpace> K = descriptor_controller(E, Acp, Bcp, Ccp, Dcp, k, k_drop, info)) {
        if (info) info->removed_order = Gs.nx() - K->nx();
        return *K;
    }
    // The decoupling needs a gap between the slow and the fast singular values of E; without
    // one, Eq. (14) is still usable while E is not singular to working precision.
    if (k_drop == 0) return regular();
    throw NumericalFailure("mcfarlane_glover: gamma = " + std::to_string(gamma) + " is within 1e-10 of gamma_min = " +
                           std::to_string(m.gamma_min) +
                           " but the singular part of E = (1 - gamma^2) I + ZX cannot be separated from the rest (no gap in its "
                           "singular values, or no separation of time scales, or an impulsive part); use a gamma_factor "
                           "further from 1");
}
//! [mcfarlane_glover]


//! [ncfsyn]
LoopShapingDesign ncfsyn(const StateSpace& G, const StateSpace& W1, const StateSpace& W2, const LoopShapingOptions& opts) {
    if (!G.is_continuous()) return ncfsyn_discrete(G, W1, W2, opts);  // SB10KD/SB10ZD (loop_shaping_discrete.hpp)
    if (!std::isfinite(opts.gamma_factor) || opts.gamma_factor < 1.0)
        throw InvalidArgument("ncfsyn: gamma_factor must be >= 1 (gamma = factor * gamma_min), got " +
                              std::to_string(opts.gamma_factor));
    if (!G.is_continuous()) throw InvalidArgument("ncfsyn: the plant must be continuous-time");
    if (W1.nu() != G.nu())
        throw InvalidArgument("ncfsyn: W1 must be " + std::to_string(G.nu()) + "x" + std::to_string(G.nu()) +
                              " (plant inputs), is " + std::to_string(W1.ny()) + "x" + std::to_string(W1.nu()));
    if (W2.nu() != G.ny())
        throw InvalidArgument("ncfsyn: W2 must be " + std::to_string(G.ny()) + "x" + std::to_string(G.ny()) +
                              " (plant outputs), is " + std::to_string(W2.ny()) + "x" + std::to_string(W2.nu()));
    check_weight(W1, "W1");
    check_weight(W2, "W2");
    const StateSpace Gs = series(series(W1, G), W2);  // Eq. (12): Gs = W2 G W1
    check_shaped_plant(G, W1, W2, Gs);
    LoopShapingDesign d;
    d.Gs = balance(Gs);
    d.margin = ncf_margin(d.Gs);                 // step ③
    d.gamma = opts.gamma_factor * d.margin.gamma_min;
    d.K_inf = mcfarlane_glover(d.Gs, d.margin, d.gamma, &d.controller_info);  // step ④
    if (d.controller_info.kept_fast > 0) {
        // A fast block was kept (γ within 1e-4 of γ_min): it makes the loop stiff, and on stiff
        // plants the certified norm of Eq. (4) then exceeds γ by rounding (4.5e-8 measured on
        // the paper's G_s at factor 1 + 1e-10). Then the controller with that block eliminated
        // (a pole beyond it dropped) is used if its certified norm is within γ(1 + 1e-8).
        // Any failure of this attempt (a loop too stiff to form: non-finite matrices, an H∞ norm
        // that does not converge) keeps the first controller; the caller's checks then decide.
        auto certified = [&](const StateSpace& K) {
            try {
                const HinfNormResult h = hinf_norm(robust_stability_tf(d.Gs, K, normalized_lcf(d.Gs, d.margin)));
                return h.ok && h.upper <= d.gamma * (1.0 + 1e-8);
            } catch (const std::exception&) {
                return false;
            }
        };
        if (!certified(d.K_inf)) {
            McFarlaneGloverInfo info2;
            try {
                const StateSpace K2 = mcfarlane_glover(d.Gs, d.margin, d.gamma, &info2, true);
                if (certified(K2)) {
                    d.K_inf = K2;
                    d.controller_info = info2;
                }
            } catch (const NumericalFailure&) {
                // keep the first controller
            }
        }
    }
    d.K = balance(series(series(W2, d.K_inf), W1));       // step ⑤: K = W1 K∞ W2
    return d;
}
//! [ncfsyn]

StateSpace robust_stability_tf(const StateSpace& G, const StateSpace& K, const LeftCoprimeFactors& f) {
    const Index ny = G.ny(), nu = G.nu(), n = G.nx();
    if (f.H.rows() != n || f.H.cols() != ny || f.R_sqrt.rows() != ny ||
        !(f.M.A - (G.A + f.H * G.C)).isZero(1e-12 * std::max(1.0, G.A.norm())))
        throw InvalidArgument("robust_stability_tf: factors do not belong to this realization of G");
    // P: w (ny), u;  z = [u; y], y.   x' = Ax − H R^{1/2} w + Bu,  y = Cx + R^{1/2} w + Du.
    MatrixXd B(n, ny + nu);
    B << -f.H * f.R_sqrt, G.B;
    MatrixXd C(nu + 2 * ny, n);
    C << MatrixXd::Zero(nu, n), G.C, G.C;
    MatrixXd D = MatrixXd::Zero(nu + 2 * ny, ny + nu);
    D.block(0, ny, nu, nu) = MatrixXd::Identity(nu, nu);
    D.block(nu, 0, ny, ny) = f.R_sqrt;
    D.block(nu, ny, ny, nu) = G.D;
    D.block(nu + ny, 0, ny, ny) = f.R_sqrt;
    D.block(nu + ny, ny, ny, nu) = G.D;
    return lft(StateSpace(G.A, B, C, D, G.Ts), K);  // [K; I](M̃ − ÑK)⁻¹
}

StateSpace four_block(const StateSpace& G, const StateSpace& K) {
    // P: w = [v1; v2], u;  z = [u; y], y.  y = G (u + v2) + v1.
    const Index ny = G.ny(), nu = G.nu(), n = G.nx();
    MatrixXd B(n, ny + 2 * nu);
    B << MatrixXd::Zero(n, ny), G.B, G.B;
    MatrixXd C(nu + 2 * ny, n);
    C << MatrixXd::Zero(nu, n), G.C, G.C;
    MatrixXd D = MatrixXd::Zero(nu + 2 * ny, ny + 2 * nu);
    D.block(0, ny + nu, nu, nu) = MatrixXd::Identity(nu, nu);          // z_u = u
    D.block(nu, 0, ny, ny) = MatrixXd::Identity(ny, ny);               // z_y = v1 + G(v2 + u)
    D.block(nu, ny, ny, nu) = G.D;
    D.block(nu, ny + nu, ny, nu) = G.D;
    D.block(nu + ny, 0, ny, ny) = MatrixXd::Identity(ny, ny);          // y
    D.block(nu + ny, ny, ny, nu) = G.D;
    D.block(nu + ny, ny + nu, ny, nu) = G.D;
    return lft(StateSpace(G.A, B, C, D, G.Ts), K);
}

StateSpace output_sensitivity(const StateSpace& G, const StateSpace& K) {
    const Index ny = G.ny();
    return feedback(StateSpace::gain(MatrixXd::Identity(ny, ny), G.Ts), series(K, G), FeedbackSign::Positive);
}

}  // namespace dobshape
