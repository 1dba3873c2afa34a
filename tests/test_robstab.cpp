// robust/robstab.hpp and `dobshape robstab`: the parametric LFT against direct substitution
// (seeded random plants), closed-form stability boundaries, the paper's two-parameter case
// against the Fig. 9 route and its brute force, and bad input.
#include <catch2/catch.hpp>

#include "cli_harness.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/freqresp.hpp"
#include "case_study.hpp"
#include "design.hpp"
#include "io/robstab_io.hpp"
#include "lti/abscissa.hpp"
#include "lti/interconnect.hpp"
#include "robust/mu.hpp"
#include "robust/robstab.hpp"
#include "robust/uncertainty.hpp"
#include "synthesis/dob.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using json = nlohmann::json;
using cd = std::complex<double>;

namespace {

using dobshape::test::kSrc;

std::string num(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "(%.17g)", v);
    return b;
}

std::string tmp_file(const std::string& name, const std::string& text) {
    const std::string p = (std::filesystem::temp_directory_path() / ("dobshape_robstab_" + name + ".json")).string();
    std::ofstream(p) << text;
    return p;
}

}  // namespace

TEST_CASE("expressions: polynomial arithmetic, precedence, and refusals", "[robstab]") {
    const std::vector<UncertainParameter> P{{"wn", 2.0, 0.5}, {"zeta", 0.1, 0.01}};
    VectorXd p(2);
    p << 3.0, 0.25;
    CHECK(ParamExpression::parse("2*zeta*wn", P).evaluate(p) == Approx(1.5).epsilon(1e-15));
    CHECK(ParamExpression::parse("-wn^2 + 1", P).evaluate(p) == Approx(-8.0).epsilon(1e-15));  // -(wn^2)
    CHECK(ParamExpression::parse("(wn - 1)^3 / 4", P).evaluate(p) == Approx(2.0).epsilon(1e-15));
    CHECK(ParamExpression::parse("1.5e1", P).is_constant());
    CHECK_THROWS_WITH(ParamExpression::parse("1/wn", P), Catch::Contains("rational dependence"));
    CHECK_THROWS_WITH(ParamExpression::parse("m*2", P), Catch::Contains("unknown name 'm'"));
    CHECK_THROWS_WITH(ParamExpression::parse("wn^2.5", P), Catch::Contains("at character"));
    CHECK_THROWS_WITH(ParamExpression::parse("wn^17", P), Catch::Contains("power above 16"));
    CHECK_THROWS_WITH(ParamExpression::parse("(wn", P), Catch::Contains("expected ')'"));
    CHECK_THROWS_WITH(ParamExpression::parse("wn/(3-3)", P), Catch::Contains("division by zero"));
    CHECK_THROWS_WITH(parametric_tf(P, {"1"}, {"wn", "1"}), Catch::Contains("den[0]") && Catch::Contains("rational"));
    CHECK_THROWS_WITH(parametric_tf(P, {"1", "0", "0"}, {"1", "1"}), Catch::Contains("improper"));
    CHECK_THROWS_AS(parametric_tf({{"1x", 1.0, 0.1}}, {"1"}, {"1", "1"}), InvalidArgument);
    CHECK_THROWS_WITH(parametric_lft(parametric_tf(P, {"wn"}, {"1", "1"})), Catch::Contains("'zeta' does not enter"));
}

