#pragma once
/// \file schur.hpp
/// \brief Ordered complex Schur form  M = U T Uᴴ  with selected eigenvalues first.
#include <Eigen/Dense>
#include <complex>
#include <functional>

#include "core/error.hpp"

namespace dobshape {

/// Result of ordered_schur(): M = U T Uᴴ, U unitary, T upper triangular, and the
/// eigenvalues T(0,0), ..., T(selected-1, selected-1) are exactly those for which the
/// predicate returned true (in their original relative order).
struct OrderedSchur {
    Eigen::MatrixXcd U;      ///< unitary Schur vectors; the first `selected` columns span the selected invariant subspace
    Eigen::MatrixXcd T;      ///< upper triangular Schur factor (strictly lower part is exactly zero)
    Eigen::Index selected = 0;  ///< number of selected eigenvalues (leading diagonal block of T)
};

/// \brief Ordered complex Schur decomposition.
///
/// Mathematics: every square M has a Schur form M = U T Uᴴ with U unitary and T upper
/// triangular, diag(T) = eigenvalues. Reordering the diagonal by unitary similarity makes
/// the first k columns of U an orthonormal basis of the invariant subspace belonging to
/// the k selected eigenvalues (e.g. the stable subspace for `Re λ < 0`), which is what
/// the Schur method for Riccati equations and many model-reduction algorithms need.
///
/// Usage:
/// \code
/// auto s = ordered_schur(H, [](std::complex<double> l) { return l.real() < 0.0; });
/// MatrixXcd basis = s.U.leftCols(s.selected);
/// \endcode
///
/// Algorithm: Eigen::ComplexSchur (Hessenberg reduction + shifted complex QR), then the
/// selected diagonal entries are bubbled to the top by swapping adjacent 1×1 blocks with
/// one Givens rotation each (Golub & Van Loan, Matrix Computations, 4th ed., §7.6.2; the
/// same swap Eigen uses in unsupported/MatrixFunctions). Each swap is backward stable.
/// The predicate is evaluated once per eigenvalue on the computed (unreordered) diagonal,
/// so eigenvalues close to the selection boundary are classified by their computed value.
/// Cost: O(N³) for the Schur form plus at most O(N²) swaps of O(N) each, N = M.rows().
///
/// \param M square complex matrix (a real matrix converts implicitly); must be finite.
/// \param select predicate on an eigenvalue; true = move to the leading block.
/// \returns U, T and the number of selected eigenvalues.
/// \throws InvalidArgument if M is not square or not finite.
/// \throws NumericalFailure if the QR iteration does not converge.
OrderedSchur ordered_schur(const Eigen::MatrixXcd& M, const std::function<bool(std::complex<double>)>& select);

/// \brief Ordered complex Schur decomposition of a real matrix (faster path).
///
/// Same result and guarantees as ordered_schur(), but the Schur form is computed in real
/// arithmetic (Eigen::RealSchur, about 4–5× faster than Eigen::ComplexSchur for N ≳ 100) and
/// its 2×2 blocks (complex-conjugate pairs) are then triangularized with one complex Givens
/// rotation each (MATLAB's rsf2csf construction), before the complex reordering.
/// \param M real square finite matrix.
/// \param select eigenvalue predicate.
/// \returns U, T (complex, T upper triangular) and the number of selected eigenvalues.
/// \throws InvalidArgument if M is not square or not finite.
/// \throws NumericalFailure if the QR iteration does not converge.
OrderedSchur ordered_schur_real(const Eigen::MatrixXd& M, const std::function<bool(std::complex<double>)>& select);

/// \brief Reorder an existing complex Schur form in place (see ordered_schur()).
///
/// On entry U unitary and T upper triangular with M = U T Uᴴ; on exit the same holds with
/// the diagonal entries for which `select` is true moved to the front.
/// \param U Schur vectors (N×N), updated.
/// \param T upper triangular Schur factor (N×N), updated.
/// \param select eigenvalue predicate.
/// \returns the number of selected eigenvalues.
Eigen::Index reorder_schur(Eigen::MatrixXcd& U, Eigen::MatrixXcd& T,
                           const std::function<bool(std::complex<double>)>& select);

/// \brief The graph form X = U21 U11⁻¹ of an n-dimensional invariant subspace.
///
/// Mathematics: if the first n columns [U11; U21] of a 2n×2n Schur basis span the stable
/// invariant subspace of a Hamiltonian (CARE) or symplectic (DARE) matrix, that subspace is the
/// graph of the stabilizing Riccati solution, X = U21 U11⁻¹. In exact arithmetic W = U11ᴴU21
/// is Hermitian; its relative asymmetry measures the rounding in the subspace.
/// Usage: `auto g = graph_subspace(s.U, n); if (!g.ok) fail(g.rcond_u11);` (care(), dare()).
/// Cost: one n×n LU and one triangular solve with n right-hand sides, O(n³).
struct GraphSubspace {
    Eigen::MatrixXd X;            ///< Re(U21 U11⁻¹), not symmetrized (empty unless ok)
    double rcond_u11 = 0.0;       ///< reciprocal condition estimate of U11 (LU based)
    double symmetry_error = 0.0;  ///< ‖W − Wᴴ‖_F / ‖W‖_F, W = U11ᴴU21 (0 unless ok)
    /// false when rcond(U11) ≤ 16·n·eps: ‖U11‖ ≤ 1, so the solve would have a relative error
    /// of order 1/(16 n) or worse, i.e. no reliable digit
    bool ok = false;
};
/// \throws InvalidArgument unless U is 2n×2n with n ≥ 1.
GraphSubspace graph_subspace(const Eigen::MatrixXcd& U, Eigen::Index n);

}  // namespace dobshape
