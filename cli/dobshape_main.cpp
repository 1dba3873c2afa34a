// dobshape: the command-line design tool.
//
//   dobshape design SPEC.json [--out FILE]           the design result as JSON (stdout or FILE)
//   dobshape export SPEC.json --format c-header|json --out FILE
//                                                    discrete Q-filter and controllers
//   dobshape report SPEC.json --out DIR              result, data files, figures, Markdown
//   dobshape robstab SPEC.json [--out FILE] [--figure DIR]
//                                                    parametric robust stability (mu), JSON result
//
// Exit status (also in --help and README.md, "The design tool"):
//   0  success
//   1  numerical failure: the spec is well formed but has no design (dobshape::NumericalFailure),
//      or an unexpected internal error (out of memory)
//   2  bad input: a bad command line, or a spec that is missing, unreadable as a spec, malformed
//      or out of range (dobshape::InvalidArgument); the message names the file and the field
//   3  I/O error: the output cannot be written (full disk, closed stdout, missing folder,
//      permissions) or the spec cannot be read after it was opened (dobshape::IoError)
// One message line on stderr, "dobshape: <spec path>: <field>: ..." for spec errors. Output files
// are written to a unique temporary file beside the target and renamed into place; `report`
// writes into a private folder beside DIR and renames it at the end. A failed run leaves no
// output behind, and --out never overwrites the spec itself.
#include <CLI/CLI.hpp>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <new>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/io_error.hpp"
#include "export/firmware.hpp"
#include "io/design_report.hpp"
#include "io/result_json.hpp"
#include "io/robstab_io.hpp"
#include "io/spec.hpp"
#include "report/ledger.hpp"

namespace {

using namespace dobshape;
namespace fs = std::filesystem;

constexpr const char* kExitStatusHelp =
    "Exit status: 0 success, 1 numerical failure (well-formed spec without a design), 2 bad input "
    "(command line or spec; the message names the file and field), 3 I/O error (output cannot be written).";

/// Words of `text` wrapped at `width` columns, every line starting with `indent`.
std::string wrap(const std::string& text, const std::string& indent, std::size_t width = 100) {
    std::string out, line = indent;
    std::size_t start = 0;
    while (start < text.size()) {
        std::size_t end = text.find(' ', start);
        if (end == std::string::npos) end = text.size();
        const std::string word = text.substr(start, end - start);
        if (line.size() > indent.size() && line.size() + 1 + word.size() > width) {
            out += line + "\n";
            line = indent;
        }
        line += (line.size() > indent.size() ? " " : "") + word;
        start = end + 1;
    }
    return out + line + "\n";
}

std::string pad(const std::string& s, std::size_t n) { return s.size() >= n ? s + " " : s + std::string(n - s.size(), ' '); }

/// The spec format, printed from the table the parser itself uses (io::spec_fields()).
std::string spec_format_help() {
    std::string h = "Spec format (a JSON object; every field is checked and an unknown field is refused):\n";
    const char* titles[][2] = {{"spec", "top level"},
                               {"system", "<system>: an object with exactly one of"},
                               {"tf", "tf"},
                               {"zpk", "zpk"},
                               {"ss", "ss"}};
    for (const auto& t : titles) {
        h += std::string("  ") + t[1] + ":\n";
        for (const io::SpecField& f : io::spec_fields()) {
            if (std::string(f.object) != t[0]) continue;
            const std::string def = std::string(f.object) == "system"      ? ""
                                    : std::string(f.default_value) == "required" ? "required"
                                                                                 : std::string("default: ") + f.default_value;
            std::string line = "    " + pad(f.name, 16) + pad(f.type, 26) + def;
            while (line.back() == ' ') line.pop_back();
            h += line + "\n" + wrap(f.meaning, "        ");
        }
    }
    h += "  Coefficients, roots and matrix entries are zero or of magnitude within [1e-150, 1e150].\n";
    return h;
}

/// A spec that designs (tests/test_cli.cpp runs it): examples/integral_disturbance_process.json.
constexpr const char* kSpecExample = R"({
  "name": "disturbance process with integral action",
  "plant": {"zpk": {"z": [], "p": [-0.1, -20, -20], "k": 8000}},
  "W1": {"tf": {"num": [1, 2], "den": [1, 0]}},
  "gamma_factor": 1.1,
  "sample_rate_hz": 1000
})";

