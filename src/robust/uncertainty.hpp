#pragma once
/// \file uncertainty.hpp
/// \brief Real parametric uncertainty of the second-order plant of Eq. (11) as an upper LFT,
///        and the closed loop seen by the uncertainty (the μ problem of Fig. 9).
///
/// Mathematics. Eq. (11), G(s) = k ωn² / (s² + 2ζωn s + ωn²), with the Sec. 4 variations
/// ωn = ωn0 (1 + a δ1), ζ = ζ0 (1 + b δ2) (a = 0.15, b = 0.05, δi real in [−1, 1]).
/// With the states x1 = y/k and x2 = ẋ1/ωn the plant reads
///     ẋ = ωn v,   v = [x2; u − x1 − 2ζ x2],   y = k x1,
/// so ωn multiplies the 2-vector v (δ1 enters twice: it carries both ωn² and 2ζωn) and ζ
/// enters once. With z1 = ωn0 v, w1 = δ1 z1, z2 = x2, w2 = δ2 z2:
///     ẋ  = ωn0 A0 x + a w1 − 2ζ0 b ωn0 e2 w2 + ωn0 e2 u,
///     z1 = ωn0 A0 x − 2ζ0 b ωn0 e2 w2 + ωn0 e2 u,    z2 = e2ᵀ x,    y = k e1ᵀ x,
/// with A0 = [0 1; −1 −2ζ0], e1 = [1; 0], e2 = [0; 1]. This is exact (no linearization) and
/// uses the smallest repetition the algebra allows: Δ = diag(δ1 I2, δ2 I1).
/// G_δ = F_u(P, Δ) = P22 + P21 Δ (I − P11 Δ)⁻¹ P12; P11 is nilpotent, so every Δ is well posed.
///
/// Usage:
/// \code
/// const UncertainPlant up = second_order_parametric_lft({7.708, 510.5, 0.0035, 0.15, 0.05});
/// StateSpace Gd = upper_lft(up.P, up.structure_matrix(VectorXd::Constant(2, 0.3)), up.ndelta());
/// StateSpace M  = uncertain_closed_loop(up, dob_controller(G, Kx, &Kdob, Fig3Reading::Classical));
/// \endcode
/// Cost: O(n³) in the closed-loop order. Source: the LFT modelling of real parameters as in
/// Zhou, *Essentials of Robust Control* (1998), ch. 9; Skogestad–Postlethwaite (2005) §7.7.
#include <vector>

#include "lti/state_space.hpp"

namespace dobshape {

/// A second-order plant of Eq. (11) with relative variations of ωn and ζ.
struct SecondOrderUncertainty {
    double k = 0.0;         ///< DC gain
    double wn = 0.0;        ///< nominal natural frequency ωn0 [rad/s], > 0
    double zeta = 0.0;      ///< nominal damping ratio ζ0, > 0
    double wn_rel = 0.0;    ///< a: ωn = ωn0 (1 + a δ1)
    double zeta_rel = 0.0;  ///< b: ζ = ζ0 (1 + b δ2)
};

/// The plant with the δ channels exposed: inputs [w (ndelta); u], outputs [z (ndelta); y].
struct UncertainPlant {
    StateSpace P;
    std::vector<Index> repetitions;  ///< repetition of each real scalar δi (here {2, 1})
    Index ndelta() const;            ///< Σ repetitions
    /// diag(δ1 I_r1, δ2 I_r2, …) for a parameter vector δ.
    MatrixXd structure_matrix(const VectorXd& delta) const;
};

/// The exact upper-LFT model of the file comment.
/// \throws InvalidArgument unless wn > 0, zeta > 0, k ≠ 0, all finite and wn_rel, zeta_rel ≥ 0.
UncertainPlant second_order_parametric_lft(const SecondOrderUncertainty& u);

/// The perturbed plant written directly, G(s) with ωn0(1 + a δ1), ζ0(1 + b δ2), in the
/// companion form (x1 = y/k): an independent route for checking the LFT.
/// Valid for every real δ: the coefficients ωn², 2ζωn are polynomials in δ, and the LFT is
/// the same polynomial identity, so a ray search may leave the physical box (ωn ≤ 0 or
/// ζ ≤ 0 beyond |δ1| = 1/a, |δ2| = 1/b) when the margin is that large.
/// \throws InvalidArgument if δ is not finite.
StateSpace second_order_perturbed(const SecondOrderUncertainty& u, double delta1, double delta2);

/// Upper LFT F_u(P, Δ) for a static Δ (nw × nw, nw = the first nw inputs and outputs of P).
/// \throws InvalidArgument on dimensions; NumericalFailure if I − P11(∞) Δ is singular.
StateSpace upper_lft(const StateSpace& P, const MatrixXd& Delta, Index nw);

/// The closed loop seen by Δ: M = F_l(P, K_y) where K_y is the y → u part of a controller
/// [r; y] → u from dob_controller() (r = 0, positive feedback u = K_y y). Inputs w, outputs z.
StateSpace uncertain_closed_loop(const UncertainPlant& up, const StateSpace& controller_ry);

/// A(δ) = A_M + B_M Δ (I − D_M Δ)⁻¹ C_M: the closed-loop A matrix with the loop w = Δ z closed.
MatrixXd closed_loop_a(const StateSpace& M, const MatrixXd& Delta);

}  // namespace dobshape
