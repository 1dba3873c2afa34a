#pragma once
/// \file lyapunov.hpp
/// \brief Lyapunov and Stein equations (Bartels–Stewart with a complex Schur form), on
///        matrices only (the Gramians of a model are in lti/gramians.hpp).
#include <Eigen/Dense>

#include "core/error.hpp"

namespace dobshape {

/// \brief Solve the continuous Lyapunov equation  A X + X Aᵀ + Q = 0.
///
/// Mathematics: the operator X ↦ A X + X Aᵀ has eigenvalues λi + λj (λ = eig A); the
/// equation has a unique solution iff no λi + λj = 0 (e.g. A stable). If Q = Qᵀ then
/// X = Xᵀ, and for stable A and Q ≥ 0 also X ≥ 0.
///
/// Usage: `MatrixXd P = lyap(A, B * B.transpose());` (controllability Gramian),
/// `lyap(A.transpose(), C.transpose() * C)` (observability Gramian).
///
/// Algorithm: Bartels & Stewart (1972) with a complex Schur form A = U T Uᴴ (computed as
/// a real Schur form + rsf2csf, see ordered_schur_real()): the
/// transformed equation T Y + Y Tᴴ = −Uᴴ Q U is solved column by column from the last
/// one with shifted triangular back substitutions, then X = Re(U Y Uᴴ). Backward error
/// O(n·eps·‖A‖·‖X‖); forward error additionally grows with 1/sep. Cost ≈ 25 n³ flops
/// (real Schur form) + O(n³) complex flops for the transformations and triangular solves.
///
/// \param A square real matrix (n×n), finite.
/// \param Q real n×n right-hand side, finite (need not be symmetric).
/// \returns X (n×n); exactly symmetric when Q is symmetric to 100·eps relative (max-norm).
/// \throws InvalidArgument on non-square / mismatched / non-finite input.
/// \throws NumericalFailure if some |λi + λj| ≤ 100·n·eps·‖A‖_F (the Sylvester operator is
///         singular to working precision: below that level rounding errors in the Schur form
///         are as large as the separation, so no digit of X would be reliable), or if the
///         Schur iteration fails.
Eigen::MatrixXd lyap(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);

/// \brief lyap() with the Schur factorization of A kept for several right-hand sides.
///
/// `LyapunovSolver L(A); X1 = L.solve(Q1); X2 = L.solve(Q2);` gives the same results as
/// lyap(A, Q1), lyap(A, Q2) but computes the Schur form of A (the O(n³) bulk, ≈ 2/3 of the
/// cost of one lyap()) only once. Same checks and exceptions as lyap(): the constructor
/// validates A and the separation, solve() validates Q.
class LyapunovSolver {
public:
    /// \throws InvalidArgument / NumericalFailure as lyap().
    explicit LyapunovSolver(const Eigen::MatrixXd& A);
    /// Solve A X + X Aᵀ + Q = 0. \param Q n×n finite. \returns X (symmetric if Q is).
    Eigen::MatrixXd solve(const Eigen::MatrixXd& Q) const;
    Eigen::Index size() const { return T_.rows(); }

private:
    Eigen::MatrixXcd U_, T_;  // A = U T Uᴴ
};

/// \brief Solve the discrete Lyapunov (Stein) equation  A X Aᵀ − X + Q = 0.
///
/// Mathematics: the operator X ↦ A X Aᵀ − X has eigenvalues λi λj − 1; unique solution
/// iff no λi λj = 1 (e.g. A Schur stable, |λ| < 1). Discrete Gramians:
/// `dlyap(A, B Bᵀ)`, `dlyap(Aᵀ, Cᵀ C)`.
///
/// Algorithm: complex Schur form A = U T Uᴴ (Bartels–Stewart / Barraud 1977 style):
/// T Y Tᴴ − Y = −Uᴴ Q U solved column by column from the last; cost O(n³).
///
/// \param A square real matrix (n×n), finite.
/// \param Q real n×n right-hand side.
/// \returns X; symmetric when Q is symmetric (as for lyap()).
/// \throws InvalidArgument on malformed input.
/// \throws NumericalFailure if some |1 − λi λ̄j| ≤ 100·n·eps·(1 + ‖A‖_F²) (singular Stein
///         operator to working precision) or the Schur iteration fails.
Eigen::MatrixXd dlyap(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);

}  // namespace dobshape
