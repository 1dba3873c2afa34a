#pragma once
/// \file baseline.hpp
/// \brief The classical DOB baseline beside the loop-shaping DOB on the paper's case study:
///        binomial Q_{3,2} (relative degree 2 = that of G_x, Eq. 11) with its −3 dB frequency
///        at 50 Hz, the nominal-inverse structure u = (1 − Q)⁻¹(u_x − Q G_x⁻¹ y), the same
///        K_x (Eq. 14, feedback channel) in both loops.
///
/// Compared (all computed): ‖S‖∞ of the output sensitivity d_out → y, |S| at 1 Hz and 10 Hz
/// and the improvement over K_x alone, and the brute-force robust-stability margin k_max over
/// the box ωn ±15 %, ζ ±5 % (k_max ≥ 1: stable on the whole box), for the classical DOB, the
/// loop-shaping DOB in both readings of Fig. 3, and K_x alone.
#include <string>
#include <vector>

#include "lti/state_space.hpp"
#include "lti/transfer_function.hpp"
#include "sim/sampled_data.hpp"

namespace dobshape::paper {

/// The baseline's design choices, stated once.
inline constexpr int kBaselineOrder = 3;          ///< n of Q_{n,r}
inline constexpr int kBaselineRelDegree = 2;      ///< r of Q_{n,r} (= relative degree of G_x)
inline constexpr double kBaselineCutoffHz = 50.0; ///< −3 dB frequency of Q (a chosen target)

struct LoopNumbers {
    std::string name;
    StateSpace controller;        ///< inputs [r; y] → u
    StateSpace S;                 ///< d_out → y
    double abscissa = 0.0;        ///< max Re of the nominal closed-loop poles
    double s_peak = 0.0, s_peak_hz = 0.0;
    double s_1hz = 0.0, s_10hz = 0.0;  ///< |S| at 1 Hz and 10 Hz
    double rs_k_max = 0.0;        ///< brute-force margin on the ωn/ζ box (+inf: none found up to k_hi)
};

struct BaselineComparison {
    double tau = 0.0;             ///< time constant of Q_c [s]
    TransferFunction Qc;          ///< binomial Q-filter
    Zpk Qc_zpk;                   ///< the same, n-fold pole exact
    double qc_cutoff_hz = 0.0;    ///< measured −3 dB frequency of Q_c (minus3db_frequency)
    double q_ls_cutoff_hz = 0.0;  ///< −3 dB frequency of the loop-shaping Q (Eq. 10)
    double rs_k_hi = 0.0;         ///< scan range of the brute-force margin
    std::vector<LoopNumbers> loops;  ///< K_x alone, classical DOB, loop-shaping (b), loop-shaping (a)
};

/// Computes the comparison (with the robust-stability margins when \p with_rs).
BaselineComparison baseline_comparison(bool with_rs = true, int n_rays = 48);

/// The time-domain side of the comparison, under the conditions of Figs. 6/7 (time_study.hpp):
/// the same 40 kHz sample rate, the same controller discretization (residualize the modes
/// above Nyquist, then Tustin), the same one-track step and the same disturbance (its corner
/// calibrated on the no-DOB loop to the 13 nm of Sec. 4, seed kDisturbanceSeed), the same
/// steady-state window t ≥ t_steady (settling_time() of the three Fig. 7 loops). The classical
/// DOB loop enters only as one more controller; it does not move the window or the
/// calibration, so the three Fig. 7 numbers are those of gen_fig7.
struct BaselineTimeLoop {
    std::string name;
    SimulationRecord sd;          ///< the 40 kHz sampled-data run
    SimulationRecord ct;          ///< the continuous loop on the same inputs (cross-check)
    double rho = 0.0;             ///< max |eig| of the discrete closed loop
    double settle_s = 0.0;        ///< own disturbance-free settling time into kSteadyBand
    double err = 0.0, err_ct = 0.0;     ///< max |y − r| for t ≥ t_steady [m]
    double agree = 0.0, agree_tol = 0.0;  ///< max |y_sd − y_ct| and its first-order bound [m]
    Index controller_order = 0;   ///< discrete controller order
};
struct BaselineTimeStudy {
    double t_steady = 0.0;        ///< start of the steady-state window [s]
    double corner_hz = 0.0;       ///< calibrated disturbance corner [Hz]
    std::vector<BaselineTimeLoop> loops;  ///< no DOB, loop-shaping (b), loop-shaping (a), classical
};

/// Runs the time study. \p classical_controller is the continuous classical DOB controller
/// (BaselineComparison::loops[1].controller). Cost: one calibration (≈ 30 runs of 4e5 samples
/// of the no-DOB loop) plus eight runs; about a second.
BaselineTimeStudy baseline_time_study(const StateSpace& classical_controller);

}  // namespace dobshape::paper
