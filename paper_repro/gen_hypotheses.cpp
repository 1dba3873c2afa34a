// gen_hypotheses: two hypotheses about how the paper's Figs. 7-9 were computed (hypotheses.hpp).
//
//  1. "Figs. 7-9 were computed with the printed Eq. (15)": the printed Q in the classical DOB
//     (reading (b) of Fig. 3, u = (1 - Q)^-1 (u_x - Q G^-1 y)) beside the paper's K_x, under the
//     Fig. 6/7 conditions (the calibrated disturbance, 40 kHz, residualize + Tustin, the same
//     window), the Fig. 8 sensitivity and the Fig. 9 mixed mu and brute-force margin.
//  2. "The authors' W_DOB1 had integral action": the printed W_DOB1 with its denominator's
//     constant term set to 0 (a pole at s = 0; the other changes tried are in hyp_integral.json
//     and have one row each), designed by the same procedure at 1.1 gamma_min.
//
// Data: hyp_printed_q_fig7b.dat (error and running max of the printed-Q loop), hyp_printed_q_fig8.dat,
// hyp_printed_q_fig9.dat, hyp_integral.json, hyp_labels.gp (the numbers of the overlays on Figs. 7-9).
// Rows: forensics_printed_q_* and forensics_integral_w_* (kind forensics), and invariants.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "analysis/dob_analysis.hpp"
#include "analysis/freqresp.hpp"
#include "design.hpp"
#include "generator.hpp"
#include "hypotheses.hpp"
#include "lti/interconnect.hpp"
#include "synthesis/dob.hpp"
#include "synthesis/loop_shaping.hpp"
#include "synthesis/ncf.hpp"
#include "time_study.hpp"

using namespace dobshape;
using namespace dobshape::paper;
using report::Comparison;
namespace hy = dobshape::paper::hypotheses;
using cd = std::complex<double>;

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
std::string f(double v, int digits = 3) { return fixed(v, digits); }
std::string g(double v, int digits = 4) { return sig(v, digits); }

const std::string kAbout = "'about 4dB': read as 4 dB to the nearest dB, half a unit = 0.5 dB (as s_peak_db)";
const std::string kStrictErr = "a strict bound stated in the text (less than 1 nm), as track_err_dob_nm";
const std::string kStrictMu = "the paper states a strict bound (SSV below 1), no rounding involved (as mu_peak_upper)";
const std::string kStrictK = "mu < 1 (strict) is equivalent to k_max > 1; k bisected to machine precision (as rs_margin_bruteforce)";

/// The bracket invariants of a robust_numbers() result (the brute force between the bounds).
void add_bracket(report::ClaimSet& claims, const std::string& id, const std::string& what, const hy::RobustNumbers& r) {
    const double ik = 1.0 / r.ray.k_max;
    claims.add({id + "_upper", "Fig. 9 (forensics, ours)", "1/k_max (brute force) <= mu upper peak, " + what, "",
                r.sweep.peak_upper, ik, 1e-6 * ik, "k_max bisected to machine precision; eigenvalue sign decisions ~1e-9 relative",
                Comparison::AtMost, "invariant", "holds", "1/k_max = " + f(ik, 6) + ", upper peak " + f(r.sweep.peak_upper, 6)});
    claims.add({id + "_lower", "Fig. 9 (forensics, ours)", "1/k_max (brute force) >= mu lower peak, " + what, "",
                r.sweep.peak_lower, ik, 1e-6 * ik, "k_max bisected to machine precision; eigenvalue sign decisions ~1e-9 relative",
                Comparison::AtLeast, "invariant", "holds", "1/k_max = " + f(ik, 6) + ", lower peak " + f(r.sweep.peak_lower, 6)});
}

}  // namespace

