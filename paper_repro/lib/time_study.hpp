#pragma once
/// \file time_study.hpp
/// \brief Sec. 4 of the paper at 40 kHz, defined once for gen_fig6, gen_fig7, tests and
///        benchmarks: the controllers of Fig. 3 brought to discrete time, the sampled-data
///        loops, the one-track step with output disturbance, and the tracking-error metric.
///
/// Controller discretization (the choice, and why): the continuous controller [r; y] → u of
/// dob_controller() contains the 1.2e7 rad/s pole of W_x1 (and, in reading (b), the plant's
/// copy inside 1 − K_DOB G). Default: residualize every mode with |λ| > π/Ts (above the
/// Nyquist frequency, where a 40 kHz controller cannot represent it anyway), then Tustin.
/// Plain Tustin puts that pole at z ≈ −0.987 (a ringing mode near Nyquist); plain ZOH puts it
/// at z ≈ 0 but delays that path by a sample. gen_fig7 reports all three (discrete closed-loop
/// eigenvalues, sensitivity mismatch against the continuous loop, fig7_discretization.json).
/// Measured on the paper's loops: residualize+Tustin and plain Tustin give the same closed-loop
/// spectral radius and the same sensitivity mismatch (≈ 0.8–1.2 % up to half Nyquist) — the
/// fast modes hardly enter the loop — but plain Tustin leaves two controller poles 0.013 from
/// z = −1 (alternating-sign ringing, and two useless states); ZOH doubles the mismatch
/// (≈ 1.6–2.5 %, the hold's half-sample delay) and moves the steady-state errors by < 0.03 nm.
/// So residualization is chosen because it is free and removes the near-Nyquist poles, not
/// because the loop would otherwise fail.
#include <string>
#include <vector>

#include "case_study.hpp"
#include "sim/disturbance.hpp"
#include "sim/sampled_data.hpp"