TEST_CASE("parametric LFT equals direct substitution on seeded random plants", "[robstab]") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (int trial = 0; trial < 12; ++trial) {
        const int np = 2 + trial % 3, nx = 1 + trial % 4, nu = 1 + trial % 2, ny = 1 + (trial / 2) % 2;
        std::vector<UncertainParameter> P;
        for (int q = 0; q < np; ++q) {
            std::string name = "p";
            name += std::to_string(q);
            P.push_back({name, 1.0 + U(rng), 0.2 + 0.3 * std::abs(U(rng))});
        }
        // each entry: a constant plus random affine, bilinear and square terms (built by
        // appending: g++ 12 warns falsely, -Wrestrict, on string&& + string&&)
        auto entry = [&](bool every) {
            std::string e = num(U(rng));
            for (int q = 0; q < np; ++q)
                if (every || U(rng) > 0.0) {
                    e += "+";
                    e += num(U(rng));
                    e += "*p";
                    e += std::to_string(q);
                }
            if (U(rng) > 0.3) {
                e += "+";
                e += num(U(rng));
                e += "*p0*p1";
            }
            if (U(rng) > 0.5) {
                e += "-";
                e += num(std::abs(U(rng)));
                e += "*p";
                e += std::to_string(np - 1);
                e += "^2";
            }
            return e;
        };
        auto mat = [&](int r, int c) {
            std::vector<std::vector<std::string>> M(static_cast<std::size_t>(r));
            for (auto& row : M)
                for (int k = 0; k < c; ++k) row.push_back(entry(false));
            return M;
        };
        auto A = mat(nx, nx);
        const auto B = mat(nx, nu), C = mat(ny, nx), D = mat(ny, nu);
        A[0][0] = entry(true);  // every parameter enters
        const ParametricPlant pp = parametric_ss(P, A, B, C, D);
        const ParametricLft L = parametric_lft(pp, 11u + static_cast<unsigned>(trial));
        INFO("trial " << trial << ", " << np << " parameters, chain channels " << L.chain_channels << ", reduced " << L.reduced);
        CHECK(L.check_max_rel_error <= kLftCheckTol);
        CHECK(L.up.ndelta() <= L.chain_channels);
        // An independent check: the ss LFT keeps the state coordinates, so F_u(P, Δ) must
        // reproduce the evaluated matrices entry by entry (rounding of a few products of O(1)
        // numbers and one small solve: 1e-12 absolute on entries of size O(1..10)).
        for (int k = 0; k < 5; ++k) {
            VectorXd d(np);
            for (int q = 0; q < np; ++q) d(q) = U(rng);
            const StateSpace G1 = upper_lft(L.up.P, L.up.structure_matrix(d), L.up.ndelta());
            const StateSpace G2 = pp.at(pp.physical(d));
            CHECK((G1.A - G2.A).lpNorm<Eigen::Infinity>() <= 1e-12 * (1.0 + G2.A.lpNorm<Eigen::Infinity>()));
            CHECK((G1.B - G2.B).lpNorm<Eigen::Infinity>() <= 1e-12 * (1.0 + G2.B.lpNorm<Eigen::Infinity>()));
            CHECK((G1.C - G2.C).lpNorm<Eigen::Infinity>() <= 1e-12 * (1.0 + G2.C.lpNorm<Eigen::Infinity>()));
            CHECK((G1.D - G2.D).lpNorm<Eigen::Infinity>() <= 1e-12 * (1.0 + G2.D.lpNorm<Eigen::Infinity>()));
        }
    }
}

TEST_CASE("robstab, closed form: third-order loop, worst point a vertex (Routh-Hurwitz)", "[robstab]") {
    // G = g/(s(s^2 + a s + b)), u = -y: s^3 + a s^2 + b s + g, stable iff a b > g. With
    // a = 3 - 0.6 k, b = 4 - k, g = 6 + 1.5 k at box scale k (the worst vertex: a b - g is
    // multilinear and decreasing toward it), the boundary is 0.6 k^2 - 6.9 k + 6 = 0, where the
    // closed loop is (s + a)(s^2 + b): the crossing is at w = sqrt(b).
    const io::RobstabSpec spec = io::load_robstab_file(kSrc + "/examples/robstab_third_order.json");
    RobstabOptions o;
    o.base_points = 150;
    const RobstabResult r = robstab(spec.plant, spec.controller, o);
    const double k = (6.9 - std::sqrt(6.9 * 6.9 - 4.0 * 0.6 * 6.0)) / (2.0 * 0.6), w = std::sqrt(4.0 - k);
    // bounds bracket the true margin (rounding of eigenvalue-certified bounds: 1e-9 relative)
    CHECK(r.margin_lower <= k * (1.0 + 1e-9));
    CHECK(r.margin_upper >= k * (1.0 - 1e-9));
    // the upper bound's conservatism here: 0.4 % measured; more than 2 % would be a regression
    CHECK(r.margin_lower >= 0.98 * k);
    // the lower bound finds the boundary (refined by golden section in w: 1e-6 relative)
    CHECK(r.margin_upper == Approx(k).epsilon(1e-6));
    REQUIRE(r.worst.found);
    CHECK(r.worst.w == Approx(w).epsilon(1e-5));
    CHECK(r.worst.delta(0) == Approx(-k).epsilon(1e-5));
    CHECK(r.worst.delta(1) == Approx(-k).epsilon(1e-5));
    CHECK(r.worst.delta(2) == Approx(k).epsilon(1e-5));
    CHECK(std::abs(r.worst.critical_pole.real()) <= 1e-6 * w);
    // the vertex search is exact here (the worst point is a vertex); bisection to ~1e-15
    CHECK(r.vertex.exhaustive);
    CHECK(r.vertex.k_min == Approx(k).epsilon(1e-9));
    CHECK(r.sample_points == 8 + o.sample_points);
    CHECK(r.sample_max_abscissa < 0.0);
}

