#pragma once
/// \file dense.hpp
/// \brief Eigen's dense decompositions behind compiled wrappers: each one is instantiated once,
/// in the library, instead of in every translation unit that uses it.
///
/// Why: a unit that uses `Eigen::EigenSolver` of MatrixXd costs about 26 s of compile time for
/// that class alone, one `Eigen::JacobiSVD` of MatrixXcd about 22 s (g++ 12), and most of the
/// library's units used several of them (README, "Build times"). The classes here mirror
/// Eigen's names and accessors, so a call site changes only its namespace (`Eigen::` to
/// `dense::`); the class templates are declared here and explicitly instantiated, for MatrixXd
/// and MatrixXcd only, in dense_eigen.cpp, dense_svd.cpp and dense_lu.cpp. This header
/// includes only `<Eigen/Core>`.
///
/// Same numbers: every wrapper calls the same Eigen algorithm with the same options (a
/// right-hand side with one column at compile time goes through Eigen's vector solve, as a
/// direct Eigen call would), so results are bit-identical to calling Eigen directly.
///
/// Usage:
/// \code
/// const dense::PartialPivLU<MatrixXd> lu(A);
/// const MatrixXd X = lu.solve(B);             // A X = B
/// const VectorXcd p = dense::eigenvalues(A);  // as A.eigenvalues()
/// const double smax = dense::JacobiSVD<MatrixXcd>(G).singularValues()(0);
/// \endcode
#include <Eigen/Core>
#include <memory>

namespace dobshape::dense {

/// The real vector type of a matrix type's scalar (VectorXd for MatrixXd and MatrixXcd).
template <class M>
using RealVectorOf = Eigen::Matrix<typename Eigen::NumTraits<typename M::Scalar>::Real, Eigen::Dynamic, 1>;

/// The column vector type of a matrix type (VectorXd for MatrixXd, VectorXcd for MatrixXcd).
template <class M>
using VectorOf = Eigen::Matrix<typename M::Scalar, Eigen::Dynamic, 1>;

/// \brief Eigenvalues of a real square matrix: the same as `A.eigenvalues()` (Eigen's EigenSolver
/// without eigenvectors: Hessenberg reduction and the real Schur QR iteration).
/// \param A real square matrix. \returns its eigenvalues, in the order of the Schur form.
Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& A);

/// \brief Eigen's EigenSolver (real nonsymmetric matrix), computed in the constructor.
/// Instantiated for MatrixXd and Matrix3d.
template <class M>
class EigenSolver {
public:
    /// \param A square matrix. \param compute_eigenvectors as Eigen's second argument.
    explicit EigenSolver(const M& A, bool compute_eigenvectors = true);
    /// Eigenvalues (complex), as Eigen returns them.
    const Eigen::VectorXcd& eigenvalues() const { return values_; }
    /// Complex eigenvectors, columns of unit 2-norm (only if computed and info() is Success).
    const Eigen::MatrixXcd& eigenvectors() const { return vectors_; }
    /// Eigen::Success, or Eigen::NoConvergence when the QR iteration failed.
    Eigen::ComputationInfo info() const { return info_; }

private:
    Eigen::VectorXcd values_;
    Eigen::MatrixXcd vectors_;
    Eigen::ComputationInfo info_ = Eigen::Success;
};

/// \brief Eigen's SelfAdjointEigenSolver (symmetric or Hermitian matrix, tridiagonal QR).
/// Instantiated for MatrixXd.
template <class M>
class SelfAdjointEigenSolver {
public:
    /// Empty; call compute().
    SelfAdjointEigenSolver() = default;
    /// \param A self-adjoint matrix (only its lower triangle is read, as in Eigen).
    /// \param options Eigen::ComputeEigenvectors or Eigen::EigenvaluesOnly.
    explicit SelfAdjointEigenSolver(const M& A, int options = Eigen::ComputeEigenvectors) { compute(A, options); }
    /// Decompose A (see the constructor). \returns *this.
    SelfAdjointEigenSolver& compute(const M& A, int options = Eigen::ComputeEigenvectors);
    /// Eigenvalues, increasing.
    const RealVectorOf<M>& eigenvalues() const { return values_; }
    /// Orthonormal eigenvectors (if computed).
    const M& eigenvectors() const { return vectors_; }
    /// Eigen::Success or Eigen::NoConvergence.
    Eigen::ComputationInfo info() const { return info_; }

private:
    RealVectorOf<M> values_;
    M vectors_;
    Eigen::ComputationInfo info_ = Eigen::Success;
};

/// \brief Eigen's GeneralizedEigenSolver (real pencil A − λB, QZ), eigenvalues only as
/// alphas / betas. Instantiated for MatrixXd.
template <class M>
class GeneralizedEigenSolver {
public:
    /// \param A, B square matrices of one size. \param compute_eigenvectors as in Eigen.
    GeneralizedEigenSolver(const M& A, const M& B, bool compute_eigenvectors = true);
    /// Numerators of the eigenvalues (complex).
    const Eigen::VectorXcd& alphas() const { return alphas_; }
    /// Denominators of the eigenvalues (real; 0 for an infinite eigenvalue).
    const Eigen::VectorXd& betas() const { return betas_; }
    /// Eigen::Success or Eigen::NoConvergence.
    Eigen::ComputationInfo info() const { return info_; }

private:
    Eigen::VectorXcd alphas_;
    Eigen::VectorXd betas_;
    Eigen::ComputationInfo info_ = Eigen::Success;
};