namespace dobshape::paper {

/// The loop: without DOB, or with it in reading (a) or (b) of Fig. 3 (see dob.hpp).
enum class LoopCase { NoDob, InnerLoop, Classical };
std::string to_string(LoopCase c);

/// How the continuous controller is brought to the sample rate.
enum class ControllerDiscretization { ResidualizeTustin, Tustin, Zoh };
std::string to_string(ControllerDiscretization m);

/// Ts = 1 / 40 kHz (Sec. 4).
double sample_time();

/// The continuous controller u = C [r; y] of Fig. 3 for the case (paper design, dob_controller).
const StateSpace& continuous_controller(LoopCase c);

struct DiscreteController {
    StateSpace K;                  ///< discrete, inputs [r; y], output u
    VectorXcd residualized_poles;  ///< continuous poles removed before Tustin (empty otherwise)
};
/// The controller at 40 kHz by the chosen method.
DiscreteController discrete_controller(LoopCase c, ControllerDiscretization m = ControllerDiscretization::ResidualizeTustin);
/// The same for any continuous controller [r; y] → u (e.g. the classical DOB baseline), so
/// that every loop of the time study is brought to 40 kHz by one definition.
DiscreteController discrete_controller(const StateSpace& K_continuous,
                                       ControllerDiscretization m = ControllerDiscretization::ResidualizeTustin);

/// The sampled-data loop of the case (plant G_x of Eq. (11) under ZOH).
SampledDataLoop sampled_loop(LoopCase c, ControllerDiscretization m = ControllerDiscretization::ResidualizeTustin);

/// The scenario of Fig. 7: a one-track (100 nm) step of r at t = 0 and the disturbance, over
/// the disturbance's horizon.
struct Scenario {
    double track = kTrackPitch;
    const std::vector<double>* disturbance = nullptr;  ///< d_k; nullptr: no disturbance
    Index steps = 0;                                   ///< number of samples
};
ExogenousInputs scenario_inputs(const Scenario& s);

/// Runs the sampled-data loop of the case on the scenario.
SimulationRecord simulate_case(const SampledDataLoop& loop, const Scenario& s, Index decimation = 1);
/// The continuous-time loop of the case (continuous controller) on the same scenario (inputs
/// held over each sample; exact integration).
SimulationRecord simulate_case_continuous(LoopCase c, const Scenario& s, Index decimation = 1);

/// max |y − r| over the records' samples with t ≥ t_from.
double max_tracking_error(const SimulationRecord& rec, double t_from);

/// Running max |y − r| over the samples with t ≥ t_from (0 before t_from), one value per kept
/// sample: the envelope plotted under Fig. 7(b); its last value is max_tracking_error().
std::vector<double> running_max_error(const SimulationRecord& rec, double t_from);

/// Start of the "steady state" of Fig. 7(b): the first time after which the disturbance-free
/// step error stays below `band` for every listed case (computed from their simulations).
double settling_time(const std::vector<LoopCase>& cases, double band, double horizon_s);
/// The same for one sampled-data loop.
double settling_time(const SampledDataLoop& loop, double band, double horizon_s);

/// Sec. 4: without DOB the error has "a maximum at 13nm" (the calibration target) [m].
inline constexpr double kNoDobClaim = 13e-9;
/// Sec. 4: with DOB the error is "less than ±1nm" [m].
inline constexpr double kDobClaim = 1e-9;
/// Band defining the steady state of Fig. 7(b): the disturbance-free step error stays below
/// a tenth of the DOB claim (so the step transient cannot be mistaken for the disturbance's
/// effect) [m].
inline constexpr double kSteadyBand = 0.1e-9;

/// The seed of every disturbance realization used for the figures and the ledger (any fixed
/// value; written into the data files).
inline constexpr std::uint64_t kDisturbanceSeed = 20090706;

/// The disturbance spec of Sec. 4 (50 nm peak over 10 s at 40 kHz) with the given corner, seed
/// and Butterworth order of its spectrum (2 for Fig. 6/7).
DisturbanceSpec disturbance_spec(double corner_hz, std::uint64_t seed = kDisturbanceSeed, int order = 2);

/// The no-DOB steady-state error [m] on the disturbance with this corner, seed and order.
double nodob_error_for_corner(double corner_hz, double t_from, std::uint64_t seed = kDisturbanceSeed, int order = 2);

/// Calibration of the one unknown: the corner f_c [Hz] for which the no-DOB steady-state error
/// (nodob_error_for_corner() with this seed and order) equals `target` (13 nm, Sec. 4): a
/// log-spaced scan of [f_lo, f_hi] (n_scan intervals), then the Illinois variant of regula falsi
/// in log f on the first bracketing interval (superlinear, and it keeps the bracket) until
/// |e − target| ≤ rel_tol · target. Each evaluation is a 10 s simulation at 40 kHz.
/// \throws NumericalFailure when no interval brackets the target or the iteration stalls.
double calibrate_corner(double target, double t_from, std::uint64_t seed = kDisturbanceSeed, int order = 2,
                        double rel_tol = 1e-9, double f_lo = 0.05, double f_hi = 200.0, int n_scan = 24);

/// Horizon of the disturbance-free step used to find the steady state of Fig. 7(b) [s].
inline constexpr double kSettleHorizon = 2.0;

/// The disturbance scenario of Figs. 6 and 7, defined once for every generator that compares
/// tracking errors (gen_fig6, gen_fig7, gen_baseline, gen_reconstructed, gen_claims_text):
///  - t_steady: settling_time() of the three paper loops (no DOB, readings (a) and (b)) with
///    band kSteadyBand over kSettleHorizon — the start of the error window;
///  - corner_hz: the one unknown of Sec. 4, calibrated so that the no-DOB error is 13 nm
///    (calibrate_corner());
///  - disturbance: the seeded Sec. 4 disturbance with that corner (disturbance_spec()).
struct Fig7Setup {
    double t_steady = 0.0;            ///< [s]
    double corner_hz = 0.0;           ///< [Hz]
    std::vector<double> disturbance;  ///< d_k [m], one per sample at 40 kHz
    /// The Fig. 7 scenario (one-track step plus this disturbance). It points into
    /// `disturbance`, so it is valid as long as this setup is.
    Scenario scenario() const;
};
/// Computed on first use (a few hundred simulations) and kept for the process.
const Fig7Setup& fig7_setup();
}  // namespace dobshape::paper
