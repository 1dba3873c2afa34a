#pragma once
/// \file hidden_modes.hpp
/// \brief Hidden modes at zero frequency (s = 0, or z = 1 in discrete time): the PBH test
///        there, and their exact removal.
///
/// A mode at zero frequency that the input does not reach or the output does not see is a
/// closed-loop eigenvalue at s = 0 (z = 1) in every loop the model is part of: no stability
/// check can tell it from a marginal loop. It arises when two channels with an integrator each
/// feed one output (reading (a) of Fig. 3, dob.hpp): the parallel realization holds two
/// integrators where the transfer function needs one.
#include "lti/state_space.hpp"

namespace dobshape {

/// The PBH test at zero frequency (λ₀ = 0 continuous, λ₀ = 1 discrete), on the power-of-two
/// balanced realization (an exact similarity): the smallest singular values of
/// \f$[A - \lambda_0 I;\ C]\f$ (observability) and \f$[A - \lambda_0 I,\ B]\f$
/// (controllability), each divided by the Frobenius norm of its matrix. 0 means a hidden mode
/// at λ₀ exactly; a value at the rounding level (~n·eps) one that cannot be told from it.
/// 1 for a model without states.
struct DcPbh {
    double observability = 1.0;    ///< σ_min([A − λ₀I; C]) / ‖[A − λ₀I; C]‖_F
    double controllability = 1.0;  ///< σ_min([A − λ₀I, B]) / ‖[A − λ₀I, B]‖_F
};

/// See DcPbh.
DcPbh dc_pbh(const StateSpace& G);

/// Result of remove_dc_hidden_modes().
struct DcReduction {
    StateSpace sys;                    ///< the reduced model (G itself, untouched, when nothing was removed)
    Index removed_unobservable = 0;    ///< states removed as unobservable at λ₀
    Index removed_uncontrollable = 0;  ///< states removed as uncontrollable at λ₀
    double tolerance = 0.0;            ///< the relative rank tolerance used
    /// Largest relative singular value among the removed directions (≤ tolerance): the
    /// removal is exact for a model whose A, B, C differ from the balanced G's by at most this
    /// times their norm (see remove_dc_hidden_modes()).
    double backward_error = 0.0;
};

/// Removes exactly the unobservable and uncontrollable modes at zero frequency (λ₀ = 0
/// continuous, λ₀ = 1 discrete) and no other state: a structured, partial minimal
/// realization, not a general minreal().
///
/// Method, on the power-of-two balanced realization: let V_n span the right singular vectors
/// of \f$M = [A - \lambda_0 I;\ C]\f$ with singular values ≤ rel_tol·‖M‖_F, and V_r the others
/// (orthonormal, V_r ⊥ V_n). In the coordinates x = V_r ξ + V_n η,
/// \f[ \dot\xi = V_r^T A V_r\, \xi + V_r^T A V_n\, \eta + V_r^T B u,\qquad
///     y = C V_r\, \xi + C V_n\, \eta + D u, \f]
/// and \f$V_r^T A V_n = V_r^T (A - \lambda_0 I) V_n\f$ and \f$C V_n\f$ are bounded by the
/// removed singular values, so η neither reaches ξ nor y up to that size: the model
/// \f$(V_r^T A V_r, V_r^T B, C V_r, D)\f$ is the exact reduction of a model within
/// backward_error·‖M‖_F of G. This is repeated until no such singular value remains (a Jordan
/// chain of hidden modes at λ₀ is removed one level per step), then the same for the
/// controllability side on \f$[A - \lambda_0 I,\ B]\f$ (left singular vectors). Orthogonal
/// transformations only. On return, no singular value of the result's
/// \f$[A - \lambda_0 I;\ C]\f$ or \f$[A - \lambda_0 I,\ B]\f$ is ≤ rel_tol times its norm.
/// Cost: one SVD of an (n + p) × n matrix per removed level, O(n³).
/// \param rel_tol relative rank tolerance; 0 means minreal()'s default n·eps·1e3 (a mode
///        within that of λ₀ that is that weakly seen cannot be told from a hidden one in
///        double precision: the realization's own rounding is n·eps·‖M‖).
DcReduction remove_dc_hidden_modes(const StateSpace& G, double rel_tol = 0.0);

}  // namespace dobshape
