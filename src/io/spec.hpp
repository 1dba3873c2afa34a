#pragma once
/// \file spec.hpp
/// \brief The JSON design spec of the `dobshape` command line: a plant, optional weights
///        W1 (input side) and W2 (output side), the γ factor of step ④ and a sample rate.
///
/// Format (every field is checked; an unknown field is an error, so a typo never passes
/// silently):
/// \code
/// {
///   "plant": <system>,                 // required; continuous, or discrete with "Ts"
///   "W1": <system>, "W2": <system>,    // optional, identity by default; a SISO weight on a
///                                      // MIMO plant is repeated on the diagonal
///   "gamma_factor": 1.1,               // optional, >= 1 (γ = factor · γ_min, step ④)
///   "sample_rate_hz": 40000            // optional, > 0; needed by export and time-domain reports
/// }
/// <system> is one of
///   {"tf":  {"num": [...], "den": [...]}}              SISO, highest power first
///   {"zpk": {"z": [...], "p": [...], "k": 1.0}}        a root is a number or [re, im]
///   {"ss":  {"A": [[...]], "B": [[...]], "C": [[...]], "D": [[...]]}}   "A": [] for a static gain
///   {"tf_matrix": [[<entry>, ...], ...]}              entries {"num","den"} or any SISO <system>
/// and each of tf, zpk, ss (and each tf_matrix entry) may carry "Ts": the sample time in
/// seconds of a discrete-time system (x[k+1] = A x[k] + B u[k]; num/den and z/p in z). Without
/// "Ts" a system is continuous.
/// \endcode
/// Discrete specs: all systems of a spec share one sample time. Every "Ts" given must be the
/// same number; a system with states and without "Ts" in a spec where another system has one
/// is a mismatch; only a static gain may omit "Ts" (it is the same gain at every rate). The
/// entries of a tf_matrix follow the same rule among themselves. A mismatch is an
/// InvalidArgument naming the field (`W1.tf.Ts: 0.001 s differs from plant.ss.Ts = 2.5e-05 s ...`).
/// In a discrete spec, sample_rate_hz may be omitted (it is 1/Ts) or must equal 1/Ts (to 1e-12
/// relative: two decimal spellings of the same rate round differently in the last bit); the
/// design is then made directly in z (ncfsyn_discrete(), SLICOT SB10KD/SB10ZD formulas).
/// Every error is an InvalidArgument whose message starts with the field path, e.g.
/// `plant.tf.den[2]: not a finite number` or `W1.zpk.p[0]: expected a number or [re, im]`.
/// Mathematical conditions on the weights (minimum phase, minimal; W2 G W1 stabilizable and
/// detectable — their poles, e.g. an integrator, are not restricted) are checked by
/// ncfsyn(), which names W1/W2 in its message.
///
/// Cost: linear in the size of the text, plus one sectioned realization (to_ss) per SISO
/// entry and one minreal() for a tf_matrix.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "lti/state_space.hpp"

