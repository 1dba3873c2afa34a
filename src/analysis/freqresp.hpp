#pragma once
/// \file freqresp.hpp
/// \brief Frequency response \f$ G(j\omega) = C (j\omega I - A)^{-1} B + D \f$ (continuous) or
///        \f$ G(e^{j\omega T_s}) \f$ (discrete) on many frequencies, via one Hessenberg reduction.
#include <complex>
#include <cstddef>
#include <vector>

#include "lti/state_space.hpp"

namespace dobshape {

/// \f$ n \f$ points \f$ 10^{e_i} \f$ with \f$ e_i = e_{lo} + (e_{hi} - e_{lo})\, i/(n-1) \f$;
/// the end points are exactly \f$ 10^{e_{lo}} \f$ and \f$ 10^{e_{hi}} \f$. A descending range
/// (lo_exp > hi_exp) gives descending points.
/// \param[in] lo_exp, hi_exp  decade exponents, finite and in [-300, 300]
/// \param[in] n               number of points, n >= 2
/// \returns the n points.
/// \throws InvalidArgument if n < 2 or an exponent is non-finite or out of range.
std::vector<double> logspace(double lo_exp, double hi_exp, std::size_t n);

/// Frequency-response evaluator that reduces the model once and then evaluates
/// \f$ G(p) = \tilde C (pI - H)^{-1} \tilde B + D \f$ in \f$ O(n^2 m) \f$ per point.
///
/// Mathematics. With a power-of-two diagonal balancing \f$ A_b = T^{-1} A T \f$ (exact in
/// floating point; Parlett–Reinsch, LAPACK `dgebal` without permutations) and an orthogonal
/// Hessenberg reduction \f$ A_b = Q H Q^T \f$ (Eigen::HessenbergDecomposition), the model is
/// \f$ H,\ \tilde B = Q^T T^{-1} B,\ \tilde C = C T Q,\ D \f$, a state-space realization with the
/// same transfer function. At every point \f$ p \f$ (\f$ p = j\omega \f$ for continuous models,
/// \f$ p = e^{j\omega T_s} \f$ for discrete ones) the upper Hessenberg system
/// \f$ (pI - H) X = \tilde B \f$ is solved by Gaussian elimination with partial pivoting between
/// adjacent rows (only the subdiagonal has to be eliminated), then back substitution. This is
/// backward stable like a dense LU, but costs \f$ O(n^2 + n^2 m) \f$ instead of \f$ O(n^3) \f$.
///
/// A pole exactly on the evaluation contour (\f$ pI - H \f$ exactly singular, e.g. an
/// integrator at \f$ \omega = 0 \f$) gives a matrix with every entry \f$ +\infty \f$ at that point
/// (and \f$ +\infty \f$ singular values); nothing is thrown.
///
/// Usage:
/// \code
/// FrequencyResponse fr(sys);                        // O(n^3) once
/// for (double w : logspace(-1, 7, 10000)) use(fr.at(w));   // O(n^2) each
/// double s = fr.sigma_max(510.5);
/// \endcode
/// The object is immutable after construction; all evaluation methods are `const` and use
/// their own (or a thread-local) workspace, so one instance may be shared between threads.
///
/// Cost: about \f$ \tfrac{10}{3} n^3 \f$ flops for the reduction; per point about
/// \f$ 4 n^2 + 4 n^2 m + 8 n m p \f$ real flops (complex arithmetic).
///
/// Source: A. J. Laub, "Efficient multivariable frequency response computations", IEEE TAC 26
/// (1981) 407–408; SLICOT TB05AD (which uses the same balancing + Hessenberg scheme).
class FrequencyResponse {
public:
    /// Balance and reduce \p sys. \p sys may be continuous or discrete; nx = 0 is allowed.
    explicit FrequencyResponse(const StateSpace& sys);

    Index nx() const { return H_.rows(); }
    Index nu() const { return D_.cols(); }
    Index ny() const { return D_.rows(); }
    double sample_time() const { return Ts_; }
    bool is_continuous() const { return Ts_ == 0.0; }

    /// \f$ G(j\omega) \f$ (continuous) or \f$ G(e^{j\omega T_s}) \f$ (discrete).
    /// \param[in] w  frequency in rad/s, finite and >= 0
    /// \returns the ny x nu response (all entries +inf if a pole lies exactly at that point).
    /// \throws InvalidArgument if w is negative or non-finite.
    MatrixXcd at(double w) const;

