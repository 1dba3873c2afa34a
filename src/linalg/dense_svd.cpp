/// \file dense_svd.cpp
/// \brief The singular value decompositions of dense.hpp, instantiated once (JacobiSVD of
/// MatrixXd and MatrixXcd).
#include <Eigen/SVD>

#include "linalg/dense.hpp"

namespace dobshape::dense {

template <class M>
JacobiSVD<M>::JacobiSVD(const M& A, unsigned int options) {
    const Eigen::JacobiSVD<M> svd(A, options);
    s_ = svd.singularValues();
    if (svd.computeU()) U_ = svd.matrixU();
    if (svd.computeV()) V_ = svd.matrixV();
}

template class JacobiSVD<Eigen::MatrixXd>;
template class JacobiSVD<Eigen::MatrixXcd>;
template class JacobiSVD<Eigen::Matrix2cd>;
template class JacobiSVD<Eigen::Matrix<std::complex<long double>, Eigen::Dynamic, Eigen::Dynamic>>;

}  // namespace dobshape::dense