int main(int argc, char** argv) {
    return run_generator(argc, argv, "gen_hypotheses", [](GeneratorContext& ctx) {
        const CaseStudy& cs = case_study();
        const PaperDesign& pd = paper_design();
        const Fig7Setup& fig7 = fig7_setup();  // the window, the calibrated corner and the disturbance of gen_fig7
        const Scenario sc = fig7.scenario();
        const std::string window = "max|y - r| for t >= " + f(fig7.t_steady, 4) + " s, 10 s run, 40 kHz (ZOH plant; controller "
                                   "residualized above Nyquist, then Tustin), the Fig. 7 disturbance (corner " +
                                   f(fig7.corner_hz, 4) + " Hz, calibrated on the no-DOB 13 nm, seed " +
                                   std::to_string(kDisturbanceSeed) + ")";
        const std::size_t n_mu = 200;  // base log points of the mu grid (plus refinement at modes and peaks)
        const int n_rays = 72;
        const std::string mu_cond = "mixed real mu, Delta = diag(d1 I2, d2) for wn +-15 %, zeta +-5 %, " + std::to_string(n_mu) +
                                    " log points 1..1e5 rad/s refined at the modes and around the peaks (golden section at each peak)";

        // =========================== 1. the printed Eq. (15) Q ===========================
        const StateSpace Cq = hy::printed_q_classical_controller();
        const hy::SensitivityNumbers sq = hy::sensitivity_numbers(Cq);
        const hy::SensitivityNumbers s0 = hy::sensitivity_numbers(continuous_controller(LoopCase::NoDob));
        const hy::TrackingNumbers tq = hy::tracking_numbers(Cq, sc, fig7.t_steady);
        const hy::RobustNumbers rq = hy::robust_numbers(Cq, n_mu, n_rays);
        std::printf("printed Q, reading (b): controller order %ld; S peak %.4f dB at %.2f Hz; worst ratio f<=50 Hz %.4f dB; "
                    "1 Hz %.3f dB\n", static_cast<long>(Cq.nx()), sq.peak_db, sq.peak_hz, sq.lowfreq_worst_db, sq.ratio_1hz_db);
        std::printf("  tracking %.4f nm (continuous %.4f nm), max|eig| %.9f; mu up %.5f lo %.5f at %.3f Hz; k_max %.5f\n",
                    tq.err * 1e9, tq.err_ct * 1e9, tq.rho, rq.sweep.peak_upper, rq.sweep.peak_lower,
                    rq.sweep.w_peak_upper / kTwoPi, rq.ray.k_max);

        // the realization against Eq. (15) evaluated directly: S = (1 - Q)(1 - G K_x)^-1
        double real_err = 0.0;
        {
            const StateSpace S = hy::sensitivity_of_controller(Cq);
            const FrequencyResponse fs(S), fg(cs.Gx), fk(pd.x.K);
            const TransferFunction qp = q_printed_tf();
            for (const double fz : sq.f_hz) {
                const double w = kTwoPi * fz;
                const cd ref = (1.0 - qp(cd(0.0, w))) / (1.0 - fg.at(w)(0, 0) * fk.at(w)(0, 0));
                real_err = std::max(real_err, std::abs(fs.at(w)(0, 0) - ref) / std::abs(ref));
            }
        }

        // data for the overlays
        {
            std::string b = "# printed Eq. (15) Q in the classical DOB (hypothesis), 40 kHz: t_s e_nm running_max_nm (t >= " +
                            f(fig7.t_steady, 4) + " s, every 20th sample)\n";
            const std::vector<double> run = running_max_error(tq.sd, fig7.t_steady);
            for (Index k = 0; k < tq.sd.kept(); ++k) {
                const double t = tq.sd.t[static_cast<std::size_t>(k)];
                if (t < fig7.t_steady || (k % 20 != 0 && k + 1 != tq.sd.kept())) continue;
                char line[160];
                std::snprintf(line, sizeof line, "%.6f %.6f %.6f\n", t, (tq.sd.y(0, k) - tq.sd.r(0, k)) * 1e9,
                              run[static_cast<std::size_t>(k)] * 1e9);
                b += line;
            }
            ctx.write_data("hyp_printed_q_fig7b.dat", b);
            std::string s = "# printed Eq. (15) Q in the classical DOB (hypothesis): f_Hz |S| dB, 20 log10 |S/S_noDOB| dB\n";
            for (std::size_t i = 0; i < sq.f_hz.size(); ++i) {
                char line[120];
                std::snprintf(line, sizeof line, "%.8e %.6f %.6f\n", sq.f_hz[i], sq.s_db[i], sq.ratio_db[i]);
                s += line;
            }
            ctx.write_data("hyp_printed_q_fig8.dat", s);
            std::string m = "# printed Eq. (15) Q in the classical DOB (hypothesis): f_Hz mu_upper mu_lower\n";
            for (std::size_t i = 0; i < rq.sweep.w.size(); ++i) {
                char line[120];
                std::snprintf(line, sizeof line, "%.10e %.10e %.10e\n", rq.sweep.w[i] / kTwoPi, rq.sweep.bounds[i].upper.bound,
                              rq.sweep.bounds[i].lower.bound);
                m += line;
            }
            ctx.write_data("hyp_printed_q_fig9.dat", m);
        }

        {
            // numbers the forensics page quotes: |S_DOB/S_noDOB| at 1 Hz, |1 - Q| at the disturbance's corner,
            // the printed W_DOB1's pole pair
            const TransferFunction qp = q_printed_tf(), w1 = w_dob1_tf();
            const double pmag = std::sqrt(w1.den[2] / w1.den[0]);
            ctx.write_data("hyp_printed_q.json",
                           nlohmann::json{{"ratio_1hz_db", sq.ratio_1hz_db},
                                          {"corner_hz", fig7.corner_hz},
                                          {"one_minus_q_at_corner", std::abs(1.0 - qp(cd(0.0, kTwoPi * fig7.corner_hz)))},
                                          {"w_dob1_pair_magnitude", pmag},
                                          {"w_dob1_pair_zeta", w1.den[1] / w1.den[0] / (2.0 * pmag)},
                                          {"track_err_nm", tq.err * 1e9},
                                          {"track_err_continuous_nm", tq.err_ct * 1e9}}
                                   .dump(2) +
                               "\n");
        }
        const std::string hyp1 = "hypothesis: Figs. 7-9 were computed with the printed Eq. (15) Q in the classical DOB (reading (b), "
                                 "u = (1-Q)^-1(u_x - Q G^-1 y)) beside K_x: ";
        ctx.claims.add({"forensics_printed_q_track_err_nm", "Sec. 4, Fig. 7 (forensics, ours)",
                        "steady-state tracking error with the printed Eq. (15) Q in the classical DOB, Fig. 7 conditions", "nm",
                        kDobClaim * 1e9, tq.err * 1e9, 0.0, kStrictErr, Comparison::AtMost, "forensics", "does not fit (not adopted)",
                        hyp1 + f(tq.err * 1e9) + " nm against 13 nm without DOB (continuous loop " + f(tq.err_ct * 1e9) + " nm); " +
                            window + ". The printed Q removes the disturbance only well below its 50 Hz cut-off: |S_DOB/S_noDOB| is " +
                            f(sq.ratio_1hz_db, 1) + " dB at 1 Hz, and the calibrated disturbance reaches " + f(fig7.corner_hz, 1) +
                            " Hz (forensics_dist_* for other disturbances)"});
        ctx.claims.add({"forensics_printed_q_s_peak_db", "Sec. 4, Fig. 8 (forensics, ours)",
                        "peak of |S| with the printed Eq. (15) Q in the classical DOB", "dB", 4.0, sq.peak_db, 0.5, kAbout,
                        Comparison::Within, "forensics", "does not fit (not adopted)",
                        hyp1 + f(sq.peak_db, 3) + " dB at " + f(sq.peak_hz, 1) + " Hz (K_x alone " + f(s0.peak_db, 3) +
                            " dB): the printed Q lowers the peak of K_x alone instead of raising it to about 4 dB"});
        ctx.claims.add({"forensics_printed_q_s_lowfreq_improvement", "Sec. 4, Fig. 8 (forensics, ours)",
                        "max over 0.1..50 Hz of 20 log10(|S_DOB|/|S_noDOB|) with the printed Eq. (15) Q in the classical DOB", "dB",
                        0.0, sq.lowfreq_worst_db, 0.0, "a qualitative statement: strict, no tolerance (as s_lowfreq_improvement)",
                        Comparison::AtMost, "forensics", "does not fit (not adopted)",
                        hyp1 + "worst " + f(sq.lowfreq_worst_db, 3) + " dB below 50 Hz (the printed Q's |1 - Q| exceeds 1 just below "
                        "its cut-off); " + f(sq.ratio_1hz_db, 2) + " dB at 1 Hz; same " + std::to_string(sq.f_hz.size()) +
                            "-point grid as Fig. 8"});
        ctx.claims.add({"forensics_printed_q_mu_upper", "Sec. 4, Fig. 9 (forensics, ours)",
                        "peak of the mixed mu upper bound with the printed Eq. (15) Q in the classical DOB", "", 1.0,
                        rq.sweep.peak_upper, 0.0, kStrictMu, Comparison::AtMost, "forensics", "does not fit (not adopted)",
                        hyp1 + "upper " + f(rq.sweep.peak_upper, 4) + ", lower " + f(rq.sweep.peak_lower, 4) + " at " +
                            f(rq.sweep.w_peak_upper / kTwoPi, 2) + " Hz; " + mu_cond});
        ctx.claims.add({"forensics_printed_q_mu_lower", "Sec. 4, Fig. 9 (forensics, ours)",
                        "peak of the certified mu lower bound with the printed Eq. (15) Q in the classical DOB", "", 1.0,
                        rq.sweep.peak_lower, 0.0, kStrictMu, Comparison::AtMost, "forensics", "does not fit (not adopted)",
                        hyp1 + "lower " + f(rq.sweep.peak_lower, 4) + " at " + f(rq.sweep.w_peak_lower / kTwoPi, 2) + " Hz"});
        ctx.claims.add({"forensics_printed_q_rs_margin", "Sec. 4, Fig. 9 (forensics, ours)",
                        "brute-force robust-stability margin k_max (box scale) with the printed Eq. (15) Q in the classical DOB", "",
                        1.0, rq.ray.k_max, 0.0, kStrictK, Comparison::AtLeast, "forensics", "does not fit (not adopted)",
                        hyp1 + "k_max = " + f(rq.ray.k_max, 4) + " from " + std::to_string(n_rays) + " rays (" +
                            std::to_string(rq.ray.evaluations) + " closed-loop eigenvalue problems of the directly perturbed plant): "
                            "stable only for |d(wn)/wn| < " + f(100.0 * kWnVariation * rq.ray.k_max, 2) + " %"});
        ctx.claims.add({"printed_q_realization", "Eq. (15) (ours)",
                        "max over the Fig. 8 grid of |S - (1 - Q_15)(1 - G K_x)^-1| / |(1 - Q_15)(1 - G K_x)^-1|: the classical-DOB "
                        "controller of the printed Q (zpk realization) against Eq. (15) evaluated directly", "", 0.0, real_err, 1e-7,
                        "polynomials of degree <= 6 from zpk, an exact integrator, the plant's 0.35 % damped mode: relative error "
                        "~ 1e3 eps x the conditioning (|1 - G K_x| down to 1e-2 near the mode), bounded by 1e-7",
                        Comparison::Within, "invariant", "holds", "relative error " + g(real_err, 3)});
        ctx.claims.add({"printed_q_discrete_stable", "Sec. 4 (ours)",
                        "max |eig| of the 40 kHz closed loop with the printed Eq. (15) Q (ZOH plant, residualized+Tustin controller)",
                        "", 1.0, tq.rho, 0.0, "strict stability: no tolerance", Comparison::AtMost, "invariant", "holds",
                        "max |eig| = " + f(tq.rho, 9) + " (the integrator of (1 - Q)^-1 maps to z = 1 - O(Ts); inside)"});
        add_bracket(ctx.claims, "printed_q_mu_bracket", "printed Eq. (15) Q, classical DOB", rq);

        // ==================== 2. an integrator in W_DOB1 (same procedure) ====================
        LoopShapingOptions opt;
        opt.gamma_factor = kGammaFactor;
        nlohmann::json jint = nlohmann::json::array();
        const std::vector<hy::WeightVariant> variants = hy::integral_w_dob1_variants();
        GnuplotVars v;
        for (std::size_t iv = 0; iv < variants.size(); ++iv) {
            const hy::WeightVariant& var = variants[iv];
            const bool primary = iv == 0;
            const LoopShapingDesign d = ncfsyn(cs.Gx, to_ss(var.w), cs.Wdob2, opt);
            // eps_max of the block-diagonal G_s of Eq. (12) with this W_DOB1 (the paper's 0.626 is of G_s)
            const double eps_gs = ncf_margin(append(d.Gs, pd.x.Gs)).eps_max;
            const QFilterAnalysis qa = analyze_q_filter(cs.Gx, d.K);
            const hy::CoefficientMatch cm = hy::q_coefficients_against_printed(qa.minimal.sys);
            const StateSpace Cb = dob_controller(cs.Gx, pd.x.K, &d.K, Fig3Reading::Classical);
            const StateSpace Ca = dob_controller(cs.Gx, pd.x.K, &d.K, Fig3Reading::InnerLoop);
            const hy::SensitivityNumbers sb = hy::sensitivity_numbers(Cb), sa = hy::sensitivity_numbers(Ca);
            const hy::TrackingNumbers tb = hy::tracking_numbers(Cb, sc, fig7.t_steady, primary);
            const hy::TrackingNumbers ta = hy::tracking_numbers(Ca, sc, fig7.t_steady, false);
            // K_DOB(0): an integrator shows as |K_DOB(j w)| growing as 1/w (evaluated at 1e-6 rad/s)
            const double kdob_lf = std::abs(FrequencyResponse(d.K).at(1e-6)(0, 0));
            std::printf("%-20s eps(G_s) %.4f (DOB channel %.4f)  Q dc %.4f dB fc %.2f Hz order %ld/%ld rd %d coef %.1f hu  "
                        "S (a) %.3f (b) %.3f dB  err (b) %.3f (a) %.3f nm\n",
                        var.id.c_str(), eps_gs, d.margin.eps_max, qa.dc_gain_db, qa.cutoff_hz, static_cast<long>(qa.minimal.order),
                        static_cast<long>(qa.reduced.order), qa.relative_degree, cm.worst_half_units, sa.peak_db, sb.peak_db,
                        tb.err * 1e9, ta.err * 1e9);
            nlohmann::json jv = {{"name", var.id},
                                 {"description", var.description},
                                 {"num", var.w.num},
                                 {"den", var.w.den},
                                 {"eps_max_gs", eps_gs},
                                 {"eps_max_dob_channel", d.margin.eps_max},
                                 {"gamma", d.gamma},
                                 {"abs_kdob_at_1e-6_rad_s", kdob_lf},
                                 {"q_dc_gain_db", qa.dc_gain_db},
                                 {"q_cutoff_hz", qa.cutoff_hz},
                                 {"q_order_minimal", qa.minimal.order},
                                 {"q_order_reduced", qa.reduced.order},
                                 {"q_relative_degree", qa.relative_degree},
                                 {"q_coefficients_half_units", cm.formed ? cm.worst_half_units : std::numeric_limits<double>::quiet_NaN()},
                                 {"s_peak_db_inner", sa.peak_db},
                                 {"s_peak_db_classical", sb.peak_db},
                                 {"track_err_classical_nm", tb.err * 1e9},
                                 {"track_err_inner_nm", ta.err * 1e9}};
            const std::string hyp2 = "hypothesis: the authors' W_DOB1 had integral action, W_DOB1 = " + var.description +
                                     "; K_DOB by ncfsyn at 1.1 gamma_min (|K_DOB(j 1e-6)| = " + g(kdob_lf, 3) + "): ";
            if (!primary) {
                ctx.claims.add({"forensics_integral_w_" + var.id + "_track_err_nm", "Sec. 4, Fig. 7 (forensics, ours)",
                                "steady-state tracking error with DOB, reading (b), W_DOB1 variant " + var.id, "nm", kDobClaim * 1e9,
                                tb.err * 1e9, 0.0, kStrictErr, Comparison::AtMost, "forensics", "does not fit (not adopted)",
                                hyp2 + f(tb.err * 1e9) + " nm (reading (a) " + f(ta.err * 1e9) + " nm); eps_max(G_s) " +
                                    f(eps_gs, 4) + "; Q: DC " + f(qa.dc_gain_db, 2) + " dB, cut-off " + f(qa.cutoff_hz, 2) +
                                    " Hz, order " + std::to_string(qa.reduced.order) + ", relative degree " +
                                    std::to_string(qa.relative_degree) + "; S peak (a) " + f(sa.peak_db, 3) + " dB, (b) " +
                                    f(sb.peak_db, 3) + " dB; " + window});
                jint.push_back(jv);
                continue;
            }
            const hy::RobustNumbers rb = hy::robust_numbers(Cb, n_mu, n_rays);
            jv["mu_upper"] = rb.sweep.peak_upper;
            jv["mu_lower"] = rb.sweep.peak_lower;
            jv["k_max"] = rb.ray.k_max;
            jv["track_err_classical_continuous_nm"] = tb.err_ct * 1e9;
            jv["coefficients_order4"] = {{"num", cm.num4}, {"den", cm.den4}};
            jint.push_back(jv);
            std::printf("  mu up %.5f lo %.5f k_max %.5f; continuous (b) %.4f nm\n", rb.sweep.peak_upper, rb.sweep.peak_lower,
                        rb.ray.k_max, tb.err_ct * 1e9);
            v.set("int_err_b", tb.err * 1e9).set("int_err_a", ta.err * 1e9).set("int_s_peak_b", sb.peak_db)
                .set("int_mu_up", rb.sweep.peak_upper);

            const std::string id = "forensics_integral_w_";
            ctx.claims.add({id + "eps_max", "Sec. 3, Eq. (5) (forensics, ours)",
                            "eps_max of G_s (Eq. 12) with the W_DOB1 of an integrator (denominator constant term 0)", "", kPaperEpsMax,
                            eps_gs, 0.0005, "printed to three decimals: half a unit (as eps_max)", Comparison::Within, "forensics",
                            "does not fit (not adopted)",
                            hyp2 + "eps_max(G_s) = " + f(eps_gs, 4) + " (DOB channel alone " + f(d.margin.eps_max, 4) +
                                ", feedback channel " + f(pd.x.margin.eps_max, 4) + "): the integrator lowers the DOB channel's margin below the feedback channel's"});
            ctx.claims.add({id + "q_dc_gain_db", "Sec. 3, Fig. 5 (forensics, ours)", "DC gain of Q with the integrating W_DOB1, 20 log10 |Q(0)|",
                            "dB", 0.0, qa.dc_gain_db, 0.5, "0 dB read to the nearest dB: half a unit (as q_dc_gain_db)",
                            Comparison::Within, "forensics", "hypothesis fits",
                            hyp2 + "|Q(0)| = 1 as the printed Eq. (15) (the integrator makes |L(0)| infinite)"});
            ctx.claims.add({id + "q_cutoff_hz", "Sec. 3, Fig. 5 (forensics, ours)", "-3 dB cut-off of Q with the integrating W_DOB1",
                            "Hz", 50.0, qa.cutoff_hz, 5.0, "50 Hz read to the nearest ten: half a unit (as q_cutoff_hz)",
                            Comparison::Within, "forensics", "does not fit (not adopted)", hyp2 + f(qa.cutoff_hz, 2) + " Hz"});
            ctx.claims.add({id + "q_order", "Sec. 3, Eq. (15) (forensics, ours)",
                            "order of Q with the integrating W_DOB1 after balanced truncation (Hankel sigma_i <= 1e-3 sigma_1)", "", 4.0,
                            static_cast<double>(qa.reduced.order), 0.0, "an integer: exact (as q_order)", Comparison::Within,
                            "forensics", "does not fit (not adopted)",
                            hyp2 + "minimal order " + std::to_string(qa.minimal.order) + ", reduced " + std::to_string(qa.reduced.order)});
            ctx.claims.add({id + "q_relative_degree", "Sec. 3, Eq. (15) (forensics, ours)", "relative degree of Q with the integrating W_DOB1",
                            "", 3.0, static_cast<double>(qa.relative_degree), 0.0, "an integer: exact (as q_relative_degree)",
                            Comparison::Within, "forensics", "hypothesis fits", hyp2 + std::to_string(qa.relative_degree)});
            ctx.claims.add({id + "q_coefficients", "Eq. (15) (forensics, ours)",
                            "max |ours - printed| over the six coefficients of Eq. (15), order-4 balanced truncation of Q with the "
                            "integrating W_DOB1 (monic denominators), in half-units of the printed second digit", "half-units", 1.0,
                            cm.formed ? cm.worst_half_units : std::numeric_limits<double>::quiet_NaN(), 0.0,
                            "within the printed rounding: at most one half-unit (as q_coefficients)", Comparison::AtMost,
                            "forensics", "does not fit (not adopted)",
                            hyp2 + "den " + g(cm.den4.size() > 4 ? cm.den4[1] : 0.0, 3) + ", " + g(cm.den4.size() > 4 ? cm.den4[2] : 0.0, 3) +
                                ", " + g(cm.den4.size() > 4 ? cm.den4[3] : 0.0, 3) + ", " + g(cm.den4.size() > 4 ? cm.den4[4] : 0.0, 3) +
                                " against 3.3e3, 4.7e6, 2.1e9, 3.1e11"});
            ctx.claims.add({id + "track_err_nm", "Sec. 4, Fig. 7 (forensics, ours)",
                            "steady-state tracking error with DOB, reading (b), integrating W_DOB1", "nm", kDobClaim * 1e9, tb.err * 1e9,
                            0.0, kStrictErr, Comparison::AtMost, "forensics", "does not fit (not adopted)",
                            hyp2 + f(tb.err * 1e9) + " nm (continuous loop " + f(tb.err_ct * 1e9) + " nm), realized as u = u_x + "
                            "K_DOB (y - G u_x) (one copy of K_DOB: two copies of an integrator leave a hidden marginal mode); " + window});
            ctx.claims.add({id + "track_err_inner_nm", "Sec. 4, Fig. 7 (forensics, ours)",
                            "steady-state tracking error with DOB, reading (a), integrating W_DOB1", "nm", kDobClaim * 1e9, ta.err * 1e9,
                            0.0, kStrictErr, Comparison::AtMost, "forensics", "does not fit (not adopted)",
                            hyp2 + f(ta.err * 1e9) + " nm: in reading (a) u = K_x(y - r) + K_DOB y the integrator of K_DOB acts on "
                            "y, not on y - r, so the DOB also rejects the 100 nm step (a static offset)"});
            ctx.claims.add({id + "s_peak_db", "Sec. 4, Fig. 8 (forensics, ours)",
                            "peak of |S| with DOB, reading (a), integrating W_DOB1", "dB", 4.0, sa.peak_db, 0.5, kAbout,
                            Comparison::Within, "forensics", "does not fit (not adopted)",
                            hyp2 + f(sa.peak_db, 3) + " dB at " + f(sa.peak_hz, 1) + " Hz"});
            ctx.claims.add({id + "s_peak_db_classical", "Sec. 4, Fig. 8 (forensics, ours)",
                            "peak of |S| with DOB, reading (b), integrating W_DOB1", "dB", 4.0, sb.peak_db, 0.5, kAbout,
                            Comparison::Within, "forensics", "hypothesis fits",
                            hyp2 + f(sb.peak_db, 3) + " dB at " + f(sb.peak_hz, 1) + " Hz (reading (a) " + f(sa.peak_db, 3) + " dB)"});
            ctx.claims.add({id + "mu_upper", "Sec. 4, Fig. 9 (forensics, ours)",
                            "peak of the mixed mu upper bound with DOB, reading (b), integrating W_DOB1", "", 1.0, rb.sweep.peak_upper,
                            0.0, kStrictMu, Comparison::AtMost, "forensics", "does not fit (not adopted)",
                            hyp2 + "upper " + f(rb.sweep.peak_upper, 4) + ", lower " + f(rb.sweep.peak_lower, 4) + ", k_max " +
                                f(rb.ray.k_max, 4) + "; " + mu_cond});
            add_bracket(ctx.claims, "integral_w_mu_bracket", "integrating W_DOB1, reading (b)", rb);
            ctx.claims.add({"integral_w_q_dc_exact", "Sec. 3 (ours)",
                            "|20 log10 |Q(0)|| with an integrator in K_DOB (must be 0: 1 - Q = (1 - K G)^-1 vanishes at s = 0)", "dB",
                            0.0, qa.dc_gain_db, 1e-6, "Q(0) from a realization of order ~10 with an exact pole at 0 in K: ~1e-9 relative, 1e-6 dB",
                            Comparison::Within, "invariant", "holds", "20 log10 |Q(0)| = " + g(qa.dc_gain_db, 3)});
        }
        ctx.write_data("hyp_integral.json", nlohmann::json{{"variants", jint}}.dump(2) + "\n");

        v.set("pq_err", tq.err * 1e9)
            .set("pq_s_peak", sq.peak_db)
            .set("pq_s_peak_hz", sq.peak_hz)
            .set("pq_lowfreq_worst", sq.lowfreq_worst_db)
            .set("pq_mu_up", rq.sweep.peak_upper)
            .set("pq_mu_lo", rq.sweep.peak_lower)
            .set("pq_mu_f", rq.sweep.w_peak_upper / kTwoPi)
            .set("pq_kmax", rq.ray.k_max);
        ctx.write_gp_vars("hyp_labels.gp", v);
    });
}