    /// As at(), into \p G (resized to ny x nu; no allocation when it already has that size).
    /// \throws InvalidArgument if w is negative or non-finite.
    void at_into(double w, MatrixXcd& G) const;

    /// SISO fast path: out[k] = G(jw[k]) (or G(e^{jw[k]Ts})) for every frequency of \p w, into
    /// \p out (resized to w.size()); +inf at a pole on the contour. Same arithmetic as at(), so
    /// bit-identical to at(w[k])(0, 0); one workspace for all points, no per-point allocation.
    /// \throws InvalidArgument if the model is not 1 x 1, or a frequency is negative or non-finite.
    void evaluate_siso(const std::vector<double>& w, std::vector<std::complex<double>>& out) const;

    /// \f$ G(p) \f$ at an arbitrary finite complex point \f$ p \f$ (\f$ s \f$ or \f$ z \f$), in
    /// \f$ O(n^2) \f$. \throws InvalidArgument if p is not finite.
    MatrixXcd at_point(std::complex<double> p) const;

    /// Responses at every frequency of \p w (rad/s, finite, >= 0; validated first).
    std::vector<MatrixXcd> operator()(const std::vector<double>& w) const;

    /// Singular values of \f$ G \f$ at each frequency of \p w: column k holds the
    /// min(ny, nu) singular values at w[k], in descending order.
    Eigen::MatrixXd sigma(const std::vector<double>& w) const;

    /// Largest singular value \f$ \bar\sigma(G(j\omega)) \f$ (or discrete counterpart) at \p w.
    double sigma_max(double w) const;

    /// The reduced realization (H upper Hessenberg, \f$ \tilde B, \tilde C \f$, D) that is
    /// evaluated; its transfer function equals that of the original model.
    const MatrixXd& hessenberg() const { return H_; }
    const MatrixXd& input_matrix() const { return B_; }
    const MatrixXd& output_matrix() const { return C_; }
    const MatrixXd& feedthrough() const { return D_; }

private:
    struct Workspace;
    /// G(p) into \p G using \p ws (sized on first use). Returns false if pI - H is singular.
    bool evaluate(std::complex<double> p, Workspace& ws, MatrixXcd& G) const;
    std::complex<double> point(double w) const;

    MatrixXd H_, B_, C_, D_;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Hr_, Br_;  ///< row-major H_, B_
    double Ts_ = 0.0;
};

/// \f$ G(j\omega_k) \f$ for continuous models, \f$ G(e^{j\omega_k T_s}) \f$ for discrete ones, for
/// every frequency \f$ \omega_k \f$ of \p w (rad/s). Uses FrequencyResponse: balancing, one
/// Hessenberg reduction, then an \f$ O(n^2) \f$ Hessenberg solve per point (Laub 1981; SLICOT
/// TB05AD). Construct a FrequencyResponse yourself to reuse the reduction across calls.
/// \param[in] sys  the model
/// \param[in] w    frequencies in rad/s, each finite and >= 0
/// \returns one ny x nu complex matrix per frequency; a pole exactly on the contour gives
///          +inf entries at that frequency.
/// \throws InvalidArgument if a frequency is negative or non-finite.
std::vector<MatrixXcd> freqresp(const StateSpace& sys, const std::vector<double>& w);

/// \f$ G(s) = C (sI - A)^{-1} B + D \f$ at an arbitrary complex point \p s (for a discrete
/// model \p s is the \f$ z \f$-domain point). One-shot: \f$ O(n^3) \f$. Exactly singular
/// \f$ sI - A \f$ gives +inf entries.
/// \throws InvalidArgument if \p s is not finite.
MatrixXcd evalfr(const StateSpace& sys, std::complex<double> s);

/// Singular values of the frequency response: column k holds the min(ny, nu) singular values
/// of \f$ G(j\omega_k) \f$ (or \f$ G(e^{j\omega_k T_s}) \f$), descending.
/// \throws InvalidArgument if a frequency is negative or non-finite.
Eigen::MatrixXd sigma(const StateSpace& sys, const std::vector<double>& w);

}  // namespace dobshape
