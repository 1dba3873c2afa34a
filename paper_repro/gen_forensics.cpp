// gen_forensics: why eps_max = 0.626 (Sec. 3) does not reproduce. Each explanation is a
// measured hypothesis, never an input change: the reproduction keeps the weights as printed.
//
//  1. Printed precision: every 2-significant-digit coefficient of W_DOB1 and W_x1 (Eq. 13)
//     uniform in ± half a unit of its last digit, Monte Carlo (fixed seed) plus the interval
//     sweep (one coefficient at a time, both ends) and the two directed corners; also the
//     printed precision of the plant parameters of Eq. (11).
//  2. gamma/eps confusion (1/0.626 = 1.597) and the other candidates printed nearby.
//  3. Sign convention: gamma_min of -G_s equals gamma_min of G_s (Eq. 6 is even in B, D).
//  4. eps_max of G_s vs of each channel vs of the unweighted plant.
//  5. Single misprints: every one-character change of one coefficient (hypotheses only).
//  6. dB definition of "DC gain of 3 dB" of L_DOB; what the printed Eq. (15) Q(0) implies.
//
// usage: gen_forensics [--samples N] --data DIR --claims FILE   (default N = 2000 per channel)
// Writes data/forensics.json, data/forensics_mc_x.dat, data/forensics_mc_dob.dat.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "analysis/dob_analysis.hpp"
#include "analysis/freqresp.hpp"
#include "core/error.hpp"
#include "design.hpp"
#include "forensics.hpp"
#include "generator.hpp"
#include "lti/interconnect.hpp"
#include "synthesis/dob.hpp"

using namespace dobshape;
using namespace dobshape::paper;
using report::Claim;
using report::Comparison;
namespace fx = dobshape::paper::forensics;

namespace {

std::string f(double v, int digits = 4) { return fixed(v, digits); }
std::string g(double v) { return sig(v, 3); }

constexpr std::uint64_t kSeed = 0x6D656D7325ULL;  // fixed: the envelope is reproducible run to run

struct ChannelForensics {
    std::string name;
    std::vector<fx::PrintedCoefficient> coeffs;
    fx::Envelope mc;
    std::vector<fx::CoefficientEffect> sweep;
    fx::Corners corners;
    fx::VertexExtremes vertices;
    double lo = 0.0, hi = 0.0;  ///< envelope: Monte Carlo and vertices together
    std::vector<fx::Misprint> misprints;
};

ChannelForensics analyse(const std::string& name, const TransferFunction& w, const StateSpace& G, std::size_t n,
                         std::uint64_t seed) {
    ChannelForensics c;
    c.name = name;
    c.coeffs = fx::printed_coefficients(w);
    c.mc = fx::monte_carlo(w, c.coeffs, G, n, seed);
    c.sweep = fx::interval_sweep(w, c.coeffs, G);
    std::sort(c.sweep.begin(), c.sweep.end(),
              [](const fx::CoefficientEffect& a, const fx::CoefficientEffect& b) { return a.spread() > b.spread(); });
    c.corners = fx::directed_corners(w, c.sweep, G);
    c.vertices = fx::vertex_extremes(w, c.coeffs, G);
    c.lo = std::min(c.mc.lo, c.vertices.lo);
    c.hi = std::max(c.mc.hi, c.vertices.hi);
    c.misprints = fx::misprint_scan(w, c.coeffs, G);
    return c;
}

std::string coeff_name(const std::string& weight, const fx::PrintedCoefficient& c) {
    return weight + " " + c.label + " (" + g(c.value) + ")";
}

}  // namespace