TEST_CASE("robstab, closed form: first-order loop losing stability at w = 0", "[robstab]") {
    // dx/dt = -a x + u, y = x, u = -g y: pole -(a + g); a = 1 +- 0.5, g = 0.5: unstable at
    // a = -0.5, i.e. delta = -3: margin 3, mu = 1/3 at w = 0 (one real parameter: mu exact).
    const ParametricPlant pp = parametric_ss({{"a", 1.0, 0.5}}, {{"-a"}}, {{"1"}}, {{"1"}}, {{"0"}});
    const StateSpace K = StateSpace::gain(MatrixXd::Constant(1, 1, -0.5));
    RobstabOptions o;
    o.base_points = 60;
    const RobstabResult r = robstab(pp, K, o);
    CHECK(r.sweep.peak_lower == Approx(1.0 / 3.0).epsilon(1e-12));
    CHECK(r.sweep.peak_upper >= r.sweep.peak_lower * (1.0 - 1e-12));
    CHECK(r.sweep.peak_upper == Approx(1.0 / 3.0).epsilon(1e-6));
    REQUIRE(r.worst.found);
    CHECK(r.worst.w == 0.0);
    CHECK(r.worst.delta(0) == Approx(-3.0).epsilon(1e-12));
    CHECK(std::abs(r.worst.critical_pole) <= 1e-12);
    CHECK(r.vertex.k_min == Approx(3.0).epsilon(1e-12));
}

TEST_CASE("robstab, closed form: damping of a second-order mode, crossing at wn", "[robstab]") {
    // G = 1/(s^2 + c s + 4) without feedback (K = 0): unstable when c = 0, c = 0.4 +- 0.1:
    // margin 4 at w = 2, in two parameters (the stiffness, 4 +- 1, does not matter for it).
    const ParametricPlant pp = parametric_tf({{"c", 0.4, 0.1}, {"kk", 4.0, 1.0}}, {"1"}, {"1", "c", "kk"});
    const StateSpace K = StateSpace::gain(MatrixXd::Zero(1, 1));
    RobstabOptions o;
    o.base_points = 100;
    const RobstabResult r = robstab(pp, K, o);
    CHECK(r.lower_exact);
    CHECK(r.margin_upper == Approx(4.0).epsilon(1e-6));
    CHECK(r.margin_lower <= 4.0 * (1.0 + 1e-9));
    CHECK(r.margin_lower >= 0.99 * 4.0);
    REQUIRE(r.worst.found);
    CHECK(r.worst.delta(0) == Approx(-4.0).epsilon(1e-6));
    // at scale 4 the stiffness may be anywhere in 4 +- 4; the crossing is at sqrt(kk)
    CHECK(r.worst.w == Approx(std::sqrt(r.worst.parameters(1))).epsilon(1e-6));
}

