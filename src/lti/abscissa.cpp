#include "lti/abscissa.hpp"

#include <algorithm>
#include <limits>

#include "lti/interconnect.hpp"

namespace dobshape {

double spectral_abscissa(const MatrixXd& A) {
    if (A.rows() != A.cols()) throw InvalidArgument("spectral_abscissa: A must be square");
    if (!A.allFinite()) throw InvalidArgument("spectral_abscissa: A contains NaN or Inf");
    const Index n = A.rows();
    return spectral_abscissa(StateSpace(A, MatrixXd::Zero(n, 0), MatrixXd::Zero(0, n), MatrixXd::Zero(0, 0)));
}

double spectral_abscissa(const StateSpace& G) {
    double m = -std::numeric_limits<double>::infinity();
    if (G.nx() == 0) return m;
    const VectorXcd p = balance(G).poles();
    for (Index i = 0; i < p.size(); ++i) m = std::max(m, p[i].real());
    return m;
}

}  // namespace dobshape
