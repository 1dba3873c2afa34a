// Correct or refuse (src/verify/checks.hpp): the independent checks behind every printed
// result, on the cases that printed wrong results before they existed.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <string>

#include "analysis/freqresp.hpp"
#include "export/firmware.hpp"
#include "io/result_json.hpp"
#include "io/spec.hpp"
#include "lti/interconnect.hpp"
#include "lti/transfer_function.hpp"
#include "verify/checks.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using json = nlohmann::json;
using cd = std::complex<double>;

namespace {

using dobshape::test::kSrc;

/// Coefficients of (s + 1)^n, expanded.
Poly binomial(int n) {
    Poly c{1.0};
    for (int i = 0; i < n; ++i) {
        Poly d(c.size() + 1, 0.0);
        for (std::size_t k = 0; k < c.size(); ++k) {
            d[k] += c[k];
            d[k + 1] += c[k];
        }
        c = d;
    }
    return c;
}

}  // namespace

TEST_CASE("minreal decides ranks on the balanced realization: a stiff slow mode is kept", "[verify][minreal]") {
    // poles 1e-6 and 1e9 rad/s, both controllable and observable; unbalanced B = [1; 1e9]
    MatrixXd A(2, 2), B(2, 1), C(1, 2), D(1, 1);
    A << -1e-6, 0, 0, -1e9;
    B << 1, 1e9;
    C << 1, 1;
    D << 0;
    const StateSpace G(A, B, C, D);
    CHECK(minreal(G).sys.nx() == 2);
    const verify::CheckedReduction r = verify::reduce_checked(G);
    CHECK(r.sys.nx() == 2);
    // DC gain 1/1e-6 + 1 = 1e6 + 1, exactly representable to rounding
    CHECK(std::abs(evalfr(r.sys, 0.0)(0, 0)) == Approx(1e6 + 1.0).epsilon(1e-12));
}

TEST_CASE("reduce_checked removes an exactly uncontrollable mode and keeps the response", "[verify][minreal]") {
    MatrixXd A(3, 3), B(3, 1), C(1, 3), D(1, 1);
    A << -1, 0, 0, 0, -10, 0, 0, 0, -100;
    B << 1, 1, 0;  // the mode at -100 is uncontrollable
    C << 1, 2, 3;
    D << 0.5;
    const StateSpace G(A, B, C, D);
    const verify::CheckedReduction r = verify::reduce_checked(G);
    CHECK(r.reduced_order == 2);
    CHECK(r.reduction_kept);
    CHECK(r.sys.nx() == 2);
    for (double w : {0.0, 1.0, 10.0, 100.0})
        CHECK(std::abs(evalfr(r.sys, cd(0, w))(0, 0) - evalfr(G, cd(0, w))(0, 0)) <= 1e-12 * std::abs(evalfr(G, cd(0, w))(0, 0)));
}

TEST_CASE("response_mismatch sees a wrongly dropped lightly damped mode", "[verify]") {
    // G = 1/(s+1) + 1e-3 w^2/(s^2 + 2 zeta w s + w^2) with zeta = 1e-4: the resonance adds
    // 1e-3/(2 zeta) = 5 at w, invisible on a coarse grid away from w
    const double w0 = 1234.5, z0 = 1e-4;
    const StateSpace a = to_ss(Zpk({}, {cd(-1, 0)}, 1.0));
    const StateSpace b = to_ss(Zpk({}, {cd(-z0 * w0, w0 * std::sqrt(1 - z0 * z0)), cd(-z0 * w0, -w0 * std::sqrt(1 - z0 * z0))},
                                   1e-3 * w0 * w0));
    const StateSpace full = parallel(a, b);
    const verify::Mismatch m = verify::response_mismatch(a, full, verify::probe_frequencies({&full}), 1e-8, 1e-10);
    CHECK(m.ratio > 1e6);
    CHECK(std::abs(m.at_rad_s - w0) < 10 * z0 * w0);  // found at the resonance
}

TEST_CASE("closed_loop_abscissa_direct agrees with the interconnection route", "[verify]") {
    // G = 1/(s - 1) (unstable), K = -3 (positive feedback): closed loop s - 1 + 3 = s + 2
    const StateSpace G = to_ss(Zpk({}, {cd(1, 0)}, 1.0));
    const StateSpace K = StateSpace::gain(MatrixXd::Constant(1, 1, -3.0));
    CHECK(verify::closed_loop_abscissa_direct(G, K) == Approx(-2.0).epsilon(1e-12));
    CHECK(verify::closed_loop_abscissa_direct(G, StateSpace::gain(MatrixXd::Constant(1, 1, 3.0))) == Approx(4.0).epsilon(1e-12));
}

TEST_CASE("a tf whose roots cannot be recovered from its coefficients is refused", "[verify][spec][roots]") {
    // (s + 1)^30 expanded: the 30-fold root is perturbed by ~eps^(1/30) ~ 0.3
    const Poly den = binomial(30);
    const TransferFunction tf({1.0}, den);
    const verify::Mismatch m = verify::tf_realization_mismatch(tf, to_ss(tf), 1e-6);
    CHECK(m.ratio > 1.0);
    // ... and the spec parser refuses it as a numerical failure naming the field
    json spec = {{"plant", {{"tf", {{"num", {1.0}}, {"den", den}}}}}};
    try {
        io::parse_spec(spec);
        FAIL("accepted");
    } catch (const NumericalFailure& e) {
        const std::string msg = e.what();
        CHECK(msg.find("plant.tf") != std::string::npos);
        CHECK(msg.find("ill-conditioned") != std::string::npos);
        CHECK(msg.find("zpk") != std::string::npos);
    }
    // the same system as zpk is exact
    json zspec = {{"plant", {{"zpk", {{"z", json::array()}, {"p", std::vector<double>(30, -1.0)}, {"k", 1.0}}}}}};
    const io::DesignSpec s = io::parse_spec(zspec);
    CHECK(std::abs(evalfr(s.plant, 0.0)(0, 0)) == Approx(1.0).epsilon(1e-9));
    // a well-conditioned tf (separated roots) realizes to far below the bound
    const TransferFunction ok({1.0, 3.0}, {1.0, 111.0, 1110.0, 1000.0});  // (s+1)(s+10)(s+100)
    CHECK(verify::tf_realization_mismatch(ok, to_ss(ok), 1e-6).ratio < 1e-3);
}