namespace {

struct PaperCase {
    StateSpace Kry, Ky;
    ParametricPlant pp;
    SecondOrderUncertainty u;
};

PaperCase paper_case() {
    using namespace dobshape::paper;
    const auto& cs = case_study();
    const PaperDesign& pd = paper_design();
    const PlantParameters p0;
    PaperCase c;
    c.Kry = dob_controller(cs.Gx, pd.x.K, &pd.dob.K, Fig3Reading::Classical);
    c.Ky = StateSpace(c.Kry.A, c.Kry.B.rightCols(1), c.Kry.C, c.Kry.D.rightCols(1));
    c.pp = parametric_tf({{"wn", p0.wn, kWnVariation * p0.wn}, {"zeta", p0.zeta, kZetaVariation * p0.zeta}},
                         {num(p0.k) + "*wn^2"}, {"1", "2*zeta*wn", "wn^2"});
    c.u = fig9_uncertainty(p0);
    return c;
}

}  // namespace

TEST_CASE("the paper's two-parameter case: the general LFT gives Fig. 9's mu at the brute-force crossing", "[robstab]") {
    const PaperCase c = paper_case();
    const ParametricLft L = parametric_lft(c.pp);
    CHECK(L.check_max_rel_error <= kLftCheckTol);
    REQUIRE(L.up.repetitions.size() == 2);
    CHECK(L.up.repetitions[1] == 1);  // zeta enters once (2 zeta wn): the exact lower-bound path applies
    const StateSpace M = lft(L.up.P, c.Ky);
    BlockStructure s;
    for (Index r : L.up.repetitions) s.blocks.push_back({BlockType::RealScalar, r});
    // ground truth as in gen_fig9: rays of closed-loop eigenvalues of the directly perturbed plant
    auto direct = [&](const VectorXd& d) { return spectral_abscissa(dob_closed_loop(second_order_perturbed(c.u, d(0), d(1)), c.Kry).A); };
    const RayMargin ray = rs_margin_bruteforce(direct, 2, 120, 2.0, 150);
    REQUIRE(std::isfinite(ray.k_max));
    // the crossing frequency at the brute-force worst point
    const VectorXcd p = dob_closed_loop(second_order_perturbed(c.u, ray.worst_delta(0), ray.worst_delta(1)), c.Kry).A.eigenvalues();
    Index k = 0;
    for (Index i = 1; i < p.size(); ++i)
        if (p[i].real() > p[k].real()) k = i;
    const double wc = std::abs(p[k].imag());
    // mu near that frequency (the peak is a fraction of a hertz wide and wc is known to ~1e-6):
    // the largest lower bound of the general LFT over wc (1 +- 1e-4) by golden section, and at
    // that frequency the hand-made LFT of Fig. 9. mu is realization independent and both lower
    // bounds are exact here (mu.hpp: polynomial path or the boundary scan refined by regula
    // falsi), so they agree, and equal 1/k_max, to Fig. 9's bracket tolerance (1e-6 relative)
    const UncertainPlant up9 = second_order_parametric_lft(c.u);
    const StateSpace M9 = uncertain_closed_loop(up9, c.Kry);
    const BlockStructure s9{{{BlockType::RealScalar, 2}, {BlockType::RealScalar, 1}}};
    auto mu_at = [&](double w) { return mu_lower(evalfr(M, cd(0.0, w)), s).bound; };
    const double g = (std::sqrt(5.0) - 1.0) / 2.0;
    double lo = wc * (1.0 - 1e-4), hi = wc * (1.0 + 1e-4), x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    double f1 = mu_at(x1), f2 = mu_at(x2);
    for (int it = 0; it < 40; ++it) {
        if (f1 > f2) { hi = x2; x2 = x1; f2 = f1; x1 = hi - g * (hi - lo); f1 = mu_at(x1); }
        else { lo = x1; x1 = x2; f1 = f2; x2 = lo + g * (hi - lo); f2 = mu_at(x2); }
    }
    const double wbest = f1 > f2 ? x1 : x2;
    const double a = std::max(f1, f2), b = mu_lower(evalfr(M9, cd(0.0, wbest)), s9).bound;
    CHECK(a == Approx(b).epsilon(1e-6));
    CHECK(a == Approx(1.0 / ray.k_max).epsilon(1e-6));
    CHECK(a <= (1.0 / ray.k_max) * (1.0 + 1e-6));
    // the upper bound there brackets it
    CHECK(mu_upper_mixed(evalfr(M, cd(0.0, wbest)), s).bound >= a * (1.0 - 1e-9));
}