/// \brief Eigen's JacobiSVD (two-sided Jacobi; the default QR preconditioner).
/// Instantiated for MatrixXd, MatrixXcd, Matrix2cd and the dynamic complex long double matrix.
template <class M>
class JacobiSVD {
public:
    /// \param A any matrix. \param options as Eigen's (0: singular values only;
    /// Eigen::ComputeFullU, ComputeThinU, ComputeFullV, ComputeThinV, or-ed).
    explicit JacobiSVD(const M& A, unsigned int options = 0);
    /// Singular values, decreasing.
    const RealVectorOf<M>& singularValues() const { return s_; }
    /// Left singular vectors (if requested).
    const M& matrixU() const { return U_; }
    /// Right singular vectors (if requested).
    const M& matrixV() const { return V_; }

private:
    RealVectorOf<M> s_;
    M U_, V_;
};

/// \brief Eigen's PartialPivLU (LU with partial pivoting; square invertible matrix).
/// Instantiated for MatrixXd, MatrixXcd and the complex long double matrix of verify/checks.cpp.
template <class M>
class PartialPivLU {
public:
    /// \param A square matrix.
    explicit PartialPivLU(const M& A);
    ~PartialPivLU();
    PartialPivLU(PartialPivLU&&) noexcept;
    PartialPivLU& operator=(PartialPivLU&&) noexcept;
    /// \returns X with A X = B (B a matrix or a vector expression, as in Eigen).
    template <class Rhs>
    auto solve(const Eigen::MatrixBase<Rhs>& B) const {
        if constexpr (Rhs::ColsAtCompileTime == 1) return solve_vector(VectorOf<M>(B));
        else return solve_matrix(M(B));
    }
    /// \returns X with Aᵀ X = B (Eigen's `lu.transpose().solve(B)`).
    M solve_transposed(const M& B) const;
    /// \returns A⁻¹.
    M inverse() const;
    /// The packed factors (Eigen's matrixLU(): U on and above the diagonal, L below, unit diagonal).
    M matrixLU() const;
    /// Estimate of the reciprocal 1-norm condition number (Eigen's rcond()).
    typename Eigen::NumTraits<typename M::Scalar>::Real rcond() const;

private:
    M solve_matrix(const M& B) const;
    VectorOf<M> solve_vector(const VectorOf<M>& b) const;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// \brief Eigen's FullPivLU (LU with complete pivoting; rank-revealing).
/// Instantiated for MatrixXd and MatrixXcd.
template <class M>
class FullPivLU {
public:
    /// \param A any matrix.
    explicit FullPivLU(const M& A);
    ~FullPivLU();
    FullPivLU(FullPivLU&&) noexcept;
    FullPivLU& operator=(FullPivLU&&) noexcept;
    /// \returns a solution X of A X = B (as Eigen's solve()).
    template <class Rhs>
    auto solve(const Eigen::MatrixBase<Rhs>& B) const {
        if constexpr (Rhs::ColsAtCompileTime == 1) return solve_vector(VectorOf<M>(B));
        else return solve_matrix(M(B));
    }
    /// \returns A⁻¹ (A square and invertible).
    M inverse() const;
    /// Eigen's isInvertible() (default threshold).
    bool isInvertible() const;
    /// Eigen's rank() (default threshold).
    Eigen::Index rank() const;
    /// Estimate of the reciprocal 1-norm condition number (Eigen's rcond()).
    double rcond() const;

private:
    M solve_matrix(const M& B) const;
    VectorOf<M> solve_vector(const VectorOf<M>& b) const;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// \brief Eigen's LLT (Cholesky factorization of a positive definite matrix, lower triangle
/// read). Instantiated for MatrixXd.
template <class M>
class LLT {
public:
    /// Empty; call compute().
    LLT();
    /// \param A self-adjoint positive definite matrix.
    explicit LLT(const M& A);
    ~LLT();
    LLT(LLT&&) noexcept;
    LLT& operator=(LLT&&) noexcept;
    /// Factorize A. \returns *this.
    LLT& compute(const M& A);
    /// \returns X with A X = B.
    template <class Rhs>
    auto solve(const Eigen::MatrixBase<Rhs>& B) const {
        if constexpr (Rhs::ColsAtCompileTime == 1) return solve_vector(VectorOf<M>(B));
        else return solve_matrix(M(B));
    }
    /// Eigen::Success, or Eigen::NumericalIssue if A is not positive definite.
    Eigen::ComputationInfo info() const;

private:
    M solve_matrix(const M& B) const;
    VectorOf<M> solve_vector(const VectorOf<M>& b) const;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// \brief The orthogonal factor Q of Eigen's HouseholderQR of A, as a dense A.rows()² matrix
/// (`MatrixXd Q = HouseholderQR(A).householderQ()`).
Eigen::MatrixXd householder_qr_q(const Eigen::MatrixXd& A);

/// \brief The first k columns of the orthogonal factor Q of Eigen's ColPivHouseholderQR of A
/// (`qr.householderQ() * MatrixXd::Identity(A.rows(), k)`, the reflectors applied to the
/// identity's columns). \param A real matrix. \param k 0 ≤ k ≤ A.rows().
Eigen::MatrixXd colpiv_qr_q_leading(const Eigen::MatrixXd& A, Eigen::Index k);

/// \brief Least-squares solution X of A X ≈ B by Eigen's ColPivHouseholderQR
/// (`A.colPivHouseholderQr().solve(B)`). \param A real matrix. \param B A.rows() rows.
Eigen::MatrixXd colpiv_qr_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

}  // namespace dobshape::dense
