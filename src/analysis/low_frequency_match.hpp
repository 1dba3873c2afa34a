#pragma once
/// \file low_frequency_match.hpp
/// \brief How well a discretization (lti/discretize.hpp) reproduces the continuous model at
///        low frequency, from the two frequency responses.
#include <cstddef>

#include "lti/state_space.hpp"

namespace dobshape {

/// Result of low_frequency_match().
struct FrequencyMatch {
    double max_rel_error = 0.0;  ///< max over the grid of ‖G(jω) − G_d(e^{jωTs})‖_max / ‖G(jω)‖_max
    double at_rad_s = 0.0;       ///< where the maximum occurs
};

/// \brief How well a discrete model reproduces a continuous one at low frequency:
/// compares G(jω) with G_d(e^{jωTs}) on n log-spaced points in [w_max·1e-3, w_max]
/// (entrywise max-norm, relative to the continuous response).
///
/// For ZOH the leading error is the half-sample delay, |1 − e^{−jωTs/2}| ≈ ωTs/2; for
/// Tustin it is the frequency warping, of relative size (ωTs)²/12 times the logarithmic
/// slope of G. A caller asserts e.g. `low_frequency_match(G, Gd, 0.01 * M_PI / Ts).max_rel_error < 0.02`.
/// Cost O(n · N²) after O(N³) Hessenberg setup per model.
/// \throws InvalidArgument if Gc is not continuous, Gd not discrete, sizes differ, w_max ≤ 0
///         or w_max ≥ π/Ts (beyond Nyquist the comparison is meaningless), or n < 2.
FrequencyMatch low_frequency_match(const StateSpace& Gc, const StateSpace& Gd, double w_max, std::size_t n = 60);

}  // namespace dobshape
