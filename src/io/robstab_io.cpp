#include "io/robstab_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <sstream>

#include "core/io_error.hpp"
#include "io/result_json.hpp"
#include "io/spec_detail.hpp"
#include "report/ledger.hpp"

namespace dobshape::io {

using json = nlohmann::json;

const std::vector<SpecField>& robstab_spec_fields() {
    static const std::vector<SpecField> f = {
        {"robstab", "parameters", "array of <parameter>", "required", "the uncertain real parameters (at least one, at most 12), each a name and a symmetric range"},
        {"robstab", "plant", "<parametric system>", "required", "the continuous plant G(p), its coefficients numbers or expressions of the parameters"},
        {"robstab", "controller", "<system>", "one of controller, design",
         "the controller K (continuous, positive feedback u = K y), in any form of the design spec (tf, zpk, ss, tf_matrix)"},
        {"robstab", "design", "object {W1, W2, gamma_factor}", "one of controller, design",
         "run the loop-shaping design of `dobshape design` on the nominal plant with these fields (as in the design spec) and analyse its K"},
        {"robstab", "grid_points", "number", "300", "log points of the base frequency grid, within [20, 5000] (the grid is refined around lightly damped modes and the peaks)"},
        {"robstab", "name", "string", "none", "a label; not used"},
        {"robstab", "comment", "string", "none", "free text; not used"},
        {"parameter", "name", "string", "required", "an identifier (a letter or _, then letters, digits, _), used in the expressions"},
        {"parameter", "nominal", "number", "required with percent, plusminus", "the nominal value (centre of the range)"},
        {"parameter", "percent", "number", "one of percent, plusminus, range", "range nominal * (1 +- percent/100); percent > 0, nominal != 0"},
        {"parameter", "plusminus", "number", "one of percent, plusminus, range", "range nominal +- plusminus; > 0"},
        {"parameter", "range", "[lo, hi]", "one of percent, plusminus, range", "the range lo < hi; the nominal value is its midpoint (no nominal field)"},
        {"parametric_system", "tf", "object {num, den}", "one of tf, ss",
         "SISO num(s)/den(s), coefficients highest power first; den[0] must not depend on a parameter (else the plant is rational in it)"},
        {"parametric_system", "ss", "object {A, B, C, D}", "one of tf, ss", "state space dx/dt = A x + B u, y = C x + D u with entries of the parameters"},
        {"ptf", "num", "array of <coefficient>", "required", "numerator, at most as long as den"},
        {"ptf", "den", "array of <coefficient>", "required", "denominator; den[0] a nonzero constant"},
        {"pss", "A", "array of rows of <coefficient>", "required", "n x n ([] for a static plant)"},
        {"pss", "B", "array of rows of <coefficient>", "required", "n x nu"},
        {"pss", "C", "array of rows of <coefficient>", "required", "ny x n"},
        {"pss", "D", "array of rows of <coefficient>", "required", "ny x nu, at least 1 x 1"},
        {"design", "W1", "<system>", "identity", "input weight, as in the design spec"},
        {"design", "W2", "<system>", "identity", "output weight, as in the design spec"},
        {"design", "gamma_factor", "number", "1.1", "gamma = gamma_factor * gamma_min, as in the design spec"},
    };
    return f;
}

namespace {

using detail::fail;
using detail::number;

void only(const json& obj, const char* object, const std::string& path) {
    detail::only_fields(obj, robstab_spec_fields(), object, path);
}

std::string sub(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

/// A coefficient: a number (kept as its shortest exact spelling) or an expression string.
std::string coefficient(const json& j, const std::string& path) {
    if (j.is_number()) {
        detail::coefficient(j, path);
        char b[40];
        std::snprintf(b, sizeof b, "%.17g", j.get<double>());
        return std::string("(") + b + ")";
    }
    if (j.is_string()) {
        const std::string s = j.get<std::string>();
        if (s.empty()) fail(path, "empty expression");
        return s;
    }
    fail(path, std::string("expected a number or an expression string, got ") + j.type_name());
}

std::vector<std::string> coefficients(const json& j, const std::string& path) {
    if (!j.is_array()) fail(path, std::string("expected an array, got ") + j.type_name());
    if (j.size() > limits::kMaxStates + 1) fail(path, "more than " + std::to_string(limits::kMaxStates + 1) + " coefficients");
    std::vector<std::string> v;
    for (std::size_t i = 0; i < j.size(); ++i) v.push_back(coefficient(j[i], path + "[" + std::to_string(i) + "]"));
    return v;
}

std::vector<std::vector<std::string>> rows(const json& j, const std::string& path) {
    if (!j.is_array()) fail(path, std::string("expected an array of rows, got ") + j.type_name());
    if (j.size() > limits::kMaxStates) fail(path, "more than " + std::to_string(limits::kMaxStates) + " rows");
    std::vector<std::vector<std::string>> r;
    for (std::size_t i = 0; i < j.size(); ++i) {
        const std::string p = path + "[" + std::to_string(i) + "]";
        if (!j[i].is_array()) fail(p, std::string("expected a row (array), got ") + j[i].type_name());
        if (j[i].size() > limits::kMaxStates) fail(p, "more than " + std::to_string(limits::kMaxStates) + " entries");
        r.emplace_back();
        for (std::size_t k = 0; k < j[i].size(); ++k) r.back().push_back(coefficient(j[i][k], p + "[" + std::to_string(k) + "]"));
    }
    return r;
}

UncertainParameter parameter(const json& j, const std::string& path) {
    only(j, "parameter", path);
    UncertainParameter p;
    if (!j.contains("name") || !j["name"].is_string()) fail(path, "missing field \"name\" (a string)");
    p.name = j["name"].get<std::string>();
    const int forms = int(j.contains("percent")) + int(j.contains("plusminus")) + int(j.contains("range"));
    if (forms != 1) fail(path, "exactly one of \"percent\", \"plusminus\", \"range\" is needed");
    if (j.contains("range")) {
        if (j.contains("nominal")) fail(sub(path, "nominal"), "not allowed with \"range\" (the nominal value is its midpoint)");
        const json& r = j["range"];
        if (!r.is_array() || r.size() != 2) fail(sub(path, "range"), "expected [lo, hi]");
        const double lo = detail::coefficient(r[0], sub(path, "range") + "[0]"), hi = detail::coefficient(r[1], sub(path, "range") + "[1]");
        if (!(lo < hi)) fail(sub(path, "range"), "need lo < hi");
        p.nominal = 0.5 * (lo + hi);
        p.half = 0.5 * (hi - lo);
    } else {
        if (!j.contains("nominal")) fail(path, "missing field \"nominal\"");
        p.nominal = detail::coefficient(j["nominal"], sub(path, "nominal"));
        if (j.contains("percent")) {
            const double pc = detail::coefficient(j["percent"], sub(path, "percent"));
            if (!(pc > 0.0)) fail(sub(path, "percent"), "must be > 0");
            if (p.nominal == 0.0) fail(sub(path, "percent"), "a relative range needs nominal != 0 (use plusminus or range)");
            p.half = std::abs(p.nominal) * pc / 100.0;
        } else {
            p.half = detail::coefficient(j["plusminus"], sub(path, "plusminus"));
            if (!(p.half > 0.0)) fail(sub(path, "plusminus"), "must be > 0");
        }
    }
    if (!(p.half > 1e-12 * std::abs(p.nominal)))
        fail(path, "range narrower than 1e-12 relative to the nominal value (not representable as an uncertainty)");
    return p;
}

/// Library errors of the plant builders name the field relative to the system ("den[0]").
template <class F>
auto at_path(const std::string& path, F&& f) -> decltype(f()) {
    try {
        return f();
    } catch (const InvalidArgument& e) {
        const std::string w = e.what();
        if (w.rfind("parameter", 0) == 0) throw;
        throw InvalidArgument(path + "." + w);
    }
}

}  // namespace

RobstabSpec parse_robstab_spec(const json& j) {
    only(j, "robstab", "spec");
    RobstabSpec s;
    if (j.contains("name")) {
        if (!j["name"].is_string()) fail("name", "expected a string");
        s.name = j["name"].get<std::string>();
    }
    if (j.contains("comment") && !j["comment"].is_string()) fail("comment", "expected a string");
    if (j.contains("grid_points")) {
        const double g = number(j["grid_points"], "grid_points");
        if (!(g >= 20 && g <= 5000 && g == std::floor(g))) fail("grid_points", "expected an integer within [20, 5000]");
        s.grid_points = static_cast<std::size_t>(g);
    }
    if (!j.contains("parameters")) fail("spec", "missing field \"parameters\"");
    const json& jp = j["parameters"];
    if (!jp.is_array() || jp.empty()) fail("parameters", "expected a non-empty array of parameters");
    // 12: 2^12 vertices for the checks, and a μ problem of at least 12 x 12 per frequency
    if (jp.size() > 12) fail("parameters", "has " + std::to_string(jp.size()) + " parameters, at most 12");
    std::vector<UncertainParameter> params;
    for (std::size_t i = 0; i < jp.size(); ++i) params.push_back(parameter(jp[i], "parameters[" + std::to_string(i) + "]"));
    if (!j.contains("plant")) fail("spec", "missing field \"plant\"");
    const json& pl = j["plant"];
    only(pl, "parametric_system", "plant");
    if (pl.size() != 1) fail("plant", "expected exactly one of \"tf\", \"ss\"");
    if (pl.contains("tf")) {
        only(pl["tf"], "ptf", "plant.tf");
        for (const char* k : {"num", "den"})
            if (!pl["tf"].contains(k)) fail("plant.tf", std::string("missing field \"") + k + "\"");
        const auto num = coefficients(pl["tf"]["num"], "plant.tf.num"), den = coefficients(pl["tf"]["den"], "plant.tf.den");
        s.plant = at_path("plant.tf", [&] { return parametric_tf(params, num, den); });
    } else {
        only(pl["ss"], "pss", "plant.ss");
        for (const char* k : {"A", "B", "C", "D"})
            if (!pl["ss"].contains(k)) fail("plant.ss", std::string("missing field \"") + k + "\"");
        const auto A = rows(pl["ss"]["A"], "plant.ss.A"), B = rows(pl["ss"]["B"], "plant.ss.B"),
                   C = rows(pl["ss"]["C"], "plant.ss.C"), D = rows(pl["ss"]["D"], "plant.ss.D");
        s.plant = at_path("plant.ss", [&] { return parametric_ss(params, A, B, C, D); });
    }
    const bool has_k = j.contains("controller"), has_d = j.contains("design");
    if (has_k == has_d) fail("spec", "exactly one of \"controller\", \"design\" is needed");
    const StateSpace G0 = s.plant.at(s.plant.physical(VectorXd::Zero(static_cast<Index>(params.size()))));
    if (has_k) {
        const SystemSpec k = parse_system(j["controller"], "controller");
        if (!k.ss.is_continuous()) fail("controller", "must be continuous (no \"Ts\"): the parametric plant is continuous");
        if (k.ss.nu() != s.plant.ny() || k.ss.ny() != s.plant.nu())
            fail("controller", "has " + std::to_string(k.ss.nu()) + " inputs and " + std::to_string(k.ss.ny()) +
                                   " outputs; u = K y needs " + std::to_string(s.plant.ny()) + " inputs and " +
                                   std::to_string(s.plant.nu()) + " outputs");
        s.controller = k.ss;
        s.controller_source = "controller";
    } else {
        const json& d = j["design"];
        only(d, "design", "design");
        json ds = d;
        ds["plant"] = {{"ss", ss_to_json(G0)}};
        DesignSpec spec;
        try {
            spec = parse_spec(ds);
        } catch (const InvalidArgument& e) {
            throw InvalidArgument(std::string("design.") + e.what());
        }
        DesignRun run;
        try {
            run = run_design(spec);
        } catch (const InvalidArgument& e) {
            throw InvalidArgument(std::string("design: ") + e.what());
        } catch (const NumericalFailure& e) {
            throw NumericalFailure(std::string("design: ") + e.what());
        }
        s.controller = run.design.K;
        s.controller_source = "design";
        s.design_gamma = run.design.gamma;
        s.design_eps_max = run.design.margin.eps_max;
    }
    return s;
}

RobstabSpec load_robstab_file(const std::string& path) {
    const std::string text = detail::read_spec_file(path);
    try {
        return parse_robstab_spec(parse_spec_json(text));
    } catch (const InvalidArgument& x) {
        throw InvalidArgument(path + ": " + x.what());
    } catch (const NumericalFailure& x) {
        throw NumericalFailure(path + ": " + x.what());
    }
}

const std::vector<std::pair<const char*, const char*>>& robstab_output_fields() {
    static const std::vector<std::pair<const char*, const char*>> f = {
        {"parameters", "[{name, nominal, low, high, repetitions}]: the ranges and how often each parameter is repeated in the LFT"},
        {"lft", "{repetitions, chain_channels, reduced, check}: the LFT and its check against direct substitution (points, max_rel_error, bound)"},
        {"controller", "{source, ss, gamma, eps_max}: the controller analysed (u = K y) and, when designed, its gamma and eps_max"},
        {"nominal_closed_loop_abscissa", "largest real part of the nominal closed-loop poles [rad/s] (< 0)"},
        {"mu", "{f_hz, upper, lower}: the mixed mu bounds over the frequency grid (upper: D-G scalings; lower: a certified destabilizing Delta)"},
        {"peak_upper, f_peak_upper_hz, peak_lower, f_peak_lower_hz", "the peaks of both bounds and where they are"},
        {"margin", "{lower, upper, lower_exact}: the stability margin in units of the modelled ranges (1 = the whole box): "
                   "lower = 1/peak_upper (guaranteed on the grid, checked at vertices and random points), upper = 1/peak_lower "
                   "(a verified destabilizing combination)"},
        {"worst", "{delta, parameters, f_hz, critical_pole, pole_distance_rel, abscissa}: the destabilizing combination of the lower bound, "
                  "put into the directly evaluated plant: its closed loop has a pole at j 2 pi f"},
        {"margin_check", "{points, scale, max_abscissa}: vertices and random points of the box at 0.999 x margin.lower, all stable"},
        {"vertex_search", "{heuristic: true, rays, exhaustive, k_min, delta, ...}: the first loss of stability along rays to the vertices; a verified upper bound of the margin, equal to it only when the worst combination is a vertex"},
        {"verdict", "\"robustly stable\" (margin.lower > 1), \"not robustly stable\" (margin.upper <= 1) or \"undecided\""},
        {"report", "the plain-words summary (as on stderr)"},
    };
    return f;
}

namespace {
double hz(double w) { return w / (2.0 * M_PI); }
json num_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
std::string pct(double k) {
    char b[64];
    std::snprintf(b, sizeof b, "%.4g %%", 100.0 * k);
    return b;
}
std::string g4(double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%.4g", v);
    return b;
}
std::string verdict(const RobstabResult& r) {
    if (r.margin_lower > 1.0) return "robustly stable";
    if (r.margin_upper <= 1.0) return "not robustly stable";
    return "undecided";
}
}  // namespace

std::vector<std::string> robstab_report(const RobstabSpec& spec, const RobstabResult& r) {
    std::vector<std::string> s;
    const auto& P = spec.plant.params;
    const std::string v = verdict(r);
    if (v == "robustly stable")
        s.push_back("The system is robustly stable for the modelled uncertainty (guaranteed on the frequency grid).");
    else if (v == "not robustly stable")
        s.push_back("The system is not robustly stable for the modelled uncertainty.");
    else
        s.push_back("Robust stability for the modelled uncertainty is undecided: the margin lies between the bounds below.");
    if (std::isfinite(r.margin_lower))
        s.push_back("It can tolerate up to " + pct(r.margin_lower) + " of the modelled uncertainty (1/peak of the mu upper bound " +
                    g4(r.sweep.peak_upper) + " at " + g4(hz(r.sweep.w_peak_upper)) + " Hz).");
    else
        s.push_back("The mu upper bound is zero on the grid: no combination of the parameters destabilizes the loop.");
    if (r.worst.found) {
        std::string combo;
        for (std::size_t i = 0; i < P.size(); ++i)
            combo += (i ? ", " : "") + P[i].name + " = " + g4(r.worst.parameters(static_cast<Index>(i)));
        s.push_back("There is a destabilizing perturbation amounting to " + pct(r.margin_upper) + " of the modelled uncertainty: " +
                    combo + ".");
        s.push_back("This perturbation causes an instability at " + g4(hz(r.worst.w)) + " Hz (" + g4(r.worst.w) +
                    " rad/s): with it put into the plant, the closed loop has a pole at " + g4(r.worst.critical_pole.real()) +
                    (r.worst.critical_pole.imag() >= 0 ? " + " : " - ") + g4(std::abs(r.worst.critical_pole.imag())) + "j.");
    }
    s.push_back(std::string("The lower bound is ") +
                (r.lower_exact ? "exact for this structure (one parameter, or two with one entering once)."
                               : "a heuristic for this structure (a verified destabilizing combination, not necessarily the worst one)."));
    if (std::isfinite(r.vertex.k_min))
        s.push_back("Vertex search (heuristic): along " + std::to_string(r.vertex.rays) + " rays to the " +
                    (r.vertex.exhaustive ? "vertices" : "randomly chosen vertices") + " of the box the loop first loses stability at " +
                    pct(r.vertex.k_min) + " of the modelled uncertainty.");
    else
        s.push_back("Vertex search (heuristic): no loss of stability along " + std::to_string(r.vertex.rays) + " rays to the vertices up to " +
                    pct(r.vertex.k_hi) + ".");
    return s;
}

json robstab_to_json(const RobstabSpec& spec, const RobstabResult& r) {
    json j;
    if (!spec.name.empty()) j["name"] = spec.name;
    j["parameters"] = json::array();
    for (std::size_t i = 0; i < spec.plant.params.size(); ++i) {
        const auto& p = spec.plant.params[i];
        j["parameters"].push_back({{"name", p.name}, {"nominal", p.nominal}, {"low", p.nominal - p.half}, {"high", p.nominal + p.half},
                                   {"repetitions", r.lft.up.repetitions[i]}});
    }
    j["lft"] = {{"repetitions", r.lft.up.repetitions},
                {"chain_channels", r.lft.chain_channels},
                {"reduced", r.lft.reduced},
                {"check", {{"points", r.lft.check_points}, {"max_rel_error", r.lft.check_max_rel_error}, {"bound", kLftCheckTol}}}};
    j["controller"] = {{"source", spec.controller_source}, {"ss", ss_to_json(spec.controller)},
                       {"feedback_convention", "positive: u = K y"}};
    if (spec.design_gamma) j["controller"]["gamma"] = *spec.design_gamma;
    if (spec.design_eps_max) j["controller"]["eps_max"] = *spec.design_eps_max;
    j["nominal_closed_loop_abscissa"] = r.nominal_abscissa;
    json f = json::array(), up = json::array(), lo = json::array();
    for (std::size_t i = 0; i < r.sweep.w.size(); ++i) {
        f.push_back(hz(r.sweep.w[i]));
        up.push_back(r.sweep.bounds[i].upper.bound);
        lo.push_back(r.sweep.bounds[i].lower.bound);
    }
    j["mu"] = {{"f_hz", f}, {"upper", up}, {"lower", lo}};
    j["peak_upper"] = r.sweep.peak_upper;
    j["f_peak_upper_hz"] = hz(r.sweep.w_peak_upper);
    j["peak_lower"] = r.sweep.peak_lower;
    j["f_peak_lower_hz"] = hz(r.sweep.w_peak_lower);
    j["margin"] = {{"lower", num_or_null(r.margin_lower)}, {"upper", num_or_null(r.margin_upper)}, {"lower_exact", r.lower_exact}};
    if (r.worst.found) {
        json params;
        for (std::size_t i = 0; i < spec.plant.params.size(); ++i)
            params[spec.plant.params[i].name] = r.worst.parameters(static_cast<Index>(i));
        j["worst"] = {{"delta", std::vector<double>(r.worst.delta.data(), r.worst.delta.data() + r.worst.delta.size())},
                      {"parameters", params},
                      {"f_hz", hz(r.worst.w)},
                      {"critical_pole", {r.worst.critical_pole.real(), r.worst.critical_pole.imag()}},
                      {"pole_distance_rel", r.worst.pole_distance_rel},
                      {"pole_distance_bound", kLftCheckTol},
                      {"abscissa", r.worst.abscissa}};
    } else {
        j["worst"] = nullptr;
    }
    j["margin_check"] = {{"points", r.sample_points}, {"scale", r.sample_scale},
                         {"max_abscissa", r.sample_points ? json(r.sample_max_abscissa) : json(nullptr)}};
    json vs = {{"heuristic", true}, {"rays", r.vertex.rays}, {"exhaustive", r.vertex.exhaustive},
               {"k_min", num_or_null(r.vertex.k_min)}, {"k_hi", r.vertex.k_hi}, {"evaluations", r.vertex.evaluations}};
    if (std::isfinite(r.vertex.k_min))
        vs["delta"] = std::vector<double>(r.vertex.delta.data(), r.vertex.delta.data() + r.vertex.delta.size());
    j["vertex_search"] = vs;
    j["verdict"] = verdict(r);
    j["report"] = robstab_report(spec, r);
    return j;
}

const std::vector<std::string>& robstab_figure_files() {
    static const std::vector<std::string> f = {"robstab_mu.dat", "robstab_mu.gp", "robstab_mu.png"};
    return f;
}

bool write_robstab_figure(const RobstabSpec& spec, const RobstabResult& r, const std::string& dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (!fs::is_directory(dir, ec)) throw IoError("cannot create the folder '" + dir + "'");
    std::ostringstream d;
    d.precision(12);
    d << "# f_Hz w_rad_s mu_upper mu_lower (dobshape robstab)\n";
    for (std::size_t i = 0; i < r.sweep.w.size(); ++i)
        if (r.sweep.w[i] > 0.0)
            d << hz(r.sweep.w[i]) << " " << r.sweep.w[i] << " " << r.sweep.bounds[i].upper.bound << " " << r.sweep.bounds[i].lower.bound
              << "\n";
    const std::string base = (fs::path(dir) / "robstab_mu").string();
    report::write_file_atomically(base + ".dat", d.str());
    auto q = [](const std::string& s) {
        std::string o = "'";
        for (char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
        return o + "'";
    };
    std::ostringstream g;
    g.precision(10);
    g << "set encoding utf8\nset terminal pngcairo enhanced color font 'Sans,10' size 900,620 linewidth 1.5\n"
      << "set output " << q(base + ".png") << "\n"
      << "set grid xtics ytics mxtics lc rgb '#d0d0d0' lw 0.7\nset border 3 lw 1.0\nset tics nomirror out\n"
      << "set key box opaque samplen 3 spacing 1.1 top left\n"
      << "set logscale x\nset format x '10^{%L}'\nset xlabel 'frequency [Hz]'\nset ylabel '{/Symbol m}'\n"
      << "set title " << q((spec.name.empty() ? std::string("robust stability") : spec.name) + ": margin in [" +
                           (std::isfinite(r.margin_lower) ? g4(r.margin_lower) : std::string("inf")) + ", " +
                           (std::isfinite(r.margin_upper) ? g4(r.margin_upper) : std::string("inf")) + "] of the box")
      << " noenhanced\n";
    if (r.worst.found && r.worst.w > 0.0)
        g << "set label 1 " << q("destabilizing at " + g4(hz(r.worst.w)) + " Hz, {/Symbol m} >= " + g4(r.sweep.peak_lower)) << " at "
          << hz(r.worst.w) << "," << r.sweep.peak_lower << " point pt 7 offset 1,0.5\n";
    g << "plot " << q(base + ".dat") << " u 1:3 w l lc rgb '#0b4f9c' lw 2 t 'upper bound', '' u 1:4 w l lc rgb '#c0392b' lw 2 dt 2 t 'lower bound', "
      << "1 w l lc rgb '#7f7f7f' lw 1 dt 3 t '{/Symbol m} = 1'\n";
    report::write_file_atomically(base + ".gp", g.str());
    if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) return false;
    std::string sq = "'";
    for (char c : base + ".gp") sq += c == '\'' ? std::string("'\\''") : std::string(1, c);
    sq += "'";
    const std::string cmd = "gnuplot " + sq + " >/dev/null 2>&1";
    return std::system(cmd.c_str()) == 0;
}

}  // namespace dobshape::io
