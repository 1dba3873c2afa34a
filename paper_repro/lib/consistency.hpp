#pragma once
/// \file consistency.hpp
/// \brief Which of the paper's stated outcomes can hold together: a family of DOB weights
///        (ours) with and without integral action, designed by the paper's procedure
///        (γ = 1.1 γ_min, Sec. 3), each design scored against every stated outcome of Secs. 3–4.
///
/// The family. W_DOB2 = 1 and
/// \f[ W_{DOB1}(s) = c\,\frac{s^2 + 2\zeta_z\omega_n s + \omega_n^2}{(s + \omega_i)(s + \omega_p)}, \f]
/// so that away from the resonance \f$L_{DOB} = G_x W_{DOB1} \approx k\omega_n^2 c/((s+\omega_i)(s+\omega_p))\f$:
/// flat at its DC gain \f$g_0\f$ below \f$\omega_i\f$, −20 dB/decade to \f$\omega_p\f$, −40 dB/decade above.
/// The zeros invert the plant's resonance with damping \f$\zeta_z\f$ (as the printed W_DOB1 of
/// Eq. (13) does). Parameters: the 0 dB crossover \f$f_c\f$ ("gain"), the roll-off corner
/// \f$\omega_p = r\,\omega_c\f$ ("corner"), and the DC gain \f$g_0\f$ ("integral action":
/// \f$g_0 = \infty\f$ puts \f$\omega_i = 0\f$, an integrator in W_DOB1 and hence in K_DOB).
/// For finite \f$g_0\f$, \f$\omega_i\f$ solves the two-pole approximation
/// \f$g_0\omega_i\omega_p = |j\omega_c + \omega_i|\,|j\omega_c + \omega_p|\f$, i.e.
/// \f$\omega_i = \omega_c\sqrt{(\omega_c^2+\omega_p^2)/(g_0^2\omega_p^2-\omega_c^2-\omega_p^2)}\f$
/// (needs \f$g_0 > \sqrt{1 + 1/r^2}\f$); c then makes \f$|L_{DOB}(j\omega_c)| = 1\f$ exactly. The
/// outcomes are measured on the resulting design, not assumed from the parameters.
///
/// The feedback channel: either the printed W_x1 of Eq. (13), or W_x1 with integral action
/// (recon_w_x1() of reconstructed.hpp with \f$\omega_1 = 0\f$: \f$L_x\f$ = a/s times a roll-off and the
/// resonance inverse, 0 dB at 100 Hz), its roll-off and zero damping chosen by the largest
/// \f$\varepsilon_{\max}\f$ among box-stable candidates.
///
/// Usage: `const ConsistencySweep& s = consistency_sweep();` (computed once per process;
/// ~0.1 s per design). The larger grid is `consistency_sweep(SweepSize::Full)`.
#include <array>
#include <string>
#include <vector>

#include "case_study.hpp"
#include "synthesis/loop_shaping.hpp"

