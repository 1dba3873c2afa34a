#include "analysis/freqresp.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace dobshape {

namespace {

using cd = std::complex<double>;

/// Power-of-two diagonal balancing of a square matrix, in place: M <- T^{-1} M T with
/// T = diag(t), t_i powers of two (so the similarity is exact in floating point).
/// Parlett–Reinsch / EISPACK `balanc` (LAPACK `dgebal` with job 'S', no permutations): sweep
/// until no row/column pair changes the sum of their off-diagonal 1-norms by 5 %.
/// Private copy; to be replaced by linalg/balance.hpp once that exists.
VectorXd balance_in_place(MatrixXd& M) {
    const Index n = M.rows();
    VectorXd t = VectorXd::Ones(n);
    constexpr double radix = 2.0, radix2 = 4.0;
    // Keep scale factors in a range where no entry can overflow or underflow to zero.
    constexpr double fmax = 0x1p+500, fmin = 0x1p-500;
    for (int sweep = 0; sweep < 200; ++sweep) {
        bool converged = true;
        for (Index i = 0; i < n; ++i) {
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

void check_frequency(double w, const char* who) {
    if (!std::isfinite(w) || w < 0.0)
        throw InvalidArgument(std::string(who) + ": frequency " + std::to_string(w) +
                              " rad/s must be finite and >= 0");
}

void check_frequencies(const std::vector<double>& w, const char* who) {
    for (std::size_t k = 0; k < w.size(); ++k) {
        if (!std::isfinite(w[k]) || w[k] < 0.0)
            throw InvalidArgument(std::string(who) + ": frequency w[" + std::to_string(k) + "] = " +
                                  std::to_string(w[k]) + " rad/s must be finite and >= 0");
    }
}

inline double abs1(cd z) { return std::abs(z.real()) + std::abs(z.imag()); }

/// Singular values of G, descending; +inf if G is not finite (pole on the contour).
VectorXd singular_values_of(const MatrixXcd& G) {
    const Index k = std::min(G.rows(), G.cols());
    if (!G.allFinite()) return VectorXd::Constant(k, std::numeric_limits<double>::infinity());
    if (k == 0) return VectorXd(0);
    if (k == 1) return VectorXd::Constant(1, G.norm());
    Eigen::JacobiSVD<MatrixXcd> svd(G);
    return svd.singularValues();
}

}  // namespace

std::vector<double> logspace(double lo_exp, double hi_exp, std::size_t n) {
    if (n < 2) throw InvalidArgument("logspace: need n >= 2 points, got " + std::to_string(n));
    if (!std::isfinite(lo_exp) || !std::isfinite(hi_exp) || std::abs(lo_exp) > 300.0 || std::abs(hi_exp) > 300.0)
        throw InvalidArgument("logspace: exponents must be finite and in [-300, 300], got " +
                              std::to_string(lo_exp) + ", " + std::to_string(hi_exp));
    std::vector<double> w(n);
    const double step = (hi_exp - lo_exp) / static_cast<double>(n - 1);
    for (std::size_t i = 0; i < n; ++i) w[i] = std::pow(10.0, lo_exp + step * static_cast<double>(i));
    w.front() = std::pow(10.0, lo_exp);
    w.back() = std::pow(10.0, hi_exp);
    return w;
}

// ---------------------------------------------------------------------------------------

struct FrequencyResponse::Workspace {
    using RowMatrix = Eigen::Matrix<cd, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    RowMatrix M;  ///< pI - H, overwritten by its triangular factor
    RowMatrix X;  ///< right-hand side B~, overwritten by the solution
};

FrequencyResponse::FrequencyResponse(const StateSpace& sys) : D_(sys.D), Ts_(sys.Ts) {
    const Index n = sys.nx();
    if (n == 0) {
        H_.resize(0, 0);
        B_.resize(0, sys.nu());
        C_.resize(sys.ny(), 0);
        return;
    }
    MatrixXd A = sys.A;
    const VectorXd t = balance_in_place(A);
    // A_b = T^{-1} A T, B_b = T^{-1} B, C_b = C T.
    const MatrixXd Bb = t.cwiseInverse().asDiagonal() * sys.B;
    const MatrixXd Cb = sys.C * t.asDiagonal();
    if (n <= 2) {  // already Hessenberg
        H_ = A;
        B_ = Bb;
        C_ = Cb;
        return;
    }
    Eigen::HessenbergDecomposition<MatrixXd> hd(A);
    H_ = hd.matrixH();  // exact zeros below the subdiagonal
    const MatrixXd Q = hd.matrixQ();
    B_ = Q.transpose() * Bb;
    C_ = Cb * Q;
}

std::complex<double> FrequencyResponse::point(double w) const {
    check_frequency(w, "FrequencyResponse");
    return is_continuous() ? cd(0.0, w) : std::polar(1.0, w * Ts_);
}

bool FrequencyResponse::evaluate(cd p, Workspace& ws, MatrixXcd& G) const {
    const Index n = nx();
    if (n == 0) {
        G = D_.cast<cd>();
        return true;
    }
    auto& M = ws.M;
    auto& X = ws.X;
    M = (-H_).cast<cd>();
    M.diagonal().array() += p;
    X = B_.cast<cd>();
    // Eliminate the subdiagonal with partial pivoting between rows k and k+1 (the only
    // candidates in column k). Rows k and k+1 are nonzero only from column k on.
    for (Index k = 0; k + 1 < n; ++k) {
        if (M(k + 1, k) == cd(0.0)) continue;
        if (abs1(M(k + 1, k)) > abs1(M(k, k))) {
            M.row(k).tail(n - k).swap(M.row(k + 1).tail(n - k));
            X.row(k).swap(X.row(k + 1));
        }
        const cd l = M(k + 1, k) / M(k, k);  // |l| <= 1 (in the 1-norm sense of abs1)
        M(k + 1, k) = 0.0;
        M.row(k + 1).tail(n - k - 1) -= l * M.row(k).tail(n - k - 1);
        X.row(k + 1) -= l * X.row(k);
    }
    // Back substitution with the upper triangular factor.
    for (Index k = n - 1; k >= 0; --k) {
        if (M(k, k) == cd(0.0)) return false;  // exactly singular: pole on the contour
        if (k + 1 < n) X.row(k) -= M.row(k).tail(n - k - 1) * X.bottomRows(n - k - 1);
        X.row(k) *= cd(1.0) / M(k, k);
    }
    G.noalias() = C_ * X;
    G += D_;
    return true;
}

MatrixXcd FrequencyResponse::at_point(cd p) const {
    if (!std::isfinite(p.real()) || !std::isfinite(p.imag()))
        throw InvalidArgument("FrequencyResponse::at_point: the point must be finite");
    Workspace ws;
    MatrixXcd G(ny(), nu());
    if (!evaluate(p, ws, G)) G.setConstant(cd(std::numeric_limits<double>::infinity(), 0.0));
    return G;
}

MatrixXcd FrequencyResponse::at(double w) const { return at_point(point(w)); }

std::vector<MatrixXcd> FrequencyResponse::operator()(const std::vector<double>& w) const {
    check_frequencies(w, "freqresp");
    Workspace ws;
    std::vector<MatrixXcd> out(w.size());
    for (std::size_t k = 0; k < w.size(); ++k) {
        MatrixXcd& G = out[k];
        G.resize(ny(), nu());
        if (!evaluate(point(w[k]), ws, G)) G.setConstant(cd(std::numeric_limits<double>::infinity(), 0.0));
    }
    return out;
}

Eigen::MatrixXd FrequencyResponse::sigma(const std::vector<double>& w) const {
    check_frequencies(w, "sigma");
    Workspace ws;
    MatrixXcd G(ny(), nu());
    MatrixXd S(std::min(ny(), nu()), static_cast<Index>(w.size()));
    for (std::size_t k = 0; k < w.size(); ++k) {
        if (!evaluate(point(w[k]), ws, G)) {
            S.col(static_cast<Index>(k)).setConstant(std::numeric_limits<double>::infinity());
            continue;
        }
        S.col(static_cast<Index>(k)) = singular_values_of(G);
    }
    return S;
}

double FrequencyResponse::sigma_max(double w) const {
    const MatrixXcd G = at(w);
    const VectorXd s = singular_values_of(G);
    return s.size() ? s(0) : 0.0;
}

// ---------------------------------------------------------------------------------------

std::vector<MatrixXcd> freqresp(const StateSpace& sys, const std::vector<double>& w) {
    check_frequencies(w, "freqresp");
    return FrequencyResponse(sys)(w);
}

MatrixXcd evalfr(const StateSpace& sys, std::complex<double> s) {
    if (!std::isfinite(s.real()) || !std::isfinite(s.imag()))
        throw InvalidArgument("evalfr: the evaluation point must be finite");
    return FrequencyResponse(sys).at_point(s);
}

Eigen::MatrixXd sigma(const StateSpace& sys, const std::vector<double>& w) {
    check_frequencies(w, "sigma");
    return FrequencyResponse(sys).sigma(w);
}

}  // namespace dobshape