TEST_CASE("robstab on the paper's two-parameter case equals the Fig. 9 route and its brute force (full sweep)", "[robstab][.slow]") {
    const PaperCase c = paper_case();
    RobstabOptions o;
    o.base_points = 200;
    const RobstabResult r = robstab(c.pp, c.Ky, o);
    CHECK(r.lower_exact);
    auto direct = [&](const VectorXd& d) { return spectral_abscissa(dob_closed_loop(second_order_perturbed(c.u, d(0), d(1)), c.Kry).A); };
    const RayMargin ray = rs_margin_bruteforce(direct, 2, 360, 3.0 * r.margin_upper, 150);
    // Fig. 9's bracket tolerance, 1e-6 of 1/k_max
    CHECK(r.margin_lower <= ray.k_max * (1.0 + 1e-6));
    CHECK(r.margin_upper == Approx(ray.k_max).epsilon(1e-6));
    // the paper's result (ledger rs_margin_bruteforce): not robustly stable over the box
    CHECK(r.margin_upper < 1.0);
}

TEST_CASE("dobshape robstab: the example runs, its help example is the example file", "[robstab][cli]") {
    const std::string out = (std::filesystem::temp_directory_path() / "dobshape_robstab_out.json").string();
    const std::string fig = (std::filesystem::temp_directory_path() / "dobshape_robstab_fig").string();
    std::filesystem::remove_all(fig);
    const test::RunResult rr =
        test::run_cli("robstab '" + kSrc + "/examples/robstab_third_order.json' --out '" + out + "' --figure '" + fig + "'", "robstab_ok");
    REQUIRE(rr.status == 0);
    CHECK(rr.err.find("dobshape robstab: There is a destabilizing perturbation amounting to 94.77 %") != std::string::npos);
    const json j = json::parse(test::slurp(out));
    for (const auto& [name, meaning] : io::robstab_output_fields()) {
        std::string n = name;
        for (std::size_t at = 0; at != std::string::npos;) {
            const std::size_t e = n.find(", ", at);
            const std::string key = n.substr(at, e == std::string::npos ? std::string::npos : e - at);
            CHECK(j.contains(key));
            at = e == std::string::npos ? e : e + 2;
        }
        (void)meaning;
    }
    CHECK(j["verdict"] == "not robustly stable");
    CHECK(j["vertex_search"]["heuristic"] == true);
    CHECK(std::filesystem::exists(fig + "/robstab_mu.dat"));
    CHECK(std::filesystem::exists(fig + "/robstab_mu.gp"));
    // the example in --help parses to the same analysis input as the file
    const test::RunResult h = test::run_cli("robstab --help", "robstab_help", ">'" + out + "'");
    REQUIRE(h.status == 0);
    const std::string help = test::slurp(out);
    const std::size_t b = help.find("Example (examples/robstab_third_order.json):\n{");
    REQUIRE(b != std::string::npos);
    const std::size_t e = help.find("\n}\n", b);
    REQUIRE(e != std::string::npos);
    json from_help = json::parse(help.substr(help.find('{', b), e + 2 - help.find('{', b)));
    json from_file = json::parse(test::slurp(kSrc + "/examples/robstab_third_order.json"));
    from_file.erase("comment");
    CHECK(from_help == from_file);
    for (const io::SpecField& f : io::robstab_spec_fields()) CHECK(help.find(std::string("    ") + f.name + " ") != std::string::npos);
    // the README documents every spec field and every output field
    const std::string readme = test::slurp(kSrc + "/README.md");
    const std::size_t sec = readme.find("## Parametric robust stability (`dobshape robstab`)");
    REQUIRE(sec != std::string::npos);
    const std::string part = readme.substr(sec, readme.find("\n## ", sec + 1) - sec);
    for (const io::SpecField& f : io::robstab_spec_fields())
        if (std::string(f.object) == "robstab" || std::string(f.object) == "parameter") CHECK(part.find(std::string("`") + f.name + "`") != std::string::npos);
    for (const auto& [name, meaning] : io::robstab_output_fields()) {
        const std::string n = name;
        std::string key = "`";
        key += n.substr(0, n.find(','));
        key += "`";
        CHECK(part.find(key) != std::string::npos);
        (void)meaning;
    }
}

