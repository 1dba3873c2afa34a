// gen_fig7: Fig. 7 (Sec. 4): one-track (100 nm) step with the Fig. 6 output disturbance at
// 40 kHz, without DOB and with the DOB in both readings of Fig. 3 (dob.hpp), plus the
// controller-discretization study (why the fast modes are residualized before Tustin) and the
// continuous-time cross-check.
//
// Data: fig7a.dat (responses, 0–10 s), fig7b.dat (steady-state errors), fig7_discretization.json.
// Ledger rows: track_err_nodob_nm (calibrated: not a test), track_err_dob_nm (the test, reading
// (b)), track_err_dob_inner_nm (reading (a)), sample_rate_hz, and invariants (discrete closed
// loops stable, sampled-data vs continuous agreement).
#include <cmath>
#include <cstdio>
#include <string>

#include "analysis/freqresp.hpp"
#include "generator.hpp"
#include "synthesis/dob.hpp"
#include "time_study.hpp"

using namespace dobshape;
using namespace dobshape::paper;
using report::Comparison;

namespace {

std::string f(double v, int digits = 3) { return fixed(v, digits); }
std::string g(double v) { return sig(v, 3); }

double max_abs_eig(const StateSpace& s) { return s.poles().cwiseAbs().maxCoeff(); }

/// max over ω in [1, 0.5 π/Ts] rad/s of |S_d(e^{jωTs}) − S_c(jω)| / |S_c(jω)|, S = d → y.
double sensitivity_mismatch(const StateSpace& cl_d, const StateSpace& cl_c) {
    const std::vector<double> w = logspace(0.0, std::log10(0.5 * M_PI / sample_time()), 400);
    auto pick = [](const StateSpace& cl) {  // input d (1), output y (0)
        return StateSpace(cl.A, cl.B.col(1), cl.C.row(0), cl.D.block(0, 1, 1, 1), cl.Ts);
    };
    const auto hd = freqresp(pick(cl_d), w), hc = freqresp(pick(cl_c), w);
    double m = 0.0;
    for (std::size_t i = 0; i < w.size(); ++i) m = std::max(m, std::abs(hd[i](0, 0) - hc[i](0, 0)) / std::abs(hc[i](0, 0)));
    return m;
}

}  // namespace

