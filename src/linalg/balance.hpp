#pragma once
/// \file balance.hpp
/// \brief Parlett–Reinsch diagonal balancing with powers of two (LAPACK xGEBAL, job 'S').
#include <Eigen/Dense>

#include "core/error.hpp"

namespace dobshape {

/// \brief Diagonal balancing scaling of a square matrix.
///
/// Mathematics: finds d (entries exact powers of two) such that B = diag(d)⁻¹ A diag(d)
/// has, for every i, the 2-norm of row i and of column i (diagonal excluded) within a
/// factor of about 2 of each other. A similarity transformation does not change the
/// eigenvalues, but it can reduce ‖B‖ by orders of magnitude for badly scaled models
/// (e.g. states in m and µm, poles from 0.1 to 1e7 rad/s), and backward-stable
/// eigenvalue algorithms have errors proportional to ‖B‖. Powers of two make the scaling
/// and its inverse exact in floating point.
///
/// Usage:
/// \code
/// VectorXd d = balance_scaling(A);
/// MatrixXd B = apply_balance(A, d);        // diag(d)^-1 A diag(d)
/// // for a state-space model x = diag(d) z:  Az = B, Bz = d.cwiseInverse().asDiagonal() * B,
/// //                                         Cz = C * d.asDiagonal()
/// \endcode
/// To balance a structured matrix (a Hamiltonian, a system matrix [A B; C D]) pass a
/// nonnegative "pattern" matrix such as |H| and combine the scalings as the structure
/// requires; the function only looks at magnitudes.
///
/// Algorithm: Parlett & Reinsch (1969), in the form of LAPACK xGEBAL (job 'S', no
/// permutation; 2-norms, convergence factor 0.95, over/underflow guards). Rows/columns
/// that are zero off the diagonal are left alone. Cost O(N²) per sweep, usually a few
/// sweeps; capped at 200 sweeps.
///
/// \param A square finite matrix.
/// \returns d with d(i) = 2^k_i > 0.
/// \throws InvalidArgument if A is not square or not finite.
Eigen::VectorXd balance_scaling(const Eigen::MatrixXd& A);

/// \brief Apply a diagonal similarity: returns diag(d)⁻¹ A diag(d).
/// \param A square matrix.
/// \param d positive scaling vector of matching size (e.g. from balance_scaling()).
/// \returns the scaled matrix (exact when d holds powers of two).
/// \throws InvalidArgument on size mismatch.
Eigen::MatrixXd apply_balance(const Eigen::MatrixXd& A, const Eigen::VectorXd& d);

/// Power-of-two diagonal balancing of a square matrix, in place: M <- T^{-1} M T with
/// T = diag(t), t_i powers of two (so the similarity is exact in floating point).
/// Parlett–Reinsch / EISPACK `balanc` with off-diagonal 1-norms (balance_scaling() uses the
/// 2-norms of LAPACK `dgebal`): sweep until no row/column pair changes the sum of their
/// off-diagonal 1-norms by 5 %; scale factors are kept within 2^±500. Used before the
/// Hessenberg reduction of the frequency response and on the H∞-norm Hamiltonians.
/// \returns t.
Eigen::VectorXd balance_in_place(Eigen::MatrixXd& M);

}  // namespace dobshape