TEST_CASE("dobshape robstab: bad input is a clear error and a non-zero exit", "[robstab][cli]") {
    const std::string ok_params = R"("parameters": [{"name": "a", "nominal": 3, "plusminus": 0.6}])";
    struct Case {
        std::string name, text, message;
        int status;
    };
    const std::vector<Case> cases = {
        {"rational", "{" + ok_params + R"(, "plant": {"tf": {"num": [1], "den": [1, "1/a"]}}, "controller": {"tf": {"num": [0], "den": [1]}}})",
         "plant.tf.den[1]: expression \"1/a\": division by an expression of a parameter (rational dependence)", 2},
        {"den0", "{" + ok_params + R"(, "plant": {"tf": {"num": [1], "den": ["a", 1]}}, "controller": {"tf": {"num": [0], "den": [1]}}})",
         "plant.tf.den[0]: \"a\" depends on a parameter", 2},
        {"unknown_name", "{" + ok_params + R"(, "plant": {"tf": {"num": ["b"], "den": [1, "a"]}}, "controller": {"tf": {"num": [0], "den": [1]}}})",
         "plant.tf.num[0]: expression \"b\": unknown name 'b' (parameters: a)", 2},
        {"unknown_field", "{" + ok_params + R"(, "plant": {"tf": {"num": [1], "den": [1, "a"]}}, "controler": {}})",
         "unknown field \"controler\"", 2},
        {"two_forms", R"({"parameters": [{"name": "a", "nominal": 3, "plusminus": 0.6, "percent": 3}], "plant": {"tf": {"num": [1], "den": [1, "a"]}}, "controller": {"tf": {"num": [0], "den": [1]}}})",
         "parameters[0]: exactly one of \"percent\", \"plusminus\", \"range\"", 2},
        {"no_controller", "{" + ok_params + R"(, "plant": {"tf": {"num": [1], "den": [1, "a"]}}})",
         "exactly one of \"controller\", \"design\"", 2},
        {"discrete_controller", "{" + ok_params + R"(, "plant": {"tf": {"num": [1], "den": [1, "a"]}}, "controller": {"tf": {"num": [0.5], "den": [1, 0], "Ts": 0.01}}})",
         "controller: must be continuous", 2},
        {"not_entering", R"({"parameters": [{"name": "a", "nominal": 3, "plusminus": 0.6}, {"name": "b", "nominal": 1, "plusminus": 0.1}], "plant": {"tf": {"num": [1], "den": [1, "a"]}}, "controller": {"tf": {"num": [0], "den": [1]}}})",
         "parameter 'b' does not enter the plant", 2},
        {"unstable_nominal", "{" + ok_params + R"(, "plant": {"tf": {"num": [1], "den": [1, "-a"]}}, "controller": {"tf": {"num": [0], "den": [1]}}})",
         "the nominal closed loop is not stable", 1},
        {"malformed", "{" + ok_params + ", ", "malformed JSON", 2},
    };
    for (const Case& c : cases) {
        const std::string path = tmp_file(c.name, c.text);
        const test::RunResult r = test::run_cli("robstab '" + path + "'", "robstab_" + c.name);
        INFO(c.name << ": " << r.err);
        CHECK(r.status == c.status);
        CHECK(r.err.find(c.message) != std::string::npos);
        CHECK(r.err.rfind("dobshape: " + path + ": ", 0) == 0);
        CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
        std::filesystem::remove(path);
    }
}

TEST_CASE("dobshape robstab on the MEMS stage example (three parameters, designed K)", "[robstab][cli][.slow]") {
    const std::string out = (std::filesystem::temp_directory_path() / "dobshape_robstab_mems.json").string();
    const test::RunResult rr = test::run_cli("robstab '" + kSrc + "/examples/robstab_mems_stage.json' --out '" + out + "'", "robstab_mems");
    REQUIRE(rr.status == 0);
    const json j = json::parse(test::slurp(out));
    CHECK(j["controller"]["source"] == "design");
    CHECK(j["margin"]["lower"].get<double>() <= j["margin"]["upper"].get<double>());
    CHECK(j["worst"]["pole_distance_rel"].get<double>() <= kLftCheckTol);
}
