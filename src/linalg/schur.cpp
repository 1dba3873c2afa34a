#include "linalg/schur.hpp"

#include "linalg/dense.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace dobshape {

using Eigen::Index;
using Eigen::MatrixXcd;
using cd = std::complex<double>;

Index reorder_schur(MatrixXcd& U, MatrixXcd& T, const std::function<bool(cd)>& select) {
    const Index n = T.rows();
    if (T.cols() != n || U.rows() != n || U.cols() != n)
        throw InvalidArgument("reorder_schur: U and T must be square of equal size");
    // Classify once, on the computed eigenvalues, then move the flags along with the swaps.
    std::vector<char> flag(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) flag[static_cast<std::size_t>(i)] = select(T(i, i)) ? 1 : 0;

    Index s = 0;  // T(0:s, 0:s) holds the selected eigenvalues found so far
    for (Index j = 0; j < n; ++j) {
        if (!flag[static_cast<std::size_t>(j)]) continue;
        // Bubble entry j up to position s; positions s..j-1 are all unselected.
        for (Index k = j - 1; k >= s; --k) {
            // Swap T(k,k) and T(k+1,k+1): the Givens rotation G with
            // Gᴴ [T(k,k+1); T(k+1,k+1)-T(k,k)] = [r; 0] (Golub–Van Loan §7.6.2).
            Eigen::JacobiRotation<cd> rot;
            rot.makeGivens(T(k, k + 1), T(k + 1, k + 1) - T(k, k));
            // Rows k, k+1 only have nonzeros in columns >= k; columns k, k+1 only in rows <= k+1.
            auto rows = T.rightCols(n - k);
            rows.applyOnTheLeft(k, k + 1, rot.adjoint());
            auto cols = T.topRows(k + 2);
            cols.applyOnTheRight(k, k + 1, rot);
            U.applyOnTheRight(k, k + 1, rot);
            T(k + 1, k) = cd(0.0, 0.0);  // exactly zero in exact arithmetic; rounding residue is O(eps‖T‖)
            std::swap(flag[static_cast<std::size_t>(k)], flag[static_cast<std::size_t>(k + 1)]);
        }
        ++s;
    }
    return s;
}

namespace {
/// The argument checks shared by both entry points: square and finite.
void check_square_finite(const char* fn, Index rows, Index cols, bool finite) {
    if (rows != cols)
        throw InvalidArgument(std::string(fn) + ": M must be square, got " + std::to_string(rows) + "x" +
                              std::to_string(cols));
    if (!finite) throw InvalidArgument(std::string(fn) + ": M contains NaN or Inf");
}
}  // namespace

OrderedSchur ordered_schur(const MatrixXcd& M, const std::function<bool(cd)>& select) {
    check_square_finite("ordered_schur", M.rows(), M.cols(), M.allFinite());
    OrderedSchur out;  // U, T default to 0x0: the result for an empty M
    const Index n = M.rows();
    if (n == 0) return out;
    Eigen::ComplexSchur<MatrixXcd> cs(M, true);
    if (cs.info() != Eigen::Success) throw NumericalFailure("ordered_schur: complex QR iteration did not converge");
    out.U = cs.matrixU();
    out.T = cs.matrixT();
    out.T.triangularView<Eigen::StrictlyLower>().setZero();
    out.selected = reorder_schur(out.U, out.T, select);
    return out;
}

OrderedSchur ordered_schur_real(const Eigen::MatrixXd& M, const std::function<bool(cd)>& select) {
    check_square_finite("ordered_schur_real", M.rows(), M.cols(), M.allFinite());
    OrderedSchur out;  // U, T default to 0x0: the result for an empty M
    const Index n = M.rows();
    if (n == 0) return out;
    Eigen::RealSchur<Eigen::MatrixXd> rs(M, true);
    if (rs.info() != Eigen::Success)
        throw NumericalFailure("ordered_schur_real: real QR iteration did not converge");
    MatrixXcd& T = out.T;
    MatrixXcd& U = out.U;
    T = rs.matrixT().cast<cd>();
    U = rs.matrixU().cast<cd>();
    for (Index j = 0; j < n; ++j)
        for (Index i = j + 2; i < n; ++i) T(i, j) = cd(0.0, 0.0);  // quasi-triangular: below subdiagonal is 0
    // Triangularize each 2x2 diagonal block [a b; c d] (c != 0) with the unitary
    // G = [conj(cs) sn; -sn cs], cs = mu/r, sn = c/r, mu = lambda_1 - d, r = |(mu, c)|
    // (rsf2csf). Bottom-up, so that already triangularized parts are not touched again.
    for (Index m = n - 1; m >= 1; --m) {
        if (T(m, m - 1) == cd(0.0, 0.0)) continue;
        const Index k = m - 1;
        const cd a = T(k, k), b = T(k, m), c = T(m, k), d = T(m, m);
        const cd half_tr = 0.5 * (a + d);
        const cd disc = std::sqrt(0.25 * (a - d) * (a - d) + b * c);
        const cd lam1 = half_tr + disc;
        const cd mu = lam1 - d;
        const double r = std::hypot(std::abs(mu), std::abs(c));
        if (!(r > 0.0)) continue;
        const cd cs = mu / r;
        const cd sn = c / r;  // real up to the (real) input
        // Rows k, m (columns k..n-1):  [x; y] <- G [x; y]
        for (Index j = k; j < n; ++j) {
            const cd x = T(k, j), y = T(m, j);
            T(k, j) = std::conj(cs) * x + sn * y;
            T(m, j) = -std::conj(sn) * x + cs * y;
        }
        // Columns k, m (rows 0..m) of T and all rows of U:  [x y] <- [x y] Gᴴ
        auto right = [&](MatrixXcd& Z, Index rows) {
            for (Index i = 0; i < rows; ++i) {
                const cd x = Z(i, k), y = Z(i, m);
                Z(i, k) = x * cs + y * std::conj(sn);
                Z(i, m) = -x * sn + y * std::conj(cs);
            }
        };
        right(T, m + 1);
        right(U, n);
        T(m, k) = cd(0.0, 0.0);
    }
    out.selected = reorder_schur(U, T, select);
    return out;
}

GraphSubspace graph_subspace(const MatrixXcd& U, Index n) {
    if (n < 1 || U.rows() != 2 * n || U.cols() != 2 * n)
        throw InvalidArgument("graph_subspace: U must be 2n x 2n with n >= 1");
    GraphSubspace g;
    const MatrixXcd U11 = U.topLeftCorner(n, n);
    const MatrixXcd U21 = U.bottomLeftCorner(n, n);
    const dense::PartialPivLU<MatrixXcd> lu(U11);
    g.rcond_u11 = lu.rcond();
    if (!(g.rcond_u11 > 16.0 * static_cast<double>(n) * std::numeric_limits<double>::epsilon())) return g;
    const MatrixXcd W = U11.adjoint() * U21;
    const double wn = W.norm();
    g.symmetry_error = wn > 0.0 ? (W - W.adjoint()).norm() / wn : 0.0;
    // X U11 = U21  <=>  U11ᵀ Xᵀ = U21ᵀ
    const MatrixXcd Xt = lu.solve_transposed(U21.transpose());
    g.X = Xt.transpose().real();
    g.ok = true;
    return g;
}

}  // namespace dobshape
