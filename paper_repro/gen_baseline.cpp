// gen_baseline: the classical DOB baseline (binomial Q_{3,2}, −3 dB at 50 Hz, nominal-inverse
// structure) beside the loop-shaping DOB of the paper on the case study, same K_x.
//
// The paper states nothing about a classical DOB, so there are no "paper" rows: the numbers
// (‖S‖∞, |S| at 1 and 10 Hz, the brute-force RS margin on the ωn ±15 %, ζ ±5 % box) go to
// data/baseline.json and to the notes; the ledger rows are invariants of the construction:
// baseline_q_dc_gain, baseline_q_relative_degree, baseline_q_cutoff_hz,
// baseline_closed_loop_stable, baseline_sensitivity_identity.
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

#include "analysis/freqresp.hpp"
#include "baseline.hpp"
#include "case_study.hpp"
#include "design.hpp"
#include "generator.hpp"
#include "synthesis/classical_dob.hpp"
#include "synthesis/loop_shaping.hpp"

using namespace dobshape;
using namespace dobshape::paper;
using report::Claim;
using report::Comparison;

namespace {

std::string f(double v, int digits = 4) { return sig(v, digits); }

double db(double x) { return 20.0 * std::log10(x); }

nlohmann::json num_or_str(double v) {
    if (std::isfinite(v)) return v;
    return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
}

}  // namespace

