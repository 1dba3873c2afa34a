#pragma once
/// \file spec.hpp
/// \brief The JSON design spec of the `dobshape` command line: a plant, optional weights
///        W1 (input side) and W2 (output side), the γ factor of step ④ and a sample rate.
///
/// Format (every field is checked; an unknown field is an error, so a typo never passes
/// silently):
/// \code
/// {
///   "plant": <system>,                 // required, continuous time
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
/// \endcode
/// Every error is an InvalidArgument whose message starts with the field path, e.g.
/// `plant.tf.den[2]: not a finite number` or `W1.zpk.p[0]: expected a number or [re, im]`.
/// Mathematical conditions on the weights (stable, minimum phase, minimal) are checked by
/// ncfsyn(), which names W1/W2 in its message.
///
/// Cost: linear in the size of the text, plus one sectioned realization (to_ss) per SISO
/// entry and one minreal() for a tf_matrix.
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "lti/state_space.hpp"

namespace dobshape::io {

/// A parsed `<system>`: its realization and, for SISO inputs, whether it was given as a
/// transfer function / zpk (kept for the report only).
struct SystemSpec {
    StateSpace ss;
    std::string form;  ///< "tf", "zpk", "ss" or "tf_matrix"
};

/// A parsed design spec. W1 is plant.nu × plant.nu, W2 plant.ny × plant.ny.
struct DesignSpec {
    StateSpace plant;
    StateSpace W1, W2;
    bool W1_given = false, W2_given = false;
    double gamma_factor = 1.1;  ///< step ④ of the paper: γ about 10 % above γ_min
    std::optional<double> sample_rate_hz;
    std::string plant_form;
    bool is_siso() const { return plant.nu() == 1 && plant.ny() == 1; }
};

/// Parses one `<system>` at field path `path` (used as the prefix of every message).
/// \throws InvalidArgument naming the field.
SystemSpec parse_system(const nlohmann::json& j, const std::string& path);

/// Parses a whole spec (already JSON). \throws InvalidArgument naming the field.
DesignSpec parse_spec(const nlohmann::json& j);

/// Parses spec text. Malformed JSON is an InvalidArgument ("spec: malformed JSON at byte N: ...").
DesignSpec parse_spec_text(std::string_view text);

/// Reads and parses a spec file. An unreadable file is an InvalidArgument naming the path.
DesignSpec load_spec_file(const std::string& path);

/// JSON of a matrix as an array of rows ([] for a matrix without rows).
nlohmann::json matrix_to_json(const MatrixXd& M);
/// {"A","B","C","D"} of a state-space model (plus "Ts" when discrete).
nlohmann::json ss_to_json(const StateSpace& G);

}  // namespace dobshape::io
