#pragma once
/// \file reduction.hpp
/// \brief Minimal realization with a reported tolerance, and model-order reduction by
///        square-root balanced truncation and singular-perturbation residualization, with
///        the Hankel singular values that justify the order (used for the Q-filter of
///        Eq. (15): "the degree of the Q-filter is 4").
#include <string>

#include "lti/state_space.hpp"

namespace dobshape {

/// How the states beyond the kept order are removed.
enum class ReductionMethod {
    Truncation,      ///< drop the weak balanced states (exact at ω = ∞: D is kept)
    Residualization  ///< set their derivatives to zero (exact at ω = 0: the DC gain is kept)
};

/// Result of balanced_reduction() and minimal_realization().
struct ReductionResult {
    StateSpace sys;          ///< the reduced model (balanced coordinates)
    Eigen::VectorXd hsv;     ///< Hankel singular values of the input model, descending
    Index order = 0;         ///< order of sys
    /// Σ_{i>r} σ_i: ‖G − G_r‖∞ ≤ 2·tail_sum (Glover 1984; Enns 1984), ≥ σ_{r+1}.
    double tail_sum = 0.0;
    double error_bound = 0.0;  ///< 2·tail_sum
    double tolerance = 0.0;    ///< relative HSV threshold used (σ_i ≤ tolerance·σ_1 dropped), 0 if order was given
    Index staircase_removed = 0;  ///< states removed exactly by the orthogonal staircase (minreal) first
    double staircase_tolerance = 0.0;  ///< the staircase's rank tolerance (see minreal())
    ReductionMethod method = ReductionMethod::Truncation;
};

/// \brief Square-root balanced truncation / residualization of a stable continuous model
///        to order r.
///
/// Mathematics. With Gramians P = Lc Lcᵀ, Q = Lo Loᵀ (A P + P Aᵀ + B Bᵀ = 0,
/// Aᵀ Q + Q A + Cᵀ C = 0) and the SVD Loᵀ Lc = U Σ Vᵀ (Σ = diag σ_i, the Hankel singular
/// values), the projections T = Lc V_k Σ_k^{-1/2} and Tl = Σ_k^{-1/2} U_kᵀ Loᵀ (Tl T = I) give a
/// balanced realization (Tl A T, Tl B, C T, D) of the k states with σ_i > 0 (k = numerical
/// rank); its Gramians are both Σ_k. Truncation keeps the first r states (Tombs–Postlethwaite
/// 1987); residualization eliminates states r+1..k by setting their derivatives to zero:
/// A_r = A11 − A12 A22⁻¹ A21, B_r = B1 − A12 A22⁻¹ B2, C_r = C1 − C2 A22⁻¹ A21,
/// D_r = D − C2 A22⁻¹ B2 (Liu–Anderson 1989), which matches the DC gain. Both keep stability
/// and satisfy σ_{r+1} ≤ ‖G − G_r‖∞ ≤ 2 Σ_{i>r} σ_i.
///
/// Usage: `auto r = balanced_reduction(Q, 4); r.sys` is a 4-state model, `r.hsv` tells why.
///
/// Cost: two Lyapunov solves, two symmetric eigen-decompositions, one SVD: O(n³).
/// Source: M. S. Tombs, I. Postlethwaite, Int. J. Control 46 (1987) 1319–1330; K. Glover,
/// Int. J. Control 39 (1984) 1115–1193; Y. Liu, B. D. O. Anderson, Int. J. Control 50 (1989).
///
/// \param sys  continuous, asymptotically stable model (balanced first with balance())
/// \param r    target order, 0 ≤ r ≤ nx; states with σ_i at rounding level (≤ n·eps·σ_1) are
///             never kept, so the returned order may be smaller than r
/// \throws InvalidArgument if r is out of range or sys is discrete;
///         NumericalFailure if sys is unstable or a Gramian cannot be computed.
ReductionResult balanced_reduction(const StateSpace& sys, Index r,
                                   ReductionMethod method = ReductionMethod::Truncation);

/// \brief Minimal realization with a tolerance that is reported.
///
/// Step 1: the orthogonal staircase (minreal()) removes exactly uncontrollable/unobservable
/// states (rank tolerance staircase_tol, 0 = minreal's default n·eps·1e3 relative).
/// Step 2 (stable models only): balanced truncation of the states whose Hankel singular
/// value satisfies σ_i ≤ hsv_rel_tol·σ_1: these are near pole/zero cancellations that the
/// staircase cannot see; the error they make is bounded by 2 Σ σ_i (reported). Unstable
/// models stop after step 1 (hsv empty).
///
/// \param hsv_rel_tol relative Hankel threshold in (0, 1); the default 1e-8 is ~1e8·eps: a
///        state whose Hankel value is that small changes the response by less than 2e-8
///        relative per state, below anything a plot or printed coefficient can see, and well
///        above the ~n·eps·cond rounding level of the Gramians.
/// \throws InvalidArgument if hsv_rel_tol ∉ (0, 1).
ReductionResult minimal_realization(const StateSpace& sys, double hsv_rel_tol = 1e-8, double staircase_tol = 0.0);

/// Order suggested by the Hankel singular values: the number of σ_i > rel_tol·σ_1.
Index hsv_order(const Eigen::VectorXd& hsv, double rel_tol);

}  // namespace dobshape
