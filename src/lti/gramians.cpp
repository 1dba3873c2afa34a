#include "lti/gramians.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "linalg/dense.hpp"
#include "linalg/lyapunov.hpp"

namespace dobshape {

using Eigen::MatrixXd;
using Eigen::VectorXd;

Gramians gramians(const StateSpace& sys) {
    if (!sys.is_continuous())
        throw NumericalFailure("gramians: the model is discrete-time (Ts > 0); continuous-time required");
    if (!sys.is_stable()) throw NumericalFailure("gramians: the model is not asymptotically stable");
    Gramians g;
    g.P = lyap(sys.A, sys.B * sys.B.transpose());
    g.Q = lyap(sys.A.transpose(), sys.C.transpose() * sys.C);
    return g;
}

namespace {
/// L with L Lᵀ = S for symmetric S ≥ 0 (up to rounding): L = V sqrt(max(Λ, 0)).
MatrixXd psd_factor(const MatrixXd& S) {
    dense::SelfAdjointEigenSolver<MatrixXd> es(S);
    if (es.info() != Eigen::Success)
        throw NumericalFailure("hankel_singular_values: symmetric eigen-decomposition failed");
    const VectorXd lam = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    return es.eigenvectors() * lam.asDiagonal();
}
}  // namespace

VectorXd hankel_singular_values(const StateSpace& sys) {
    const Gramians g = gramians(sys);
    if (sys.nx() == 0) return VectorXd(0);
    const MatrixXd Lp = psd_factor(g.P);
    const MatrixXd Lq = psd_factor(g.Q);
    dense::JacobiSVD<MatrixXd> svd(Lq.transpose() * Lp);
    VectorXd s = svd.singularValues();  // already descending
    std::sort(s.data(), s.data() + s.size(), [](double a, double b) { return a > b; });
    return s;
}

}  // namespace dobshape