TEST_CASE("the stiff plant of the issue: Q at low frequency equals Eq. (10), or the design is refused",
          "[verify][cli]") {
    const io::DesignSpec spec = io::parse_spec_text(
        R"({"plant": {"ss": {"A": [[-1e-6, 0], [0, -1e9]], "B": [[1], [1e9]], "C": [[1, 1]], "D": [[0]]}}})");
    io::DesignRun run;
    try {
        run = io::run_design(spec);
    } catch (const NumericalFailure& e) {
        SUCCEED("refused: " << e.what());
        return;
    }
    REQUIRE(run.Q_min);
    for (double w : {0.0, 1e-4, 1e-2, 1.0, 1e3, 1e6}) {
        const cd g = evalfr(spec.plant, cd(0, w))(0, 0), k = evalfr(run.design.K, cd(0, w))(0, 0);
        const cd q = -k * g / (1.0 - k * g);
        CHECK(std::abs(evalfr(*run.Q_min, cd(0, w))(0, 0) - q) <= 1e-6 * std::abs(q) + 1e-12);
    }
    CHECK(run.verification.all_passed());
}

TEST_CASE("gamma at and just above gamma_min: certified <= gamma, every check passes", "[verify][cli]") {
    // The optimal controller (factor 1, descriptor form reduced) and the factors just above it
    // are designs like any other: no refusal, every check of verify_design passes. One known
    // exception, written here so that it is seen: the paper's stiff x-axis G_s at factor
    // 1 + 1e-8, where neither the kept fast block nor its elimination is certified within
    // γ(1 + 1e-8) (certified 9e-8 and 3e-8 above γ); it must then be refused with the reason.
    for (const char* file : {"/paper_repro/paper_spec.json", "/paper_repro/paper_spec_x.json"}) {
        for (double f : {1.0, 1.0 + 1e-12, 1.0 + 1e-10, 1.0 + 1e-8, 1.0 + 1e-6, 1.1}) {
            io::DesignSpec spec = io::load_spec_file(kSrc + file);
            spec.gamma_factor = f;
            CAPTURE(file, f);
            const bool known_hard = std::string(file) == "/paper_repro/paper_spec_x.json" && f == 1.0 + 1e-8;
            try {
                const io::DesignRun run = io::run_design(spec);
                INFO(run.verification.to_json().dump(2));
                CHECK(run.achieved.upper <= run.design.gamma * (1.0 + 1e-8));
                CHECK(run.verification.all_passed());
            } catch (const NumericalFailure& e) {
                INFO(e.what());
                CHECK(known_hard);
                CHECK(std::string(e.what()).find("achieves a certified norm of") != std::string::npos);
            }
        }
    }
}

TEST_CASE("the paper's design passes every check, and the JSON carries them", "[verify][cli]") {
    for (const char* f : {"/paper_repro/paper_spec.json", "/paper_repro/paper_spec_x.json"}) {
        const io::DesignSpec spec = io::load_spec_file(kSrc + f);
        const io::DesignRun run = io::run_design(spec);
        INFO(f << "\n" << run.verification.to_json().dump(2));
        CHECK(run.verification.all_passed());
        const json j = io::to_json(run);
        REQUIRE(j.contains("verification"));
        for (const char* c : {"closed_loop_stable", "shaped_loop_stable", "riccati_residual", "achieved_norm_le_gamma",
                              "achieved_norm_upper_vs_grid", "q_stable", "q_matches_eq10", "q_matches_eq9",
                              "q_zpk_matches_eq9", "q_tf_matches_ss"}) {
            CHECK(j["verification"].contains(c));
            CHECK(j["verification"][c]["passed"].get<bool>());
        }
        const firmware::Export e = firmware::export_design(run);
        INFO(e.verification.to_json().dump(2));
        CHECK(e.verification.all_passed());
        for (const char* c : {"Q_ss_tustin_exact", "Q_sos_tustin_exact", "K_ss_tustin_exact", "Q_discrete_stable",
                              "K_sampled_loop_stable", "Q_matches_continuous", "K_matches_continuous"})
            CHECK(firmware::to_json(e)["verification"].contains(c));
    }
}

TEST_CASE("a failed check is a NumericalFailure naming it", "[verify]") {
    verify::Report r;
    r.add("ok_check", "fine", 0.5, "<=", 1.0);
    r.add("bad_check", "the thing", 2.0, "<=", 1.0);
    r.add("nan_check", "a NaN never passes", std::nan(""), "<", 1.0);
    CHECK_FALSE(r.all_passed());
    CHECK(r.first_failure()->name == "bad_check");
    CHECK_FALSE(r.checks[2].passed);
    try {
        verify::require(r, "design");
        FAIL("no throw");
    } catch (const NumericalFailure& e) {
        CHECK(std::string(e.what()).find("bad_check") != std::string::npos);
    }
}
