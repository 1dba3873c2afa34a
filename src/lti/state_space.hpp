#pragma once
/// \file state_space.hpp
/// \brief MIMO state-space model  x' = A x + B u,  y = C x + D u  (continuous, Ts = 0)
///        or x[k+1] = A x[k] + B u[k] (discrete, sample time Ts > 0).
#include <Eigen/Dense>

#include "core/error.hpp"

namespace dobshape {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::MatrixXcd;
using Eigen::VectorXd;
using Eigen::VectorXcd;

/// A state-space model. Dimensions are checked on construction; an empty state
/// (nx = 0) is allowed and represents a static gain D.
struct StateSpace {
    MatrixXd A, B, C, D;
    double Ts = 0.0;  ///< sample time in seconds; 0 means continuous time

    StateSpace() = default;
    /// \throws InvalidArgument on inconsistent dimensions, non-finite entries or Ts < 0.
    StateSpace(MatrixXd A_, MatrixXd B_, MatrixXd C_, MatrixXd D_, double Ts_ = 0.0);
    /// A static gain.
    static StateSpace gain(const MatrixXd& D, double Ts = 0.0);

    Index nx() const { return A.rows(); }
    Index nu() const { return D.cols(); }
    Index ny() const { return D.rows(); }
    bool is_continuous() const { return Ts == 0.0; }
    /// Eigenvalues of A (the poles of a minimal realization).
    VectorXcd poles() const;
    /// Continuous: all Re(p) < 0; discrete: all |p| < 1 (strict, no tolerance).
    bool is_stable() const;
};

}  // namespace dobshape
