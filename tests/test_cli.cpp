// Issue 7: the JSON design spec, the design result, the export, and the `dobshape` command
// line on the paper's spec and on a corpus of bad specs (tests/bad_specs/).
#include <catch2/catch.hpp>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <fstream>
#include <sstream>
#include <string>

#include "analysis/freqresp.hpp"
#include "case_study.hpp"
#include "design.hpp"
#include "export/firmware.hpp"
#include "io/result_json.hpp"
#include "io/spec.hpp"
#include "synthesis/dob.hpp"

using namespace dobshape;
using json = nlohmann::json;
using cd = std::complex<double>;

namespace {

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

json tf_json(const TransferFunction& tf) { return {{"tf", {{"num", tf.num}, {"den", tf.den}}}}; }

/// The paper's two channels of Eq. (12) as specs, built from case_study.hpp (the single
/// definition): the DOB channel (whose K gives the Q-filter of Eq. 15) and the feedback channel.
json paper_spec(bool dob_channel) {
    using namespace dobshape::paper;
    json j;
    j["name"] = dob_channel ? "paper, DOB channel of Eq. (12): G_x (Eq. 11), W_DOB1, W_DOB2 (Eq. 13)"
                            : "paper, feedback channel of Eq. (12): G_x (Eq. 11), W_x1, W_x2 (Eq. 13)";
    j["comment"] = "generated from paper_repro/lib/case_study.hpp by tests/test_cli.cpp; do not edit";
    j["plant"] = tf_json(plant_tf());
    j["W1"] = tf_json(dob_channel ? w_dob1_tf() : w_x1_tf());
    j["W2"] = tf_json(dob_channel ? w_dob2_tf() : w_x2_tf());
    j["gamma_factor"] = kGammaFactor;
    j["sample_rate_hz"] = kSampleRateHz;
    return j;
}

const std::string kSrc = DOBSHAPE_SOURCE_DIR;
const std::string kCli = DOBSHAPE_CLI_PATH;

struct RunResult {
    int status = -1;
    std::string err;
};

/// Runs the CLI through the shell with stderr captured in a file; returns the exit status.
RunResult run_cli(const std::string& args, const std::string& tag) {
    const std::string err = (std::filesystem::temp_directory_path() / ("dobshape_test_" + tag + ".err")).string();
    const std::string cmd = "'" + kCli + "' " + args + " >/dev/null 2>'" + err + "'";
    const int rc = std::system(cmd.c_str());
    RunResult r;
    r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    r.err = slurp(err);
    std::filesystem::remove(err);
    return r;
}

}  // namespace

TEST_CASE("paper_spec.json equals the case study (defined once)", "[cli][spec]") {
    for (bool dob : {true, false}) {
        const std::string path = kSrc + (dob ? "/paper_repro/paper_spec.json" : "/paper_repro/paper_spec_x.json");
        const json expected = paper_spec(dob);
        if (std::getenv("DOBSHAPE_WRITE_PAPER_SPEC")) {  // regeneration: DOBSHAPE_WRITE_PAPER_SPEC=1 dobshape_tests "[spec]"
            std::ofstream(path) << expected.dump(2) << "\n";
        }
        INFO(path << " differs from case_study.hpp; regenerate with DOBSHAPE_WRITE_PAPER_SPEC=1");
        // exact equality: nlohmann-json prints doubles with round-trip precision
        CHECK(json::parse(slurp(path)) == expected);
    }
}

TEST_CASE("the paper's spec gives the paper_design() of the case study", "[cli][spec]") {
    const io::DesignSpec spec = io::load_spec_file(kSrc + "/paper_repro/paper_spec.json");
    REQUIRE(spec.is_siso());
    REQUIRE(spec.sample_rate_hz.has_value());
    const io::DesignRun run = io::run_design(spec);
    const LoopShapingDesign& ref = paper::paper_design().dob;
    // same coefficients and the same realization code (to_ss) as case_study(): equal up to
    // rounding of identical arithmetic; 1e-12 relative leaves room for nothing else
    CHECK(run.design.margin.gamma_min == Approx(ref.margin.gamma_min).epsilon(1e-12));
    CHECK(run.design.gamma == Approx(ref.gamma).epsilon(1e-12));
    // step ④: gamma = factor * gamma_min exactly as computed
    CHECK(run.design.gamma == Approx(spec.gamma_factor * run.design.margin.gamma_min).epsilon(1e-15));
    // McFarlane-Glover: the achieved Eq. (4) norm is at most gamma (the central controller
    // satisfies ||.|| <= gamma); 1e-8 relative: the norm's tolerance 1e-10 with margin
    CHECK(run.achieved.norm <= run.design.gamma * (1.0 + 1e-8));
    CHECK(run.achieved.norm >= run.design.margin.gamma_min * (1.0 - 1e-8));

    REQUIRE(run.Q_min.has_value());
    const json r = io::to_json(run);
    for (const char* f : {"gamma_min", "eps_max", "gamma", "achieved_norm", "controller", "shaped_controller", "Q",
                          "q_dc_gain_db", "q_order", "q_relative_degree", "care"})
        CHECK(r.contains(f));
    // Q of the result (tf and ss) against Eq. (10) evaluated pointwise from K and G
    const TransferFunction qtf(r["Q"]["tf"]["num"].get<Poly>(), r["Q"]["tf"]["den"].get<Poly>());
    for (double w : {1.0, 50.0, 314.0, 3000.0, 3e4}) {
        const cd s(0.0, w);
        const cd g = evalfr(spec.plant, s)(0, 0), k = evalfr(run.design.K, s)(0, 0);
        const cd q = -k * g / (1.0 - k * g);
        // the loop gain reaches ~1e5 at low frequency; minreal and the zpk route lose about
        // that factor times eps times the roots' spread: 1e-6 relative
        CHECK(std::abs(evalfr(*run.Q_min, s)(0, 0) - q) <= 1e-6 * std::abs(q));
        CHECK(std::abs(qtf(s) - q) <= 1e-6 * std::abs(q));
    }
    CHECK(r["q_relative_degree"].get<long>() == static_cast<long>(qtf.den.size() - qtf.num.size()));
    UNSCOPED_INFO("Q order " << r["q_order"] << " (realization " << r["q_realization_order"] << "), relative degree "
                             << r["q_relative_degree"] << ", DC gain " << r["q_dc_gain_db"] << " dB; paper Eq. (15): 4, 3");
}

