#pragma once
/// \file frequency_grid.hpp
/// \brief Frequency grids for sweeps and plots that resolve lightly damped poles and zeros
///        (as MATLAB's `bode`/`sigma` refine their grids around resonances).
///
/// Why. A logarithmic grid of n points over D decades has a relative spacing of
/// \f$ \ln 10 \cdot D/(n-1) \f$. A resonance of damping \f$ \zeta \f$ has a half-power
/// half-bandwidth of \f$ \zeta \omega_n \f$, i.e. a relative width \f$ \zeta \f$. The plant of
/// Eq. (11) has \f$ \zeta = 0.0035 \f$: 1400 points over 7 decades (spacing 1.15 %) sample its
/// peak up to 1.6 half-bandwidths away, and the plotted peak of Fig. 4(a) was 4.9 dB too low
/// (19.6 dB instead of 24.5 dB). Notches (lightly damped zeros, e.g. the plant's mode in a
/// sensitivity \f$ (1 - GK)^{-1} \f$) are under-resolved the same way.
///
/// What. The grid is the union of
///  - the base grid: n_base log points over \f$ [10^{lo}, 10^{hi}] \f$ rad/s (logspace());
///  - for every root \f$ r \f$ (pole, and for square systems transmission zero) with
///    \f$ \operatorname{Im} r > 0 \f$ and damping \f$ -\operatorname{Re} r/|r| \f$ below the
///    threshold: FrequencyGridOptions::points_per_mode points
///    \f$ \omega_k = \operatorname{Im} r + h\, A \sinh(b u_k) \f$, \f$ u_k \f$ uniform in
///    \f$ [-1, 1] \f$ (the centre \f$ u = 0 \f$ included for an odd count),
///    \f$ h = |\operatorname{Re} r| \f$ the half-bandwidth, \f$ A \sinh b \f$ =
///    FrequencyGridOptions::half_widths and \f$ b = 5 \f$: nearly uniform spacing within a few
///    half-bandwidths of the centre (0.07 h at the centre, 0.18 h at \f$ \pm h \f$ for 61 points),
///    geometric further out, so that the response is sampled densely where it changes fastest.
///
/// Points outside \f$ [10^{lo}, 10^{hi}] \f$ are dropped; the result is sorted and free of
/// duplicates. A discrete model's roots are mapped to \f$ s = \ln(z)/T_s \f$ (principal
/// branch), so the same rule applies below the Nyquist frequency.
///
/// Accuracy (tested in tests/test_frequency_grid.cpp): on a second-order system with
/// \f$ \zeta \f$ from 0.001 to 0.04 the largest |G| on the grid is within 0.1 dB of the
/// analytic peak \f$ k / (2\zeta\sqrt{1-\zeta^2}) \f$; a notch's depth likewise.
///
/// Usage:
/// \code
/// // 0.01 Hz .. 100 kHz, 1400 base points plus the plant's and the weights' modes
/// std::vector<double> w = frequency_grid(Gs, std::log10(2 * M_PI * 1e-2), std::log10(2 * M_PI * 1e5), 1400);
/// // one grid for several curves of one figure (S with and without DOB, and the plant whose
/// // poles are the notches of S):
/// std::vector<double> w8 = frequency_grid({&S0, &Sa, &Sb, &G}, -0.2, 4.8, 1500);
/// \endcode
#include <complex>
#include <cstddef>
#include <vector>

#include "lti/state_space.hpp"

namespace dobshape {

/// Options of frequency_grid().
struct FrequencyGridOptions {
    /// Refine around roots with damping \f$ -\operatorname{Re} r/|r| \f$ below this.
    double damping_threshold = 0.05;
    /// Points added around each such root (odd: the centre \f$ \operatorname{Im} r \f$ is one of them).
    std::size_t points_per_mode = 61;
    /// The added points span \f$ \pm \f$ this many half-bandwidths \f$ |\operatorname{Re} r| \f$.
    double half_widths = 30.0;
    /// Also refine around lightly damped transmission zeros (notches); only for square systems.
    bool include_zeros = true;
};

/// A lightly damped root found by lightly_damped_roots().
struct LightlyDampedRoot {
    std::complex<double> s;  ///< the root in the s-plane (upper half, Im s > 0) [rad/s]
    bool is_zero = false;    ///< transmission zero (true) or pole (false)
    double damping() const { return -s.real() / std::abs(s); }
};

/// The poles (and, for square systems when include_zeros, the transmission zeros: the finite
/// generalized eigenvalues of the Rosenbrock pencil \f$ [A - sI,\ B;\ C,\ D] \f$ of the balanced
/// model) with Im s > 0 and damping below the threshold, in the s-plane.
/// \throws InvalidArgument if the threshold is not in (0, 1].
std::vector<LightlyDampedRoot> lightly_damped_roots(const StateSpace& sys, double damping_threshold = 0.05,
                                                    bool include_zeros = true);

/// The grid described in the file comment, in rad/s.
/// \param[in] sys     the model whose response will be evaluated (continuous or discrete)
/// \param[in] lo_exp, hi_exp  decade exponents of the range in rad/s, lo_exp < hi_exp
/// \param[in] n_base  points of the base log grid, >= 2
/// \throws InvalidArgument for n_base < 2, lo_exp >= hi_exp, or options out of range
///         (points_per_mode = 0 is allowed: the base grid alone).
std::vector<double> frequency_grid(const StateSpace& sys, double lo_exp, double hi_exp, std::size_t n_base,
                                   const FrequencyGridOptions& o = {});

/// One grid for several models (e.g. every curve of one figure): the base grid plus the
/// refinement around the lightly damped roots of each model. Null pointers are rejected.
/// \throws InvalidArgument as above, or for an empty list or a null pointer.
std::vector<double> frequency_grid(const std::vector<const StateSpace*>& systems, double lo_exp, double hi_exp,
                                   std::size_t n_base, const FrequencyGridOptions& o = {});

/// \f$ \omega / 2\pi \f$ of every point: a grid in Hz for plotting.
std::vector<double> to_hz(const std::vector<double>& w_rad_s);

}  // namespace dobshape