/// A robstab spec that runs (tests/test_robstab.cpp runs it): examples/robstab_third_order.json.
constexpr const char* kRobstabExample = R"({
  "name": "third-order loop with three interval coefficients",
  "parameters": [{"name": "a", "nominal": 3, "plusminus": 0.6},
                 {"name": "b", "nominal": 4, "percent": 25},
                 {"name": "g", "range": [4.5, 7.5]}],
  "plant": {"tf": {"num": ["g"], "den": [1, "a", "b", 0]}},
  "controller": {"tf": {"num": [-1], "den": [1]}}
})";

/// One field of the design result (`dobshape design`, the report's result.json).
struct OutputField {
    const char* name;
    const char* meaning;
};

/// The fields of io::to_json() (src/io/result_json.cpp); tests/test_cli.cpp checks that every
/// key of a printed result is listed.
const std::vector<OutputField>& output_fields() {
    static const std::vector<OutputField> f = {
        {"plant", "{nu, ny, nx, form}: inputs, outputs, states of G and the form it was given in"},
        {"feedback_convention", "\"positive: u = K y\" (connect K with positive feedback; in a negative-feedback tool use -K)"},
        {"gamma_factor, gamma_min, gamma", "the spec's factor, gamma_min = 1/eps_max (Eq. 5) and gamma = factor * gamma_min"},
        {"eps_max", "maximum stability margin of G_s = W2 G W1 (Eq. 5); > 0.25 is the usual guideline for a good loop shape"},
        {"achieved_norm", "the Eq. (4) norm ||[K_inf; I](I - G_s K_inf)^-1 M^-1|| of the shaped loop, <= gamma; 1/achieved_norm is the robustness margin"},
        {"achieved_norm_upper, achieved_norm_lower", "certified bounds of that norm"},
        {"achieved_norm_peak_rad_s", "frequency of its peak [rad/s]"},
        {"shaped_plant_order", "states of G_s = W2 G W1"},
        {"controller_integrators", "poles of K at s = 0 from the weights (integral action; counted for continuous designs)"},
        {"controller", "K = W1 K_inf W2 as {A, B, C, D} (plus Ts when discrete): u = K y"},
        {"shaped_controller", "K_inf, the controller of G_s (Eq. 14; SLICOT SB10KD/SB10ZD formulas when discrete)"},
        {"closed_loop_stable", "true when the loop of the plant and K is stable (checked also in verification)"},
        {"closed_loop_abscissa", "continuous: largest real part of the closed-loop poles [rad/s]"},
        {"care", "continuous: {x, z}, diagnostics of the two Riccati equations of Eq. (6) (residual, conditioning)"},
        {"Ts, formula, closed_loop_spectral_radius, dare, rcond, x_routes_rel_difference, gamma_min_hankel",
         "discrete designs: the sample time, SB10KD or SB10ZD, the largest closed-loop pole magnitude, the three DAREs' "
         "diagnostics, reciprocal condition numbers, the two routes to X and gamma_min by the Hankel norm"},
        {"sample_rate_hz", "the spec's rate (1/Ts for a discrete spec), when given"},
        {"Q", "SISO: the Q-filter of Eq. (10), Q = -K G (1 - K G)^-1, as ss, tf and zpk; tf or zpk is null (with tf_omitted / "
              "zpk_omitted saying why) when it does not reproduce the verified state space"},
        {"q_dc_gain_db", "SISO: 20 log10 |Q(0)| (|Q(1)| in z): 0 dB with integral action"},
        {"q_order, q_realization_order", "SISO: states of the printed (minimal) Q and of the Eq. (10) realization"},
        {"q_reduction", "SISO: {proposed_order, kept, mismatch_ratio, note}, the checked minimal realization of Q"},
        {"q_relative_degree", "SISO: poles minus zeros of Q (null when its zeros are not reliable)"},
        {"verification", "{<check>: {passed, measured, relation, bound, what}, all_passed}: every independent check of "
                         "the design; a failed check is exit status 1, never a printed result"},
    };
    return f;
}

std::string output_help() {
    std::string h = "Output (JSON, `design` on stdout or --out, `report` as result.json):\n";
    for (const OutputField& f : output_fields()) h += wrap(f.name, "  ") + wrap(f.meaning, "        ");
    return h;
}

