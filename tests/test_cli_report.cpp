// Issue 13: the spec format and the output fields as `dobshape --help` and the README document
// them (checked against the parser's own table and against printed results, so the
// documentation cannot drift), and `dobshape report`: its sections, its plain-words reading and
// its numbers against result.json.
#include <catch2/catch.hpp>

#include "cli_harness.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/freqresp.hpp"
#include "analysis/hinf_norm.hpp"
#include "io/spec.hpp"
#include "lti/interconnect.hpp"
#include "synthesis/loop_shaping.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using json = nlohmann::json;

namespace {

using test::run_cli;
using test::RunResult;
using test::ScratchDir;
using test::slurp;

using dobshape::test::kSrc;

/// The stdout of `dobshape ARGS` (exit status required 0).
std::string cli_stdout(const std::string& args, const ScratchDir& dir, const std::string& tag) {
    const std::string out = dir / (tag + ".out");
    const RunResult r = run_cli(args, tag, ">'" + out + "'");
    INFO(r.err);
    REQUIRE(r.status == 0);
    return slurp(out);
}

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> v;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) v.push_back(l);
    return v;
}

/// The names listed in the "Output (JSON ...)" section of the help: its lines indented by
/// exactly two spaces, split at ", ".
std::set<std::string> output_names(const std::string& help) {
    std::set<std::string> names;
    bool in = false;
    for (const std::string& l : lines_of(help)) {
        if (l.rfind("Output (JSON", 0) == 0) in = true;
        else if (in && (l.empty() || l[0] != ' ')) break;
        else if (in && l.size() > 2 && l[0] == ' ' && l[1] == ' ' && l[2] != ' ')
            for (std::size_t a = 2; a < l.size();) {
                std::size_t b = l.find(", ", a);
                if (b == std::string::npos) b = l.size();
                names.insert(l.substr(a, b - a));
                a = b + 2;
            }
    }
    return names;
}

/// The number in the report.md table row whose first cell is `label`, its second cell's first token.
double table_value(const std::string& md, const std::string& label) {
    const std::string key = "| " + label + " | ";
    const std::size_t p = md.find(key);
    if (p == std::string::npos) FAIL("report.md has no row '" << label << "'");
    return std::stod(md.substr(p + key.size()));
}

/// Relative allowance of a number printed with 4 significant digits: half a unit of the 4th digit.
constexpr double k4Digits = 5e-4;

/// A printed {"A", "B", "C", "D"[, "Ts"]} as a StateSpace (through the spec parser's "ss" form).
StateSpace parsed_ss(const json& j) { return io::parse_spec(json{{"plant", {{"ss", j}}}}).plant; }

}  // namespace

TEST_CASE("--help documents every spec field the parser accepts, and its example designs", "[cli][help]") {
    ScratchDir dir("help");
    for (const char* args : {"--help", "design --help", "report --help", "export --help"}) {
        INFO(args);
        const std::string help = cli_stdout(args, dir, "help");
        const std::vector<std::string> lines = lines_of(help);
        // every field of the parser's table (the parser takes its allowed fields from it) is a line
        // "    <name> <type> ..." of the spec-format section
        for (const io::SpecField& f : io::spec_fields()) {
            INFO(f.object << "." << f.name);
            bool listed = false;
            for (const std::string& l : lines) listed = listed || l.rfind(std::string("    ") + f.name + " ", 0) == 0;
            CHECK(listed);
        }
        CHECK(help.find("default: 1.1") != std::string::npos);  // gamma_factor's default, from the table
        if (std::string(args) == "export --help") continue;
        // the example is a spec that designs
        const std::size_t a = help.find("Example:\n{"), b = help.find("\n}\n", a);
        REQUIRE(a != std::string::npos);
        REQUIRE(b != std::string::npos);
        const std::string example = help.substr(a + 9, b + 2 - (a + 9));
        const std::string spec = dir / "example.json";
        std::ofstream(spec) << example;
        const RunResult r = run_cli("design '" + spec + "'", "example");
        INFO(r.err);
        CHECK(r.status == 0);
    }
}

