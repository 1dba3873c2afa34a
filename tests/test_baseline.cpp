// The classical DOB baseline (binomial Q-filter, nominal-inverse structure): construction
// properties and the nominal loop on the paper's plant.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "analysis/dob_analysis.hpp"
#include "analysis/freqresp.hpp"
#include "baseline.hpp"
#include "case_study.hpp"
#include "core/error.hpp"
#include "design.hpp"
#include "synthesis/classical_dob.hpp"
#include "synthesis/dob.hpp"
#include "time_study.hpp"

using namespace dobshape;
using cd = std::complex<double>;

TEST_CASE("binomial Q: Q(0) = 1 exactly, relative degree, coefficients", "[baseline]") {
    for (int n = 1; n <= 6; ++n)
        for (int r = 1; r <= n; ++r) {
            const double tau = 1e-3 * (n + r);
            const TransferFunction q = binomial_q(n, r, tau);
            CHECK(q.num.back() == 1.0);  // exact: C(n,0) tau^0
            CHECK(q.den.back() == 1.0);
            CHECK(relative_degree(q) == r);
            const Zpk z = binomial_q_zpk(n, r, tau);
            CHECK(relative_degree(z) == r);
            // Q and 1 − Q sum to 1 at a test point (rounding of degree-6 polynomials: 1e-13)
            const cd s(30.0, 700.0);
            CHECK(std::abs(q(s) + binomial_one_minus_q(n, r, tau)(s) - 1.0) < 1e-13);
            CHECK(std::abs(z(s) - q(s)) < 1e-12 * std::abs(q(s)));  // roots of a polynomial of degree <= 5
        }
    // Q_{3,2} = (3 tau s + 1)/(tau s + 1)^3
    const TransferFunction q32 = binomial_q(3, 2, 0.5);
    REQUIRE(q32.num.size() == 2);
    CHECK(q32.num[0] == 1.5);
    CHECK(q32.den[0] == 0.125);
    CHECK_THROWS_AS(binomial_q(2, 3, 1.0), InvalidArgument);
    CHECK_THROWS_AS(binomial_q(3, 2, 0.0), InvalidArgument);
    CHECK_THROWS_AS(binomial_q_tau_for_cutoff(3, 2, -1.0), InvalidArgument);
}

TEST_CASE("binomial Q: cut-off at the target (independent -3 dB search on the realization)", "[baseline]") {
    for (auto [n, r] : {std::pair{2, 2}, std::pair{3, 2}, std::pair{4, 2}, std::pair{3, 3}}) {
        for (double fc : {5.0, 50.0, 2000.0}) {
            const double tau = binomial_q_tau_for_cutoff(n, r, fc);
            const double w = minus3db_frequency(to_ss(binomial_q_zpk(n, r, tau)));
            // both are bisections to ~1e-13 relative; the realization adds rounding only
            CHECK(std::abs(w / (2.0 * std::numbers::pi) - fc) < 1e-9 * fc);
        }
    }
    // n = r: 1/(tau s + 1)^n, cut-off sqrt(2^(1/n) − 1)/tau in closed form
    CHECK(std::abs(binomial_q_normalized_cutoff(2, 2) - std::sqrt(std::sqrt(2.0) - 1.0)) < 1e-12);
}

TEST_CASE("classical DOB controller: input checks", "[baseline]") {
    const StateSpace K = StateSpace::gain(MatrixXd::Constant(1, 1, -0.1));
    const Zpk P2 = to_zpk(paper::plant_tf());
    const Zpk Q1 = binomial_q_zpk(2, 1, 1e-3);
    CHECK_THROWS_AS(classical_dob_controller(P2, Q1, K), InvalidArgument);  // rel. degree 1 < 2
    const Zpk nmp({cd(5.0, 0.0)}, {cd(-1.0, 0.0), cd(-2.0, 0.0)}, 1.0);
    CHECK_THROWS_AS(classical_dob_controller(nmp, binomial_q_zpk(3, 2, 1e-3), K), InvalidArgument);
    const Zpk Qbad({}, {cd(-1.0, 0.0), cd(-1.0, 0.0)}, 0.5);  // Q(0) = 0.5
    CHECK_THROWS_AS(classical_dob_controller(P2, Qbad, K), InvalidArgument);
}

