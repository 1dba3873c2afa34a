#pragma once
/// \file gramians.hpp
/// \brief Gramians and Hankel singular values of a stable continuous-time model (two
///        Lyapunov solves, linalg/lyapunov.hpp).
#include <Eigen/Dense>

#include "lti/state_space.hpp"

namespace dobshape {

/// Controllability and observability Gramians of a stable model.
struct Gramians {
    Eigen::MatrixXd P;  ///< controllability Gramian: A P + P Aᵀ + B Bᵀ = 0
    Eigen::MatrixXd Q;  ///< observability Gramian:   Aᵀ Q + Q A + Cᵀ C = 0
};

/// \brief Gramians of a stable continuous-time model (two lyap() calls).
/// \param sys continuous-time (Ts = 0), asymptotically stable model.
/// \returns P and Q, both symmetric positive semidefinite.
/// \throws NumericalFailure if sys is discrete or not stable, or a Lyapunov solve fails.
Gramians gramians(const StateSpace& sys);

/// \brief Hankel singular values σ1 ≥ σ2 ≥ ... ≥ 0 of a stable continuous-time model.
///
/// Mathematics: σi = sqrt(λi(P Q)). Computed by the square-root method (Laub, Heath,
/// Paige & Ward 1987): with factors P = Lp Lpᵀ, Q = Lq Lqᵀ, σ = singular values of
/// Lqᵀ Lp, which avoids the non-symmetric product P Q. The factors come from symmetric
/// eigen-decompositions with negative rounding-level eigenvalues clipped to 0, so
/// semidefinite (non-minimal) Gramians are tolerated. Example: 1/(s+1) has σ1 = 0.5.
/// Cost: two Lyapunov solves, two symmetric eigen-decompositions and one SVD, all O(n³).
///
/// \param sys continuous-time stable model.
/// \returns the nx Hankel singular values, sorted descending.
/// \throws NumericalFailure as gramians().
Eigen::VectorXd hankel_singular_values(const StateSpace& sys);

}  // namespace dobshape
