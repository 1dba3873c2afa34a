#pragma once
/// \file robstab_io.hpp
/// \brief `dobshape robstab`: the spec of a parametric robust-stability analysis (named
///        uncertain real parameters, a plant whose coefficients are expressions of them, a
///        controller or a loop-shaping design), the JSON result, the plain-words report in
///        the wording of MATLAB's `robstab`, and the μ figure (gnuplot).
///
/// Spec (every field is checked, an unknown one refused; the table robstab_spec_fields() is
/// what the parser accepts and what `dobshape robstab --help` and the README print):
/// \code
/// {
///   "parameters": [{"name": "wn", "nominal": 510.5, "percent": 15}, ...],
///   "plant": {"tf": {"num": ["k*wn^2"], "den": [1, "2*zeta*wn", "wn^2"]}},
///   "design": {"W1": <system>, "W2": <system>, "gamma_factor": 1.1}    // or "controller": <system>
/// }
/// \endcode
/// A parameter has a name and exactly one of percent (with nominal), plusminus (with
/// nominal) or range [lo, hi] (nominal = its midpoint). The plant is {"tf": {num, den}} or
/// {"ss": {A, B, C, D}}; every coefficient or entry is a number or an expression string
/// (robust/robstab.hpp: + − * ^, parentheses, numbers, parameter names, division by
/// constants). The controller (u = K y, continuous) is a system object of the design spec
/// (io/spec.hpp), or `design` runs the loop-shaping design of `dobshape design` on the
/// nominal plant with those weights and takes its K.
/// Cost: one design (if asked) and one robstab() analysis.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/spec.hpp"
#include "robust/robstab.hpp"

namespace dobshape::io {

/// The fields of the robstab spec: objects "robstab" (top level), "parameter",
/// "parametric_system" (the one key of the plant), "ptf", "pss" (its fields) and "design".
const std::vector<SpecField>& robstab_spec_fields();

/// A parsed robstab spec.
struct RobstabSpec {
    std::string name;
    ParametricPlant plant;
    StateSpace controller;            ///< u = K y
    std::string controller_source;    ///< "controller" (given) or "design" (synthesized)
    std::optional<double> design_gamma, design_eps_max;  ///< of the design, when synthesized
    std::size_t grid_points = 300;
};

/// Parses (and, for "design", runs the design). \throws InvalidArgument naming the field,
/// NumericalFailure if the design fails.
RobstabSpec parse_robstab_spec(const nlohmann::json& j);
/// Reads and parses a spec file (size limit and JSON checks as load_spec_file()); messages start
/// with the path.
RobstabSpec load_robstab_file(const std::string& path);

/// The fields of robstab_to_json(), for --help: {name, meaning}.
const std::vector<std::pair<const char*, const char*>>& robstab_output_fields();

/// The JSON result.
nlohmann::json robstab_to_json(const RobstabSpec& spec, const RobstabResult& r);
/// The plain-words report (MATLAB robstab's wording), one sentence per line; each sentence
/// chosen by a rule on the computed numbers.
std::vector<std::string> robstab_report(const RobstabSpec& spec, const RobstabResult& r);

/// Names of the files write_robstab_figure() writes into its folder.
const std::vector<std::string>& robstab_figure_files();
/// Writes robstab_mu.dat (f_Hz, w, upper, lower), robstab_mu.gp and, when gnuplot is on PATH,
/// robstab_mu.png into dir (created). Returns false when the PNG was not drawn.
/// \throws IoError when a file cannot be written.
bool write_robstab_figure(const RobstabSpec& spec, const RobstabResult& r, const std::string& dir);

}  // namespace dobshape::io
