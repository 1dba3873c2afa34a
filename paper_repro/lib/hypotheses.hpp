#pragma once
/// \file hypotheses.hpp
/// \brief Two hypotheses about how the paper's Figs. 7–9 were computed, and how much the
///        Fig. 7 verdict depends on the unknown disturbance: the pieces shared by
///        gen_hypotheses, gen_disturbance_sweep and the tests.
///
/// 1. *The printed Q.* Eq. (15) put into the classical DOB (reading (b) of Fig. 3, the
///    structure of Fig. 1(b)) beside K_x:
///    \f$ u = (1 - Q)^{-1}(u_x - Q G_x^{-1} y) \f$, \f$ u_x = K_x (y - r) \f$. The printed Q has
///    Q(0) = 1 (both constant terms 3.1e11) and relative degree 3 ≥ 2 (that of G_x, Eq. 11),
///    so \f$ Q G_x^{-1} \f$ is proper; it is realized by classical_dob_controller() from zeros
///    and poles (1 − Q has its zero at s = 0 exact, so the controller carries an exact
///    integrator). With the nominal plant the output sensitivity is
///    \f$ S = (1 - Q)(1 - G_x K_x)^{-1} \f$: the check against Eq. (15) evaluated directly.
/// 2. *An integrator in W_DOB1.* K_DOB = W_DOB1 K_DOB∞ W_DOB2 carries the poles of W_DOB1, so
///    a pole of W_DOB1 at s = 0 gives K_DOB an integrator and Q(0) = 1 (with Eq. (10),
///    \f$ Q = -L/(1 - L) \to 1 \f$ as \f$ |L(0)| \to \infty \f$). The printed W_DOB1 has a complex pole
///    pair (|p| = 505.5 rad/s, ζ = 0.77), so "its slowest pole moved to 0" has no unique
///    meaning; integral_w_dob1_variants() lists the changes tried and why.
///    In reading (b) dob_controller() realizes \f$ u = u_x + K_{DOB}(y - G_x u_x) \f$ with one copy
///    each of K_x, G_x and K_DOB, so an integrating K_DOB leaves no hidden mode at s = 0.
///
/// Every loop is evaluated exactly like the paper's loops in gen_fig7, gen_fig8, gen_fig9:
/// tracking error on the calibrated Fig. 7 scenario at 40 kHz (time_study.hpp), output
/// sensitivity on the Fig. 8 grid, mixed μ and the brute-force margin on the ωn ± 15 %,
/// ζ ± 5 % box (uncertainty.hpp, mu.hpp).
#include <cstdint>
#include <string>
#include <vector>

#include "lti/state_space.hpp"
#include "lti/transfer_function.hpp"
#include "robust/mu.hpp"
#include "sim/sampled_data.hpp"
#include "time_study.hpp"

namespace dobshape::paper::hypotheses {

/// The classical DOB of reading (b) with the printed Eq. (15) Q and the paper's K_x
/// (inputs [r; y], output u; positive feedback).
StateSpace printed_q_classical_controller();


/// The output sensitivity d_out → y of a controller [r; y] → u in the loop with G_x.
StateSpace sensitivity_of_controller(const StateSpace& controller);

/// The Fig. 8 numbers of a loop (same grid as gen_fig8: 0.1 Hz..10 kHz, 1500 log points plus
/// the refinement at the lightly damped poles and zeros of S and of K_x alone's S_0).
struct SensitivityNumbers {
    double peak_db = 0.0, peak_hz = 0.0;   ///< ‖S‖∞ (hinf_norm) and where
    double lowfreq_worst_db = 0.0;         ///< max over grid points f ≤ 50 Hz of 20 log10 |S/S_0|
    double ratio_1hz_db = 0.0;             ///< 20 log10 |S/S_0| at 1 Hz
    std::vector<double> f_hz, s_db, ratio_db;  ///< the curve on the grid
};
/// \throws NumericalFailure if the nominal loop is unstable or the H∞ norm fails.
SensitivityNumbers sensitivity_numbers(const StateSpace& controller);

/// The Fig. 7 numbers of a loop under the Fig. 6/7 conditions of time_study.hpp.
struct TrackingNumbers {
    double err = 0.0;      ///< max |y − r| for t ≥ t_from, 40 kHz sampled-data loop [m]
    double err_ct = 0.0;   ///< the same for the continuous loop on the same inputs [m]
    double rho = 0.0;      ///< max |eig| of the discrete closed loop
    SimulationRecord sd;   ///< the 40 kHz run
};
/// Brings the controller to 40 kHz with discrete_controller() (residualize, Tustin), closes the
/// loop with the ZOH plant and runs the scenario. \throws NumericalFailure if the discrete loop
/// is unstable.
TrackingNumbers tracking_numbers(const StateSpace& controller, const Scenario& sc, double t_from, bool continuous = true);

/// The Fig. 9 numbers of a loop: mixed μ (Δ = diag(δ1 I2, δ2), real) on a log grid
/// 1..1e5 rad/s of n_base points refined at the closed loop's lightly damped modes and once
/// around the peaks (±1 %, 201 points; mu_sweep refines each peak by golden section), and the brute-force margin from closed-loop eigenvalues
/// of the directly perturbed plant along n_rays rays.
struct RobustNumbers {
    MuSweep sweep;
    RayMargin ray;
};
RobustNumbers robust_numbers(const StateSpace& controller, std::size_t n_base, int n_rays);

/// A modified W_DOB1 tried as the hypothesis of an integrator.
struct WeightVariant {
    std::string id;           ///< short name, used in data files
    std::string description;  ///< what was changed, and why it was tried
    TransferFunction w;       ///< the modified W_DOB1
};
/// The changes of the printed W_DOB1 tried (the first is the primary hypothesis):
///  - "a0_zero": the denominator's constant term 4.6e11 set to 0 (one printed coefficient;
///    poles 0 and −1.4e9/1.8e6 = −777.8 rad/s, numerator and the gain above the pair unchanged);
///  - "pair_to_s_s_plus_p": the complex pair replaced by s (s + |p|) (the pair's magnitude kept
///    by the remaining real pole);
///  - "pi_a_1", "pi_a_10", "pi_a_100": the printed W_DOB1 times (s + a)/s (the textbook
///    integral-action factor, changes W_DOB1 only below about a rad/s).
std::vector<WeightVariant> integral_w_dob1_variants();

/// The coefficient-by-coefficient comparison with Eq. (15) used by gen_fig5: the order-4
/// balanced truncation of a minimal Q, its transfer function with a monic denominator,
/// and max over the six printed coefficients (a3, a2, a1, a0, b1, b0) of |ours − printed| in
/// half-units of the printed second significant digit.
struct CoefficientMatch {
    bool formed = false;          ///< false when Q has fewer than 4 states
    double worst_half_units = 0.0;
    Poly num4, den4;              ///< of the order-4 truncation (num padded to den's length)
};
/// \throws InvalidArgument unless SISO.
CoefficientMatch q_coefficients_against_printed(const StateSpace& Q_minimal);

}  // namespace dobshape::paper::hypotheses
