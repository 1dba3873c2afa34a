#pragma once
/// \file reconstructed.hpp
/// \brief A reconstructed design, **ours and not the paper's**: weights found by a small,
///        deterministic grid search that keeps the intent stated in Sec. 3 and tries to meet
///        its stated outcomes.
///
/// Mathematics. Both weights invert the plant's resonance with a pair of lightly damped zeros
/// at \f$\omega_n\f$ (as the printed weights of Eq. (13) do, with zero damping \f$\zeta_z\f$) and
/// impose a target loop:
/// \f[ L_{DOB}(s) = g\,\frac{\omega_p^2}{s^2 + 2\zeta_p\omega_p s + \omega_p^2}\cdot
///        \frac{s^2 + 2\zeta_z\omega_n s + \omega_n^2}{s^2 + 2\zeta\omega_n s + \omega_n^2},\qquad
///     g = 10^{3/20}\ \text{(DC gain 3 dB)}, \f]
/// \f[ L_x(s) = \frac{a}{s + \omega_1}\cdot\frac{\omega_h^2}{s^2 + 1.4\,\omega_h s + \omega_h^2}\cdot
///        \frac{s^2 + 2\zeta_z\omega_n s + \omega_n^2}{s^2 + 2\zeta\omega_n s + \omega_n^2},\qquad
///     \omega_1 = 2\pi\cdot 1\ \mathrm{Hz}, \f]
/// with \f$a\f$ set so that \f$|L_x|\f$ crosses 0 dB at 100 Hz (−20 dB/decade from 1 Hz to the
/// crossover). The weights are \f$W_1 = L / G_x\f$, \f$W_2 = 1\f$. The search runs over
/// \f$\omega_p, \zeta_p, \zeta_z, \omega_h\f$ on fixed grids (no randomness). Feedback channel: the
/// largest \f$\varepsilon_{\max}\f$ among the candidates whose loop (without DOB) stays stable over a
/// 7 x 3 grid of the parameter box of Sec. 4. DOB channel, ranked in tiers: box-stable with the DOB
/// in both readings of Fig. 3, then \f$\varepsilon_{\max} \ge 0.626\f$; within a tier the Q-filter
/// cut-off (−3 dB below |Q(0)|) nearest to 50 Hz (or, below 0.626, the largest \f$\varepsilon_{\max}\f$).
///
/// Usage: `const ReconstructedDesign& r = reconstructed_design();` then `r.dob`, `r.x` as for
/// paper_design(). Cost: one ncfsyn per grid point (a few hundred CARE pairs of order ≤ 7);
/// computed once on first use.
#include <string>
#include <vector>

#include "case_study.hpp"
#include "synthesis/dob.hpp"
#include "synthesis/loop_shaping.hpp"

namespace dobshape::paper {

/// Parameters of the reconstructed weights (see the file comment).
struct ReconstructedParameters {
    double dc_gain = 1.4125375446227544;  ///< g = 10^(3/20): 3 dB, as stated in Sec. 3
    double wp = 0.0;       ///< [rad/s] L_DOB low-pass corner
    double zeta_p = 0.0;   ///< L_DOB low-pass damping
    double zeta_z = 0.0;   ///< damping of the W_DOB1 zeros at wn (inverting the resonance)
    double zeta_zx = 0.0;  ///< damping of the W_x1 zeros at wn
    double w1 = 0.0;       ///< [rad/s] start of the −20 dB/decade slope of L_x (1 Hz)
    double wc = 0.0;       ///< [rad/s] crossover of L_x (100 Hz)
    double wh = 0.0;       ///< [rad/s] high-frequency roll-off of L_x
};

/// W_DOB1 and W_x1 for a parameter set (W_DOB2 = W_x2 = 1).
TransferFunction recon_w_dob1(const ReconstructedParameters& p, const PlantParameters& plant = {});
TransferFunction recon_w_x1(const ReconstructedParameters& p, const PlantParameters& plant = {});

/// −3 dB cut-off [Hz] of a low-pass SISO model: the first frequency where |H| falls below
/// |H(0)|/√2, interpolated in log frequency on a 400-point-per-decade grid from 0.01 Hz.
/// \throws NumericalFailure if |H| never falls below that level up to 1 MHz.
double cutoff_hz(const StateSpace& H);

/// Largest real part of the closed-loop poles (inputs [r; d_out]) over an n_wn x n_zeta grid of
/// the box \f$\omega_n \in [0.85, 1.15]\,\omega_{n0}\f$, \f$\zeta \in [0.95, 1.05]\,\zeta_0\f$ (Sec. 4), with the
/// controller of Fig. 3 designed for the nominal plant (K_dob == nullptr: without DOB). A direct
/// eigenvalue check of the box, not the structured singular value. \pre n_wn, n_zeta >= 2.
double box_abscissa(const StateSpace& K_x, const StateSpace* K_dob, Fig3Reading reading, int n_wn, int n_zeta);

/// The same for a fixed controller C (inputs [r; y], from dob_controller() or any other
/// construction): the largest real part of the closed-loop poles over the n_wn x n_zeta grid of
/// the box (the edges included). box_abscissa() is this with C = dob_controller(G_x, K_x, K_dob).
double box_abscissa_controller(const StateSpace& C, int n_wn, int n_zeta);

/// The reconstructed design and the outcomes used to select it.
struct ReconstructedDesign {
    ReconstructedParameters params;
    LoopShapingDesign dob, x;       ///< as in PaperDesign, for the reconstructed weights
    double eps_max = 0.0;           ///< ε_max(G_s) = min of the two channels
    double q_dc = 0.0;              ///< |Q(0)|
    double q_cutoff_hz = 0.0;       ///< −3 dB cut-off of Q
    double ldob_cutoff_hz = 0.0;    ///< −3 dB bandwidth of L_DOB
    double lx_crossover_hz = 0.0;   ///< |L_x| = 1
    std::size_t candidates = 0;     ///< grid points evaluated
    std::size_t failed = 0;         ///< grid points where synthesis failed
    bool box_stable = false;        ///< the selected design passed the 7 x 3 box check (both readings)
};

/// Runs the search once (thread-safe static) and returns the selected design.
const ReconstructedDesign& reconstructed_design();

}  // namespace dobshape::paper
