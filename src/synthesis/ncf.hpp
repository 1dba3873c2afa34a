#pragma once
/// \file ncf.hpp
/// \brief Normalized left coprime factorization and the maximum stability margin,
///        Eqs. (1), (5) and (6) of the paper.
#include "linalg/care.hpp"
#include "lti/state_space.hpp"

namespace dobshape {

/// Normalized left coprime factors G = M̃⁻¹ Ñ (Eq. 1) with [Ñ M̃] co-inner.
struct LeftCoprimeFactors {
    StateSpace N;   ///< Ñ
    StateSpace M;   ///< M̃ (biproper)
    StateSpace NM;  ///< [Ñ M̃] in one realization (inputs: u then y)
    MatrixXd H;     ///< output injection −(B Dᵀ + Z Cᵀ) R⁻¹, in the plant's state coordinates
    MatrixXd R_sqrt;  ///< R^{1/2}, R = I + D Dᵀ
};

/// The maximum stability margin and the two Riccati solutions of Eq. (6).
struct NcfMargin {
    double gamma_min = 0.0;  ///< Eq. (5): (1 + ρ(XZ))^{1/2}
    double eps_max = 0.0;    ///< 1 / gamma_min
    MatrixXd X, Z;           ///< solutions of the two Riccati equations (6)
    MatrixXd R, S;           ///< R = I + D Dᵀ, S = I + Dᵀ D
    CareResult care_x, care_z;  ///< diagnostics of the two CARE solves
};

/// Solves the two Riccati equations of Eq. (6) for the realization (A, B, C, D) and returns
/// γ_min, ε_max of Eq. (5):
/// \f[ \tilde A Z + Z \tilde A^T - Z C^T R^{-1} C Z + B S^{-1} B^T = 0,\quad
///     \tilde A^T X + X \tilde A - X B S^{-1} B^T X + C^T R^{-1} C = 0,\quad
///     \tilde A = A - B S^{-1} D^T C. \f]
/// \pre sys is continuous-time; (A, B) stabilizable and (C, A) detectable.
/// \throws InvalidArgument for a discrete or empty system; NumericalFailure with the CARE's
///         reason when either equation has no stabilizing solution.
NcfMargin ncf_margin(const StateSpace& sys);

/// Normalized left coprime factorization of Eq. (1) (Zhou, Essentials of Robust Control,
/// Thm. 13.xx; Skogestad & Postlethwaite Eq. 4.xx): with H = -(B Dᵀ + Z Cᵀ) R⁻¹,
/// Ñ = (A + H C, B + H D, R^{-1/2} C, R^{-1/2} D),  M̃ = (A + H C, H, R^{-1/2} C, R^{-1/2}).
LeftCoprimeFactors normalized_lcf(const StateSpace& sys, const NcfMargin& margin);
LeftCoprimeFactors normalized_lcf(const StateSpace& sys);

/// Second, independent route to ε_max (Eq. 5, left side): the Hankel norm of [Ñ M̃],
/// ε_max = (1 − ‖[Ñ M̃]‖_H²)^{1/2}, from the Gramians of the factor realization.
double eps_max_hankel(const LeftCoprimeFactors& f);

}  // namespace dobshape