int main(int argc, char** argv) {
    // Strip our own flag before the common command line.
    std::size_t samples = 2000;
    std::vector<char*> args;
    for (int i = 0; i < argc; ++i) {
        if (std::string(argv[i]) == "--samples" && i + 1 < argc) {
            const long v = std::strtol(argv[++i], nullptr, 10);
            if (v < 1) {
                std::fprintf(stderr, "gen_forensics: --samples needs a positive integer\n");
                return 2;
            }
            samples = static_cast<std::size_t>(v);
        } else {
            args.push_back(argv[i]);
        }
    }
    return run_generator(static_cast<int>(args.size()), args.data(), "gen_forensics", [samples](GeneratorContext& ctx) {
        const CaseStudy& cs = case_study();
        const PaperDesign& pd = paper_design();
        const double pe = kPaperEpsMax;
        const double tol_eps = 5e-4;
        const std::string printed = "0.626 printed to three decimals: half a unit of the last digit";

        //! [forensics_rounding]
        const ChannelForensics dob = analyse("W_DOB1", w_dob1_tf(), cs.Gx, samples, kSeed);
        const ChannelForensics x = analyse("W_x1", w_x1_tf(), cs.Gx, samples, kSeed + 1);
        // G_s of Eq. (12) is block diagonal: eps_max(G_s) = min(eps_dob, eps_x) sample by sample.
        std::vector<double> gs;
        for (std::size_t i = 0; i < std::min(dob.mc.values.size(), x.mc.values.size()); ++i)
            gs.push_back(std::min(dob.mc.values[i], x.mc.values[i]));
        //! [forensics_rounding]
        // Over the joint box the extremes of min(eps_dob, eps_x) are the min of the channel extremes.
        const double gs_lo = std::min(*std::min_element(gs.begin(), gs.end()), std::min(dob.lo, x.lo));
        const double gs_hi = std::max(*std::max_element(gs.begin(), gs.end()), std::min(dob.hi, x.hi));

        std::printf("rounding envelope of eps_max (%zu samples per channel, seed fixed)\n", samples);
        for (const ChannelForensics* c : {&dob, &x}) {
            std::printf("  %-7s nominal %.6f  MC [%.6f, %.6f] (rejected %zu)  vertices [%.6f, %.6f] (%zu)  directed corners [%.6f, %.6f]\n",
                        c->name.c_str(), c->mc.nominal, c->mc.lo, c->mc.hi, c->mc.rejected, c->vertices.lo,
                        c->vertices.hi, c->vertices.vertices, c->corners.eps_down, c->corners.eps_up);
            for (const auto& e : c->sweep)
                std::printf("      %-10s %-10s  eps(-h) %.6f  eps(+h) %.6f  spread %.2e\n", e.c.label.c_str(),
                            g(e.c.value).c_str(), e.eps_minus, e.eps_plus, e.spread());
        }
        std::printf("  G_s     MC [%.6f, %.6f]\n", gs_lo, gs_hi);

        // Plant parameters of Eq. (11): k, wn printed with 4 significant digits, zeta with 2.
        const PlantParameters p0;
        struct PlantEnd { std::string name; double eps_x_minus, eps_x_plus, eps_dob_minus, eps_dob_plus; };
        std::vector<PlantEnd> plant_ends;
        double plant_x_hi = -std::numeric_limits<double>::infinity(), plant_x_lo = std::numeric_limits<double>::infinity();
        for (int which = 0; which < 3; ++which) {
            PlantEnd pe_{};
            pe_.name = which == 0 ? "k" : which == 1 ? "wn" : "zeta";
            for (int sgn : {-1, 1}) {
                PlantParameters p = p0;
                double& v = which == 0 ? p.k : which == 1 ? p.wn : p.zeta;
                v += sgn * fx::half_unit(v, which == 2 ? 2 : 4);
                const StateSpace Gp = to_ss(plant_tf(p));
                const double ex = fx::channel_eps_max(w_x1_tf(), Gp), ed = fx::channel_eps_max(w_dob1_tf(), Gp);
                (sgn < 0 ? pe_.eps_x_minus : pe_.eps_x_plus) = ex;
                (sgn < 0 ? pe_.eps_dob_minus : pe_.eps_dob_plus) = ed;
                plant_x_hi = std::max(plant_x_hi, ex);
                plant_x_lo = std::min(plant_x_lo, ex);
            }
            plant_ends.push_back(pe_);
        }

        // gamma / eps confusion and other nearby printed quantities.
        const double gmin_x = pd.x.margin.gamma_min, gmin_d = pd.dob.margin.gamma_min;
        struct Candidate { std::string what; double value; };
        const std::vector<Candidate> candidates = {
            {"eps_max of the feedback channel", 1.0 / gmin_x},
            {"eps_max of the DOB channel", 1.0 / gmin_d},
            {"1/gamma at gamma = 1.1 gamma_min, feedback channel", 1.0 / (kGammaFactor * gmin_x)},
            {"1/gamma at gamma = 1.1 gamma_min, DOB channel", 1.0 / (kGammaFactor * gmin_d)},
            {"eps_max^2 of the DOB channel", 1.0 / (gmin_d * gmin_d)},
            {"Hankel norm of [N M], feedback channel", std::sqrt(1.0 - 1.0 / (gmin_x * gmin_x))},
            {"Hankel norm of [N M], DOB channel", std::sqrt(1.0 - 1.0 / (gmin_d * gmin_d))},
        };
        const Candidate* nearest = &candidates.front();
        for (const auto& c : candidates)
            if (std::abs(c.value - pe) < std::abs(nearest->value - pe)) nearest = &c;

        // Sign convention: Eq. (6) involves B only through B S^-1 B^T and B S^-1 D^T C.
        //! [forensics_sign]
        const double gmin_x_neg = ncf_margin(negate(pd.x.Gs)).gamma_min;
        const double gmin_d_neg = ncf_margin(negate(pd.dob.Gs)).gamma_min;
        //! [forensics_sign]

        // Unweighted plant.
        const double eps_gx = ncf_margin(cs.Gx).eps_max;

        // Misprints landing on 0.626 (x channel moves G_s; the DOB channel is above 0.626 already).
        std::vector<fx::Misprint> hits;
        const fx::Misprint* nearest_mis = nullptr;
        for (const auto& m : x.misprints) {
            if (std::abs(m.eps_max - pe) <= tol_eps) hits.push_back(m);
            if (!nearest_mis || std::abs(m.eps_max - pe) < std::abs(nearest_mis->eps_max - pe)) nearest_mis = &m;
        }
        std::printf("misprint hypotheses of W_x1 within 0.626 +- 5e-4: %zu of %zu\n", hits.size(), x.misprints.size());
        for (const auto& m : hits)
            std::printf("   %s read as %s -> eps_x %.6f\n", m.c.label.c_str(), g(m.read_as).c_str(), m.eps_max);

        // L_DOB DC gain and the printed Q(0).
        const double ldc = std::abs(evalfr(pd.dob.Gs, {0.0, 0.0})(0, 0));
        const double ldc_db20 = 20.0 * std::log10(ldc), ldc_db10 = 10.0 * std::log10(ldc);
        const TransferFunction qp = q_printed_tf();
        const double q_printed_dc = qp.num.back() / qp.den.back();
        const double kdc = std::abs((evalfr(pd.dob.K, {0.0, 0.0}) * evalfr(cs.Gx, {0.0, 0.0}))(0, 0));
        const double q_ours_dc = std::abs(evalfr(q_filter(cs.Gx, pd.dob.K), {0.0, 0.0})(0, 0));
        // Rounding of the two printed constants 3.1e11: Q(0) in [3.05/3.15, 3.15/3.05].
        const double q_dc_tol = (3.15 / 3.05) - 1.0;
        // Q = -L/(1-L) with L = K_DOB G_x real at DC and Q(0) >= 1 - q_dc_tol needs |L(0)| >= (1-δ)/δ.
        const double delta = 1.0 - 3.05 / 3.15;
        const double l_needed = (1.0 - delta) / delta;

        // ---------------------------------------------------------------- data file
        nlohmann::json j;
        for (const ChannelForensics* c : {&dob, &x}) {
            nlohmann::json s = nlohmann::json::array();
            for (const auto& e : c->sweep)
                s.push_back({{"coefficient", e.c.label}, {"printed", e.c.value}, {"half_unit", e.c.half_unit},
                             {"eps_minus", e.eps_minus}, {"eps_plus", e.eps_plus}, {"spread", e.spread()}});
            nlohmann::json mis = nlohmann::json::array();
            for (const auto& m : c->misprints)
                mis.push_back({{"coefficient", m.c.label}, {"printed", m.c.value}, {"read_as", m.read_as}, {"eps_max", m.eps_max}});
            j[c->name] = {{"nominal", c->mc.nominal}, {"mc_lo", c->mc.lo}, {"mc_hi", c->mc.hi}, {"mc_mean", c->mc.mean},
                          {"samples", c->mc.samples}, {"rejected", c->mc.rejected}, {"corner_down", c->corners.eps_down},
                          {"corner_up", c->corners.eps_up},
                          {"vertex_lo", c->vertices.lo}, {"vertex_hi", c->vertices.hi}, {"vertex_argmax", c->vertices.argmax},
                          {"envelope_lo", c->lo}, {"envelope_hi", c->hi}, {"sweep", s}, {"misprints", mis}};
            std::string dat = "# eps_max of the channel for each Monte Carlo sample (draw order)\n";
            for (double v : c->mc.values) dat += f(v, 8) + "\n";
            ctx.write_data(std::string("forensics_mc_") + (c == &x ? "x" : "dob") + ".dat", dat);
        }
        {
            std::string dat = "# eps_max(G_s) = min(eps_dob, eps_x) for each joint Monte Carlo sample (draw order)\n";
            for (double v : gs) dat += f(v, 8) + "\n";
            ctx.write_data("forensics_mc_gs.dat", dat);
            std::size_t from_dob = 0;  // samples where the DOB channel sets eps_max(G_s)
            for (std::size_t i = 0; i < gs.size(); ++i) from_dob += dob.mc.values[i] < x.mc.values[i] ? 1 : 0;
            GnuplotVars v;
            v.set("gs_from_dob", static_cast<double>(from_dob))
                .set("paper_eps", pe)
                .set("paper_eps_tol", tol_eps)
                .set("eps_x_nominal", x.mc.nominal)
                .set("eps_dob_nominal", dob.mc.nominal)
                .set("eps_gs_nominal", std::min(x.mc.nominal, dob.mc.nominal))
                .set("eps_x_lo", x.lo)
                .set("eps_x_hi", x.hi)
                .set("eps_dob_lo", dob.lo)
                .set("eps_dob_hi", dob.hi)
                .set("eps_gs_lo", gs_lo)
                .set("eps_gs_hi", gs_hi)
                .set("samples_x", static_cast<double>(x.mc.values.size()))
                .set("samples_dob", static_cast<double>(dob.mc.values.size()))
                .set("vertices_x", static_cast<double>(x.vertices.vertices));
            ctx.write_gp_vars("forensics_labels.gp", v);
        }
        j["G_s"] = {{"mc_lo", gs_lo}, {"mc_hi", gs_hi}};
        j["seed"] = kSeed;
        nlohmann::json pj = nlohmann::json::array();
        for (const auto& e : plant_ends)
            pj.push_back({{"parameter", e.name}, {"eps_x_minus", e.eps_x_minus}, {"eps_x_plus", e.eps_x_plus},
                          {"eps_dob_minus", e.eps_dob_minus}, {"eps_dob_plus", e.eps_dob_plus}});
        j["plant_rounding"] = pj;
        nlohmann::json cj = nlohmann::json::array();
        for (const auto& c : candidates) cj.push_back({{"what", c.what}, {"value", c.value}});
        j["confusion_candidates"] = cj;
        j["sign"] = {{"gamma_min_x", gmin_x}, {"gamma_min_x_negated", gmin_x_neg}, {"gamma_min_dob", gmin_d},
                     {"gamma_min_dob_negated", gmin_d_neg}};
        j["eps_unweighted_plant"] = eps_gx;
        j["ldob_dc"] = {{"abs", ldc}, {"db20", ldc_db20}, {"db10", ldc_db10}};
        j["q_dc"] = {{"printed", q_printed_dc}, {"ours", q_ours_dc}, {"loop_gain_dc", kdc}, {"loop_gain_needed", l_needed}};
        ctx.write_data("forensics.json", j.dump(2) + "\n");

        // ---------------------------------------------------------------- ledger rows
        const std::string src = "Sec. 3, Eq. (13) (forensics, ours)";
        const auto top = [](const ChannelForensics& c, std::size_t i) {
            return c.sweep[i].c.label + " (" + g(c.sweep[i].c.value) + ", spread " + g(c.sweep[i].spread()) + ")";
        };
        const auto inside = [&](double lo, double hi) { return (pe >= lo && pe <= hi) ? "inside" : "outside"; };
        const std::string mc_reason = "0.626 printed to three decimals: half a unit of the last digit";

        //! [forensics_rows]
        ctx.claims.add({"forensics_eps_rounding_range_x", src,
                        "largest eps_max of the feedback channel with W_x1 anywhere in its 2-digit rounding box (Monte Carlo and all vertices)",
                        "", pe, x.hi, tol_eps, mc_reason, Comparison::AtLeast, "forensics", "does not fit (not adopted)",
                        "eps_x in [" + f(x.lo) + ", " + f(x.hi) + "] (Monte Carlo, " + std::to_string(x.mc.values.size()) +
                            " samples: [" + f(x.mc.lo) + ", " + f(x.mc.hi) + "]; " + std::to_string(x.vertices.vertices) +
                            " vertices: [" + f(x.vertices.lo) + ", " + f(x.vertices.hi) + "]; nominal " + f(x.mc.nominal) +
                            "); 0.626 is " + inside(x.lo, x.hi) +
                            "; most sensitive: " + top(x, 0) + ", then " + top(x, 1)});
        //! [forensics_rows]
        ctx.claims.add({"forensics_eps_rounding_range_dob", src,
                        "smallest eps_max of the DOB channel with W_DOB1 anywhere in its rounding box (Monte Carlo and all vertices)", "",
                        pe, dob.lo, tol_eps, mc_reason, Comparison::AtMost, "forensics", "does not fit (not adopted)",
                        "eps_dob in [" + f(dob.lo) + ", " + f(dob.hi) + "] (Monte Carlo [" + f(dob.mc.lo) + ", " +
                            f(dob.mc.hi) + "], vertices [" + f(dob.vertices.lo) + ", " + f(dob.vertices.hi) + "]; nominal " +
                            f(dob.mc.nominal) + "); 0.626 is " + inside(dob.lo, dob.hi) + "; most sensitive: " + top(dob, 0) +
                            ", then " + top(dob, 1)});
        ctx.claims.add({"forensics_eps_rounding_range_gs", src,
                        "largest eps_max(G_s) = min of the channels over the joint rounding box", "", pe,
                        gs_hi, tol_eps, mc_reason, Comparison::AtLeast, "forensics", "does not fit (not adopted)",
                        "eps(G_s) in [" + f(gs_lo) + ", " + f(gs_hi) + "]; 0.626 is " + inside(gs_lo, gs_hi)});
        ctx.claims.add({"forensics_eps_vertex_max_x", src,
                        "largest eps_max of the feedback channel over all 2^8 vertices of the W_x1 rounding box", "", pe,
                        x.vertices.hi, tol_eps, mc_reason, Comparison::AtLeast, "forensics", "does not fit (not adopted)",
                        "vertices [" + f(x.vertices.lo) + ", " + f(x.vertices.hi) + "]; the directed corner (each "
                        "coefficient at its own raising end) gives " + f(x.corners.eps_up) +
                            ": the coefficients interact, so the vertices are enumerated"});
        ctx.claims.add({"forensics_eps_plant_rounding_x", "Sec. 3, Eq. (11) (forensics, ours)",
                        "largest eps_max of the feedback channel with k, wn (4 digits) or zeta (2 digits) at an end of its rounding interval",
                        "", pe, plant_x_hi, tol_eps, mc_reason, Comparison::AtLeast, "forensics", "does not fit (not adopted)",
                        "eps_x in [" + f(plant_x_lo, 6) + ", " + f(plant_x_hi, 6) + "] over the plant's printed precision"});
        ctx.claims.add({"forensics_gamma_eps_confusion", "Sec. 3 (forensics, ours)",
                        "the quantity nearest to 0.626 among gamma/eps confusions (1/eps, 1/(1.1 gamma_min), eps^2, Hankel norm)",
                        "", pe, nearest->value, tol_eps, printed, Comparison::Within, "forensics", "does not fit (not adopted)",
                        "nearest: " + nearest->what + " = " + f(nearest->value) + "; 1/0.626 = " + f(1.0 / pe) +
                            " vs gamma_min_x = " + f(gmin_x) + ", gamma_min_dob = " + f(gmin_d) +
                            ", 1.1 gamma_min: " + f(kGammaFactor * gmin_x) + ", " + f(kGammaFactor * gmin_d)});
        const std::string sign_reason =
            "Eq. (6) is even in (B, D): the CAREs see identical data; 1e-12 relative covers rounding in forming them";
        ctx.claims.add({"forensics_sign_invariance_x", "Eq. (6), step 4", "gamma_min of -G_s vs of G_s (feedback channel)",
                        "", gmin_x, gmin_x_neg, 1e-12 * gmin_x, sign_reason, Comparison::Within, "invariant", "holds",
                        "gamma_min(G_s) " + f(gmin_x, 9) + ", gamma_min(-G_s) " + f(gmin_x_neg, 9) +
                            ": the feedback sign cannot explain 0.626"});
        ctx.claims.add({"forensics_sign_invariance_dob", "Eq. (6), step 4", "gamma_min of -G_s vs of G_s (DOB channel)", "",
                        gmin_d, gmin_d_neg, 1e-12 * gmin_d, sign_reason, Comparison::Within, "invariant", "holds",
                        "gamma_min(G_s) " + f(gmin_d, 9) + ", gamma_min(-G_s) " + f(gmin_d_neg, 9)});
        ctx.claims.add({"forensics_eps_unweighted_plant", "Sec. 3 (forensics, ours)",
                        "eps_max of the unweighted plant G_x (hypothesis: margin computed before shaping)", "", pe, eps_gx,
                        tol_eps, printed, Comparison::Within, "forensics", "does not fit (not adopted)", "eps_max(G_x) = " + f(eps_gx)});
        std::string hit_text;
        for (const auto& m : hits)
            hit_text += (hit_text.empty() ? "" : "; ") + coeff_name("W_x1", m.c) + " read as " + g(m.read_as) + " -> " + f(m.eps_max);
        ctx.claims.add({"forensics_misprint_x", "Sec. 3, Eq. (13) (forensics, hypothesis only)",
                        "eps_max of the feedback channel under the single-character misprint of W_x1 nearest to 0.626", "",
                        pe, nearest_mis ? nearest_mis->eps_max : std::nan(""), tol_eps, printed, Comparison::Within,
                        "forensics", "hypothesis fits",
                        std::to_string(x.misprints.size()) + " misprints scanned, " + std::to_string(hits.size()) +
                            " land within 5e-4 of 0.626" + (hit_text.empty() ? "" : ": " + hit_text) +
                            ". Not adopted: the reproduction keeps the printed weights."});
        ctx.claims.add({"forensics_ldob_dc_gain_db20", "Sec. 3 (forensics, ours)",
                        "DC gain of L_DOB = G_x W_DOB1 as 20 log10 |L(0)|", "dB", 3.0, ldc_db20, 0.5,
                        "3 dB printed as an integer: half a unit", Comparison::Within, "forensics", "does not fit (not adopted)",
                        "|L_DOB(0)| = " + f(ldc) + " = " + f(ldc_db20, 2) + " dB (20 log10), " + f(ldc_db10, 2) +
                            " dB (10 log10)"});
        ctx.claims.add({"forensics_ldob_dc_gain_db10", "Sec. 3 (forensics, hypothesis: power dB)",
                        "DC gain of L_DOB = G_x W_DOB1 as 10 log10 |L(0)| (power-ratio reading of '3 dB')", "dB", 3.0,
                        ldc_db10, 0.5, "3 dB printed as an integer: half a unit", Comparison::Within, "forensics",
                        "hypothesis fits",
                        "a power-ratio dB would make the printed weight consistent with '3 dB'; the paper's other dB "
                        "values (Q 0 dB, S 4 dB) are amplitude dB"});
        // Bandwidth definitions (Fig. 4(a): "L_DOB ... 50Hz", "L_x ... 100Hz"). The ledger's
        // ld/lx_bandwidth_hz use the 0 dB crossover of |L|; the other usual definitions, for the
        // target loop L closed with negative feedback (S = 1/(1+L), T = L/(1+L), as a loop shape
        // is read): ω_B where |S| first reaches 1/√2 from below (Skogestad–Postlethwaite §2.4.5),
        // ω_BT where |T| falls 3 dB below |T(0)|, and the -3 dB-from-DC point of |L| itself (the
        // reading of L_DOB as a "2nd-order low pass"). Each row takes the definition nearest to the
        // printed value, so a "not reproduced" means no definition reaches it.
        //! [forensics_bandwidth]
        const auto bandwidths = [](const StateSpace& L) {
            constexpr double kTwoPiHz = 2.0 * std::numbers::pi;
            const double lo = kTwoPiHz * 0.1, hi = kTwoPiHz * 1e4;  // 0.1 Hz .. 10 kHz [rad/s]
            const StateSpace one = StateSpace::gain(MatrixXd::Identity(1, 1));
            // emplace_back, not push_back({...}): g++ 12 -O3 with the precompiled header warns
            // (-Warray-bounds, a false positive) on moving the braced pair's std::string
            std::vector<std::pair<std::string, double>> b;
            b.emplace_back("0 dB crossover of |L|", gain_crossover(L, lo, hi) / kTwoPiHz);
            // |S| = 1/sqrt(2) from below  <=>  |(1 + L)/sqrt(2)| = 1 from above
            b.emplace_back("w_B: |S| reaches -3 dB", gain_crossover(scale(parallel(one, L), 1.0 / std::sqrt(2.0)), lo, hi) / kTwoPiHz);
            b.emplace_back("w_BT: |T| 3 dB below |T(0)|", minus3db_frequency(feedback(L, one, FeedbackSign::Negative)) / kTwoPiHz);
            b.emplace_back("|L| 3 dB below |L(0)|", minus3db_frequency(L) / kTwoPiHz);
            return b;
        };
        //! [forensics_bandwidth]
        using BandwidthCase = std::tuple<const char*, const char*, const StateSpace*, double, double>;
        for (const auto& [id, loop_name, L, printed_hz, tol_hz] :
             {BandwidthCase{"forensics_bandwidth_defs_dob", "L_DOB", &pd.dob.Gs, 50.0, 5.0},
              BandwidthCase{"forensics_bandwidth_defs_x", "L_x", &pd.x.Gs, 100.0, 5.0}}) {
            const auto b = bandwidths(*L);
            std::size_t best = 0;
            std::string all;
            for (std::size_t i = 0; i < b.size(); ++i) {
                all += (i ? "; " : "") + b[i].first + " " + (std::isfinite(b[i].second) ? f(b[i].second, 2) + " Hz" : "none");
                if (std::isfinite(b[i].second) &&
                    (!std::isfinite(b[best].second) || std::abs(b[i].second - printed_hz) < std::abs(b[best].second - printed_hz)))
                    best = i;
            }
            std::printf("%s: %s\n", id, all.c_str());
            ctx.claims.add({id, "Sec. 3, Fig. 4(a) (forensics: bandwidth definitions)",
                            std::string("bandwidth of ") + loop_name +
                                " by the usual definition nearest to the printed value (target loop, negative-feedback S and T)",
                            "Hz", printed_hz, b[best].second, tol_hz,
                            "as ld/lx_bandwidth_hz: the printed value read to the nearest 10 Hz, half a unit",
                            Comparison::Within, "forensics", "does not fit (not adopted)",
                            "nearest: " + b[best].first + ". All: " + all + "."});
        }

        ctx.claims.add({"forensics_q_dc_printed", "Eq. (15) (forensics, ours)",
                        "|Q(0)| of our Q-filter vs the printed Eq. (15) (constant terms 3.1e11 / 3.1e11)", "",
                        q_printed_dc, q_ours_dc, q_dc_tol, "two 2-digit constants: ratio within [3.05/3.15, 3.15/3.05]",
                        Comparison::Within, "forensics", "does not fit (not adopted)",
                        "printed Q(0) = 1 within rounding needs |K_DOB(0) G_x(0)| >= " + f(l_needed, 1) +
                            "; ours has " + f(kdc, 3) + ", so |Q(0)| = " + f(q_ours_dc, 4)});
        // Hypothesis: K_DOB taken from the joint design of the block-diagonal G_s (Eq. 14 with
        // one gamma = 1.1 gamma_min(G_s), set by the feedback channel) instead of the DOB
        // channel's own gamma. K of the joint design is block diagonal; its (1,1) block is K_DOB.
        {
            const StateSpace& Kj = pd.full.K;
            const StateSpace Kdob_joint(Kj.A, Kj.B.col(0), Kj.C.row(0), Kj.D.block(0, 0, 1, 1));
            const StateSpace Qj = q_filter(case_study().Gx, Kdob_joint);
            const double qj_dc_db = 20.0 * std::log10(std::abs(evalfr(Qj, {0.0, 0.0})(0, 0)));
            ctx.claims.add({"forensics_q_dc_joint_gamma", "Sec. 3, Eq. (14) (forensics, hypothesis: one gamma for G_s)",
                            "DC gain of Q with K_DOB from the joint design of G_s (gamma = 1.1 gamma_min(G_s))", "dB", 0.0,
                            qj_dc_db, 0.5, "printed as '0dB': half a unit of the last printed digit", Comparison::Within,
                            "forensics", "does not fit (not adopted)",
                            "joint gamma " + f(pd.full.gamma, 4) + " vs the DOB channel's " + f(pd.dob.gamma, 4) +
                                ": |Q(0)| = " + f(std::pow(10.0, qj_dc_db / 20.0), 4) + " against " + f(q_ours_dc, 4) +
                                (std::abs(std::pow(10.0, qj_dc_db / 20.0) - 1.0) > std::abs(q_ours_dc - 1.0)
                                     ? ", further from 1: the choice of gamma does not explain Q(0) = 1"
                                     : ", closer to 1")});
        }

        // Hypothesis: the design was done in discrete time at the 40 kHz rate of Sec. 4 (ZOH of
        // the shaped plant, discrete normalized coprime factors, b_opt from the Hankel norm).
        {
            //! [forensics_discrete]
            const std::vector<double> rates{5e3, 1e4, 2e4, kSampleRateHz, 1e5, 4e5, 4e6};
            std::vector<fx::DiscreteEps> dx, dd;
            for (double r : rates) {
                dx.push_back(fx::discrete_eps_max(pd.x.Gs, r));
                dd.push_back(fx::discrete_eps_max(pd.dob.Gs, r));
            }
            //! [forensics_discrete]
            const double ex_c = pd.x.margin.eps_max, ed_c = pd.dob.margin.eps_max;
            std::size_t i40 = 0;
            for (std::size_t i = 0; i < rates.size(); ++i)
                if (rates[i] == kSampleRateHz) i40 = i;
            const fx::DiscreteEps& x40 = dx[i40];
            const double gs40 = std::min(x40.eps_hankel, dd[i40].eps_hankel);
            std::string dat = "# rate_hz eps_x_discrete eps_dob_discrete eps_x_continuous eps_dob_continuous (ZOH, b_opt via Hankel norm)\n";
            std::string trend;
            double worst_route = 0.0, worst_res = 0.0, worst_norm = 0.0;
            for (std::size_t i = 0; i < rates.size(); ++i) {
                dat += sig(rates[i], 6) + " " + f(dx[i].eps_hankel, 10) + " " + f(dd[i].eps_hankel, 10) + " " + f(ex_c, 10) + " " +
                       f(ed_c, 10) + "\n";
                trend += (trend.empty() ? "" : ", ") + sig(rates[i] / 1e3, 4) + " kHz " + f(dx[i].eps_hankel);
                for (const fx::DiscreteEps* e : {&dx[i], &dd[i]}) {
                    worst_route = std::max({worst_route, std::abs(e->eps_hankel - e->eps_bilinear) / e->eps_hankel,
                                            std::abs(e->eps_hankel - e->eps_rho) / e->eps_hankel});
                    worst_res = std::max(worst_res, e->dare_residual);
                    worst_norm = std::max(worst_norm, e->normalization_error);
                }
            }
            ctx.write_data("forensics_discrete.dat", dat);
            std::printf("discrete eps_max (ZOH): %s; continuous %.6f\n", trend.c_str(), ex_c);
            const double shift = x40.eps_hankel - ex_c;
            ctx.claims.add({"forensics_eps_max_discrete_40k", "Sec. 3 and Sec. 4 (forensics, hypothesis: design at 40 kHz)",
                            "eps_max(G_s) of the ZOH-sampled shaped plant at 40 kHz (discrete normalized coprime factors, b_opt)",
                            "", pe, gs40, tol_eps, printed, Comparison::Within, "forensics", "does not fit (not adopted)",
                            "feedback channel " + f(x40.eps_hankel) + " (continuous " + f(ex_c) + ", shift " + f(shift, 5) +
                                "), DOB channel " + f(dd[i40].eps_hankel) + " (continuous " + f(ed_c) + "); 0.626 needs " +
                                f(pe - ex_c, 4) + " above the continuous value, sampling moves it " +
                                (shift < 0.0 ? "the other way" : "the same way") + " by " + f(std::abs(shift), 4) + " (" +
                                f(100.0 * std::abs(shift) / (pe - ex_c), 1) + " % of the gap" +
                                (shift < 0.0 ? " in the wrong direction" : "") +
                                "): discretization does not explain 0.626. Trend (feedback channel): " + trend});
            ctx.claims.add({"forensics_eps_discrete_routes_agree", "Eq. (5), discrete (invariant)",
                            "max relative difference between the Hankel-norm, bilinear-map and (1 + rho(XZ))^-1/2 routes to the discrete eps_max (both channels, all rates)",
                            "", 0.0, worst_route, 1e-8,
                            "three routes through different Riccati and Stein solves: eps amplified by the conditioning, which grows with the rate (at 4 MHz the slowest closed-loop modes sit ~2e-6 from the unit circle: eps/2e-6 ~ 1e-10); 1e-8 leaves a factor ~60 over the largest observed",
                            Comparison::AtMost, "invariant", "holds",
                            "largest difference " + sig(worst_route, 3) + "; largest DARE residual " + sig(worst_res, 3) +
                                "; largest normalization error of [N M] on the circle " + sig(worst_norm, 3)});
            const double d40 = std::abs(x40.eps_hankel - ex_c), dlast = std::abs(dx.back().eps_hankel - ex_c);
            const double predicted = d40 * kSampleRateHz / rates.back();
            ctx.claims.add({"forensics_eps_discrete_converges", "Eq. (5), discrete (invariant)",
                            "|eps_d - eps_c| of the feedback channel at 4 MHz: must approach the continuous value at first order in Ts",
                            "", 0.0, dlast, 2.0 * predicted,
                            "ZOH error is first order in Ts: the 40 kHz deviation scaled by the rate ratio (100x), with a factor 2 for the higher-order terms",
                            Comparison::Within, "invariant", "holds",
                            "deviation " + sig(d40, 3) + " at 40 kHz, " + sig(dlast, 3) + " at 4 MHz (first-order prediction " +
                                sig(predicted, 3) + ")"});
        }
    });
}