/// The robstab spec format, printed from the table its parser uses (io::robstab_spec_fields()).
std::string robstab_help() {
    std::string h = "Robstab spec format (a JSON object; every field is checked and an unknown field is refused):\n";
    const char* titles[][2] = {{"robstab", "top level"},
                               {"parameter", "<parameter>"},
                               {"parametric_system", "<parametric system>: an object with exactly one of"},
                               {"ptf", "tf"},
                               {"pss", "ss"},
                               {"design", "design"}};
    for (const auto& t : titles) {
        h += std::string("  ") + t[1] + ":\n";
        for (const io::SpecField& f : io::robstab_spec_fields()) {
            if (std::string(f.object) != t[0]) continue;
            const std::string def = std::string(f.default_value) == "required" ? "required" : std::string("default: ") + f.default_value;
            std::string line = "    " + pad(f.name, 16) + pad(f.type, 32) + def;
            while (line.back() == ' ') line.pop_back();
            h += line + "\n" + wrap(f.meaning, "        ");
        }
    }
    h += wrap("A <coefficient> is a number or an expression string of the parameter names with + - * ^ (integer powers "
              "0..16), numbers, parentheses and division by parameter-free expressions: the plant is polynomial in the "
              "parameters (affine, multi-affine, powers). Rational dependence (a parameter in a divisor or in den[0]) is "
              "refused: give the reciprocal a parameter of its own. A <system> is as in the design spec (--help of design).",
              "  ");
    h += "\nExample (examples/robstab_third_order.json):\n" + std::string(kRobstabExample) + "\n\nOutput (JSON on stdout or --out; the summary also on stderr):\n";
    for (const auto& [name, meaning] : io::robstab_output_fields()) h += wrap(name, "  ") + wrap(meaning, "        ");
    h += wrap("Exact and heuristic: the LFT is exact (checked against direct substitution); margin.lower = 1/peak of the mu upper "
              "bound is guaranteed at the grid frequencies (and checked by eigenvalues at vertices and random points); "
              "margin.upper is a verified destabilizing combination; the lower bound is exact for one parameter, or two of "
              "which one enters once, a heuristic otherwise; the vertex search is a heuristic.",
              "");
    return h + "\n" + kExitStatusHelp;
}

std::string full_footer() {
    return spec_format_help() + "\nExample:\n" + std::string(kSpecExample) + "\n\n" + output_help() + "\n" +
           kExitStatusHelp;
}

/// Messages stay one line and bounded: control characters (a newline in a file name or key)
/// are shown as '?', and anything past 2000 bytes is cut at a whole UTF-8 character.
std::string one_line(const std::string& what) {
    std::string s;
    for (char c : what) s += (static_cast<unsigned char>(c) < 0x20 || c == '\x7f') ? '?' : c;
    if (s.size() > 2000) {
        std::size_t cut = 2000;
        while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
        s = s.substr(0, cut) + " ...";
    }
    return s;
}

