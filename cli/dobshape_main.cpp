// dobshape: the command-line design tool (issue 7).
//
//   dobshape design SPEC.json [--out FILE]           the design result as JSON (stdout or FILE)
//   dobshape export SPEC.json --format c-header|json --out FILE
//                                                    discrete Q-filter and controllers
//   dobshape report SPEC.json --out DIR              result, data files, figures, Markdown
//
// Exit status: 0 success, 2 bad input (dobshape::InvalidArgument, a bad command line),
// 1 numerical failure (dobshape::NumericalFailure). One message on stderr. Output files are
// written through a temporary file and a rename, so a failed run leaves none behind.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <iostream>
#include <numbers>
#include <string>

#include "core/error.hpp"
#include "export/firmware.hpp"
#include "io/result_json.hpp"
#include "io/spec.hpp"
#include "report/ledger.hpp"
#include "io/design_report.hpp"

namespace {

using namespace dobshape;

int fail(int code, const std::string& what) {
    std::cerr << "dobshape: " << what << "\n";
    return code;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"dobshape: disturbance-observer design by H-infinity loop shaping (McFarlane-Glover).\n"
                 "Positive feedback everywhere: u = K y."};
    app.require_subcommand(1);
    app.set_version_flag("--version", "dobshape 0.1.0");

    std::string spec_path, out, format = "json";
    double prewarp_hz = 0.0;

    CLI::App* design = app.add_subcommand("design", "synthesize the controller (and the Q-filter of Eq. (10) for a SISO "
                                                    "plant) and print the result as JSON");
    design->add_option("spec", spec_path, "design spec (JSON)")->required();
    design->add_option("--out", out, "write the result to FILE instead of stdout");

    CLI::App* exp = app.add_subcommand("export", "discretize the Q-filter and the controllers at the spec's sample rate "
                                                 "(Tustin) and write them as second-order sections and balanced state "
                                                 "space, double and float, with the float quantization error bound");
    exp->add_option("spec", spec_path, "design spec (JSON) with sample_rate_hz")->required();
    exp->add_option("--format", format, "c-header or json")->check(CLI::IsMember({"c-header", "json"}))->required();
    exp->add_option("--out", out, "output file")->required();
    exp->add_option("--prewarp-hz", prewarp_hz, "Tustin prewarping frequency in Hz (default: none)")
        ->check(CLI::NonNegativeNumber);

    CLI::App* rep = app.add_subcommand("report", "the design result plus data files, figures (gnuplot, if installed) "
                                                 "and a Markdown report in DIR; progress on stderr");
    rep->add_option("spec", spec_path, "design spec (JSON)")->required();
    rep->add_option("--out", out, "output directory (created)")->required();

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
        return fail(2, e.what() + std::string(" (run with --help)"));
    }

    try {
        const io::DesignSpec spec = io::load_spec_file(spec_path);
        if (*design) {
            const io::DesignRun run = io::run_design(spec);
            const std::string text = io::to_json(run).dump(2) + "\n";
            if (out.empty()) std::cout << text << std::flush;
            else report::write_file_atomically(out, text);
        } else if (*exp) {
            if (!spec.sample_rate_hz)
                throw InvalidArgument(spec_path + ": sample_rate_hz: required by export (the discrete filters' rate)");
            const io::DesignRun run = io::run_design(spec);
            const firmware::Export e = firmware::export_design(run, 2.0 * std::numbers::pi * prewarp_hz);
            const std::string text = format == "json" ? firmware::to_json(e).dump(2) + "\n" : firmware::to_c_header(e);
            report::write_file_atomically(out, text);
        } else if (*rep) {
            io::write_design_report(spec, spec_path, out, std::cerr);
        }
    } catch (const InvalidArgument& e) {
        return fail(2, e.what());
    } catch (const NumericalFailure& e) {
        return fail(1, std::string("numerical failure: ") + e.what());
    } catch (const std::exception& e) {  // I/O errors from the atomic writer, allocation failure
        return fail(1, e.what());
    }
    return 0;
}
