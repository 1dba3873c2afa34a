#pragma once
/// \file firmware.hpp
/// \brief Export of a design for a sampled-data implementation: the Q-filter (Eq. 10) and
///        the controller K = W1 K∞ W2, discretized at the spec's sample rate, as second-order
///        sections and as a balanced state-space realization, in double and float, with the
///        float coefficient-quantization error bound on the frequency response (sos.hpp).
///
/// Mathematics. Each continuous filter F is reduced to a minimal realization; modes faster
/// than the Nyquist frequency π/Ts are residualized (residualize_fast_modes(): the DC gain is
/// kept, see discretize.hpp for why Tustin of such a mode rings at z ≈ −1); the rest is mapped
/// by Tustin s = c (z − 1)/(z + 1) (c = 2/Ts, or prewarped at ω_p): in state space by
/// c2d_tustin(), and on the roots by tustin_zpk() for the sections. The two routes are
/// compared on a grid (`sos_vs_ss_rel_error`, an internal consistency check).
/// The balanced realization is the square-root balanced one of the discrete model
/// (Gramians from dlyap; Laub–Heath–Paige–Ward 1987) when it is stable and minimal, which
/// makes the entries of (A, B, C) well scaled for fixed word lengths; otherwise a
/// power-of-two diagonal balancing (balance()) is used and `balancing` says so.
///
/// A discrete design (a spec with "Ts", designed in z by ncfsyn_discrete()) is not discretized
/// again: Q and K are exported from their own matrices at the design's sample time (minimal
/// realization, balanced, sections from their z-domain zeros/poles), and the checks compare
/// the printed sections and state space with the design's own filters on the unit circle.
/// Prewarping does not apply then (refused).
///
/// Usage:
/// \code
/// io::DesignRun run = io::run_design(io::load_spec_file("spec.json"));
/// firmware::Export e = firmware::export_design(run);          // needs sample_rate_hz
/// report::write_file_atomically("filters.h", firmware::to_c_header(e));
/// \endcode
/// Cost: O(n³) per filter plus O(n² · 600) for the quantization grid.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/low_frequency_match.hpp"
#include "export/sos.hpp"
#include "io/result_json.hpp"
#include "lti/discretize.hpp"
#include "verify/checks.hpp"

namespace dobshape::firmware {

/// One exported SISO filter (or a MIMO controller, state space only).
struct ExportedFilter {
    std::string name;         ///< C identifier: "Q", "K"
    std::string description;
    StateSpace continuous;    ///< minimal continuous realization (empty for a discrete design)
    VectorXcd residualized_poles;  ///< modes above Nyquist removed before Tustin
    StateSpace discrete;      ///< Tustin of the reduced model (c2d_tustin)
    bool has_sos = false;     ///< SISO only, and only when the sections reproduce the filter
    std::string sos_omitted;  ///< why a SISO filter has no sections (export_design's check), else empty
    Zpk zpk;                  ///< discrete zeros/poles/gain
    Sos sos;
    StateSpace balanced;      ///< balanced realization of `discrete`
    std::string balancing;    ///< "square-root balanced" or "diagonal (reason)"
    VectorXd hankel_singular_values;  ///< discrete HSVs when balanced
    QuantizationReport quant_sos, quant_ss;  ///< float quantization of the sections / balanced ss
    double sos_vs_ss_rel_error = 0.0;  ///< max over the grid |H_sos − H_ss| / max over the grid |H_ss|
    FrequencyMatch continuous_match;   ///< discrete vs continuous up to 0.1·Nyquist
    StateSpace tustin_input;  ///< the continuous model Tustin was applied to (after residualization)
    double tustin_c = 0.0;    ///< c of s = c (z − 1)/(z + 1)
    /// Poles at s = 0 the filter is known to have (K's integrators, from the weights), kept
    /// exactly at z = 1: in tustin_input they are an exactly nilpotent leading block of A (the
    /// computed eigenvalues, at rounding level, moved to 0 by an orthogonal Schur split), in
    /// `discrete` and `balanced` a unit upper-triangular leading block with zeros below (entries
    /// float represents exactly), and in the sections poles_at_one (sos.hpp).
    Index integrators = 0;
    /// The realization with exact integrators against the computed one (before the split), at
    /// the probe_frequencies() of the filter's other poles, the difference evaluated in long
    /// double, allowing 1e-8 relative, 1e-10 of the peak, and twice the first-order effect of
    /// the entries the split set to 0 (rounding-level: ~eps ||A||, ~sqrt(eps) ||A|| for two
    /// integrators in series). max_abs_error and peak are sigma_max values.
    verify::Mismatch integrator_split;
    /// Integrator poles that are not exactly at z = 1 in the printed sections (double, float)
    /// and state space (double, float); 0 when all are (the export checks it).
    Index integrators_not_exact = 0;
};

struct Export {
    double Ts = 0.0;
    bool designed_discrete = false;  ///< the design itself was discrete: exported as designed, no Tustin
    double prewarp_rad_s = 0.0;
    std::vector<ExportedFilter> filters;
    /// Independent checks of what is exported (all passed when export_design() returns):
    /// per filter, the printed sections and the printed balanced state space against the
    /// continuous model at the Tustin-warped frequency ω_c = c·tan(ωTs/2) (exact for Tustin,
    /// so agreement to 1e-4 relative is required: rounding near z = 1 only), the discrete Q stable, the discrete K
    /// stabilizing the ZOH-sampled plant (positive feedback, closed loop assembled directly),
    /// and each discrete filter within 5 % of the continuous one up to 0.1·Nyquist; for K with
    /// integrators, that they are exactly at z = 1 in every printed form.
    verify::Report verification;
};

/// One filter: reduce, residualize above Nyquist, Tustin, sections, balanced form, bounds.
/// \p integrators: the number of poles of F at s = 0 known from its structure (the weights'
/// integrators in K = W1 K∞ W2); they are kept exactly at z = 1 (ExportedFilter::integrators).
/// \throws InvalidArgument for a discrete F or bad Ts / prewarp; NumericalFailure when the
///         integrators cannot be separated from the filter's other poles (the smallest poles
///         are not at rounding level of s = 0, or not a thousand times below the next).
ExportedFilter export_filter(const std::string& name, const std::string& description, const StateSpace& F, double Ts,
                             double prewarp_rad_s = 0.0, Index integrators = 0);

/// One filter of a discrete design, exported as designed (no discretization): minimal
/// realization (checked), sections from its z-domain zeros/poles, balanced form, bounds.
/// \throws InvalidArgument for a continuous F.
ExportedFilter export_discrete_filter(const std::string& name, const std::string& description, const StateSpace& F);

/// Q (SISO plants) and K of a design at the spec's sample rate, verified (Export::verification).
/// A discrete design is exported at its own Ts without a second discretization.
/// \throws InvalidArgument if the spec has no sample_rate_hz, or prewarping is asked for a
///         discrete design; NumericalFailure naming the check when a verification fails
///         (nothing is exported then).
Export export_design(const io::DesignRun& run, double prewarp_rad_s = 0.0);

/// The export as JSON: per filter {sos_double, sos_float, gain, ss_double, ss_float, bounds...}.
nlohmann::json to_json(const Export& e);

/// The export as a self-contained C header (C99, static const arrays, double and float).
std::string to_c_header(const Export& e);

}  // namespace dobshape::firmware