TEST_CASE("the spec parser accepts exactly the fields of spec_fields()", "[cli][help][spec]") {
    const json base = {{"plant", {{"tf", {{"num", {1.0}}, {"den", {1.0, 1.0}}}}}}};
    const auto message = [](const json& j) {
        try {
            io::parse_spec(j);
            return std::string();
        } catch (const std::exception& e) {
            return std::string(e.what());
        }
    };
    for (const io::SpecField& f : io::spec_fields()) {
        INFO(f.object << "." << f.name);
        json j = base;
        const std::string object = f.object;
        if (object == "spec") j[f.name] = nullptr;
        else if (object == "system") j["plant"] = {{f.name, nullptr}};
        else if (object == "tf") j["plant"]["tf"][f.name] = nullptr;
        else j["plant"] = {{object, {{f.name, nullptr}}}};
        // a wrong value may be refused, but never as an unknown field
        const std::string m = message(j);
        CHECK(m.find("unknown field") == std::string::npos);
        CHECK(m.find("unknown system form") == std::string::npos);
    }
    for (const char* object : {"spec", "tf", "zpk", "ss"}) {
        json j = base;
        if (std::string(object) == "spec") j["bogus"] = 1;
        else if (std::string(object) == "tf") j["plant"]["tf"]["bogus"] = 1;
        else j["plant"] = {{object, {{"bogus", 1}}}};
        CHECK(message(j).find("unknown field \"bogus\"") != std::string::npos);
    }
    CHECK(message(json{{"plant", {{"bogus", 1}}}}).find("unknown system form") != std::string::npos);
}

TEST_CASE("--help and the README list every field of a printed design result; the README every spec field",
          "[cli][help]") {
    ScratchDir dir("outfields");
    const std::string readme = slurp(kSrc + "/README.md");
    const std::set<std::string> help_names = output_names(cli_stdout("design --help", dir, "dhelp"));
    CHECK(help_names == output_names(cli_stdout("--help", dir, "help")));
    REQUIRE(help_names.size() > 10);
    // a continuous SISO design with Q, a discrete one, a MIMO one: together every field of to_json()
    for (const std::string& spec : {kSrc + "/paper_repro/paper_spec.json", kSrc + "/examples/discrete_servo.json",
                                   kSrc + "/examples/mimo_integral_unstable.json"}) {
        const json out = json::parse(cli_stdout("design '" + spec + "'", dir, "design"));
        for (const auto& [key, value] : out.items()) {
            INFO(spec << ": " << key);
            CHECK(help_names.count(key) == 1);
            CHECK(readme.find("`" + key + "`") != std::string::npos);
        }
    }
    for (const io::SpecField& f : io::spec_fields()) {
        INFO(f.name);
        CHECK(readme.find(std::string("| `") + f.name + "` |") != std::string::npos);
    }
}

