// Issue 7: the JSON design spec, the design result, the export, and the `dobshape` command
// line on the paper's spec and on a corpus of bad specs (tests/bad_specs/).
#include <catch2/catch.hpp>

#include "cli_harness.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/freqresp.hpp"
#include "case_study.hpp"
#include "design.hpp"
#include "export/firmware.hpp"
#include "io/design_report.hpp"
#include "io/result_json.hpp"
#include "io/spec.hpp"
#include "synthesis/dob.hpp"
#include "synthesis/loop_shaping.hpp"
#include "verify/checks.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using json = nlohmann::json;
using cd = std::complex<double>;

namespace {

using test::run_cli;  // tests/cli_harness.hpp
using test::RunResult;
using test::slurp;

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

using dobshape::test::kCli;
using dobshape::test::kSrc;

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
        // every spec-derived message names the file first
        CHECK(r.err.rfind("dobshape: " + entry.path().string() + ": ", 0) == 0);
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

namespace {

using test::ScratchDir;  // tests/cli_harness.hpp

/// Names in a folder (to check that nothing, not even a temporary file, was left behind).
std::vector<std::string> listing(const std::filesystem::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

const std::string kPaperSpec = kSrc + "/paper_repro/paper_spec.json";

}  // namespace

TEST_CASE("spec parser: nesting depth is bounded before anything deep is built", "[cli][hostile]") {
    SECTION("JSON text nested 10 000 and 1 000 000 deep: a clean refusal, no stack overflow") {
        for (std::size_t depth : {std::size_t{10000}, std::size_t{1000000}}) {
            std::string text = "{\"plant\": ";
            for (std::size_t i = 0; i < depth; ++i) text += "{\"tf_matrix\": [[";
            text += "{\"tf\": {\"num\": [1], \"den\": [1, 1]}}";
            for (std::size_t i = 0; i < depth; ++i) text += "]]}";
            text += "}";
            CHECK_THROWS_WITH(io::parse_spec_text(text), Catch::Contains("nested deeper than 64 levels"));
        }
        CHECK_THROWS_WITH(io::parse_spec_text(std::string(100000, '[')), Catch::Contains("nested deeper than 64 levels"));
    }
    SECTION("a JSON document built deep in memory: destroyed without recursion, systems nesting refused") {
        json sys = {{"tf", {{"num", {1}}, {"den", {1, 1}}}}};
        for (int i = 0; i < 100000; ++i) {  // built with moves: O(1) per level, no recursive copy
            json row = json::array(), rows = json::array(), outer = json::object();
            row.push_back(std::move(sys));
            rows.push_back(std::move(row));
            outer["tf_matrix"] = std::move(rows);
            sys = std::move(outer);
        }
        json spec = json::object();
        spec["plant"] = std::move(sys);
        CHECK_THROWS_WITH(io::parse_spec(spec), Catch::Contains("plant.tf_matrix[0][0].tf_matrix[0][0].tf_matrix[0][0]."
                                                                "tf_matrix[0][0]: systems nested deeper than 4 levels"));
    }  // spec destroyed here: nlohmann >= 3.10 flattens it iteratively (static_assert in spec.cpp)
    SECTION("the CLI on a 10 000-deep tf_matrix file") {
        ScratchDir dir("deep");
        std::string text = "{\"plant\": ";
        for (int i = 0; i < 10000; ++i) text += "{\"tf_matrix\": [[";
        text += "{\"tf\": {\"num\": [1], \"den\": [1, 1]}}";
        for (int i = 0; i < 10000; ++i) text += "]]}";
        std::ofstream(dir / "deep.json") << text << "}\n";
        const RunResult r = run_cli("design '" + (dir / "deep.json") + "'", "deep");
        CHECK(r.status == 2);
        CHECK(r.err.find("nested deeper than 64 levels") != std::string::npos);
        CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    }
}

TEST_CASE("spec parser: duplicate keys, NUL bytes, UTF-8, limits", "[cli][hostile]") {
    CHECK_THROWS_WITH(io::parse_spec_text(R"({"plant": {"tf": {"num": [1], "den": [1, 1]}}, "plant": {"tf": {"num": [1], "den": [1, 2]}}})"),
                      "spec: duplicate key \"plant\" (each key may appear once)");
    CHECK_THROWS_WITH(io::parse_spec_text(R"({"plant": {"ss": {"A": [[-1]], "B": [[1]], "C": [[1]], "D": [[0]], "A": [[-2]]}}})"),
                      "plant.ss: duplicate key \"A\" (each key may appear once)");
    CHECK_THROWS_WITH(io::parse_spec_text(R"({"plant": {"tf_matrix": [[{"num": [1], "num": [2], "den": [1, 1]}]]}})"),
                      "plant.tf_matrix[0][0]: duplicate key \"num\" (each key may appear once)");
    const std::string ok = R"({"plant": {"tf": {"num": [1], "den": [1, 1]}}})";
    CHECK_NOTHROW(io::parse_spec_text(ok));
    CHECK_THROWS_WITH(io::parse_spec_text(ok + std::string(1, '\0') + "garbage"), Catch::StartsWith("spec: NUL byte at byte 46"));
    CHECK_THROWS_WITH(io::parse_spec_text(std::string(1, '\0') + ok), Catch::StartsWith("spec: NUL byte at byte 0"));
    // invalid UTF-8 inside and outside strings, overlong form, surrogate, truncated sequence
    for (const std::string& bad : {std::string("\xff"), std::string("\xc0\xaf"), std::string("\xed\xa0\x80"), std::string("\xe2\x82")}) {
        CHECK_THROWS_WITH(io::parse_spec_text(R"({"comment": ")" + bad + R"(", "plant": 1})"),
                          Catch::StartsWith("spec: invalid UTF-8 at byte 13"));
    }
    CHECK_NOTHROW(io::parse_spec_text(R"({"comment": "caf)" "\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80" R"(", "plant": {"tf": {"num": [1], "den": [1, 1]}}})"));
    // magnitudes: 1e150 is accepted, 1e151 is not
    CHECK_NOTHROW(io::parse_spec_text(R"({"plant": {"tf": {"num": [1e150], "den": [1, 1]}}})"));
    CHECK_THROWS_WITH(io::parse_spec_text(R"({"plant": {"tf": {"num": [1e151], "den": [1, 1]}}})"),
                      Catch::StartsWith("plant.tf.num[0]: magnitude 1e+151 outside the accepted range"));
    CHECK_THROWS_WITH(io::parse_spec_text(R"({"plant": {"zpk": {"p": [[-1, 1e-200], [-1, -1e-200]], "k": 1}}})"),
                      Catch::StartsWith("plant.zpk.p[0][1]: magnitude 1e-200"));
    // sample rate range: the ends are accepted
    CHECK_NOTHROW(io::parse_spec_text(R"({"plant": {"tf": {"num": [1], "den": [1, 1]}}, "sample_rate_hz": 0.001})"));
    CHECK_NOTHROW(io::parse_spec_text(R"({"plant": {"tf": {"num": [1], "den": [1, 1]}}, "sample_rate_hz": 1e9})"));
    CHECK_THROWS_WITH(io::parse_spec_text(R"({"plant": {"tf": {"num": [1], "den": [1, 1]}}, "sample_rate_hz": 1.1e9})"),
                      Catch::StartsWith("sample_rate_hz: must be within"));
    // a megabyte-long unknown key is quoted and cut in the message
    const std::string long_key(1 << 20, 'x');
    try {
        io::parse_spec_text(R"({"plant": {"tf": {"num": [1], "den": [1, 1]}}, ")" + long_key + R"(": 1})");
        FAIL("no exception");
    } catch (const InvalidArgument& e) {
        CHECK(std::string(e.what()).size() < 300);
    }
}

TEST_CASE("CLI: hostile command lines and paths", "[cli][hostile]") {
    ScratchDir dir("paths");
    const std::string spec = dir / "spec.json";
    std::filesystem::copy_file(kPaperSpec, spec);
    const std::string original = slurp(spec);
    SECTION("misspelt subcommand") {
        const RunResult r = run_cli("desing '" + spec + "'", "desing");
        CHECK(r.status == 2);
        CHECK(r.err == "dobshape: unknown subcommand 'desing'; expected design, export, report or robstab (run with --help)\n");
    }
    SECTION("spec is a folder, or does not exist") {
        RunResult r = run_cli("design '" + dir.path.string() + "'", "folder");
        CHECK(r.status == 2);
        CHECK(r.err == "dobshape: " + dir.path.string() + ": is a directory, not a spec file\n");
        r = run_cli("design '" + (dir / "missing.json") + "'", "missing");
        CHECK(r.status == 2);
        CHECK(r.err.find("missing.json: cannot open the spec file: No such file or directory") != std::string::npos);
    }
    SECTION("--out equal to the spec, under any spelling: refused, spec untouched") {
        std::filesystem::create_symlink(spec, dir / "link.json");
        std::filesystem::create_hard_link(spec, dir / "hard.json");
        for (const std::string& o : {spec, dir.path.string() + "/./spec.json", dir / "link.json", dir / "hard.json"}) {
            INFO(o);
            for (const std::string& cmd : {std::string("design"), std::string("export --format json")}) {
                const RunResult r = run_cli(cmd + " '" + spec + "' --out '" + o + "'", "same");
                CHECK(r.status == 2);
                CHECK(r.err.find("is the spec file") != std::string::npos);
            }
            const RunResult r = run_cli("report '" + spec + "' --out '" + o + "'", "same_report");
            CHECK(r.status == 2);
            CHECK(r.err.find("is the spec file") != std::string::npos);
        }
        CHECK(slurp(spec) == original);
        // a report folder that holds the spec under a name the report writes
        std::filesystem::create_directory(dir / "rep");
        std::filesystem::copy_file(spec, dir / "rep/result.json");
        const RunResult r = run_cli("report '" + (dir / "rep/result.json") + "' --out '" + (dir / "rep") + "'", "inside");
        CHECK(r.status == 2);
        CHECK(r.err.find("the report would overwrite the spec file") != std::string::npos);
        CHECK(listing(dir.path / "rep") == std::vector<std::string>{"result.json"});
    }
    SECTION("--out a folder, into a missing folder, or ending with '/'") {
        RunResult r = run_cli("design '" + spec + "' --out '" + dir.path.string() + "'", "outdir");
        CHECK(r.status == 2);
        CHECK(r.err.find("is a directory; expected a file name") != std::string::npos);
        r = run_cli("design '" + spec + "' --out '" + (dir / "nowhere/x.json") + "'", "nowhere");
        CHECK(r.status == 3);
        CHECK(r.err.find("does not exist") != std::string::npos);
        r = run_cli("design '" + spec + "' --out '" + (dir / "x/") + "'", "slash");
        CHECK(r.status == 2);
        CHECK(listing(dir.path) == std::vector<std::string>{"spec.json"});
    }
    SECTION("stdout that cannot be written: exit 3 with an I/O message") {
        if (std::filesystem::exists("/dev/full")) {
            const RunResult r = run_cli("design '" + spec + "'", "full", ">/dev/full");
            CHECK(r.status == 3);
            CHECK(r.err.find("dobshape: cannot write the result to stdout") == 0);
        }
        const RunResult r = run_cli("design '" + spec + "'", "closed", ">&-");
        CHECK(r.status == 3);
        CHECK(r.err.find("dobshape: cannot write the result to stdout") == 0);
    }
    SECTION("export with an out-of-range sample rate names the field") {
        std::ofstream(dir / "fs.json") << R"({"plant": {"tf": {"num": [1], "den": [1, 1, 0]}}, "sample_rate_hz": 1e-300})";
        const RunResult r = run_cli("export '" + (dir / "fs.json") + "' --format json --out '" + (dir / "x.json") + "'", "fs");
        CHECK(r.status == 2);
        CHECK(r.err.find(dir / "fs.json" + ": sample_rate_hz: must be within") != std::string::npos);
        CHECK(!std::filesystem::exists(dir / "x.json"));
        const RunResult p = run_cli("export '" + spec + "' --format json --prewarp-hz 1e300 --out '" + (dir / "x.json") + "'", "pw");
        CHECK(p.status == 2);
        CHECK(p.err.find("--prewarp-hz 1") != std::string::npos);
        CHECK(p.err.find("must be below the Nyquist frequency") != std::string::npos);
        CHECK(!std::filesystem::exists(dir / "x.json"));
    }
}

TEST_CASE("CLI: concurrent runs writing the same --out leave one complete file", "[cli][hostile]") {
    ScratchDir dir("concurrent");
    const std::string out = dir / "result.json";
    // four processes at once, twice over; each writes its own mkstemp file and renames it
    std::string cmd;
    for (int i = 0; i < 4; ++i) cmd += "'" + kCli + "' design '" + kPaperSpec + "' --out '" + out + "' 2>/dev/null & ";
    cmd += "wait";
    for (int round = 0; round < 2; ++round) REQUIRE(std::system(cmd.c_str()) == 0);
    const json j = json::parse(slurp(out));  // complete, valid JSON
    CHECK(j["gamma_min"].get<double>() == Approx(paper::paper_design().dob.margin.gamma_min).epsilon(1e-12));
    CHECK(listing(dir.path) == std::vector<std::string>{"result.json"});  // no temporary file left
}

TEST_CASE("CLI report: nothing written when the design fails; staged and renamed otherwise", "[cli][hostile][report]") {
    ScratchDir dir("report");
    SECTION("a failed design creates no folder, not even the missing parents") {
        const RunResult r = run_cli("report '" + kSrc + "/tests/bad_specs/no_stabilizing_solution.json' --out '" +
                                        (dir / "a/b/rep") + "'",
                                    "rep_fail");
        CHECK(r.status == 1);
        CHECK(listing(dir.path).empty());
    }
    SECTION("a folder that cannot be created: exit 3, nothing left") {
        std::ofstream(dir / "file") << "x";
        const RunResult r = run_cli("report '" + kPaperSpec + "' --out '" + (dir / "file/rep") + "'", "rep_io");
        CHECK(r.status == 3);
        CHECK(listing(dir.path) == std::vector<std::string>{"file"});
    }
    SECTION("a successful report, then a second one into the same folder") {
        const std::string rep = dir / "it's a report";  // a quote in the path: gnuplot and the shell are quoted
        for (int i = 0; i < 2; ++i) {
            const RunResult r = run_cli("report '" + kPaperSpec + "' --out \"" + rep + "\"", "rep_ok");
            INFO(r.err);
            REQUIRE(r.status == 0);
        }
        CHECK(listing(dir.path) == std::vector<std::string>{"it's a report"});  // no staging folder left
        const std::vector<std::string> files = listing(rep);
        for (const char* f : {"result.json", "report.md", "loop_shapes.dat", "q.dat"})
            CHECK(std::find(files.begin(), files.end(), f) != files.end());
        for (const std::string& f : files) CHECK(std::find(io::report_file_names().begin(), io::report_file_names().end(), f) !=
                                                 io::report_file_names().end());
    }
}

TEST_CASE("CLI: a write that fails midway (file-size limit, folder in the way) leaves nothing behind", "[cli][hostile][report]") {
    ScratchDir dir("midway");
    // ulimit -f N (/bin/sh, POSIX: 512-byte blocks): bigger files fail with EFBIG (SIGXFSZ is
    // ignored by the CLI). The paper's result.json is about 7.5 kB, loop_shapes.dat about 40 kB.
    SECTION("design --out") {
        const std::string cmd = "ulimit -f 8; '" + kCli + "' design '" + kPaperSpec + "' --out '" + (dir / "r.json") + "' 2>/dev/null";
        const int rc = std::system(cmd.c_str());
        INFO(cmd);
        CHECK(WIFEXITED(rc));
        CHECK(WEXITSTATUS(rc) == 3);
        CHECK(listing(dir.path).empty());
    }
    SECTION("report: some files written, a later one fails") {
        const std::string cmd = "ulimit -f 16; '" + kCli + "' report '" + kPaperSpec + "' --out '" + (dir / "a/rep") + "' 2>/dev/null";
        const int rc = std::system(cmd.c_str());
        CHECK(WIFEXITED(rc));
        CHECK(WEXITSTATUS(rc) == 3);
        CHECK(listing(dir.path).empty());  // neither the staging folder nor the created parent "a"
    }
    SECTION("report into an existing folder where a folder is in the way of report.md") {
        std::filesystem::create_directories(dir.path / "rep/report.md/x");
        const RunResult r = run_cli("report '" + kPaperSpec + "' --out '" + (dir / "rep") + "'", "in_the_way");
        CHECK(r.status == 3);
        CHECK(r.err.find("is a directory, in the way of the report file") != std::string::npos);
        CHECK(listing(dir.path) == std::vector<std::string>{"rep"});
        CHECK(listing(dir.path / "rep") == std::vector<std::string>{"report.md"});
    }
}

namespace {

/// A printed {"A", "B", "C", "D", "Ts"} as a continuous StateSpace, read back through the spec
/// parser's "ss" form (the discrete ones of the export are only inspected entrywise).
StateSpace printed_ss(json j) {
    j.erase("Ts");
    return io::parse_spec(json{{"plant", {{"ss", j}}}}).plant;
}

}  // namespace

TEST_CASE("CLI: the integral-action examples (examples/*.json): design, export, report, checked from the printed output",
          "[cli][integral]") {
    ScratchDir dir("integral");
    std::size_t n = 0;
    for (const auto& entry : std::filesystem::directory_iterator(kSrc + "/examples")) {
        if (entry.path().extension() != ".json") continue;
        const std::string spec = entry.path().string(), name = entry.path().stem().string();
        if (name.rfind("robstab_", 0) == 0) continue;  // robstab specs, not design specs (tests/test_robstab.cpp)
        INFO(name);
        const io::DesignSpec ps = io::load_spec_file(spec);
        if (ps.is_discrete()) continue;  // the discrete example has its own test (test_cli_discrete.cpp)
        ++n;
        const StateSpace& G = ps.plant;
        // design: every check passed, K has the weights' integrators, the printed K stabilizes the
        // plant (closed loop assembled here from the printed matrices) and rejects a step output
        // disturbance completely: S(0) = (I - G K)^-1 at 0 vanishes to the rounding bound of evaluating it
        const RunResult r = run_cli("design '" + spec + "' --out '" + (dir / (name + ".json")) + "'", "int_" + name);
        INFO(r.err);
        REQUIRE(r.status == 0);
        const json out = json::parse(slurp(dir / (name + ".json")));
        CHECK(out["verification"]["all_passed"].get<bool>());
        CHECK(out["controller_integrators"].get<long>() == static_cast<long>(G.nu()));  // W1 = (s + a)/s on each input
        const StateSpace K = printed_ss(out["controller"]);
        CHECK(verify::closed_loop_abscissa_direct(G, K) < 0.0);
        const StateSpace S = output_sensitivity(G, K);
        CHECK(FrequencyResponse(S).sigma_max(0.0) <= verify::evaluation_rounding_bound(S, {0.0})[0]);
        if (G.nu() == 1) {
            CHECK(out["verification"]["q_dc_gain_one"]["passed"].get<bool>());
            const StateSpace Q = printed_ss(out["Q"]["ss"]);
            CHECK(std::abs(evalfr(Q, cd(0.0, 0.0))(0, 0) - 1.0) <= verify::evaluation_rounding_bound(Q, {0.0})[0]);
        }
        // export: the printed float sections and float state space keep the integrators at z = 1
        const RunResult e = run_cli("export '" + spec + "' --format json --out '" + (dir / (name + "_x.json")) + "'",
                                    "intx_" + name);
        INFO(e.err);
        REQUIRE(e.status == 0);
        const json x = json::parse(slurp(dir / (name + "_x.json")));
        const json& fk = x["filters"]["K"];
        CHECK(fk["integrators"]["exact_at_z_1"].get<bool>());
        const long m = fk["integrators"]["count"].get<long>();
        CHECK(m == static_cast<long>(G.nu()));
        if (G.nu() == 1) {
            // a section's denominator 1 + a1 z^-1 + a2 z^-2 vanishes at z = 1 for the printed
            // float coefficients, in exact arithmetic (long double sums of these floats are exact)
            long at_one = 0;
            for (const auto& row : fk["sos_float"]) {
                const long double a1 = row[4].get<double>(), a2 = row[5].get<double>();
                if (1.0L + a1 + a2 == 0.0L) ++at_one;
            }
            CHECK(at_one == m);
        }
        const StateSpace Kf = printed_ss(fk["ss_float"]);
        for (Index j = 0; j < m; ++j) {
            CHECK(Kf.A(j, j) == 1.0);
            for (Index i = j + 1; i < Kf.nx(); ++i) CHECK(Kf.A(i, j) == 0.0);
        }
        // report: the steady state and Q(0) = 1 are stated
        const RunResult p = run_cli("report '" + spec + "' --out '" + (dir / (name + "_rep")) + "'", "intr_" + name);
        INFO(p.err);
        REQUIRE(p.status == 0);
        const std::string md = slurp(dir / (name + "_rep") + "/report.md");
        CHECK(md.find("(0 exactly: integral action") != std::string::npos);
    }
    CHECK(n >= 3);
}
