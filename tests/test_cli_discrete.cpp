// Discrete specs ("Ts" in ss/tf/zpk): parsing and the shared-sample-time rule, `dobshape design`
// on a discrete spec (the design is made in z, SLICOT SB10KD/SB10ZD formulas, and verified on
// the unit circle), `report` up to Nyquist, and `export` without a second discretization.
#include <catch2/catch.hpp>

#include "cli_harness.hpp"
#include <sys/wait.h>

#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "analysis/freqresp.hpp"
#include "case_study.hpp"
#include "export/firmware.hpp"
#include "io/result_json.hpp"
#include "io/spec.hpp"
#include "lti/discretize.hpp"
#include "lti/transfer_function.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using json = nlohmann::json;
using cd = std::complex<double>;

namespace {

using dobshape::test::kSrc;
const std::string kExample = kSrc + "/examples/discrete_servo.json";

using test::RunResult;  // tests/cli_harness.hpp
using test::slurp;

/// examples/discrete_servo.json from the case study (the single definition): the paper's DOB
/// channel of Eq. (12) with the plant sampled by ZOH and W_DOB1 by Tustin at 40 kHz, W_DOB2 = 1
/// (a static gain, which may omit "Ts").
json discrete_servo_spec() {
    using namespace dobshape::paper;
    const double Ts = 1.0 / kSampleRateHz;
    json j;
    j["name"] = "paper, DOB channel of Eq. (12) sampled at 40 kHz: G_x (Eq. 11) by ZOH, W_DOB1 (Eq. 13) by Tustin, "
                "W_DOB2 = 1; designed in discrete time";
    j["comment"] = "generated from paper_repro/lib/case_study.hpp by tests/test_cli_discrete.cpp; do not edit";
    j["plant"] = {{"ss", io::ss_to_json(c2d_zoh(to_ss(plant_tf()), Ts))}};
    j["W1"] = {{"ss", io::ss_to_json(c2d_tustin(to_ss(w_dob1_tf()), Ts))}};
    j["W2"] = {{"tf", {{"num", {1.0}}, {"den", {1.0}}}}};
    j["gamma_factor"] = kGammaFactor;
    j["sample_rate_hz"] = kSampleRateHz;
    return j;
}

/// The shared runner, its stderr file named "disc_" + tag (as before).
RunResult run_disc(const std::string& args, const std::string& tag) { return test::run_cli(args, "disc_" + tag); }

using TempDir = test::ScratchDir;  // tests/cli_harness.hpp

}  // namespace

TEST_CASE("examples/discrete_servo.json equals the sampled case study", "[cli][spec][discrete]") {
    const json expected = discrete_servo_spec();
    if (std::getenv("DOBSHAPE_WRITE_PAPER_SPEC")) std::ofstream(kExample) << expected.dump(2) << "\n";
    INFO(kExample << " differs from case_study.hpp; regenerate with DOBSHAPE_WRITE_PAPER_SPEC=1");
    CHECK(json::parse(slurp(kExample)) == expected);  // round-trip precision: exact
}