TEST_CASE("dobshape report: sections, plain-words reading and numbers agree with result.json", "[cli][report]") {
    ScratchDir dir("report13");
    // an open-loop unstable SISO plant whose loop is stable: its step section must be there too
    const std::string unstable = dir / "unstable.json";
    std::ofstream(unstable) << R"({"plant": {"zpk": {"p": [1, -20], "k": 40}}, "W1": {"tf": {"num": [4], "den": [1]}},
                                   "sample_rate_hz": 2000})";
    const bool gnuplot = std::system("command -v gnuplot >/dev/null 2>&1") == 0;
    for (const std::string& spec : {kSrc + "/paper_repro/paper_spec.json", unstable, kSrc + "/examples/discrete_servo.json",
                                   kSrc + "/examples/mimo_integral_unstable.json",
                                   kSrc + "/examples/integral_disturbance_process.json"}) {
        INFO(spec);
        const std::string rep = dir / std::filesystem::path(spec).stem().string();
        const RunResult r = run_cli("report '" + spec + "' --out '" + rep + "'", "rep13");
        INFO(r.err);
        REQUIRE(r.status == 0);
        const std::string md = slurp(rep + "/report.md");
        const json res = json::parse(slurp(rep + "/result.json"));
        const io::DesignSpec ds = io::load_spec_file(spec);
        for (const char* section : {"## Summary", "## What the design means", "## Loop shapes", "## Controller",
                                    "## Sensitivity", "## Step disturbance", "## Wiring the exported Q and K",
                                    "## Numerical checks"})
            CHECK(md.find(section) != std::string::npos);
        CHECK(md.find("**u = K y**") != std::string::npos);
        CHECK(md.find("(a) inner loop:") != std::string::npos);
        CHECK(md.find("(b) classical DOB") != std::string::npos);
        // numbers formatted for a reader: none with 6 or more significant digits (%.6g walls)
        {
            const std::regex number(R"([0-9]+(\.[0-9]+)?)");
            for (auto it = std::sregex_iterator(md.begin(), md.end(), number); it != std::sregex_iterator(); ++it) {
                std::string digits;
                for (char c : it->str())
                    if (c != '.' && !(digits.empty() && c == '0')) digits += c;
                // an integer's trailing zeros are not significant (125700 is 1.257e5 to 4 digits)
                if (it->str().find('.') == std::string::npos)
                    while (!digits.empty() && digits.back() == '0') digits.pop_back();
                INFO(it->str());
                CHECK(digits.size() < 6);
            }
        }
        // the table agrees with result.json to its 4 printed digits
        CHECK(table_value(md, "gamma_min (Eq. 5)") == Approx(res["gamma_min"].get<double>()).epsilon(k4Digits));
        CHECK(table_value(md, "eps_max = 1/gamma_min") == Approx(res["eps_max"].get<double>()).epsilon(k4Digits));
        // the sensitivity peak and S(0), recomputed here from the printed controller and the spec's plant
        const StateSpace K = parsed_ss(res["controller"]);
        const StateSpace S = output_sensitivity(ds.plant, K);
        const HinfNormResult h = hinf_norm(S);
        REQUIRE(h.ok);
        CHECK(table_value(md, "peak of the sensitivity, sigma_max(S) [dB]") ==
              Approx(20.0 * std::log10(h.norm)).epsilon(k4Digits).margin(5e-4));
        const double s0 = FrequencyResponse(S).sigma_max(0.0);
        CHECK(table_value(md, "steady-state output after a unit output step disturbance, sigma_max(S(0))") ==
              Approx(s0).epsilon(k4Digits).margin(1e-9));
        // the step section, for every design (also the open-loop unstable plants): a finite response
        // that ends near its stated final value S(0) (SISO: the DC gain of S; 2 % is the settling band)
        REQUIRE(std::filesystem::exists(rep + "/step_disturbance.dat"));
        {
            std::istringstream st(slurp(rep + "/step_disturbance.dat"));
            double last_y = std::nan(""), t = 0.0, y = 0.0;
            int rows = 0;
            for (std::string line; std::getline(st, line);) {
                if (line.empty() || line[0] == '#') continue;
                std::istringstream ls(line);
                ls >> t >> y;
                CHECK(std::isfinite(y));
                last_y = y;
                ++rows;
            }
            CHECK(rows > 100);
            if (ds.is_siso() && md.find("within 2 % of it after") != std::string::npos)
                CHECK(std::abs(last_y - FrequencyResponse(S).at(0.0)(0, 0).real()) <= 0.02 * std::max(1.0, std::abs(last_y)));
        }
        // the plain-words reading of Q(0), with its numbers from result.json
        if (ds.is_siso()) {
            const double q0 = std::pow(10.0, res["q_dc_gain_db"].get<double>() / 20.0);
            std::smatch m;
            if (res["controller_integrators"].get<long>() > 0) {
                CHECK(md.find("Q(0) = 1 and S(0) = 0") != std::string::npos);
            } else if (std::regex_search(md, m, std::regex(R"(\|Q\(0\)\| = ([0-9.]+): the DOB removes ([0-9.]+) %)"))) {
                CHECK(std::stod(m[1]) == Approx(q0).epsilon(0.05));        // two printed digits
                CHECK(std::stod(m[2]) == Approx(100.0 * q0).epsilon(0.05));  // two printed digits
                CHECK(md.find("integral action in W1") != std::string::npos);
            } else {
                CHECK(md.find("- **Constant disturbances.**") != std::string::npos);
            }
        }
        if (ds.sample_rate_hz) CHECK(md.find("Nyquist") != std::string::npos);
        if (gnuplot) {
            for (const char* f : {"loop_shapes.png", "controller.png", "sensitivity.png", "step_disturbance.png"}) {
                INFO(f);
                CHECK(std::filesystem::exists(rep + "/" + f));
                CHECK(md.find(std::string("](") + f + ")") != std::string::npos);
            }
        }
    }
}