namespace dobshape::io {

/// Limits on a spec, each with its reason. Beyond them a spec is refused with a message naming
/// the field, before any large allocation or deep recursion.
namespace limits {
/// Size of the spec text: the largest spec within the limits below (three ss systems of 100
/// states and 32 channels, 17 significant digits) is about 1.5 MB; 16 MiB leaves room for
/// formatting and comments while keeping the parsed tree to a few hundred MB at most.
inline constexpr std::size_t kMaxSpecBytes = std::size_t{16} << 20;
/// Nesting of JSON arrays/objects: a valid spec nests about 8 levels (spec, plant, tf_matrix,
/// row, entry, zpk, p, [re, im]) plus 3 per nested tf_matrix; 64 is ample, and keeps every
/// recursive walk of the tree (copies, dump, ==) far from the stack limit.
inline constexpr std::size_t kMaxJsonDepth = 64;
/// tf_matrix entries are systems and may be tf_matrix themselves: at most 4 systems deep
/// (1 = plant/W1/W2 itself), which no sensible spec needs more than twice.
inline constexpr int kMaxSystemNesting = 4;
/// States of one system and of the shaped plant W2 G W1 together: the design runs dense
/// O(n³) Schur/eigen solvers on Hamiltonians of order 2n and an H∞-norm bisection on the closed
/// loop; a 100-state plant took 24 s (measured, loaded 2-core machine; the time grows as n³),
/// and 100 is far above the orders of practical DOB plants and weights (the paper's: 4 + 2 + 1).
inline constexpr std::size_t kMaxStates = 100;
/// Inputs or outputs of one system (also rows/columns of a tf_matrix).
inline constexpr std::size_t kMaxChannels = 32;
/// Coefficients, roots, gains and matrix entries are zero or have a magnitude within
/// [1e-150, 1e150]: the product and the ratio of any two are finite normal doubles.
inline constexpr double kMaxMagnitude = 1e150;
inline constexpr double kMinMagnitude = 1e-150;
/// gamma_factor <= 1000: γ² enters the controller formulas (Eq. 14); far above γ_min the
/// design is its γ → ∞ limit to all printed digits, and nothing larger is useful.
inline constexpr double kMaxGammaFactor = 1e3;
/// sample_rate_hz within [1 mHz, 1 GHz]: the discretization (Tustin, ZOH) and the frequency
/// grids up to Nyquist (log10 of π·f) are made for rates in this range, which covers every
/// digital DOB implementation (kHz to MHz) with decades to spare.
inline constexpr double kMinSampleRateHz = 1e-3;
inline constexpr double kMaxSampleRateHz = 1e9;
/// "Ts" within [1 ns, 1000 s]: the same range as sample_rate_hz, as a sample time.
inline constexpr double kMinSampleTimeS = 1.0 / kMaxSampleRateHz;
inline constexpr double kMaxSampleTimeS = 1.0 / kMinSampleRateHz;
}  // namespace limits

/// One field of the spec format: the object it belongs to, its JSON type, its default and its
/// meaning. The parser takes its lists of allowed fields from this table (an unknown field is
/// refused with the allowed ones listed), and `dobshape --help` and the README print it, so the
/// documented format is the accepted one (tests/test_cli.cpp checks --help against it).
struct SpecField {
    const char* object;         ///< "spec" (top level), "system" (the one key of a `<system>`), "tf", "zpk" or "ss"
    const char* name;           ///< the JSON key
    const char* type;           ///< its JSON type
    const char* default_value;  ///< "required", or what an omitted field means
    const char* meaning;        ///< one sentence
};

/// Every field the spec parser accepts, grouped by object, in the order of the documentation.
const std::vector<SpecField>& spec_fields();

/// The names of the fields of one object of spec_fields() ("spec", "system", "tf", "zpk", "ss").
std::vector<std::string> spec_field_names(std::string_view object);

/// A parsed `<system>`: its realization and, for SISO inputs, whether it was given as a
/// transfer function / zpk (kept for the report only).
struct SystemSpec {
    StateSpace ss;
    std::string form;     ///< "tf", "zpk", "ss" or "tf_matrix"
    std::string ts_path;  ///< field path of the "Ts" that made it discrete (empty: none given)
};

/// A parsed design spec. W1 is plant.nu × plant.nu, W2 plant.ny × plant.ny.
struct DesignSpec {
    StateSpace plant;
    StateSpace W1, W2;
    bool W1_given = false, W2_given = false;
    double gamma_factor = 1.1;  ///< step ④ of the paper: γ about 10 % above γ_min
    std::optional<double> sample_rate_hz;  ///< for a discrete spec: 1/Ts (given or not)
    double Ts = 0.0;          ///< the spec's sample time in seconds; 0: continuous
    std::string ts_path;      ///< the field that set Ts (for messages), empty when continuous
    std::string plant_form;
    bool is_discrete() const { return Ts > 0.0; }
    bool is_siso() const { return plant.nu() == 1 && plant.ny() == 1; }
};

/// Parses one `<system>` at field path `path` (used as the prefix of every message).
/// \throws InvalidArgument naming the field.
SystemSpec parse_system(const nlohmann::json& j, const std::string& path);

/// Parses a whole spec (already JSON). \throws InvalidArgument naming the field.
DesignSpec parse_spec(const nlohmann::json& j);

/// Parses spec text into JSON, checking during the parse (SAX, before the tree is built) the
/// nesting depth (limits::kMaxJsonDepth) and duplicate keys, and before it NUL bytes and
/// UTF-8 validity. Malformed JSON is an InvalidArgument ("spec: malformed JSON at byte N: ...");
/// the others name the byte offset or the field path ("plant: duplicate key \"tf\" ...").
nlohmann::json parse_spec_json(std::string_view text);

/// Parses spec text: parse_spec(parse_spec_json(text)).
DesignSpec parse_spec_text(std::string_view text);

/// Reads and parses a spec file; every message starts with the path. A missing file, a
/// directory, or a file larger than limits::kMaxSpecBytes is an InvalidArgument; a read error
/// on an opened file is an IoError (core/io_error.hpp).
DesignSpec load_spec_file(const std::string& path);

/// JSON of a matrix as an array of rows ([] for a matrix without rows).
nlohmann::json matrix_to_json(const MatrixXd& M);
/// {"A","B","C","D"} of a state-space model (plus "Ts" when discrete).
nlohmann::json ss_to_json(const StateSpace& G);

}  // namespace dobshape::io
