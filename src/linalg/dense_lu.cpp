/// \file dense_lu.cpp
/// \brief The LU, Cholesky and QR factorizations of dense.hpp, instantiated once
/// (PartialPivLU and FullPivLU of MatrixXd and MatrixXcd, LLT of MatrixXd, HouseholderQR
/// and ColPivHouseholderQR of MatrixXd).
#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>

#include "linalg/dense.hpp"

namespace dobshape::dense {

// --- PartialPivLU ---
template <class M>
struct PartialPivLU<M>::Impl {
    Eigen::PartialPivLU<M> lu;
};

template <class M>
PartialPivLU<M>::PartialPivLU(const M& A) : impl_(new Impl{Eigen::PartialPivLU<M>(A)}) {}
template <class M>
PartialPivLU<M>::~PartialPivLU() = default;
template <class M>
PartialPivLU<M>::PartialPivLU(PartialPivLU&&) noexcept = default;
template <class M>
PartialPivLU<M>& PartialPivLU<M>::operator=(PartialPivLU&&) noexcept = default;
template <class M>
M PartialPivLU<M>::solve_matrix(const M& B) const { return impl_->lu.solve(B); }
template <class M>
VectorOf<M> PartialPivLU<M>::solve_vector(const VectorOf<M>& b) const { return impl_->lu.solve(b); }
template <class M>
M PartialPivLU<M>::solve_transposed(const M& B) const { return impl_->lu.transpose().solve(B); }
template <class M>
M PartialPivLU<M>::inverse() const { return impl_->lu.inverse(); }
template <class M>
M PartialPivLU<M>::matrixLU() const { return impl_->lu.matrixLU(); }
template <class M>
typename Eigen::NumTraits<typename M::Scalar>::Real PartialPivLU<M>::rcond() const { return impl_->lu.rcond(); }

template class PartialPivLU<Eigen::MatrixXd>;
template class PartialPivLU<Eigen::MatrixXcd>;
template class PartialPivLU<Eigen::Matrix<std::complex<long double>, Eigen::Dynamic, Eigen::Dynamic>>;

// --- FullPivLU ---
template <class M>
struct FullPivLU<M>::Impl {
    Eigen::FullPivLU<M> lu;
};

template <class M>
FullPivLU<M>::FullPivLU(const M& A) : impl_(new Impl{Eigen::FullPivLU<M>(A)}) {}
template <class M>
FullPivLU<M>::~FullPivLU() = default;
template <class M>
FullPivLU<M>::FullPivLU(FullPivLU&&) noexcept = default;
template <class M>
FullPivLU<M>& FullPivLU<M>::operator=(FullPivLU&&) noexcept = default;
template <class M>
M FullPivLU<M>::solve_matrix(const M& B) const { return impl_->lu.solve(B); }
template <class M>
VectorOf<M> FullPivLU<M>::solve_vector(const VectorOf<M>& b) const { return impl_->lu.solve(b); }
template <class M>
M FullPivLU<M>::inverse() const { return impl_->lu.inverse(); }
template <class M>
bool FullPivLU<M>::isInvertible() const { return impl_->lu.isInvertible(); }
template <class M>
Eigen::Index FullPivLU<M>::rank() const { return impl_->lu.rank(); }
template <class M>
double FullPivLU<M>::rcond() const { return impl_->lu.rcond(); }

template class FullPivLU<Eigen::MatrixXd>;
template class FullPivLU<Eigen::MatrixXcd>;

// --- LLT ---
template <class M>
struct LLT<M>::Impl {
    Eigen::LLT<M> llt;
};

template <class M>
LLT<M>::LLT() : impl_(new Impl{}) {}
template <class M>
LLT<M>::LLT(const M& A) : impl_(new Impl{Eigen::LLT<M>(A)}) {}
template <class M>
LLT<M>::~LLT() = default;
template <class M>
LLT<M>::LLT(LLT&&) noexcept = default;
template <class M>
LLT<M>& LLT<M>::operator=(LLT&&) noexcept = default;
template <class M>
LLT<M>& LLT<M>::compute(const M& A) {
    impl_->llt.compute(A);
    return *this;
}
template <class M>
M LLT<M>::solve_matrix(const M& B) const { return impl_->llt.solve(B); }
template <class M>
VectorOf<M> LLT<M>::solve_vector(const VectorOf<M>& b) const { return impl_->llt.solve(b); }
template <class M>
Eigen::ComputationInfo LLT<M>::info() const { return impl_->llt.info(); }

template class LLT<Eigen::MatrixXd>;

// --- QR ---
Eigen::MatrixXd householder_qr_q(const Eigen::MatrixXd& A) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
    Eigen::MatrixXd Q = qr.householderQ();
    return Q;
}

Eigen::MatrixXd colpiv_qr_q_leading(const Eigen::MatrixXd& A, Eigen::Index k) {
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
    return qr.householderQ() * Eigen::MatrixXd::Identity(A.rows(), k);
}

Eigen::MatrixXd colpiv_qr_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) { return A.colPivHouseholderQr().solve(B); }

}  // namespace dobshape::dense
