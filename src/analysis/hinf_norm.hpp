#pragma once
/// \file hinf_norm.hpp
/// \brief H∞ norm \f$ \|G\|_\infty = \sup_\omega \bar\sigma(G(j\omega)) \f$ of a stable LTI model,
///        by the Bruinsma–Steinbuch / Boyd–Balakrishnan Hamiltonian iteration.
#include <limits>
#include <string>

#include "lti/state_space.hpp"

namespace dobshape {

/// Options of hinf_norm.
struct HinfNormOptions {
    /// Relative tolerance: on success the true norm lies in [lower, upper] (see
    /// HinfNormResult::upper for what is ignored), usually with upper = (1 + 2 rel_tol) lower
    /// (larger when a level had to be raised). Default 1e-10: well above the ~1e-13 relative accuracy
    /// to which the Hamiltonian test can resolve a peak, well below anything a plot or a
    /// synthesis margin can see. Must be in [1e-14, 0.1].
    double rel_tol = 1e-10;
    /// Maximum number of Hamiltonian eigenvalue problems. Default 100; the iteration converges
    /// quadratically (Boyd–Balakrishnan), typically in 2–6 iterations. Must be >= 1.
    int max_iter = 100;
    /// Polish the peak with a golden-section search on sigma_max(G(jw)) after the iteration.
    /// Default true: it makes `norm` accurate to rounding instead of to rel_tol, for about 30
    /// O(n^2) evaluations. (false is for testing the Hamiltonian iteration alone.)
    bool polish_peak = true;
};

/// Result of hinf_norm: the answer and its diagnostics.
struct HinfNormResult {
    bool ok = false;      ///< true if the iteration converged and the model is stable
    std::string failure;  ///< reason when !ok
    /// The norm: the largest value \f$ \bar\sigma(G(j\omega)) \f$ found (attained at
    /// peak_frequency, so it is a certified lower bound); +inf for unstable models.
    double norm = std::numeric_limits<double>::quiet_NaN();
    /// Frequency in rad/s where \p norm is attained; +inf if attained at \f$ \omega = \infty \f$
    /// (continuous) and \f$ \pi/T_s \f$ for the Nyquist frequency of a discrete model;
    /// 0 for a static gain (the response is the same at every frequency).
    double peak_frequency = std::numeric_limits<double>::quiet_NaN();
    double lower = 0.0;                                       ///< certified lower bound (= norm)
    /// Upper bound: a level gamma at which the Hamiltonian test, run on the balanced Hessenberg
    /// realization that FrequencyResponse evaluates, found no imaginary-axis eigenvalue. Precisely:
    /// every eigenvalue of the (gamma-normalized, balanced) M_gamma that first-order perturbation
    /// theory cannot exclude from the axis (|Re lambda| <= 100 kappa(lambda) ||E||, ||E|| the
    /// backward error of the eigenvalue computation and of forming M_gamma), and every eigenvalue
    /// passing the generous relative test, was examined by sigma_max evaluations at and around its
    /// imaginary part (and the Bruinsma–Steinbuch midpoints), and none reached gamma. When no
    /// eigenvalue is in doubt this is the Hamiltonian certificate; when some are (ill-conditioned
    /// clusters of the closed loops of Eq. (4)), they are resolved by those local searches, and if
    /// the test cannot be carried out at all (eigenvalue iteration failure, R singular) the level
    /// is raised until it can. What it ignores: rounding in the evaluations of sigma_max (double
    /// precision; on ill-conditioned realizations far above eps, see tests/test_hinf_certified.cpp)
    /// and in the balancing/Hessenberg reduction of the realization (backward stable, but the
    /// transfer function of an ill-conditioned realization is sensitive to it). Usually
    /// upper = (1 + 2 rel_tol) lower; it may be larger (never smaller than lower); +inf when !ok.
    double upper = std::numeric_limits<double>::infinity();
    int iterations = 0;                                       ///< Hamiltonian eigenvalue problems solved
};

/// H∞ norm of a stable continuous or discrete model.
///
/// Mathematics (continuous). For \f$ \gamma > \bar\sigma(D) \f$ let
/// \f$ R = \gamma^2 I - D^T D \f$ and
/// \f[ M_\gamma = \begin{bmatrix} A + B R^{-1} D^T C & B R^{-1} B^T \\ -C^T (I + D R^{-1} D^T) C &
///       -(A + B R^{-1} D^T C)^T \end{bmatrix}. \f]
/// \f$ \gamma \f$ is a singular value of \f$ G(j\omega) \f$ iff \f$ j\omega \f$ is an eigenvalue
/// of \f$ M_\gamma \f$ (Boyd–Balakrishnan–Kabamba 1989; Zhou–Doyle–Glover Lemma 4.7); hence
/// \f$ \|G\|_\infty < \gamma \f$ iff \f$ M_\gamma \f$ has no imaginary-axis eigenvalue. Starting
/// from a lower bound \f$ \gamma_{lb} \f$ taken at \f$ \omega = 0, \infty \f$ and at each pole's
/// natural frequency \f$ |\lambda_i| \f$ (as SLICOT AB13DD does), each step sets
/// \f$ \gamma = (1 + 2\,\mathrm{tol})\gamma_{lb} \f$, finds the imaginary-axis eigenvalues
/// \f$ j\omega_1 < \dots < j\omega_k \f$ of the (balanced) \f$ M_\gamma \f$, and raises
/// \f$ \gamma_{lb} \f$ to the largest \f$ \bar\sigma(G(j\,(\omega_i + \omega_{i+1})/2)) \f$
/// (Bruinsma–Steinbuch 1990); convergence is quadratic. The set where
/// \f$ \bar\sigma \ge \gamma \f$ is a union of intervals whose end points are crossings, so if
/// \f$ \|G\|_\infty \ge \gamma \f$ some midpoint reaches \f$ \gamma \f$. The imaginary-axis test
/// is therefore deliberately generous (every candidate is verified by an evaluation), and is
/// combined with a scaled test (eigenvalue condition numbers from the eigenvectors): the
/// iteration stops only when no evaluation at a candidate or midpoint reaches \f$ \gamma \f$
/// *and* every eigenvalue the scaled test cannot exclude from the axis has been examined by local
/// searches of \f$ \bar\sigma \f$ around its imaginary part (see HinfNormResult::upper). A final
/// golden-section search on
/// \f$ \bar\sigma(G(j\omega)) \f$ around the best frequency polishes the peak.
///
/// Discrete models (\f$ T_s > 0 \f$) are mapped to continuous time with the bilinear map
/// \f$ z = (1 + s)/(1 - s) \f$, which maps the unit circle onto the imaginary axis and preserves
/// the H∞ norm; the peak \f$ \nu \f$ maps back to \f$ \omega = 2\arctan(\nu)/T_s \f$.
///
/// Usage:
/// \code
/// HinfNormResult r = hinf_norm(sys);
/// if (!r.ok) throw NumericalFailure("hinf_norm: " + r.failure);
/// std::cout << r.norm << " at " << r.peak_frequency << " rad/s\n";
/// \endcode
///
/// Cost: one \f$ O(n^3) \f$ reduction and pole computation, then per iteration one
/// \f$ 2n \times 2n \f$ real eigenvalue problem (about \f$ 10\,(2n)^3 \f$ flops) plus
/// \f$ O(n^2) \f$ per frequency evaluation.
///
/// Sources: N. A. Bruinsma, M. Steinbuch, "A fast algorithm to compute the H∞-norm of a transfer
/// function matrix", Systems & Control Letters 14 (1990) 287–293; S. Boyd, V. Balakrishnan,
/// "A regularity result for the singular values of a transfer matrix and a quadratically
/// convergent algorithm for computing its L∞-norm", Systems & Control Letters 15 (1990) 1–7;
/// SLICOT AB13DD (start points).
///
/// \param[in] sys   the model; nx = 0 (static gain) gives \f$ \bar\sigma(D) \f$
/// \param[in] opts  tolerance and iteration limit
/// \returns the norm with bounds and diagnostics. An unstable model (a pole with
///          Re \f$ \ge 0 \f$, or \f$ |z| \ge 1 \f$ for discrete) gives ok = false,
///          failure = "system is not stable (H∞ norm is infinite)" and norm = +inf.
/// \throws InvalidArgument if an option is out of range.
HinfNormResult hinf_norm(const StateSpace& sys, const HinfNormOptions& opts = {});

}  // namespace dobshape
