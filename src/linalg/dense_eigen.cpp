/// \file dense_eigen.cpp
/// \brief The eigenvalue decompositions of dense.hpp, instantiated once (EigenSolver,
/// SelfAdjointEigenSolver, GeneralizedEigenSolver of MatrixXd).
#include <Eigen/Eigenvalues>

#include "linalg/dense.hpp"

namespace dobshape::dense {

Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& A) { return A.eigenvalues(); }

template <class M>
EigenSolver<M>::EigenSolver(const M& A, bool compute_eigenvectors) {
    const Eigen::EigenSolver<M> es(A, compute_eigenvectors);
    info_ = es.info();
    values_ = es.eigenvalues();
    if (compute_eigenvectors && info_ == Eigen::Success) vectors_ = es.eigenvectors();
}

template <class M>
SelfAdjointEigenSolver<M>& SelfAdjointEigenSolver<M>::compute(const M& A, int options) {
    const Eigen::SelfAdjointEigenSolver<M> es(A, options);
    info_ = es.info();
    values_ = es.eigenvalues();
    if ((options & Eigen::ComputeEigenvectors) != 0) vectors_ = es.eigenvectors();
    return *this;
}

template <class M>
GeneralizedEigenSolver<M>::GeneralizedEigenSolver(const M& A, const M& B, bool compute_eigenvectors) {
    const Eigen::GeneralizedEigenSolver<M> ges(A, B, compute_eigenvectors);
    info_ = ges.info();
    alphas_ = ges.alphas();
    betas_ = ges.betas();
}

template class EigenSolver<Eigen::MatrixXd>;
template class EigenSolver<Eigen::Matrix3d>;
template class SelfAdjointEigenSolver<Eigen::MatrixXd>;
template class GeneralizedEigenSolver<Eigen::MatrixXd>;

}  // namespace dobshape::dense
