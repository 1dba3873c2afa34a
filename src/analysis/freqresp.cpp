#include "analysis/freqresp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "linalg/balance.hpp"
#include "linalg/dense.hpp"

namespace dobshape {

namespace {

using cd = std::complex<double>;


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
    dense::JacobiSVD<MatrixXcd> svd(G);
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
    std::vector<cd> M;  ///< pI - H, row-major, overwritten by its triangular factor
    std::vector<cd> X;  ///< right-hand side B~ (n x m, row-major), overwritten by the solution
    std::vector<cd> inv;  ///< reciprocals of the pivots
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
    } else {
        Eigen::HessenbergDecomposition<MatrixXd> hd(A);
        H_ = hd.matrixH();  // exact zeros below the subdiagonal
        const MatrixXd Q = hd.matrixQ();
        B_ = Q.transpose() * Bb;
        C_ = Cb * Q;
    }
    // Row-major copies for the per-point kernel.
    Hr_ = H_;
    Br_ = B_;
}

std::complex<double> FrequencyResponse::point(double w) const {
    check_frequency(w, "FrequencyResponse");
    return is_continuous() ? cd(0.0, w) : std::polar(1.0, w * Ts_);
}

namespace {
// Complex arithmetic without the C99 Annex G NaN/Inf recovery branches of std::complex's
// operator* and operator/ (all operands here are finite; a zero pivot is tested explicitly).
inline cd cmul(cd a, cd b) {
    return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}
/// 1/b for b != 0: conj(b)/|b|^2 (one division) when |b|^2 can neither overflow nor
/// underflow, else Smith's scaling.
inline cd crecip(cd b) {
    const double br = b.real(), bi = b.imag();
    const double a1 = std::abs(br) + std::abs(bi);
    if (a1 > 1e-150 && a1 < 1e150) {
        const double inv = 1.0 / (br * br + bi * bi);
        return {br * inv, -bi * inv};
    }
    if (std::abs(br) >= std::abs(bi)) {
        const double r = bi / br, den = br + bi * r;
        return {1.0 / den, -r / den};
    }
    const double r = br / bi, den = br * r + bi;
    return {r / den, -1.0 / den};
}
}  // namespace

namespace {
/// The per-point kernel: G(p) = C~ (pI - H)^{-1} B~ + D for n >= 1 states, written into G
/// (column-major q x m). MM > 0 fixes the number of inputs at compile time (MM = 1: the SISO
/// and single-input paths); MM = 0 takes mm_dyn. The arithmetic is the same, operation for
/// operation, for every MM, so the results are bit-identical. Returns false if pI - H is
/// exactly singular.
template <std::size_t MM>
bool hessenberg_kernel(cd p, std::size_t nn, std::size_t mm_dyn, Index q, const double* h, const double* b,
                       const MatrixXd& Cm, const MatrixXd& Dm, cd* M, cd* X, cd* inv, cd* G) {
    const std::size_t mm = MM > 0 ? MM : mm_dyn;
    // Only the Hessenberg part (j >= i - 1) is ever read.
    for (std::size_t i = 0; i < nn; ++i) {
        for (std::size_t j = i == 0 ? 0 : i - 1; j < nn; ++j) M[i * nn + j] = cd(-h[i * nn + j], 0.0);
        M[i * nn + i] += p;
    }
    for (std::size_t i = 0; i < nn * mm; ++i) X[i] = cd(b[i], 0.0);

    // Eliminate the subdiagonal with partial pivoting between rows k and k+1 (the only
    // candidates in column k). Rows k and k+1 are nonzero only from column k on. After the
    // pivoting in step k, M(k,k) is final: its reciprocal is kept for the back substitution.
    for (std::size_t k = 0; k + 1 < nn; ++k) {
        cd* rk = M + k * nn;
        cd* rk1 = rk + nn;
        if (rk1[k] == cd(0.0)) {
            inv[k] = rk[k] == cd(0.0) ? cd(0.0) : crecip(rk[k]);
            continue;
        }
        if (abs1(rk1[k]) > abs1(rk[k])) {
            for (std::size_t j = k; j < nn; ++j) std::swap(rk[j], rk1[j]);
            for (std::size_t j = 0; j < mm; ++j) std::swap(X[k * mm + j], X[(k + 1) * mm + j]);
        }
        inv[k] = crecip(rk[k]);                // rk[k] != 0: abs1(rk[k]) >= abs1(rk1[k]) > 0
        const cd l = cmul(rk1[k], inv[k]);     // abs1(l) <= 2
        rk1[k] = 0.0;
        for (std::size_t j = k + 1; j < nn; ++j) rk1[j] -= cmul(l, rk[j]);
        for (std::size_t j = 0; j < mm; ++j) X[(k + 1) * mm + j] -= cmul(l, X[k * mm + j]);
    }
    {
        const cd last = M[nn * nn - 1];
        inv[nn - 1] = last == cd(0.0) ? cd(0.0) : crecip(last);
    }
    // Back substitution with the upper triangular factor (dot-product form, accumulating in
    // registers).
    for (std::size_t k = nn; k-- > 0;) {
        const cd* rk = M + k * nn;
        if (rk[k] == cd(0.0)) return false;  // exactly singular: pole on the contour
        for (std::size_t j = 0; j < mm; ++j) {
            double ar = X[k * mm + j].real(), ai = X[k * mm + j].imag();
            for (std::size_t i = k + 1; i < nn; ++i) {
                const cd u = rk[i], x = X[i * mm + j];
                ar -= u.real() * x.real() - u.imag() * x.imag();
                ai -= u.real() * x.imag() + u.imag() * x.real();
            }
            X[k * mm + j] = cmul(cd(ar, ai), inv[k]);
        }
    }
    // G = C~ X + D.
    const auto m = static_cast<Index>(mm);
    for (Index i = 0; i < q; ++i) {
        for (Index j = 0; j < m; ++j) {
            double re = Dm(i, j), im = 0.0;
            for (std::size_t k = 0; k < nn; ++k) {
                const double c = Cm(i, static_cast<Index>(k));
                const cd x = X[k * mm + static_cast<std::size_t>(j)];
                re += c * x.real();
                im += c * x.imag();
            }
            G[i + j * q] = cd(re, im);
        }
    }
    return true;
}
}  // namespace