int main(int argc, char** argv) {
    return run_generator(argc, argv, "gen_baseline", [](GeneratorContext& ctx) {
        const BaselineComparison b = baseline_comparison(true, 48);
        const LoopNumbers& nod = b.loops[0];

        nlohmann::json j;
        j["q_filter"] = {{"family", "Q_{n,r}(s) = sum_{k=0}^{n-r} C(n,k)(tau s)^k / (tau s + 1)^n"},
                         {"n", kBaselineOrder},
                         {"r", kBaselineRelDegree},
                         {"tau_s", b.tau},
                         {"target_cutoff_hz", kBaselineCutoffHz},
                         {"measured_cutoff_hz", b.qc_cutoff_hz},
                         {"num", b.Qc.num},
                         {"den", b.Qc.den}};
        j["loop_shaping_q_cutoff_hz"] = b.q_ls_cutoff_hz;
        j["rs_box"] = {{"wn_rel", kWnVariation}, {"zeta_rel", kZetaVariation}, {"k_hi", b.rs_k_hi},
                       {"meaning", "k_max >= 1: stable on the whole box; inf: no instability found up to k_hi"}};
        std::printf("Q_c = Q_{%d,%d}, tau = %.6g s, cut-off %.6g Hz (target %.6g); loop-shaping Q cut-off %.6g Hz\n",
                    kBaselineOrder, kBaselineRelDegree, b.tau, b.qc_cutoff_hz, kBaselineCutoffHz, b.q_ls_cutoff_hz);
        std::printf("%-32s %10s %10s %10s %10s %12s %12s %8s\n", "loop", "|S|inf", "at Hz", "|S|1Hz dB", "|S|10Hz dB",
                    "impr 1Hz dB", "impr 10Hz dB", "k_max");
        for (const LoopNumbers& L : b.loops) {
            const double i1 = db(nod.s_1hz / L.s_1hz), i10 = db(nod.s_10hz / L.s_10hz);
            std::printf("%-32s %10.4f %10.2f %10.2f %10.2f %12.2f %12.2f %8.4f\n", L.name.c_str(), L.s_peak, L.s_peak_hz,
                        db(L.s_1hz), db(L.s_10hz), i1, i10, L.rs_k_max);
            j["loops"].push_back({{"name", L.name},
                                  {"closed_loop_abscissa", L.abscissa},
                                  {"s_peak", L.s_peak},
                                  {"s_peak_db", db(L.s_peak)},
                                  {"s_peak_hz", L.s_peak_hz},
                                  {"s_1hz_db", db(L.s_1hz)},
                                  {"s_10hz_db", db(L.s_10hz)},
                                  {"improvement_1hz_db", i1},
                                  {"improvement_10hz_db", i10},
                                  {"rs_k_max", num_or_str(L.rs_k_max)},
                                  {"controller_order", L.controller.nx()}});
        }
        ctx.write_data("baseline.json", j.dump(2) + "\n");

        const LoopNumbers& cl = b.loops[1];
        const LoopNumbers& ls = b.loops[2];
        const std::string summary = "classical: ||S||inf " + f(cl.s_peak) + ", |S(1 Hz)| " + f(db(cl.s_1hz)) +
                                    " dB, k_max " + f(cl.rs_k_max) + "; loop-shaping (b): ||S||inf " + f(ls.s_peak) +
                                    ", |S(1 Hz)| " + f(db(ls.s_1hz)) + " dB, k_max " + f(ls.rs_k_max) +
                                    " (k_max >= 1: stable on the box)";

        const double q0 = b.Qc.num.back() / b.Qc.den.back();
        ctx.claims.add({"baseline_q_dc_gain", "baseline (not in the paper)", "Q_c(0) of the binomial Q-filter", "", 1.0, q0,
                        0.0, "exact by construction: both constant coefficients are 1", Comparison::Within, "invariant",
                        "reproduced", ""});
        ctx.claims.add({"baseline_q_relative_degree", "baseline, Eq. (11)",
                        "relative degree of Q_c minus that of G_x (Q P_n^-1 proper needs >= 0)", "", 0.0,
                        static_cast<double>(relative_degree(b.Qc) - relative_degree(plant_tf())), 0.0,
                        "integer, no tolerance", Comparison::AtLeast, "invariant", "reproduced", ""});
        ctx.claims.add({"baseline_q_cutoff_hz", "baseline (not in the paper)",
                        "-3 dB frequency of Q_c measured on its realization vs the target", "Hz", kBaselineCutoffHz,
                        b.qc_cutoff_hz, 1e-9 * kBaselineCutoffHz,
                        "two bisections to ~1e-13 relative; the sectioned realization of a triple pole adds ~1e-11 "
                        "to |Q|; 1e-9 relative leaves margin",
                        Comparison::Within, "invariant", "reproduced",
                        "tau = " + f(b.tau, 6) + " s; the loop-shaping Q of Eq. (10) has its -3 dB point at " +
                            f(b.q_ls_cutoff_hz) + " Hz"});
        ctx.claims.add({"baseline_closed_loop_stable", "baseline, Fig. 1(b)",
                        "max Re of the nominal closed-loop poles, classical DOB with K_x", "rad/s", 0.0, cl.abscissa, 0.0,
                        "strict stability: no tolerance", Comparison::AtMost, "invariant", "reproduced", summary});
        // S = (1 − Q)(1 − G K_x)^-1 for the nominal plant, checked pointwise on a grid.
        const FrequencyResponse fs(cl.S), f1q(to_ss(binomial_one_minus_q(kBaselineOrder, kBaselineRelDegree, b.tau))), fx(output_sensitivity(case_study().Gx, paper_design().x.K));
        double worst = 0.0;
        for (double w : logspace(-1.0, 5.0, 121)) {
            const std::complex<double> want = f1q.at(w)(0, 0) * fx.at(w)(0, 0);
            worst = std::max(worst, std::abs(fs.at(w)(0, 0) - want) / std::max(std::abs(want), 1e-300));
        }
        ctx.claims.add({"baseline_sensitivity_identity", "baseline, Fig. 1(b)",
                        "max relative |S - (1 - Q_c)(1 - G_x K_x)^-1| over 0.1..1e5 rad/s", "", 0.0, worst, 1e-5,
                        "1 - Q_c from its exact coefficients; the loop holds a defective (triple) hidden mode at -1/tau "
                        "(zeros of (1 - Q)^-1 cancelling poles of Q P_n^-1), sensitivity eps^(1/3) ~ 6e-6: 1e-5",
                        Comparison::AtMost, "invariant", "reproduced", "measured " + f(worst, 3)});
    });
}