TEST_CASE("spec parser: Ts in tf, zpk, ss and tf_matrix entries; static gains take the spec's Ts", "[cli][spec][discrete]") {
    SECTION("tf and zpk in z agree, the default weights are discrete gains") {
        const io::DesignSpec a = io::parse_spec_text(R"({"plant": {"tf": {"num": [0.5, 0.25], "den": [1, -1.5, 0.7], "Ts": 0.01}}})");
        const io::DesignSpec b = io::parse_spec_text(R"({"plant": {"zpk": {"z": [-0.5], "p": [[0.75, 0.37080992435478316],
                                                          [0.75, -0.37080992435478316]], "k": 0.5, "Ts": 0.01}}})");
        REQUIRE(a.is_discrete());
        CHECK(a.Ts == 0.01);
        CHECK(a.ts_path == "plant.tf.Ts");
        CHECK(a.plant.Ts == 0.01);
        CHECK(a.W1.Ts == 0.01);
        CHECK(a.W2.Ts == 0.01);
        REQUIRE(a.sample_rate_hz);
        CHECK(*a.sample_rate_hz == Approx(100.0).epsilon(1e-15));  // implied: 1/Ts
        for (double th : {0.1, 1.0, 3.0}) {
            const cd z = std::polar(1.0, th);
            const cd ga = evalfr(a.plant, z)(0, 0), gb = evalfr(b.plant, z)(0, 0);
            // (z - 0.75)^2 + 0.1375 = z^2 - 1.5 z + 0.7: a few roundings of O(1) data
            CHECK(std::abs(ga - gb) <= 1e-13 * std::abs(gb));
            const cd ref = (0.5 * z + 0.25) / (z * z - 1.5 * z + 0.7);
            CHECK(std::abs(ga - ref) <= 1e-13 * std::abs(ref));
        }
    }
    SECTION("tf_matrix entries share Ts; a static entry without Ts takes it") {
        const io::DesignSpec m = io::parse_spec_text(R"({
          "plant": {"tf_matrix": [[{"num": [1], "den": [1, -0.5], "Ts": 0.1}, {"num": [0], "den": [1]}],
                                  [{"num": [0.5], "den": [1]}, {"zpk": {"p": [0.2], "k": 1, "Ts": 0.1}}]]}})");
        CHECK(m.Ts == 0.1);
        CHECK(m.plant.Ts == 0.1);
        CHECK(m.ts_path == "plant.tf_matrix[0][0].Ts");
        const MatrixXcd g = evalfr(m.plant, cd(2.0, 0.0));
        CHECK(std::abs(g(0, 0) - 1.0 / 1.5) <= 1e-14);
        CHECK(std::abs(g(1, 0) - 0.5) <= 1e-14);
        CHECK(std::abs(g(1, 1) - 1.0 / 1.8) <= 1e-14);
    }
    SECTION("the rule: equal Ts, only a static gain may omit it") {
        CHECK_THROWS_WITH(io::parse_spec_text(R"({"plant": {"tf": {"num": [1], "den": [1, 0.5]}},
                                                 "W1": {"tf": {"num": [1, 0.5], "den": [1, 0.2], "Ts": 0.1}}})"),
                          Catch::Contains("plant: continuous-time (no \"Ts\") but W1.tf.Ts = 0.1 s"));
        CHECK_THROWS_WITH(io::parse_spec_text(R"({"plant": {"ss": {"A": [[0.5]], "B": [[1]], "C": [[1]], "D": [[0]], "Ts": 0.1}},
                                                 "W2": {"zpk": {"z": [0.1], "p": [0.3], "k": 1, "Ts": 0.2}}})"),
                          Catch::Contains("W2.zpk.Ts: 0.2 s differs from plant.ss.Ts = 0.1 s"));
        CHECK_THROWS_WITH(io::parse_spec_text(R"({"plant": {"tf": {"num": [1], "den": [1, 0.5], "Ts": -1}}})"),
                          Catch::Contains("plant.tf.Ts: must be > 0"));
        CHECK_THROWS_WITH(io::parse_spec_text(R"({"plant": {"tf": {"num": [1], "den": [1, 0.5], "Ts": 1e4}}})"),
                          Catch::Contains("plant.tf.Ts: must be within [1e-9, 1000] s"));
        CHECK_THROWS_WITH(io::parse_spec_text(R"({"plant": {"tf": {"num": [1], "den": [1, 0.5], "Ts": "fast"}}})"),
                          Catch::Contains("plant.tf.Ts: expected a number, got string"));
        // a static weight given with Ts, and sample_rate_hz equal to 1/Ts, are accepted
        const io::DesignSpec ok = io::parse_spec_text(R"({"plant": {"tf": {"num": [1], "den": [1, -0.5], "Ts": 0.1}},
                                                         "W1": {"tf": {"num": [2], "den": [1], "Ts": 0.1}}, "sample_rate_hz": 10})");
        CHECK(ok.W1.D(0, 0) == 2.0);
        CHECK(ok.W1.Ts == 0.1);
    }
}

