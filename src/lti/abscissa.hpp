#pragma once
/// \file abscissa.hpp
/// \brief The spectral abscissa max Re λ(A) of a model or a matrix: the decay rate of the slowest
///        mode of a continuous system (< 0: asymptotically stable), as every stability check of
///        the library, the case study and the tests reads it.
#include "lti/state_space.hpp"

namespace dobshape {

/// max Re λ(A) of a square real matrix, computed on the balanced matrix (a diagonal power-of-two
/// similarity, exact in floating point, so the eigenvalues are those of A; it keeps the
/// eigenvalues of stiff matrices such as the paper's, whose entries span 1e-1..1e7, accurate).
/// −∞ for a 0×0 matrix (no mode). Throws InvalidArgument for a non-square or non-finite A.
double spectral_abscissa(const MatrixXd& A);

/// spectral_abscissa(G.A): for a continuous model, < 0 exactly when it is asymptotically stable.
/// (For a discrete model the stability test is the spectral radius; this still returns max Re.)
double spectral_abscissa(const StateSpace& G);

}  // namespace dobshape
