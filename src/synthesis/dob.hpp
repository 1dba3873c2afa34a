#pragma once
/// \file dob.hpp
/// \brief The disturbance observer built from a loop-shaping controller: the Q-filter of
///        Eqs. (9)/(10), K_DOB back from Q (Eq. 8), and the two readings of Fig. 3.
///
/// Feedback convention: positive feedback, u = K y (as everywhere in dobshape). With a
/// reference r the feedback controller acts on y − r: u_x = K_x (y − r).
///
/// Fig. 3 is given only as a caption, so two readings are provided, both written down:
///  - Reading (a), InnerLoop: the DOB is a second feedback path beside K_x,
///        u = K_x (y − r) + K_DOB y,
///    output sensitivity S_a = (1 − G K_x − G K_DOB)⁻¹.
///  - Reading (b), Classical: the DOB structure of Fig. 1(b), u = (1 − Q)⁻¹ (u_x − Q G⁻¹ y).
///    With Eq. (10), (1 − Q)⁻¹ = 1 − K_DOB G and −(1 − Q)⁻¹ Q G⁻¹ = K_DOB (Eq. 8), so
///        u = (1 − K_DOB G) K_x (y − r) + K_DOB y,
///    which is proper, and S_b = (1 − G K_DOB)⁻¹ (1 − G K_x)⁻¹ (SISO: the product of the
///    two channels' sensitivities).
#include "lti/state_space.hpp"

namespace dobshape {

/// Eq. (10) (SISO) and Eq. (9) for square MIMO plants, in state space:
/// Q = −K G (I − K G)⁻¹. Eq. (9), Q = K (K − Ñ⁻¹M̃)⁻¹, reduces to this since Ñ⁻¹M̃ = G⁻¹:
/// K (K − G⁻¹)⁻¹ = K G (K G − I)⁻¹.
/// Realized as −(I − K G)⁻¹ K G (a single copy of the series K G closed through a static I):
/// order nx(K) + nx(G), which is minimal when K G is; callers wanting the minimal order apply
/// minreal(). (An earlier realization formed K G twice, doubling the order before minreal.)
/// Cost: one series and one feedback interconnection, O((nx(K) + nx(G))²) memory.
/// \throws InvalidArgument for non-square or mismatched systems; NumericalFailure if the
///         loop is ill-posed.
StateSpace q_filter(const StateSpace& G, const StateSpace& K_dob);

/// Eq. (8): K_DOB = −(I − Q)⁻¹ Q G⁻¹, evaluated pointwise at s: returns K_DOB(s) given Q(s)
/// and G(s) (G⁻¹ is improper for a strictly proper plant, so no state-space form is formed).
MatrixXcd k_dob_from_q(const MatrixXcd& Q, const MatrixXcd& G);

/// Which reading of Fig. 3 (see the file comment).
enum class Fig3Reading { InnerLoop, Classical };

/// The two-degree-of-freedom controller u = C [r; y] of Fig. 3 (positive feedback in y).
/// Without DOB (K_dob == nullptr): u = K_x (y − r).
///
/// Realizations (continuous or discrete, as G): without DOB, K_x's own states. Reading (b):
/// u = u_x + K_DOB (y − G u_x), one copy each of K_x, G and K_DOB (the expanded sum
/// (I − K_DOB G) u_x + K_DOB y would hold two copies of K_DOB, whose difference is hidden).
/// Reading (a): the two channels side by side, u = K_x (y − r) + K_DOB y, with the modes at
/// zero frequency (s = 0, z = 1) that u does not see removed by remove_dc_hidden_modes(): when
/// both K_x and K_DOB have an integrator, the map [r; y] → u = [−K_x, K_x + K_DOB] needs one
/// integrator per independent direction of the summed residues, and the side-by-side form
/// holds one per channel; the extra one would be a closed-loop pole at s = 0 in every loop.
/// So the reading-(a) controller passes the PBH test at zero frequency (dc_pbh()); reading (b)
/// is returned as built (with integrators in both channels the controller has a double pole
/// at s = 0 from (I − K_DOB G) K_x, seen and reached, not a hidden one).
StateSpace dob_controller(const StateSpace& G, const StateSpace& K_x, const StateSpace* K_dob, Fig3Reading reading);

/// The closed loop of G with a controller from dob_controller(): inputs [r; d_out],
/// outputs [y; u], where y = G u + d_out.
StateSpace dob_closed_loop(const StateSpace& G, const StateSpace& controller);

/// Output sensitivity d_out → y of Fig. 8 for a reading (K_dob == nullptr: without DOB).
StateSpace dob_output_sensitivity(const StateSpace& G, const StateSpace& K_x, const StateSpace* K_dob,
                                  Fig3Reading reading);

}  // namespace dobshape