TEST_CASE("classical DOB on the paper's plant: nominally stable, S = (1 - Q)(1 - G K_x)^-1", "[baseline]") {
    using namespace dobshape::paper;
    const paper::BaselineComparison b = baseline_comparison(false);
    REQUIRE(b.loops.size() == 4);
    // the cut-off is the target, computed from the formula, measured on the realization
    CHECK(std::abs(b.qc_cutoff_hz - kBaselineCutoffHz) < 1e-9 * kBaselineCutoffHz);
    CHECK(relative_degree(b.Qc) >= relative_degree(plant_tf()));
    for (const auto& L : b.loops) CHECK(L.abscissa < 0.0);  // strict stability
    const auto& cl = b.loops[1];
    const FrequencyResponse fs(cl.S), fq(to_ss(binomial_one_minus_q(kBaselineOrder, kBaselineRelDegree, b.tau)));
    const FrequencyResponse fx(b.loops[0].S);
    for (double w : logspace(-1.0, 5.0, 25)) {
        const cd want = fq.at(w)(0, 0) * fx.at(w)(0, 0);
        // defective hidden mode at -1/tau: sensitivity eps^(1/3) ~ 6e-6 (see gen_baseline)
        CHECK(std::abs(fs.at(w)(0, 0) - want) <= 1e-5 * std::abs(want));
    }
    // DOB with Q(0) = 1 and 1 − Q = O(s^2): |S| falls faster than K_x alone at low frequency
    CHECK(cl.s_1hz < b.loops[0].s_1hz);
}

TEST_CASE("dobshape report: classical baseline table for a SISO spec", "[baseline][cli]") {
    namespace fs = std::filesystem;
    const std::string out = (fs::temp_directory_path() / "dobshape_test_baseline_report").string();
    fs::remove_all(out);
    const std::string cmd = std::string("'") + DOBSHAPE_CLI_PATH + "' report '" + DOBSHAPE_SOURCE_DIR +
                            "/paper_repro/paper_spec.json' --out '" + out + "' >/dev/null 2>&1";
    REQUIRE(std::system(cmd.c_str()) == 0);
    std::ifstream in(out + "/report.md");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string md = ss.str();
    CHECK(md.find("## Classical DOB baseline") != std::string::npos);
    CHECK(md.find("| -3 dB frequency [Hz] |") != std::string::npos);
    CHECK(md.find("Not applicable") == std::string::npos);
    // side by side: both sensitivities on one grid, and (the paper spec has a sample rate) the
    // step-disturbance responses, each with a finite value in every column
    CHECK(md.find("| unit step disturbance: peak abs(y)") != std::string::npos);
    for (const char* name : {"/baseline.dat", "/baseline_step.dat"}) {
        std::ifstream f(out + name);
        REQUIRE(f.good());
        std::string line;
        std::getline(f, line);  // header
        int rows = 0;
        bool finite = true;
        while (std::getline(f, line)) {
            std::istringstream ls(line);
            double v = 0.0;
            int cols = 0;
            while (ls >> v) {
                finite = finite && std::isfinite(v);
                ++cols;
            }
            finite = finite && cols >= 3;
            ++rows;
        }
        CHECK(rows > 100);
        CHECK(finite);
    }
    fs::remove_all(out);
}

TEST_CASE("classical DOB at 40 kHz: stable sampled-data loop, the step settles, zero steady error", "[baseline][time]") {
    const auto& cs = paper::case_study();
    const auto& pd = paper::paper_design();
    const double tau = binomial_q_tau_for_cutoff(paper::kBaselineOrder, paper::kBaselineRelDegree, paper::kBaselineCutoffHz);
    const StateSpace C = classical_dob_controller(to_zpk(paper::plant_tf()),
                                                  binomial_q_zpk(paper::kBaselineOrder, paper::kBaselineRelDegree, tau), pd.x.K);
    const paper::DiscreteController dc = paper::discrete_controller(C);
    const SampledDataLoop loop(cs.Gx, dc.K);
    const double rho = loop.closed_loop().poles().cwiseAbs().maxCoeff();
    CHECK(rho < 1.0);  // strict stability: no tolerance
    // disturbance-free one-track step over 0.5 s: the loop has integral action through 1 − Q
    // (a double zero at s = 0), so the error decays; it must enter the 0.1 nm band of Fig. 7(b)
    // well before the end of the run (settling_time throws if it never does).
    const double t_settle = paper::settling_time(loop, paper::kSteadyBand, 0.5);
    CHECK(t_settle > 0.0);
    CHECK(t_settle < 0.4);
    // the same loop through the LoopCase path gives the same settling time for K_x alone
    // (one definition of the discretization and of the settling time)
    const SampledDataLoop nodob(cs.Gx, paper::discrete_controller(paper::continuous_controller(paper::LoopCase::NoDob)).K);
    CHECK(paper::settling_time(nodob, paper::kSteadyBand, 0.5) ==
          paper::settling_time({paper::LoopCase::NoDob}, paper::kSteadyBand, 0.5));
}