TEST_CASE("spec parser: system forms, defaults, MIMO weights", "[cli][spec]") {
    SECTION("zpk with complex roots equals the tf") {
        const io::DesignSpec a = io::parse_spec_text(R"({"plant": {"zpk": {"z": [-3], "p": [[-1, 2], [-1, -2]], "k": 2}}})");
        const io::DesignSpec b = io::parse_spec_text(R"({"plant": {"tf": {"num": [2, 6], "den": [1, 2, 5]}}})");
        for (double w : {0.1, 1.0, 10.0}) {
            const cd ga = evalfr(a.plant, {0.0, w})(0, 0), gb = evalfr(b.plant, {0.0, w})(0, 0);
            CHECK(std::abs(ga - gb) <= 1e-13 * std::abs(gb));  // a few roundings of O(1) data
        }
        CHECK(a.gamma_factor == 1.1);
        CHECK(!a.sample_rate_hz);
        CHECK(a.W1.nx() == 0);
        CHECK(a.W1.D(0, 0) == 1.0);
    }
    SECTION("tf_matrix, SISO weights repeated on the diagonal, static-gain ss") {
        const io::DesignSpec m = io::parse_spec_text(R"({
          "plant": {"tf_matrix": [[{"num": [1], "den": [1, 1]}, {"tf": {"num": [0.1], "den": [1, 1]}}],
                                  [{"num": [0], "den": [1]}, {"num": [2], "den": [1, 3]}]]},
          "W1": {"tf": {"num": [1, 2], "den": [1, 0.01]}},
          "W2": {"ss": {"A": [], "B": [], "C": [], "D": [[1, 0], [0, 2]]}}})");
        CHECK(m.plant.nu() == 2);
        CHECK(m.plant.ny() == 2);
        CHECK(m.W1.nu() == 2);
        CHECK(m.W1.nx() == 2);
        CHECK(m.W2.D(1, 1) == 2.0);
        const MatrixXcd g = evalfr(m.plant, {0.0, 1.0});
        CHECK(std::abs(g(0, 1) - 0.1 / cd(1.0, 1.0)) <= 1e-14);
        CHECK(std::abs(g(1, 0)) <= 1e-14);
        CHECK(std::abs(g(1, 1) - 2.0 / cd(3.0, 1.0)) <= 1e-14);
        const io::DesignRun run = io::run_design(m);  // MIMO: no Q
        CHECK(!run.Q);
        CHECK(run.closed_loop_abscissa < 0.0);
    }
    SECTION("non-finite values inside a JSON document are named by field path") {
        json j = json::parse(R"({"plant": {"tf": {"num": [1], "den": [1, 2, 3]}}})");
        j["plant"]["tf"]["den"][2] = std::numeric_limits<double>::quiet_NaN();
        CHECK_THROWS_WITH(io::parse_spec(j), "plant.tf.den[2]: not a finite number");
    }
    SECTION("ss_to_json round trip") {
        const StateSpace G = to_ss(paper::plant_tf());
        const json j = {{"plant", {{"ss", io::ss_to_json(G)}}}};
        const io::DesignSpec s = io::parse_spec(j);
        CHECK(s.plant.A == G.A);
        CHECK(s.plant.D == G.D);
    }
}