int main(int argc, char** argv) {
    return run_generator(argc, argv, "gen_fig7", [](GeneratorContext& ctx) {
        const std::vector<LoopCase> cases{LoopCase::NoDob, LoopCase::InnerLoop, LoopCase::Classical};
        const Fig7Setup& fig7 = fig7_setup();  // window start, calibrated corner, disturbance
        const double t_ss = fig7.t_steady, fc = fig7.corner_hz;
        const Scenario sc = fig7.scenario();

        // --- 1. how the controller is brought to 40 kHz ------------------------------------
        nlohmann::json disc;
        std::printf("controller discretization (Ts = 1/40 kHz):\n");
        std::printf("%-16s %-20s %8s %16s %14s %14s\n", "case", "method", "order", "max|eig| loop", "S mismatch",
                    "err (nm)");
        for (LoopCase c : cases) {
            const StateSpace cl_c = dob_closed_loop(case_study().Gx, continuous_controller(c));
            for (auto m : {ControllerDiscretization::ResidualizeTustin, ControllerDiscretization::Tustin,
                           ControllerDiscretization::Zoh}) {
                const DiscreteController dc = discrete_controller(c, m);
                const SampledDataLoop loop(case_study().Gx, dc.K);
                const StateSpace cl_d = loop.closed_loop();
                const double rho = max_abs_eig(cl_d);
                const double mis = sensitivity_mismatch(cl_d, cl_c);
                const double err = rho < 1.0 ? max_tracking_error(simulate_case(loop, sc), t_ss)
                                             : std::numeric_limits<double>::quiet_NaN();
                // the controller pole closest to z = -1 (Tustin's image of the fast modes)
                const VectorXcd pk = dc.K.poles();
                double near_minus1 = 2.0;
                for (Index i = 0; i < pk.size(); ++i) near_minus1 = std::min(near_minus1, std::abs(pk[i] + 1.0));
                std::vector<double> removed;
                for (Index i = 0; i < dc.residualized_poles.size(); ++i) removed.push_back(dc.residualized_poles[i].real());
                disc[to_string(c)][to_string(m)] = {{"controller_order", dc.K.nx()},
                                                    {"closed_loop_max_abs_eig", rho},
                                                    {"sensitivity_rel_mismatch", mis},
                                                    {"controller_pole_distance_to_minus1", near_minus1},
                                                    {"residualized_poles_real", removed},
                                                    {"steady_error_nm", err * 1e9}};
                std::printf("%-16s %-20s %8ld %16.9f %14.3g %14.4f\n", to_string(c).c_str(), to_string(m).c_str(),
                            static_cast<long>(dc.K.nx()), rho, mis, err * 1e9);
            }
        }
        ctx.write_data("fig7_discretization.json", disc.dump(2) + "\n");

        // --- 2. the Fig. 7 runs (default discretization) and the continuous cross-check ----
        std::vector<SimulationRecord> sd, ct;
        std::vector<double> err, err_ct, agree, agree_tol, rho;
        for (LoopCase c : cases) {
            const SampledDataLoop loop = sampled_loop(c);
            rho.push_back(max_abs_eig(loop.closed_loop()));
            sd.push_back(simulate_case(loop, sc));
            ct.push_back(simulate_case_continuous(c, sc));
            err.push_back(max_tracking_error(sd.back(), t_ss));
            err_ct.push_back(max_tracking_error(ct.back(), t_ss));
            // agreement over the whole run, and the first-order bound on the sampling effect:
            // a controller that acts half a sample late shifts y by about half its per-sample
            // change; the loop's sensitivity amplifies it by at most its peak (the 6 dB = 2
            // specification of Sec. 4), so |y_sd − y_ct| <= 2 · max_k |y_ct[k+1] − y_ct[k]|.
            double a = 0.0, dy = 0.0;
            for (Index j = 0; j < sd.back().kept(); ++j) a = std::max(a, std::abs(sd.back().y(0, j) - ct.back().y(0, j)));
            for (Index j = 0; j + 1 < ct.back().kept(); ++j)
                dy = std::max(dy, std::abs(ct.back().y(0, j + 1) - ct.back().y(0, j)));
            agree.push_back(a);
            agree_tol.push_back(2.0 * dy);
        }
        std::printf("steady state from t = %.4f s, corner %.4f Hz\n", t_ss, fc);
        for (std::size_t i = 0; i < cases.size(); ++i)
            std::printf("%-16s max|eig| %.9f  err %.4f nm (continuous loop %.4f nm)  |y_sd - y_ct| %.3g nm (bound %.3g)\n",
                        to_string(cases[i]).c_str(), rho[i], err[i] * 1e9, err_ct[i] * 1e9, agree[i] * 1e9,
                        agree_tol[i] * 1e9);

        // fig7a: full rate for the first 50 ms (the step), every 100th sample after
        std::string a = "# Fig. 7(a): one-track step (100 nm) with the Fig. 6 disturbance (corner " + f(fc, 4) +
                        " Hz), 40 kHz sampled-data loops\n# t_s r_nm y_nodob_nm y_dob_inner_nm y_dob_classical_nm d_nm\n";
        for (Index k = 0; k < sc.steps; k += (k < 2000 ? 1 : 100)) {
            char line[200];
            std::snprintf(line, sizeof line, "%.6f %.4f %.6f %.6f %.6f %.6f\n", sd[0].t[static_cast<std::size_t>(k)],
                          sd[0].r(0, k) * 1e9, sd[0].y(0, k) * 1e9, sd[1].y(0, k) * 1e9, sd[2].y(0, k) * 1e9,
                          sd[0].d(0, k) * 1e9);
            a += line;
        }
        ctx.write_data("fig7a.dat", a);
        std::string b = "# Fig. 7(b): steady-state error y - r for t >= " + f(t_ss, 4) +
                        " s (every 20th sample)\n# t_s e_nodob_nm e_dob_inner_nm e_dob_classical_nm "
                        "e_nodob_continuous_nm e_dob_classical_continuous_nm\n";
        for (Index k = 0; k < sc.steps; k += 20) {
            if (sd[0].t[static_cast<std::size_t>(k)] < t_ss) continue;
            auto e = [&](const SimulationRecord& r) { return (r.y(0, k) - r.r(0, k)) * 1e9; };
            char line[200];
            std::snprintf(line, sizeof line, "%.6f %.6f %.6f %.6f %.6f %.6f\n", sd[0].t[static_cast<std::size_t>(k)],
                          e(sd[0]), e(sd[1]), e(sd[2]), e(ct[0]), e(ct[2]));
            b += line;
        }
        ctx.write_data("fig7b.dat", b);

        // Fig. 7(b) envelopes: running max |y - r| from the window start, at the full 40 kHz rate
        // (written every 20th sample); the last value of each is the ledger's error.
        {
            const std::vector<const SimulationRecord*> recs{&sd[0], &sd[1], &sd[2], &ct[0], &ct[2]};
            std::vector<double> run(recs.size(), 0.0);
            std::string env = "# Fig. 7(b): running max |y - r| [nm] from t = " + f(t_ss, 4) +
                              " s (40 kHz, every 20th sample written)\n# t_s nodob dob_inner dob_classical "
                              "nodob_continuous dob_classical_continuous\n";
            double ct_sd_nodob = 0.0, ct_sd_classical = 0.0;  // max |e_sd - e_ct| in the window
            for (Index k = 0; k < sc.steps; ++k) {
                if (sd[0].t[static_cast<std::size_t>(k)] < t_ss) continue;
                for (std::size_t i = 0; i < recs.size(); ++i)
                    run[i] = std::max(run[i], std::abs(recs[i]->y(0, k) - recs[i]->r(0, k)));
                ct_sd_nodob = std::max(ct_sd_nodob, std::abs(sd[0].y(0, k) - ct[0].y(0, k)));
                ct_sd_classical = std::max(ct_sd_classical, std::abs(sd[2].y(0, k) - ct[2].y(0, k)));
                if (k % 20 != 0 && k + 1 != sc.steps) continue;
                char line[200];
                std::snprintf(line, sizeof line, "%.6f %.6f %.6f %.6f %.6f %.6f\n", sd[0].t[static_cast<std::size_t>(k)],
                              run[0] * 1e9, run[1] * 1e9, run[2] * 1e9, run[3] * 1e9, run[4] * 1e9);
                env += line;
            }
            ctx.write_data("fig7b_envelope.dat", env);

            // Fig. 7(a): do the curves lie on top of each other at the plot's scale? The figure
            // says so when the largest difference over the run is below 1 % of the plotted range
            // (0..160 nm: 1.6 nm, about the width of a line in the 900 px figure).
            double d_ab = 0.0, d_0b = 0.0, y_lo = 0.0, y_hi = 0.0;
            for (Index k = 0; k < sc.steps; ++k) {
                d_ab = std::max(d_ab, std::abs(sd[1].y(0, k) - sd[2].y(0, k)));
                d_0b = std::max(d_0b, std::abs(sd[0].y(0, k) - sd[2].y(0, k)));
                for (const SimulationRecord* r : {&sd[0], &sd[1], &sd[2]}) {
                    y_lo = std::min(y_lo, r->y(0, k));
                    y_hi = std::max(y_hi, r->y(0, k));
                }
            }
            const double overlap_thr = 0.01 * 160e-9;
            auto overlap_text = [&](double d, const std::string& first, const std::string& bname) {
                return d < overlap_thr ? first + " lies under " + bname + " (max difference " + f(d * 1e9, 2) + " nm)"
                                       : first + " and " + bname + " differ by up to " + f(d * 1e9, 2) + " nm";
            };
            GnuplotVars v;
            v.set("t_ss", t_ss)
                .set("corner_hz", fc)
                .set("err_nodob", err[0] * 1e9)
                .set("err_inner", err[1] * 1e9)
                .set("err_classical", err[2] * 1e9)
                .set("err_nodob_ct", err_ct[0] * 1e9)
                .set("err_classical_ct", err_ct[2] * 1e9)
                .set("claim_dob_nm", kDobClaim * 1e9)
                .set("claim_nodob_nm", kNoDobClaim * 1e9)
                .set("steady_band_nm", kSteadyBand * 1e9)
                .set("ct_vs_sd_nodob_nm", ct_sd_nodob * 1e9)
                .set("ct_vs_sd_classical_nm", ct_sd_classical * 1e9)
                .set("y_min_nm", y_lo * 1e9)
                .set("y_max_nm", y_hi * 1e9)
                .set("overlap_threshold_nm", overlap_thr * 1e9)
                .set_text("overlap_ab_text", overlap_text(d_ab, "DOB (a)", "DOB (b)"))
                .set_text("overlap_0b_text", overlap_text(d_0b, "without DOB", "DOB (b)"));
            ctx.write_gp_vars("fig7_labels.gp", v);
            std::printf("fig7a overlap: |y_a - y_b| <= %.3f nm, |y_0 - y_b| <= %.3f nm; window: |e_sd - e_ct| <= %.3f nm (no DOB), %.3f nm (b)\n",
                        d_ab * 1e9, d_0b * 1e9, ct_sd_nodob * 1e9, ct_sd_classical * 1e9);
        }
        ctx.write_data("fig7_summary.json",
                       nlohmann::json{{"corner_hz", fc},
                                      {"steady_state_from_s", t_ss},
                                      {"err_nm", {{"no_dob", err[0] * 1e9}, {"dob_inner_loop", err[1] * 1e9}, {"dob_classical", err[2] * 1e9}}},
                                      {"err_continuous_nm",
                                       {{"no_dob", err_ct[0] * 1e9}, {"dob_inner_loop", err_ct[1] * 1e9}, {"dob_classical", err_ct[2] * 1e9}}}}
                               .dump(2) +
                           "\n");

        // --- 3. ledger -------------------------------------------------------------------------
        const double Ts = sampled_loop(LoopCase::Classical).sample_time();
        ctx.claims.add({"sample_rate_hz", "Sec. 4", "sample rate of the discrete controllers and the ZOH plant (an input)",
                        "Hz", kSampleRateHz, 1.0 / Ts, kSampleRateHz * 4 * std::numeric_limits<double>::epsilon(),
                        "1/(1/40000) in floating point: a few ulps", Comparison::Within, "input", "input as printed",
                        "an input: Ts = 1/40 kHz for c2d of the plant (ZOH) and the controllers (residualize, Tustin)"});
        const std::string window = "max|y - r| for t >= " + f(t_ss, 4) +
                                   " s (after the disturbance-free step error stays below 0.1 nm), 10 s run, 40 kHz";
        ctx.claims.add({"track_err_nodob_nm", "Sec. 4, Fig. 7", "steady-state tracking error without DOB", "nm",
                        kNoDobClaim * 1e9, err[0] * 1e9, 0.5, "13 nm printed to the nanometre: half a unit",
                        Comparison::Within, "calibrated", "calibrated",
                        "CALIBRATED, not a test: the disturbance spectrum is not given, so its corner f_c = " + f(fc, 4) +
                            " Hz was chosen (bisection) so that this error equals 13 nm; " + window +
                            ". Continuous-time loop on the same disturbance: " + f(err_ct[0] * 1e9) + " nm"});
        ctx.claims.add({"track_err_dob_nm", "Sec. 4, Fig. 7", "steady-state tracking error with DOB, reading (b) of Fig. 3",
                        "nm", kDobClaim * 1e9, err[2] * 1e9, 0.0, "a strict bound stated in the text (less than 1 nm)",
                        Comparison::AtMost, "paper", "not reproduced",
                        "the test: same disturbance as the calibrated no-DOB row; classical DOB (Fig. 1(b) structure) " +
                            f(err[2] * 1e9) + " nm, " + window + ". Continuous loop " + f(err_ct[2] * 1e9) +
                            " nm; reading (a) " + f(err[1] * 1e9) +
                            " nm. Why: the Q of the printed weights has |Q(0)| < 1 (q_dc_gain_db: no integral action, "
                            "forensics_q_dc_printed), so the DOB removes only part of the low-frequency disturbance"});
        ctx.claims.add({"track_err_dob_inner_nm", "Sec. 4, Fig. 7",
                        "steady-state tracking error with DOB, reading (a) of Fig. 3 (inner loop)", "nm", kDobClaim * 1e9,
                        err[1] * 1e9, 0.0, "a strict bound stated in the text (less than 1 nm)", Comparison::AtMost, "paper",
                        "not reproduced",
                        "reading (a): " + f(err[1] * 1e9) + " nm on the calibrated disturbance; continuous loop " +
                            f(err_ct[1] * 1e9) +
                            " nm. Why: as track_err_dob_nm, |Q(0)| < 1 (forensics_q_dc_printed)"});
        for (std::size_t i = 0; i < cases.size(); ++i) {
            ctx.claims.add({"sd_loop_stable_" + to_string(cases[i]), "Sec. 4",
                            "max |eig| of the 40 kHz closed loop (ZOH plant, residualized+Tustin controller)", "", 1.0,
                            rho[i], 0.0, "strict stability: no tolerance", Comparison::AtMost, "invariant", "holds",
                            "max |eig| = " + f(rho[i], 9)});
            ctx.claims.add({"sd_vs_ct_" + to_string(cases[i]), "Sec. 4",
                            "max |y_sampled - y_continuous| over the 10 s run (same r, d held per sample)", "nm", 0.0,
                            agree[i] * 1e9, agree_tol[i] * 1e9,
                            "first-order sampling effect: half a sample of lag times the sensitivity peak (<= 2, the 6 dB "
                            "spec of Sec. 4) = 2 max_k|y[k+1]-y[k]| of the continuous run",
                            Comparison::Within, "invariant", "holds",
                            "agreement " + g(agree[i] * 1e9) + " nm vs bound " + g(agree_tol[i] * 1e9) + " nm"});
        }
    });
}
