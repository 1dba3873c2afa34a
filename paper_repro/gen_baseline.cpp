// gen_baseline: the classical DOB baseline (binomial Q_{3,2}, −3 dB at 50 Hz, nominal-inverse
// structure) beside the loop-shaping DOB of the paper on the case study, same K_x.
//
// The paper states nothing about a classical DOB, so there are no "paper" rows: the numbers
// (‖S‖∞, |S| at 1 and 10 Hz, the brute-force RS margin on the ωn ±15 %, ζ ±5 % box) go to
// data/baseline.json and to the notes; the ledger rows are invariants of the construction:
// baseline_q_dc_gain, baseline_q_relative_degree, baseline_q_cutoff_hz,
// baseline_closed_loop_stable, baseline_sensitivity_identity.
//
// Time domain, under the conditions of Figs. 6/7 (baseline_time_study(): same disturbance,
// 40 kHz, discretization and steady-state window as gen_fig7): data baseline_step.dat,
// baseline_steady.dat, baseline_time.json, baseline_sensitivity.dat (figures/baseline_*.gp);
// invariant rows baseline_sd_loop_stable, baseline_settled_in_window, baseline_track_err_nm
// (the 40 kHz error against the continuous loop; its note compares it with no DOB and the
// loop-shaping DOB), baseline_sd_vs_ct.
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