TEST_CASE("bad spec corpus: parser messages and CLI exit codes", "[cli][bad]") {
    const std::string dir = kSrc + "/tests/bad_specs";
    const json expected = json::parse(slurp(dir + "/expected.json"));
    std::size_t n = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        const std::string name = entry.path().filename().string();
        if (name == "expected.json") continue;
        INFO(name);
        REQUIRE(expected.contains(name));  // every corpus file has an expectation
        const int exit_code = expected[name]["exit"].get<int>();
        const std::string msg = expected[name]["message"].get<std::string>();
        ++n;
        // library route
        std::string what;
        int code = 0;
        try {
            io::run_design(io::load_spec_file(entry.path().string()));
        } catch (const InvalidArgument& e) {
            what = e.what();
            code = 2;
        } catch (const NumericalFailure& e) {
            what = e.what();
            code = 1;
        }
        INFO("library message: " << what);
        CHECK(code == exit_code);
        if (exit_code == 2) CHECK(what.find(msg) != std::string::npos);
        // the built CLI: exit status, one message line on stderr, no output file
        const std::string out = (std::filesystem::temp_directory_path() / ("dobshape_bad_" + name + ".out")).string();
        std::filesystem::remove(out);
        const RunResult r = run_cli("design '" + entry.path().string() + "' --out '" + out + "'", name);
        INFO("stderr: " << r.err);
        CHECK(r.status == exit_code);
        CHECK(r.err.find(msg) != std::string::npos);
        CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
        CHECK(!std::filesystem::exists(out));
    }
    CHECK(n + 1 == static_cast<std::size_t>(expected.size()));  // +1: the _comment entry
}

TEST_CASE("CLI: design on the paper's spec, help, usage errors", "[cli]") {
    const std::string out = (std::filesystem::temp_directory_path() / "dobshape_test_design.json").string();
    const RunResult r = run_cli("design '" + kSrc + "/paper_repro/paper_spec.json' --out '" + out + "'", "design");
    INFO(r.err);
    REQUIRE(r.status == 0);
    const json j = json::parse(slurp(out));
    std::filesystem::remove(out);
    CHECK(j["gamma_min"].get<double>() == Approx(paper::paper_design().dob.margin.gamma_min).epsilon(1e-12));
    CHECK(j["controller"]["A"].size() == static_cast<std::size_t>(paper::paper_design().dob.K.nx()));
    for (const char* sub : {"", "design ", "report ", "export "}) CHECK(run_cli(std::string(sub) + "--help", "help").status == 0);
    CHECK(run_cli("", "nosub").status == 2);
    CHECK(run_cli("design", "nospec").status == 2);
    CHECK(run_cli("design /nonexistent/spec.json", "nofile").status == 2);
    const RunResult e = run_cli("export '" + kSrc + "/paper_repro/paper_spec.json' --format yaml --out /tmp/x", "fmt");
    CHECK(e.status == 2);
}

TEST_CASE("export: Tustin sections and balanced form of the paper's Q and K, float bounds", "[cli][export]") {
    const io::DesignRun run = io::run_design(io::load_spec_file(kSrc + "/paper_repro/paper_spec.json"));
    const firmware::Export x = firmware::export_design(run);
    REQUIRE(x.filters.size() == 2);
    for (const firmware::ExportedFilter& f : x.filters) {
        INFO(f.name << ": balancing " << f.balancing << ", peak " << f.quant_sos.peak << ", sos bound "
                    << f.quant_sos.bound_abs << " measured " << f.quant_sos.measured_abs << ", ss bound "
                    << f.quant_ss.bound_abs << " measured " << f.quant_ss.measured_abs << ", sos vs ss "
                    << f.sos_vs_ss_rel_error << ", vs continuous " << f.continuous_match.max_rel_error);
        REQUIRE(f.has_sos);
        CHECK(f.discrete.is_stable());
        // the two Tustin routes (roots / state space) agree relative to the peak gain: both are
        // backward stable, the residual is rounding amplified by the roots' sensitivity
        // (poles within ~1e-2 of z = 1): 1e-6
        CHECK(f.sos_vs_ss_rel_error < 1e-6);
        // the first-order bound holds for the measured float error; 1.01: neglected O(u^2) terms
        CHECK(f.quant_sos.measured_abs <= 1.01 * f.quant_sos.bound_abs);
        CHECK(f.quant_ss.measured_abs <= 1.01 * f.quant_ss.bound_abs);
        // up to 0.1 Nyquist, Tustin's warping error is about (w Ts)^2/12 times the logarithmic
        // slope of F, and the slope is at most the order of F (discretize.hpp)
        const double wts = 0.1 * M_PI;
        CHECK(f.continuous_match.max_rel_error < wts * wts / 12.0 * static_cast<double>(f.continuous.nx()));
    }
    // the C header is valid C: compile it when a C compiler is present
    const std::string h = (std::filesystem::temp_directory_path() / "dobshape_test_export.h").string();
    std::ofstream(h) << firmware::to_c_header(x);
    if (std::system("command -v cc >/dev/null 2>&1") == 0) {
        const std::string cmd = "cc -std=c99 -Wall -Werror -Wno-unused-const-variable -fsyntax-only -x c '" + h + "'";
        CHECK(std::system(cmd.c_str()) == 0);
    }
    std::filesystem::remove(h);
    const json j = firmware::to_json(x);
    CHECK(j["filters"]["Q"]["sos_float"].size() == x.filters[0].sos.sections.size());
}
