#include "linalg/balance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace dobshape {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

VectorXd balance_scaling(const MatrixXd& A) {
    const Index n = A.rows();
    if (A.cols() != n)
        throw InvalidArgument("balance_scaling: A must be square, got " + std::to_string(A.rows()) + "x" +
                              std::to_string(A.cols()));
    if (!A.allFinite()) throw InvalidArgument("balance_scaling: A contains NaN or Inf");
    VectorXd d = VectorXd::Ones(n);
    if (n < 2) return d;

    constexpr double radix = 2.0;
    constexpr double factor = 0.95;  // LAPACK: only rescale if c + r drops by >= 5 %
    const double sfmin1 = std::numeric_limits<double>::min() / std::numeric_limits<double>::epsilon();
    const double sfmax1 = 1.0 / sfmin1;
    const double sfmin2 = sfmin1 * radix;
    const double sfmax2 = 1.0 / sfmin2;

    MatrixXd B = A.cwiseAbs();  // only magnitudes matter; work on a copy
    B.diagonal().setZero();      // the diagonal is invariant under diagonal similarity
    bool noconv = true;
    for (int sweep = 0; noconv && sweep < 200; ++sweep) {
        noconv = false;
        for (Index i = 0; i < n; ++i) {
            double c = B.col(i).norm();
            double r = B.row(i).norm();
            if (c == 0.0 || r == 0.0) continue;
            double ca = B.col(i).maxCoeff();
            double ra = B.row(i).maxCoeff();
            double g = r / radix;
            double f = 1.0;
            const double s = c + r;
            while (c < g && std::max({f, c, ca}) < sfmax2 && std::min({r, g, ra}) > sfmin2) {
                f *= radix;
                c *= radix;
                ca *= radix;
                r /= radix;
                g /= radix;
                ra /= radix;
            }
            g = c / radix;
            while (g >= r && std::max(r, ra) < sfmax2 && std::min({f, c, g, ca}) > sfmin2) {
                f /= radix;
                c /= radix;
                g /= radix;
                ca /= radix;
                r *= radix;
                ra *= radix;
            }
            if (c + r >= factor * s) continue;
            if (f < 1.0 && d(i) < 1.0 && f * d(i) <= sfmin1) continue;
            if (f > 1.0 && d(i) > 1.0 && d(i) >= sfmax1 / f) continue;
            d(i) *= f;
            noconv = true;
            B.row(i) /= f;  // B <- diag(f)^-1 B diag(f) for index i
            B.col(i) *= f;
        }
    }
    return d;
}

MatrixXd apply_balance(const MatrixXd& A, const VectorXd& d) {
    if (A.rows() != A.cols() || d.size() != A.rows())
        throw InvalidArgument("apply_balance: A must be square and d must have A.rows() entries");
    return d.cwiseInverse().asDiagonal() * A * d.asDiagonal();
}

Eigen::VectorXd balance_in_place(Eigen::MatrixXd& M) {
    const Eigen::Index n = M.rows();
    Eigen::VectorXd t = Eigen::VectorXd::Ones(n);
    constexpr double radix = 2.0, radix2 = 4.0;
    // Keep scale factors in a range where no entry can overflow or underflow to zero.
    constexpr double fmax = 0x1p+500, fmin = 0x1p-500;
    for (int sweep = 0; sweep < 200; ++sweep) {
        bool converged = true;
        for (Eigen::Index i = 0; i < n; ++i) {
            // Off-diagonal 1-norms of column i and row i.
            const double c = M.col(i).head(i).cwiseAbs().sum() + M.col(i).tail(n - i - 1).cwiseAbs().sum();
            const double r = M.row(i).head(i).cwiseAbs().sum() + M.row(i).tail(n - i - 1).cwiseAbs().sum();
            if (!(c > 0.0) || !(r > 0.0)) continue;
            double g = r / radix, f = 1.0, cc = c;
            const double s = c + r;
            while (cc < g && t(i) * f < fmax) {
                f *= radix;
                cc *= radix2;
            }
            g = r * radix;
            while (cc >= g && t(i) * f > fmin) {
                f /= radix;
                cc /= radix2;
            }
            if ((cc + r) / f < 0.95 * s) {
                converged = false;
                t(i) *= f;
                M.row(i) /= f;
                M.col(i) *= f;
            }
        }
        if (converged) break;
    }
    return t;
}

}  // namespace dobshape
