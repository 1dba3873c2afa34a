#pragma once
/// \file discretize.hpp
/// \brief Continuous → discrete conversion: zero-order hold (exact for piecewise-constant
///        inputs), Tustin (bilinear) with optional prewarping, residualization of modes too
///        fast for the sample rate (the low-frequency agreement check of a discretization
///        is analysis/low_frequency_match.hpp).
///
/// Why residualize before Tustin (the paper's K_x, Sec. 4 at 40 kHz): W_x1 of Eq. (13) has a
/// pole near 1.2e7 rad/s, 48× above the Nyquist frequency π/Ts ≈ 1.26e5 rad/s. Tustin maps
/// s = −1.2e7 to z = (1 − 150)/(1 + 150) ≈ −0.987: a real pole next to z = −1 that rings
/// (alternating sign every sample) and gives the discrete controller a gain peak at Nyquist
/// that the continuous one does not have. ZOH maps it to e^{−300} ≈ 0 but then adds one
/// sample of delay to that path. The mode contributes only a phase lag ω/1.2e7 below Nyquist
/// (< 0.011 rad at 2π·20 kHz), i.e. it is a static gain at every frequency the 40 kHz loop can
/// represent; singular-perturbation residualization (x_fast' = 0) keeps exactly that (and the DC
/// gain), and Tustin of the remaining slow part is then faithful. The generators show all three
/// choices (closed-loop discrete eigenvalues, sensitivity mismatch).
#include <cstddef>

#include "lti/state_space.hpp"

namespace dobshape {

/// \brief Zero-order-hold discretization (Van Loan 1978):
/// \f[ \exp\!\left(\begin{bmatrix} A & B \\ 0 & 0\end{bmatrix} T_s\right) =
///     \begin{bmatrix} A_d & B_d \\ 0 & I \end{bmatrix}, \quad C_d = C,\; D_d = D. \f]
/// Exact at the sampling instants when the input is constant over each sample interval.
///
/// Usage: `StateSpace Gd = c2d_zoh(G, 1.0 / 40000.0);`
///
/// The state part of the augmented matrix is balanced first by an exact power-of-two
/// diagonal similarity (balance_scaling, Parlett–Reinsch), the exponential (Eigen's
/// scaling-and-squaring Padé, unsupported/MatrixFunctions) is taken of the balanced matrix,
/// and the result is scaled back exactly, so A_d, B_d are in the caller's coordinates.
/// Stiff models (poles from 0.1 to 1.2e7 rad/s, ‖A‖Ts ≈ 300) are handled by the squaring.
/// Cost O((n+m)³ log‖A Ts‖).
/// \throws InvalidArgument if G is discrete or Ts is not finite and positive.
StateSpace c2d_zoh(const StateSpace& G, double Ts);

/// \brief Tustin (bilinear) discretization: G_d(z) = G(s) at s = c (z − 1)/(z + 1), with
/// c = 2/Ts, or c = ω_p / tan(ω_p Ts / 2) when prewarp_rad_s = ω_p > 0 (then G_d(e^{jω_p Ts})
/// = G(jω_p) exactly). With α = 1/c and M = (I − αA)⁻¹:
/// A_d = M (I + αA), B_d = 2α M B, C_d = C M, D_d = D + α C M B.
///
/// Usage: `StateSpace Kd = c2d_tustin(residualize_fast_modes(K, M_PI / Ts).sys, Ts);`
///
/// The state matrix is balanced first (exact similarity), so the solves with I − αA are
/// well scaled. Cost O(n³). See the file comment for why fast modes should be removed first.
/// \throws InvalidArgument for a discrete G, Ts ≤ 0, or ω_p ≥ π/Ts (tan undefined/negative);
///         NumericalFailure if I − αA is singular (a pole at s = c).
StateSpace c2d_tustin(const StateSpace& G, double Ts, double prewarp_rad_s = 0.0);

/// Result of residualize_fast_modes().
struct ResidualizationResult {
    StateSpace sys;             ///< the reduced model (slow modes only)
    VectorXcd removed_poles;    ///< the eigenvalues residualized
    double basis_condition = 1; ///< 2-norm condition number of the slow/fast basis [V_s V_f]
};

/// \brief Singular-perturbation residualization of the modes with |λ| > w_cut.
///
/// Mathematics: a real basis T = [V_s V_f] of the slow and fast invariant subspaces of A
/// block-diagonalizes the model: z_s' = A_s z_s + B_s u, z_f' = A_f z_f + B_f u,
/// y = C_s z_s + C_f z_f + D u. Setting z_f' = 0 (the fast transient is over within a
/// sample) gives (A_s, B_s, C_s, D − C_f A_f⁻¹ B_f): the DC gain is kept exactly and the
/// error at frequency ω is of order ω/|λ_f| relative to the fast path.
///
/// Usage: `auto r = residualize_fast_modes(K, M_PI / Ts); StateSpace Kr = r.sys;`
///
/// Algorithm: model balanced first; bases from two ordered Schur forms (slow first, fast
/// first), made real by an orthonormal basis of [Re U₁, Im U₁] (the selections are closed
/// under conjugation since they depend on |λ| only). Cost O(n³).
/// (A small local version; a general balanced truncation / residualization module is the
/// analysis issue's.)
/// \throws InvalidArgument for a discrete model, w_cut ≤ 0, or an unstable/marginal fast
///         mode (residualization needs Re λ < 0); NumericalFailure if the two subspaces are
///         nearly parallel (basis condition above 1e10: the split is not numerically meaningful).
ResidualizationResult residualize_fast_modes(const StateSpace& G, double w_cut);

}  // namespace dobshape