namespace dobshape::paper {

/// Parameters of W_DOB1 of the family (see the file comment).
struct DobWeightParams {
    double crossover_hz = 50.0;  ///< f_c: |L_DOB(j 2π f_c)| = 1
    double pole_ratio = 5.0;     ///< r: ω_p = r ω_c
    double dc_gain_db = 3.0;     ///< g_0 in dB; +inf: integrator (ω_i = 0)
    double zeta_z = 0.1;         ///< damping of the zeros at ω_n
};

/// W_DOB1 of the family. \throws InvalidArgument when g_0 is too small for the corner ratio
/// (g_0 ≤ √(1 + 1/r²)), or for non-positive f_c, r, ζ_z.
TransferFunction family_w_dob1(const DobWeightParams& p, const PlantParameters& plant = {});

/// The DOB-channel loop-shaping design of the family: ncfsyn on G_x with W_DOB1 =
/// family_w_dob1(p), W_DOB2 of Eq. (13), γ = kGammaFactor · γ_min (step ④).
LoopShapingDesign family_dob_design(const DobWeightParams& p);

/// Which W_x1 the feedback channel uses.
enum class XWeight { Printed, Integral };
std::string to_string(XWeight x);

/// The feedback-channel design for a choice of W_x1 (computed once per choice).
struct XChannel {
    XWeight which = XWeight::Printed;
    TransferFunction w_x1;
    LoopShapingDesign design;
    double crossover_hz = 0.0;  ///< 0 dB crossover of L_x
};
const XChannel& x_channel(XWeight which);

/// The paper's stated outcomes, in the order of the consistency table.
enum Outcome : int {
    kEpsMax = 0,    ///< ε_max(G_s) ≥ 0.626 (−5e-4, printed precision)
    kLdobDc,        ///< |L_DOB(0)| = 3 dB ± 0.5
    kLdobBw,        ///< 0 dB crossover of L_DOB 50 Hz ± 5
    kLxBw,          ///< 0 dB crossover of L_x 100 Hz ± 5
    kQdc,           ///< |Q(0)| = 0 dB ± 0.5
    kQcut,          ///< −3 dB cut-off of Q 50 Hz ± 5
    kQorder,        ///< order of Q (Hankel 1e-3 truncation, as row q_order) = 4
    kQreldeg,       ///< relative degree of Q = 3
    kSabout4,       ///< |S| peak (reading (b)) 4 dB ± 0.5
    kSbelow6,       ///< |S| peak (reading (b)) ≤ 6 dB
    kTrack,         ///< Fig. 7 tracking error with the DOB (reading (b)) < 1 nm
    kRobust,        ///< robustly stable over ω_n ± 15 %, ζ ± 5 % (eigenvalue grid; μ < 1)
    kOutcomeCount
};
/// Short label (for tables and figures) and the statement with its tolerance.
const char* outcome_label(int o);
const char* outcome_statement(int o);

/// Everything measured on one design of the family.
struct DesignScore {
    DobWeightParams params;
    XWeight x = XWeight::Printed;
    bool ok = false;             ///< designed, nominally stable and analysed
    std::string failure;         ///< why not (when !ok)
    double eps_dob = 0.0, eps_x = 0.0, eps = 0.0;
    double ldob_dc_db = 0.0;     ///< +inf with integral action
    double ldob_bw_hz = 0.0, lx_bw_hz = 0.0;
    double l0 = 0.0;             ///< L(0) = K_DOB(0) G_x(0) (−inf with integral action)
    double kinf_dc = 0.0;        ///< |K_DOB∞(0)| (finite: the central controller has no pole at 0)
    double q_dc_db = 0.0, q_cut_hz = 0.0;
    int q_order = 0, q_reldeg = 0;
    double s_peak_db = 0.0;      ///< reading (b)
    double box_abscissa = 0.0;   ///< max Re of closed-loop poles over the box grid, reading (b)
    double track_nm = 0.0;       ///< reading (b), Fig. 7 conditions
    std::array<bool, kOutcomeCount> met{};
    unsigned mask() const;       ///< bit o set iff met[o]
};

/// Scores one design: ncfsyn of the DOB channel at 1.1 γ_min, then every outcome.
/// `box_n` x 5 grid for robust stability. Failures are recorded in the score, not thrown.
DesignScore score_design(const DobWeightParams& p, XWeight x, int box_n = 9);

enum class SweepSize { Default, Full };

struct ConsistencySweep {
    std::vector<DesignScore> designs;   ///< every grid point (ok or not)
    std::vector<double> crossover_hz, pole_ratio, dc_gain_db, zeta_z;  ///< the grid
    std::vector<XWeight> x_weights;
};
/// The sweep (Default: computed once per process and cached; Full: computed on each call).
const ConsistencySweep& consistency_sweep();
ConsistencySweep consistency_sweep(SweepSize size);

/// Maximal subsets of outcomes met together by some design: bit masks of the ok designs that
/// are not strictly contained in another design's mask, sorted by size (largest first).
std::vector<unsigned> maximal_subsets(const std::vector<DesignScore>& designs);


/// The reconstructed design with integral action (ours): W_DOB1 of the family with an integrator
/// (g_0 = ∞, ζ_z = 0.1) and W_x1 with integral action; among f_c ∈ {40, 50, 60, 80, 100, 200, 300} Hz
/// and r ∈ {2, 5, 10}, the candidates that are robustly stable on the box grid, have |S| ≤ 6 dB and
/// Q(0) = 0 dB are ranked: a Q cut-off of 50 ± 5 Hz first, then the Fig. 7 tracking error
/// (smallest first). Computed once.
struct IntegralReconstruction {
    DesignScore score;                 ///< outcomes of the selected candidate
    LoopShapingDesign dob;             ///< its DOB channel
    const XChannel* x = nullptr;       ///< its feedback channel
    std::vector<DesignScore> candidates;
};
const IntegralReconstruction& integral_reconstruction();

/// SISO DC identity (positive feedback): Q(0) = −L(0)/(1 − L(0)) with L = K G. Returns the
/// residual |Q(0) − (−L(0)/(1 − L(0)))| for a design, both sides evaluated independently
/// (Q from q_filter(), L from the series K G).
double dc_identity_residual(const StateSpace& G, const StateSpace& K_dob);

}  // namespace dobshape::paper