int fail(int code, const std::string& what) {
    std::cerr << "dobshape: " << one_line(what) << "\n" << std::flush;
    return code;
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

/// Runs f, prefixing the spec path to messages of library errors that do not name it yet
/// (run_design and export_design name the field, W1/W2, ..., but not the file).
template <class F>
auto for_spec(const std::string& spec_path, F&& f) -> decltype(f()) {
    const std::string prefix = spec_path + ": ";
    try {
        return f();
    } catch (const InvalidArgument& e) {
        if (starts_with(e.what(), prefix)) throw;
        throw InvalidArgument(prefix + e.what());
    } catch (const NumericalFailure& e) {
        throw NumericalFailure(prefix + "numerical failure: " + e.what());
    }
}

/// True when `a` exists and is the same file as `b` (any spelling, symlink or hard link).
bool same_file(const std::string& a, const std::string& b) {
    std::error_code ec;
    return fs::exists(a, ec) && fs::equivalent(a, b, ec) && !ec;
}

/// Checks a single-file --out before anything is computed.
void check_out_file(const std::string& out, const std::string& spec_path) {
    if (same_file(out, spec_path))
        throw InvalidArgument("--out '" + out + "' is the spec file '" + spec_path + "' itself; refusing to overwrite it");
    std::error_code ec;
    if (fs::is_directory(out, ec)) throw InvalidArgument("--out '" + out + "' is a directory; expected a file name");
    if (!out.empty() && out.back() == '/') throw InvalidArgument("--out '" + out + "' ends with '/'; expected a file name");
    fs::path parent = fs::path(out).parent_path();
    if (parent.empty()) parent = ".";
    if (!fs::is_directory(parent, ec))
        throw IoError("cannot write '" + out + "': the folder '" + parent.string() + "' does not exist");
}

/// Checks the report's --out DIR before anything is computed: not the spec, not an existing
/// file, and not a folder holding the spec under a name the report writes (result.json, ...).
void check_out_dir(const std::string& out, const std::string& spec_path) {
    if (same_file(out, spec_path))
        throw InvalidArgument("--out '" + out + "' is the spec file '" + spec_path + "' itself; refusing to overwrite it");
    std::error_code ec;
    if (fs::exists(out, ec) && !fs::is_directory(out, ec))
        throw InvalidArgument("--out '" + out + "' exists and is not a directory");
    if (!fs::is_directory(out, ec)) return;
    for (const std::string& name : io::report_file_names()) {
        const std::string f = (fs::path(out) / name).string();
        if (same_file(f, spec_path))
            throw InvalidArgument("--out '" + out + "': the report would overwrite the spec file '" + spec_path + "' (as " +
                                  name + "); choose another directory");
    }
}

/// Writes text to stdout and checks that it got there (a full disk, /dev/full, a closed
/// stdout all fail here, not silently).
void write_stdout(const std::string& text) {
    errno = 0;
    std::cout << text << std::flush;
    if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout)) {
        const int e = errno;
        throw IoError(std::string("cannot write the result to stdout") + (e ? std::string(": ") + std::strerror(e) : ""));
    }
    // close(2) can report a deferred write error (NFS, quotas); nothing is written to stdout after this
    if (std::fclose(stdout) != 0) throw IoError(std::string("cannot write the result to stdout: ") + std::strerror(errno));
}

/// First non-option argument: the subcommand (the top level has only --help and --version,
/// neither takes a value).
const char* subcommand_word(int argc, char** argv) {
    for (int i = 1; i < argc; ++i)
        if (argv[i][0] != '-') return argv[i];
    return nullptr;
}

}  // namespace