bool FrequencyResponse::evaluate(cd p, Workspace& ws, MatrixXcd& G) const {
    const Index n = nx(), m = nu(), q = ny();
    if (n == 0) {
        G = D_.cast<cd>();
        return true;
    }
    const auto nn = static_cast<std::size_t>(n), mm = static_cast<std::size_t>(m);
    ws.M.resize(nn * nn);
    ws.X.resize(nn * mm);
    ws.inv.resize(nn);
    G.resize(q, m);
    if (m == 1)
        return hessenberg_kernel<1>(p, nn, mm, q, Hr_.data(), Br_.data(), C_, D_, ws.M.data(), ws.X.data(),
                                    ws.inv.data(), G.data());
    return hessenberg_kernel<0>(p, nn, mm, q, Hr_.data(), Br_.data(), C_, D_, ws.M.data(), ws.X.data(),
                                ws.inv.data(), G.data());
}

void FrequencyResponse::at_into(double w, MatrixXcd& G) const {
    const cd p = point(w);
    thread_local Workspace ws;  // per thread: the object stays shareable between threads
    if (!evaluate(p, ws, G)) G.setConstant(cd(std::numeric_limits<double>::infinity(), 0.0));
}

void FrequencyResponse::evaluate_siso(const std::vector<double>& w, std::vector<std::complex<double>>& out) const {
    if (nu() != 1 || ny() != 1)
        throw InvalidArgument("FrequencyResponse::evaluate_siso: the model is " + std::to_string(ny()) + " x " +
                              std::to_string(nu()) + ", not SISO");
    check_frequencies(w, "FrequencyResponse::evaluate_siso");
    out.resize(w.size());
    const auto nn = static_cast<std::size_t>(nx());
    if (nn == 0) {
        std::fill(out.begin(), out.end(), cd(D_(0, 0), 0.0));
        return;
    }
    std::vector<cd> M(nn * nn), X(nn), inv(nn);
    const cd inf(std::numeric_limits<double>::infinity(), 0.0);
    for (std::size_t k = 0; k < w.size(); ++k) {
        cd g;
        const cd p = is_continuous() ? cd(0.0, w[k]) : std::polar(1.0, w[k] * Ts_);
        out[k] = hessenberg_kernel<1>(p, nn, 1, 1, Hr_.data(), Br_.data(), C_, D_, M.data(), X.data(), inv.data(), &g)
                     ? g
                     : inf;
    }
}

MatrixXcd FrequencyResponse::at_point(cd p) const {
    if (!std::isfinite(p.real()) || !std::isfinite(p.imag()))
        throw InvalidArgument("FrequencyResponse::at_point: the point must be finite");
    thread_local Workspace ws;  // per thread: the object stays shareable between threads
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
