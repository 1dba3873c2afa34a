#include "linalg/lyapunov.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include "core/numeric.hpp"
#include "linalg/schur.hpp"

namespace dobshape {

using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Eigen::VectorXd;
using cd = std::complex<double>;

namespace {

using numeric::kEps;  // machine epsilon (core/numeric.hpp)

void check_square_pair(const char* fn, const MatrixXd& A, const MatrixXd& Q) {
    const std::string f(fn);
    if (A.rows() != A.cols())
        throw InvalidArgument(f + ": A must be square, got " + std::to_string(A.rows()) + "x" +
                              std::to_string(A.cols()));
    if (Q.rows() != A.rows() || Q.cols() != A.rows())
        throw InvalidArgument(f + ": Q must be " + std::to_string(A.rows()) + "x" + std::to_string(A.rows()) +
                              " (as A), got " + std::to_string(Q.rows()) + "x" + std::to_string(Q.cols()));
    if (!A.allFinite()) throw InvalidArgument(f + ": A contains NaN or Inf");
    if (!Q.allFinite()) throw InvalidArgument(f + ": Q contains NaN or Inf");
}

bool is_symmetric(const MatrixXd& Q) {
    const double scale = Q.size() ? Q.cwiseAbs().maxCoeff() : 0.0;
    return (Q - Q.transpose()).cwiseAbs().maxCoeff() <= 100.0 * kEps * scale;
}

OrderedSchur schur_of(const char* fn, const MatrixXd& A) {
    try {
        return ordered_schur_real(A, [](cd) { return false; });  // no reordering needed
    } catch (const NumericalFailure& e) {
        throw NumericalFailure(std::string(fn) + ": " + e.what());
    }
}

MatrixXd finish(const MatrixXcd& U, const MatrixXcd& Y, bool symmetric) {
    MatrixXd X = (U * Y * U.adjoint()).real();
    if (symmetric) X = 0.5 * (X + X.transpose()).eval();
    return X;
}

}  // namespace

LyapunovSolver::LyapunovSolver(const MatrixXd& A) {
    if (A.rows() != A.cols())
        throw InvalidArgument("lyap: A must be square, got " + std::to_string(A.rows()) + "x" +
                              std::to_string(A.cols()));
    if (!A.allFinite()) throw InvalidArgument("lyap: A contains NaN or Inf");
    const Index n = A.rows();
    if (n == 0) return;
    auto cs = schur_of("lyap", A);
    U_ = std::move(cs.U);
    T_ = std::move(cs.T);
    const VectorXcd lam = T_.diagonal();

    // Separation check: eigenvalues of the Sylvester operator are λi + λ̄j (equivalently
    // λi + λj for real A, whose spectrum is closed under conjugation).
    const double tol = 100.0 * static_cast<double>(n) * kEps * A.norm();
    double sep = std::numeric_limits<double>::infinity();
    for (Index i = 0; i < n; ++i)
        for (Index j = 0; j < n; ++j) sep = std::min(sep, std::abs(lam(i) + std::conj(lam(j))));
    if (!(sep > tol))
        throw NumericalFailure("lyap: A has eigenvalues with lambda_i + lambda_j ~ 0 (min |lambda_i + lambda_j| = " +
                               std::to_string(sep) + " <= " + std::to_string(tol) +
                               "); the Lyapunov operator is singular");
}

MatrixXd LyapunovSolver::solve(const MatrixXd& Q) const {
    const Index n = T_.rows();
    if (Q.rows() != n || Q.cols() != n)
        throw InvalidArgument("lyap: Q must be " + std::to_string(n) + "x" + std::to_string(n) + " (as A), got " +
                              std::to_string(Q.rows()) + "x" + std::to_string(Q.cols()));
    if (!Q.allFinite()) throw InvalidArgument("lyap: Q contains NaN or Inf");
    if (n == 0) return MatrixXd(0, 0);
    const MatrixXcd& T = T_;
    const MatrixXcd& U = U_;
    // T Y + Y Tᴴ = -F, F = Uᴴ Q U. Column j: (T + conj(t_jj) I) y_j = -f_j - sum_{k>j} conj(T(j,k)) y_k.
    MatrixXcd Y = -(U.adjoint() * (Q * U));  // real x complex product: half the flops
    VectorXcd rhs(n);
    for (Index j = n - 1; j >= 0; --j) {
        rhs = Y.col(j);
        const Index m = n - 1 - j;
        if (m > 0) rhs.noalias() -= Y.rightCols(m) * T.row(j).tail(m).adjoint();
        const cd shift = std::conj(T(j, j));
        for (Index i = n - 1; i >= 0; --i) {  // column-oriented back substitution
            rhs(i) /= (T(i, i) + shift);
            if (i > 0) rhs.head(i).noalias() -= T.col(i).head(i) * rhs(i);
        }
        Y.col(j) = rhs;
    }
    return finish(U, Y, is_symmetric(Q));
}

MatrixXd lyap(const MatrixXd& A, const MatrixXd& Q) {
    check_square_pair("lyap", A, Q);
    return LyapunovSolver(A).solve(Q);
}

MatrixXd dlyap(const MatrixXd& A, const MatrixXd& Q) {
    check_square_pair("dlyap", A, Q);
    const Index n = A.rows();
    if (n == 0) return MatrixXd(0, 0);
    const auto cs = schur_of("dlyap", A);
    const MatrixXcd& T = cs.T;
    const MatrixXcd& U = cs.U;
    const VectorXcd lam = T.diagonal();

    const double nA = A.norm();
    const double tol = 100.0 * static_cast<double>(n) * kEps * (1.0 + nA * nA);
    double sep = std::numeric_limits<double>::infinity();
    for (Index i = 0; i < n; ++i)
        for (Index j = 0; j < n; ++j) sep = std::min(sep, std::abs(1.0 - lam(i) * std::conj(lam(j))));
    if (!(sep > tol))
        throw NumericalFailure("dlyap: A has eigenvalues with lambda_i * lambda_j ~ 1 (min |1 - lambda_i conj(lambda_j)| = " +
                               std::to_string(sep) + " <= " + std::to_string(tol) +
                               "); the Stein operator is singular");

    // T Y Tᴴ - Y = -F. Column j: (conj(t_jj) T - I) y_j = -f_j - T w, w = sum_{k>j} conj(T(j,k)) y_k.
    MatrixXcd Y = -(U.adjoint() * (Q * U));  // real x complex product: half the flops
    VectorXcd rhs(n), w(n);
    for (Index j = n - 1; j >= 0; --j) {
        rhs = Y.col(j);
        const Index m = n - 1 - j;
        if (m > 0) {
            w.noalias() = Y.rightCols(m) * T.row(j).tail(m).adjoint();
            rhs.noalias() -= T.triangularView<Eigen::Upper>() * w;
        }
        const cd c = std::conj(T(j, j));
        for (Index i = n - 1; i >= 0; --i) {
            rhs(i) /= (c * T(i, i) - 1.0);
            if (i > 0) rhs.head(i).noalias() -= (c * rhs(i)) * T.col(i).head(i);
        }
        Y.col(j) = rhs;
    }
    return finish(U, Y, is_symmetric(Q));
}

}  // namespace dobshape
