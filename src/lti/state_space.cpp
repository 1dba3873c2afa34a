#include "lti/state_space.hpp"

#include "linalg/dense.hpp"

#include <cmath>
#include <string>

namespace dobshape {

StateSpace::StateSpace(MatrixXd A_, MatrixXd B_, MatrixXd C_, MatrixXd D_, double Ts_)
    : A(std::move(A_)), B(std::move(B_)), C(std::move(C_)), D(std::move(D_)), Ts(Ts_) {
    const Index n = A.rows();
    if (A.cols() != n)
        throw InvalidArgument("StateSpace: A must be square, got " + std::to_string(A.rows()) + "x" +
                              std::to_string(A.cols()));
    if (B.rows() != n)
        throw InvalidArgument("StateSpace: B must have " + std::to_string(n) + " rows (as A), got " +
                              std::to_string(B.rows()));
    if (C.cols() != n)
        throw InvalidArgument("StateSpace: C must have " + std::to_string(n) + " columns (as A), got " +
                              std::to_string(C.cols()));
    if (D.rows() != C.rows() || D.cols() != B.cols())
        throw InvalidArgument("StateSpace: D must be " + std::to_string(C.rows()) + "x" + std::to_string(B.cols()) +
                              " (rows of C x columns of B), got " + std::to_string(D.rows()) + "x" +
                              std::to_string(D.cols()));
    if (!A.allFinite() || !B.allFinite() || !C.allFinite() || !D.allFinite())
        throw InvalidArgument("StateSpace: matrices contain NaN or Inf");
    if (!(Ts >= 0.0) || !std::isfinite(Ts)) throw InvalidArgument("StateSpace: sample time must be finite and >= 0");
}

StateSpace StateSpace::gain(const MatrixXd& D, double Ts) {
    return StateSpace(MatrixXd(0, 0), MatrixXd(0, D.cols()), MatrixXd(D.rows(), 0), D, Ts);
}

VectorXcd StateSpace::poles() const {
    if (nx() == 0) return VectorXcd(0);
    dense::EigenSolver<MatrixXd> es(A, false);
    return es.eigenvalues();
}

bool StateSpace::is_stable() const {
    const VectorXcd p = poles();
    for (Index i = 0; i < p.size(); ++i) {
        if (is_continuous() ? !(p[i].real() < 0.0) : !(std::abs(p[i]) < 1.0)) return false;
    }
    return true;
}

}  // namespace dobshape
