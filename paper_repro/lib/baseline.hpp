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

}  // namespace dobshape::paper