#include "analysis/freqresp.hpp"
#include "analysis/frequency_grid.hpp"
#include "baseline.hpp"
#include "case_study.hpp"
#include "design.hpp"
#include "generator.hpp"
#include "synthesis/classical_dob.hpp"
#include "synthesis/loop_shaping.hpp"
#include "time_study.hpp"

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
                        "holds", ""});
        ctx.claims.add({"baseline_q_relative_degree", "baseline, Eq. (11)",
                        "relative degree of Q_c minus that of G_x (Q P_n^-1 proper needs >= 0)", "", 0.0,
                        static_cast<double>(relative_degree(b.Qc) - relative_degree(plant_tf())), 0.0,
                        "integer, no tolerance", Comparison::AtLeast, "invariant", "holds", ""});
        ctx.claims.add({"baseline_q_cutoff_hz", "baseline (not in the paper)",
                        "-3 dB frequency of Q_c measured on its realization vs the target", "Hz", kBaselineCutoffHz,
                        b.qc_cutoff_hz, 1e-9 * kBaselineCutoffHz,
                        "two bisections to ~1e-13 relative; the sectioned realization of a triple pole adds ~1e-11 "
                        "to |Q|; 1e-9 relative leaves margin",
                        Comparison::Within, "invariant", "holds",
                        "tau = " + f(b.tau, 6) + " s; the loop-shaping Q of Eq. (10) has its -3 dB point at " +
                            f(b.q_ls_cutoff_hz) + " Hz"});
        ctx.claims.add({"baseline_closed_loop_stable", "baseline, Fig. 1(b)",
                        "max Re of the nominal closed-loop poles, classical DOB with K_x", "rad/s", 0.0, cl.abscissa, 0.0,
                        "strict stability: no tolerance", Comparison::AtMost, "invariant", "holds", summary});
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
                        Comparison::AtMost, "invariant", "holds", "measured " + f(worst, 3)});

        // --- sensitivities side by side (figures/baseline_sensitivity.gp) ---------------------
        {
            std::string dat = "# |S(jw)| d_out -> y [dB], nominal plant G_x, same K_x in every loop\n# f_Hz";
            std::vector<FrequencyResponse> frs;
            for (const LoopNumbers& L : b.loops) {
                frs.emplace_back(L.S);
                std::string col = L.name;
                for (char& ch : col)
                    if (ch == ' ' || ch == ',' || ch == '(' || ch == ')') ch = '_';
                dat += " " + col;
            }
            dat += "\n";
            // 0.1 Hz .. 10 kHz: 501 log points plus the lightly damped poles and zeros of every S
            // (the plant's mode is a notch of each: frequency_grid.hpp)
            std::vector<const StateSpace*> ss;
            for (const LoopNumbers& L : b.loops) ss.push_back(&L.S);
            const std::vector<double> fgrid = to_hz(frequency_grid(ss, std::log10(2.0 * std::numbers::pi * 0.1),
                                                                   std::log10(2.0 * std::numbers::pi * 1e4), 501));
            for (double fhz : fgrid) {
                char line[64];
                std::snprintf(line, sizeof line, "%.6g", fhz);
                dat += line;
                for (const FrequencyResponse& fr : frs) {
                    std::snprintf(line, sizeof line, " %.6f", db(std::abs(fr.at(2.0 * std::numbers::pi * fhz)(0, 0))));
                    dat += line;
                }
                dat += "\n";
            }
            ctx.write_data("baseline_sensitivity.dat", dat);
        }

        // --- time domain under the conditions of Figs. 6/7 -----------------------------------
        const BaselineTimeStudy ts = baseline_time_study(cl.controller);
        std::printf("time study: steady state from t = %.4f s, corner %.4f Hz (as gen_fig7)\n", ts.t_steady, ts.corner_hz);
        nlohmann::json jt;
        jt["steady_state_from_s"] = ts.t_steady;
        jt["corner_hz"] = ts.corner_hz;
        jt["disturbance_seed"] = kDisturbanceSeed;
        for (const BaselineTimeLoop& L : ts.loops) {
            std::printf("%-32s order %3ld  max|eig| %.9f  settle %.4f s  err %.4f nm (continuous %.4f nm)  |y_sd - y_ct| "
                        "%.3g nm (bound %.3g)\n",
                        L.name.c_str(), static_cast<long>(L.controller_order), L.rho, L.settle_s, L.err * 1e9,
                        L.err_ct * 1e9, L.agree * 1e9, L.agree_tol * 1e9);
            jt["loops"].push_back({{"name", L.name},
                                   {"discrete_controller_order", L.controller_order},
                                   {"closed_loop_max_abs_eig", L.rho},
                                   {"settling_time_s", L.settle_s},
                                   {"steady_error_nm", L.err * 1e9},
                                   {"steady_error_continuous_nm", L.err_ct * 1e9},
                                   {"sd_vs_ct_nm", L.agree * 1e9},
                                   {"sd_vs_ct_bound_nm", L.agree_tol * 1e9}});
        }
        ctx.write_data("baseline_time.json", jt.dump(2) + "\n");
        const BaselineTimeLoop& t_nod = ts.loops[0];
        const BaselineTimeLoop& t_lsb = ts.loops[1];
        const BaselineTimeLoop& t_lsa = ts.loops[2];
        const BaselineTimeLoop& t_cl = ts.loops[3];
        {
            std::string a = "# one-track step (100 nm) with the Fig. 6 disturbance (corner " + fixed(ts.corner_hz, 4) +
                            " Hz), 40 kHz sampled-data loops\n# t_s r_nm y_nodob_nm y_ls_b_nm y_ls_a_nm y_classical_nm d_nm\n";
            for (Index k = 0; k < t_nod.sd.kept(); k += (k < 2000 ? 1 : 100)) {
                char line[200];
                std::snprintf(line, sizeof line, "%.6f %.4f %.6f %.6f %.6f %.6f %.6f\n", t_nod.sd.t[static_cast<std::size_t>(k)],
                              t_nod.sd.r(0, k) * 1e9, t_nod.sd.y(0, k) * 1e9, t_lsb.sd.y(0, k) * 1e9, t_lsa.sd.y(0, k) * 1e9,
                              t_cl.sd.y(0, k) * 1e9, t_nod.sd.d(0, k) * 1e9);
                a += line;
            }
            ctx.write_data("baseline_step.dat", a);
            std::string e = "# steady-state error y - r [nm] for t >= " + fixed(ts.t_steady, 4) +
                            " s (every 20th sample)\n# t_s e_nodob_nm e_ls_b_nm e_ls_a_nm e_classical_nm\n";
            for (Index k = 0; k < t_nod.sd.kept(); k += 20) {
                if (t_nod.sd.t[static_cast<std::size_t>(k)] < ts.t_steady) continue;
                auto err = [&](const SimulationRecord& r) { return (r.y(0, k) - r.r(0, k)) * 1e9; };
                char line[200];
                std::snprintf(line, sizeof line, "%.6f %.6f %.6f %.6f %.6f\n", t_nod.sd.t[static_cast<std::size_t>(k)],
                              err(t_nod.sd), err(t_lsb.sd), err(t_lsa.sd), err(t_cl.sd));
                e += line;
            }
            ctx.write_data("baseline_steady.dat", e);
            // running max |y - r| from the window start (full rate, every 20th sample written)
            std::vector<std::vector<double>> env;
            for (const BaselineTimeLoop* L : {&t_nod, &t_lsb, &t_lsa, &t_cl}) env.push_back(running_max_error(L->sd, ts.t_steady));
            std::string ev = "# running max |y - r| [nm] from t = " + fixed(ts.t_steady, 4) +
                             " s\n# t_s nodob ls_b ls_a classical\n";
            for (Index k = 0; k < t_nod.sd.kept(); ++k) {
                if (t_nod.sd.t[static_cast<std::size_t>(k)] < ts.t_steady || (k % 20 != 0 && k + 1 != t_nod.sd.kept())) continue;
                const auto kk = static_cast<std::size_t>(k);
                char line[200];
                std::snprintf(line, sizeof line, "%.6f %.6f %.6f %.6f %.6f\n", t_nod.sd.t[kk], env[0][kk] * 1e9,
                              env[1][kk] * 1e9, env[2][kk] * 1e9, env[3][kk] * 1e9);
                ev += line;
            }
            ctx.write_data("baseline_envelope.dat", ev);
            GnuplotVars v;
            v.set("t_ss", ts.t_steady)
                .set("corner_hz", ts.corner_hz)
                .set("err_nodob", t_nod.err * 1e9)
                .set("err_ls_b", t_lsb.err * 1e9)
                .set("err_ls_a", t_lsa.err * 1e9)
                .set("err_classical", t_cl.err * 1e9)
                .set("settle_classical", t_cl.settle_s)
                .set("claim_dob_nm", kDobClaim * 1e9)
                .set("claim_nodob_nm", kNoDobClaim * 1e9)
                .set("steady_band_nm", kSteadyBand * 1e9);
            ctx.write_gp_vars("baseline_labels.gp", v);
        }
        const std::string tsum = "steady-state max|y - r| for t >= " + fixed(ts.t_steady, 4) + " s (window of Fig. 7), corner " +
                                 fixed(ts.corner_hz, 4) + " Hz: no DOB " + fixed(t_nod.err * 1e9, 3) + " nm, loop-shaping (b) " +
                                 fixed(t_lsb.err * 1e9, 3) + " nm, (a) " + fixed(t_lsa.err * 1e9, 3) + " nm, classical " +
                                 fixed(t_cl.err * 1e9, 3) + " nm (continuous loop " + fixed(t_cl.err_ct * 1e9, 3) +
                                 " nm); classical settles into 0.1 nm at " + fixed(t_cl.settle_s, 4) + " s";
        ctx.claims.add({"baseline_sd_loop_stable", "baseline, Sec. 4 conditions",
                        "max |eig| of the 40 kHz classical DOB loop (ZOH plant, residualized+Tustin controller)", "", 1.0,
                        t_cl.rho, 0.0, "strict stability: no tolerance", Comparison::AtMost, "invariant", "holds",
                        "max |eig| = " + fixed(t_cl.rho, 9) + "; discrete controller order " +
                            std::to_string(t_cl.controller_order)});
        ctx.claims.add({"baseline_settled_in_window", "baseline, Sec. 4 conditions",
                        "disturbance-free settling time of the classical loop into 0.1 nm vs the start of the Fig. 7 "
                        "window (the window must not contain its step transient)",
                        "s", ts.t_steady, t_cl.settle_s, 0.0, "a time ordering: no tolerance", Comparison::AtMost,
                        "invariant", "holds", tsum});
        // The classical loop's error in the Fig. 7 window, checked against the same loop in
        // continuous time: |max|e_sd| − max|e_ct|| <= max|y_sd − y_ct| <= the sampling bound.
        // (Orderings against the other loops are not invariants — |1 − Q_c| exceeds 1 near the
        // cut-off — so they are measured in the note, not asserted.)
        ctx.claims.add({"baseline_track_err_nm", "baseline, Sec. 4 conditions",
                        "steady-state tracking error of the classical DOB loop at 40 kHz (paper column: the same loop "
                        "in continuous time, not a printed number)",
                        "nm", t_cl.err_ct * 1e9, t_cl.err * 1e9, t_cl.agree_tol * 1e9,
                        "first-order sampling effect as in gen_fig7 (bounds max|y_sd - y_ct|, hence the difference of "
                        "the two maxima): 2 max_k|y[k+1]-y[k]| of the continuous run",
                        Comparison::Within, "invariant", "holds",
                        tsum + "; classical minus loop-shaping (b): " + fixed((t_cl.err - t_lsb.err) * 1e9, 3) +
                            " nm, classical minus no DOB: " + fixed((t_cl.err - t_nod.err) * 1e9, 3) + " nm"});
        ctx.claims.add({"baseline_sd_vs_ct", "baseline, Sec. 4 conditions",
                        "max |y_sampled - y_continuous| of the classical DOB loop over the 10 s run", "nm", 0.0,
                        t_cl.agree * 1e9, t_cl.agree_tol * 1e9,
                        "first-order sampling effect as in gen_fig7: half a sample of lag times the sensitivity peak "
                        "(<= 2) = 2 max_k|y[k+1]-y[k]| of the continuous run",
                        Comparison::Within, "invariant", "holds",
                        "agreement " + sig(t_cl.agree * 1e9, 3) + " nm vs bound " + sig(t_cl.agree_tol * 1e9, 3) + " nm"});
    });
}
