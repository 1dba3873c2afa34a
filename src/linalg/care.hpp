#pragma once
/// \file care.hpp
/// \brief Continuous-time algebraic Riccati equation  Aᵀ X + X A − X G X + Q = 0.
#include <Eigen/Dense>
#include <string>

#include "core/error.hpp"

namespace dobshape {

/// Options of care().
struct CareOptions {
    bool balance = true;   ///< structure-preserving power-of-two balancing of the Hamiltonian
    int newton_steps = 2;  ///< Newton–Kleinman refinement steps, 0 = off
};

/// Result and diagnostics of care(). When `ok` is false, `failure` says why; X may then be
/// empty (no solution formed) or hold the rejected candidate (closed loop not stable).
struct CareResult {
    bool ok = false;
    std::string failure;          ///< reason when !ok
    Eigen::MatrixXd X;            ///< stabilizing solution (A − G X stable), exactly symmetric
    double rel_residual = 0.0;    ///< ‖AᵀX + XA − XGX + Q‖_F / (‖AᵀX‖_F + ‖XA‖_F + ‖XGX‖_F + ‖Q‖_F)
    double rcond_u11 = 0.0;       ///< reciprocal 1-norm condition estimate of U11 (LU based)
    double symmetry_error = 0.0;  ///< ‖W − Wᴴ‖_F / ‖W‖_F with W = U11ᴴU21, before symmetrizing
    Eigen::Index stable_count = 0;   ///< Hamiltonian eigenvalues with Re < 0 (must be n)
    double min_abs_real_eig = 0.0;   ///< min |Re λ| / (1 + |λ|) over Hamiltonian eigenvalues
    int newton_iterations = 0;       ///< refinement steps actually applied (accepted)
    double closed_loop_abscissa = 0.0;  ///< max Re eig(A − G X) (must be < 0)
};

/// \brief Stabilizing solution of the continuous algebraic Riccati equation.
///
/// Mathematics: for Aᵀ X + X A − X G X + Q = 0 with G = Gᵀ, Q = Qᵀ, the Hamiltonian
/// H = [A −G; −Q −Aᵀ] has spectrum symmetric about the imaginary axis. If H has no
/// imaginary-axis eigenvalues and its stable invariant subspace is span [U11; U21] with
/// U11 invertible, then X = U21 U11⁻¹ is the unique symmetric solution with A − G X
/// stable. For G ≥ 0 this holds iff (A, G) is stabilizable and (Q, A) has no unobservable
/// modes on the imaginary axis (e.g. detectable). Indefinite G (H∞ Riccati equations) is
/// accepted: the same checks then decide whether the stabilizing solution exists.
///
/// Usage (LQR: G = B R⁻¹ Bᵀ, Q = Cᵀ C):
/// \code
/// CareResult r = care(A, B * R.inverse() * B.transpose(), C.transpose() * C);
/// if (!r.ok) throw NumericalFailure("lqr: " + r.failure);
/// MatrixXd K = R.inverse() * B.transpose() * r.X;
/// \endcode
///
/// Algorithm: Schur method (Laub 1979): balance H by diag(D, D⁻¹) with D a power-of-two
/// diagonal (structure preserving, Benner 2001; the same construction as SciPy's
/// solve_continuous_are), ordered complex Schur form with the n eigenvalues Re λ < 0 first
/// (see ordered_schur()), X = U21 U11⁻¹ by an LU solve, undo the scaling, symmetrize, and
/// polish with up to `newton_steps` Newton–Kleinman steps (Kleinman 1968; Benner & Byers
/// 1998) in correction form: (A − GX)ᵀ Δ + Δ (A − GX) + R(X) = 0, X ← X + Δ, which is
/// algebraically the Kleinman update (A − GX)ᵀ X₊ + X₊ (A − GX) + Q + XGX = 0; the Schur
/// form of A − GX is computed once and reused by later steps; a step is kept only if it
/// lowers the relative residual. Finally A − G X is checked to be stable.
/// Cost: O((2n)³) for the real Schur form of H (≈ 200 n³ flops, the dominant part), O(n³)
/// for reordering, and one n×n Schur form plus O(n³) per Newton step. n = 200: ≈ 0.3 s.
///
/// Ill-conditioned U11 (rcond ≤ 16·n·eps, so X = U21 U11⁻¹ has no reliable digit): this
/// usually means only that X is huge or spans many decades (high gain, slow weakly
/// controllable modes), not that no solution exists. For G, Q ≥ 0 the state is rescaled by
/// powers of two so that the estimated X gets a diagonal ≤ 1 (then rcond(U11) ≥ 1/√(1 + n²))
/// and the Schur method is repeated (at most twice); failing that, Newton–Kleinman with exact
/// line search (Benner & Byers 1998) is run from the Schur candidate if it is stabilizing, or
/// from X = 0 when A is stable. Such a solution is accepted only with relative residual
/// ≤ 1e3·n·eps and A − G X stable.
///
/// Residual acceptance: an unrescaled Schur solution is accepted only with relative residual
/// ≤ √eps after its Newton refinement; above that Newton–Kleinman with exact line search is
/// run from it, and it is refused ("too ill-conditioned ...") if that does not reach √eps.
///
/// Stable A with G, Q ≥ 0 (the stabilizing solution exists): a failure of the Schur method
/// (eigenvalue split, closed loop, residual) is not reported as non-existence; care() then
/// runs Newton–Kleinman with line search from X = 0 and accepts it at relative residual ≤ √eps
/// with A − G X stable, or refuses with "too ill-conditioned to compute to verified accuracy"
/// (naming the Schur failure, the Newton stop reason and min |λ(A)| / ‖A‖).
///
/// Failure (ok = false) reasons: Hamiltonian eigenvalues on the imaginary axis
/// (|Re λ| ≤ 100·√eps·(1 + |λ|)); wrong number of stable eigenvalues; "(A, G) is not
/// stabilizable" only when the PBH test on the eigenvalues of A with Re λ ≥ 0 finds one not
/// reached by G; otherwise "too ill-conditioned to compute to verified accuracy" (with
/// rcond(U11), and "A is stable" when it is); closed loop not stable (for a stable A, said
/// to be a loss of accuracy); Schur iteration not converged.
///
/// \param A n×n state matrix.
/// \param G n×n symmetric (typically ≥ 0) quadratic term.
/// \param Q n×n symmetric constant term.
/// \param opts balancing and refinement options.
/// \returns the solution and diagnostics; never throws for well-formed input.
/// \throws InvalidArgument if a matrix is not n×n, contains NaN/Inf, or G or Q is not
///         symmetric to ‖M − Mᵀ‖_max ≤ 1e-10·‖M‖_max (loose enough for products such as
///         B R⁻¹ Bᵀ formed in floating point, tight enough to catch a wrong matrix), or
///         newton_steps < 0. G and Q are symmetrized before use.
CareResult care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::MatrixXd& Q,
                const CareOptions& opts = {});

/// \brief Relative CARE residual ‖AᵀX + XA − XGX + Q‖_F / (‖AᵀX‖_F + ‖XA‖_F + ‖XGX‖_F + ‖Q‖_F)
///        (0 when the denominator is 0). Sizes are not checked.
double care_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& X);

}  // namespace dobshape
