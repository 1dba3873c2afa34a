#include "linalg/schur.hpp"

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

OrderedSchur ordered_schur(const MatrixXcd& M, const std::function<bool(cd)>& select) {
    if (M.rows() != M.cols())
        throw InvalidArgument("ordered_schur: M must be square, got " + std::to_string(M.rows()) + "x" +
                              std::to_string(M.cols()));
    if (!M.allFinite()) throw InvalidArgument("ordered_schur: M contains NaN or Inf");
    OrderedSchur out;
    const Index n = M.rows();
    if (n == 0) {
        out.U = MatrixXcd(0, 0);
        out.T = MatrixXcd(0, 0);
        return out;
    }
    Eigen::ComplexSchur<MatrixXcd> cs(M, true);
    if (cs.info() != Eigen::Success) throw NumericalFailure("ordered_schur: complex QR iteration did not converge");
    out.U = cs.matrixU();
    out.T = cs.matrixT();
    out.T.triangularView<Eigen::StrictlyLower>().setZero();
    out.selected = reorder_schur(out.U, out.T, select);
    return out;
}

}  // namespace dobshape