int main(int argc, char** argv) {
    // Past a file-size limit (ulimit -f) write(2) fails with EFBIG instead of the process being
    // killed by SIGXFSZ: the writer reports it as an I/O error (exit 3) and removes its temporary.
    std::signal(SIGXFSZ, SIG_IGN);
    CLI::App app{"dobshape: disturbance-observer design by H-infinity loop shaping (McFarlane-Glover).\n"
                 "Positive feedback everywhere: u = K y."};
    app.require_subcommand(1);
    app.set_version_flag("--version", "dobshape 0.1.0");
    const std::string footer = full_footer();
    app.footer(footer);

    std::string spec_path, out, format = "json";
    double prewarp_hz = 0.0;

    CLI::App* design = app.add_subcommand("design", "synthesize the controller (and the Q-filter of Eq. (10) for a SISO "
                                                    "plant) and print the result as JSON");
    design->add_option("spec", spec_path, "design spec (JSON)")->required();
    design->add_option("--out", out, "write the result to FILE instead of stdout");
    design->footer(footer);

    CLI::App* exp = app.add_subcommand("export", "discretize the Q-filter and the controllers at the spec's sample rate "
                                                 "(Tustin; a discrete design, spec with \"Ts\", is exported as designed) and write them as second-order sections and balanced state "
                                                 "space, double and float, with the float quantization error bound");
    exp->add_option("spec", spec_path, "design spec (JSON) with sample_rate_hz")->required();
    exp->add_option("--format", format, "c-header or json")->check(CLI::IsMember({"c-header", "json"}))->required();
    exp->add_option("--out", out, "output file")->required();
    exp->add_option("--prewarp-hz", prewarp_hz, "Tustin prewarping frequency in Hz (default: none)")
        ->check(CLI::NonNegativeNumber);
    exp->footer(spec_format_help() + "\n" + kExitStatusHelp);

    CLI::App* rep = app.add_subcommand("report", "the design result plus data files, figures (gnuplot, if installed) "
                                                 "and a Markdown report in DIR; progress on stderr");
    rep->add_option("spec", spec_path, "design spec (JSON)")->required();
    rep->add_option("--out", out, "output directory (created)")->required();
    rep->footer(footer);

    std::string figure_dir;
    CLI::App* rob = app.add_subcommand("robstab", "parametric robust stability: mu bounds over frequency for a plant with named "
                                                  "uncertain real parameters and a controller (given or designed), the worst "
                                                  "parameter combination verified by closed-loop eigenvalues, and the margin");
    rob->add_option("spec", spec_path, "robstab spec (JSON)")->required();
    rob->add_option("--out", out, "write the result to FILE instead of stdout");
    rob->add_option("--figure", figure_dir, "write robstab_mu.dat, .gp and (gnuplot) .png into DIR (created)");
    rob->footer(robstab_help());

    if (const char* sub = subcommand_word(argc, argv)) {
        const std::string s = sub;
        if (s != "design" && s != "export" && s != "report" && s != "robstab")
            return fail(2, "unknown subcommand '" + s + "'; expected design, export, report or robstab (run with --help)");
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
        return fail(2, e.what() + std::string(" (run with --help)"));
    }

    try {
        if (*rep) check_out_dir(out, spec_path);
        else if (!out.empty()) check_out_file(out, spec_path);
        if (*rob) {
            if (!figure_dir.empty()) {
                std::error_code ec;
                if (fs::exists(figure_dir, ec) && !fs::is_directory(figure_dir, ec))
                    throw InvalidArgument("--figure '" + figure_dir + "' exists and is not a directory");
                for (const std::string& name : io::robstab_figure_files())
                    if (same_file((fs::path(figure_dir) / name).string(), spec_path))
                        throw InvalidArgument("--figure '" + figure_dir + "' would overwrite the spec file '" + spec_path + "'");
            }
            const io::RobstabSpec rs = io::load_robstab_file(spec_path);
            const RobstabResult r = for_spec(spec_path, [&] {
                RobstabOptions ro;
                ro.base_points = rs.grid_points;
                return robstab(rs.plant, rs.controller, ro);
            });
            const std::string text = io::robstab_to_json(rs, r).dump(2) + "\n";
            for (const std::string& line : io::robstab_report(rs, r)) std::cerr << "dobshape robstab: " << line << "\n";
            if (!figure_dir.empty() && !io::write_robstab_figure(rs, r, figure_dir))
                std::cerr << "dobshape robstab: gnuplot not found or failed: robstab_mu.png not drawn (data and script written)\n";
            if (out.empty()) write_stdout(text);
            else report::write_file_atomically(out, text);
            return 0;
        }
        const io::DesignSpec spec = io::load_spec_file(spec_path);
        if (*design) {
            const io::DesignRun run = for_spec(spec_path, [&] { return io::run_design(spec); });
            const std::string text = io::to_json(run).dump(2) + "\n";
            if (out.empty()) write_stdout(text);
            else report::write_file_atomically(out, text);
        } else if (*exp) {
            if (!spec.sample_rate_hz)
                throw InvalidArgument(spec_path + ": sample_rate_hz: required by export (the discrete filters' rate)");
            // Tustin prewarping is defined below Nyquist only (tan(w Ts / 2) is finite there)
            if (!(prewarp_hz < *spec.sample_rate_hz / 2.0))
                throw InvalidArgument("--prewarp-hz " + std::to_string(prewarp_hz) + ": must be below the Nyquist frequency "
                                      "sample_rate_hz/2 = " + std::to_string(*spec.sample_rate_hz / 2.0) + " Hz of " + spec_path);
            const std::string text = for_spec(spec_path, [&] {
                const io::DesignRun run = io::run_design(spec);
                const firmware::Export e = firmware::export_design(run, 2.0 * std::numbers::pi * prewarp_hz);
                return format == "json" ? firmware::to_json(e).dump(2) + "\n" : firmware::to_c_header(e);
            });
            report::write_file_atomically(out, text);
        } else if (*rep) {
            for_spec(spec_path, [&] { io::write_design_report(spec, spec_path, out, std::cerr); });
        }
    } catch (const InvalidArgument& e) {
        return fail(2, e.what());
    } catch (const IoError& e) {
        return fail(3, e.what());
    } catch (const NumericalFailure& e) {
        return fail(1, e.what());
    } catch (const std::bad_alloc&) {
        return fail(1, "out of memory");
    } catch (const std::exception& e) {
        return fail(1, std::string("internal error: ") + e.what());
    }
    return 0;
}