TEST_CASE("design/report/export on the discrete example: designed and verified in z, no re-discretization",
          "[cli][discrete]") {
    const io::DesignSpec spec = io::load_spec_file(kExample);
    REQUIRE(spec.is_discrete());
    const double Ts = spec.Ts, nyq = std::numbers::pi / Ts;
    const io::DesignRun run = io::run_design(spec);
    REQUIRE(run.design.discrete);
    CHECK(run.design.discrete->formula == "SB10KD");  // ZOH and Tustin products here have D = 0
    CHECK(run.verification.all_passed());
    CHECK(run.closed_loop_abscissa < 1.0);
    CHECK(run.achieved.upper <= run.design.gamma * (1.0 + 1e-8));
    CHECK(run.design.K.Ts == Ts);
    REQUIRE(run.Q_min);
    CHECK(run.Q_min->Ts == Ts);
    // Q against Eq. (10) from the spec's plant and K at a few points of the circle (the
    // verification does this on its own grid; here independently, by dense evaluation): 1e-6
    // relative, the verification's allowance
    for (double w : {10.0, 500.0, 3000.0, 0.5 * nyq, nyq}) {
        const cd z = std::polar(1.0, w * Ts);
        const cd g = evalfr(spec.plant, z)(0, 0), k = evalfr(run.design.K, z)(0, 0);
        const cd q = -k * g / (1.0 - k * g);
        CHECK(std::abs(evalfr(*run.Q_min, z)(0, 0) - q) <= 1e-6 * std::abs(q) + 1e-9);
    }
    // every verification probe of a discrete design lies in (0, pi/Ts]
    for (double w : verify::probe_frequencies({&spec.plant, &run.design.K, &*run.Q})) {
        CHECK(w > 0.0);
        CHECK(w <= nyq);
    }
    const json r = io::to_json(run);
    CHECK(r["Ts"].get<double>() == Ts);
    CHECK(r["controller"]["Ts"].get<double>() == Ts);
    CHECK(r["closed_loop_stable"].get<bool>());
    CHECK(r.contains("dare"));
    CHECK(!r.contains("care"));
    CHECK(r["verification"]["all_passed"].get<bool>());

    // export: the design's own matrices, at its own Ts, no Tustin
    const firmware::Export x = firmware::export_design(run);
    CHECK(x.designed_discrete);
    CHECK(x.Ts == Ts);
    CHECK(x.verification.all_passed());
    for (const firmware::ExportedFilter& f : x.filters) {
        const StateSpace& H = f.name == "Q" ? *run.Q_min : run.design.K;
        for (double w : {10.0, 3000.0, nyq}) {
            const cd z = std::polar(1.0, w * Ts);
            const cd a = evalfr(f.balanced, z)(0, 0), b = evalfr(H, z)(0, 0);
            // an exact similarity (balancing) of the design's filter: 1e-6, the export's check
            CHECK(std::abs(a - b) <= 1e-6 * std::abs(b) + 1e-9);
        }
    }
    CHECK_THROWS_AS(firmware::export_design(run, 100.0), InvalidArgument);  // no prewarping of a discrete design

    // the CLI: design, export (JSON and C header), report
    TempDir dir("cli", "dobshape_disc_");
    REQUIRE(run_disc("design '" + kExample + "' --out '" + (dir / "r.json") + "'", "design").status == 0);
    const json rj = json::parse(slurp(dir / "r.json"));
    CHECK(rj["formula"].get<std::string>().rfind("SB10KD", 0) == 0);
    REQUIRE(run_disc("export '" + kExample + "' --format json --out '" + (dir / "e.json") + "'", "export").status == 0);
    const json ej = json::parse(slurp(dir / "e.json"));
    CHECK(ej["discretization"].get<std::string>().rfind("none", 0) == 0);
    CHECK(ej["sample_time_s"].get<double>() == Ts);
    REQUIRE(run_disc("export '" + kExample + "' --format c-header --out '" + (dir / "e.h") + "'", "header").status == 0);
    CHECK(slurp(dir / "e.h").find("Discretization: none (designed in discrete time)") != std::string::npos);
    const RunResult pw = run_disc("export '" + kExample + "' --format json --prewarp-hz 100 --out '" + (dir / "p.json") + "'", "pw");
    CHECK(pw.status == 2);
    CHECK(pw.err.find("prewarping does not apply") != std::string::npos);
    REQUIRE(run_disc("report '" + kExample + "' --out '" + (dir / "rep") + "'", "report").status == 0);
    // the report's frequency grid ends at Nyquist
    std::istringstream ls(slurp(dir / "rep/loop_shapes.dat"));
    std::string line;
    double last = 0.0;
    while (std::getline(ls, line))
        if (!line.empty() && line[0] != '#') last = std::stod(line.substr(0, line.find(' ')));
    CHECK(last == Approx(nyq).epsilon(1e-5));  // printed with 6 significant digits
    CHECK(std::filesystem::exists(dir / "rep/step_disturbance.dat"));
    CHECK(slurp(dir / "rep/report.md").find("discrete design") != std::string::npos);
}

TEST_CASE("second-order sections of a strictly proper discrete zpk: zeros at infinity as delays", "[export][discrete]") {
    // relative degree 2 and 3 (a pole pair without zeros, a real pole with none), gain 2
    for (const std::vector<cd>& zeros : {std::vector<cd>{0.5}, std::vector<cd>{}}) {
        const Zpk g(zeros, {cd(0.9, 0.0), cd(0.2, 0.3), cd(0.2, -0.3)}, 2.0, 1.0);
        const firmware::Sos s = firmware::zpk_to_sos(g);
        CHECK(s.sections.size() == 2);
        for (double w : {0.0, 0.3, 1.0, 2.5, std::numbers::pi}) {
            const cd z = std::polar(1.0, w);
            // a few roundings in each factor: 1e-14 relative
            CHECK(std::abs(firmware::evaluate(s, w) - g(z)) <= 1e-14 * std::abs(g(z)));
        }
    }
    CHECK_THROWS_AS(firmware::zpk_to_sos(Zpk({cd(0.1, 0.0), cd(0.2, 0.0)}, {cd(0.5, 0.0)}, 1.0, 1.0)), InvalidArgument);
}
