// gen_reconstructed: a reconstructed design (ours, NOT the paper's), with integral action in both
// weights (integral_reconstruction(), consistency.hpp; reading (b) realized by dob_controller() with
// one copy of K_DOB), run through the same pipeline as the as-printed design,
// beside it: eps_max (Eq. 5), L_DOB low-frequency gain and bandwidth,
// L_x crossover, the Q-filter (Eq. 10) DC gain and cut-off, the output-sensitivity peak for
// both readings of Fig. 3, and robust stability over the parameter box of Sec. 4 (wn +-15 %,
// zeta +-5 %) checked directly by closed-loop eigenvalues on a grid of the box (not mu).
// The rest of the pipeline, beside the as-printed design under the same conditions:
//  - the Fig. 7 scenario at 40 kHz (time_study.hpp: residualize+Tustin controllers, the
//    disturbance calibrated on the as-printed no-DOB loop, same seed, same step);
//  - the structured singular value of Fig. 9 (mixed real mu, wn +-15 %, zeta +-5 %) on a
//    mu_frequency_grid of ~200 base points, and the brute-force margin k_max (ray search on
//    closed-loop eigenvalues of the directly perturbed plant), as gen_fig9 does.
//
// Writes data/reconstructed.json, recon_q.dat, recon_sens.dat, recon_step.dat,
// recon_mu_printed.dat, recon_mu_recon.dat and the ledger rows recon_*.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "analysis/freqresp.hpp"
#include "analysis/frequency_grid.hpp"
#include "design.hpp"
#include "generator.hpp"
#include "linalg/dense.hpp"
#include "lti/abscissa.hpp"
#include "lti/interconnect.hpp"
#include "consistency.hpp"
#include "reconstructed.hpp"
#include "robust/mu.hpp"
#include "robust/uncertainty.hpp"
#include "time_study.hpp"
#include "synthesis/dob.hpp"

using namespace dobshape;
using namespace dobshape::paper;
using report::Comparison;

namespace {

std::string f(double v, int digits = 4) { return fixed(v, digits); }

double db(double v) { return 20.0 * std::log10(v); }

/// Peak of |S(jw)| in dB on a log grid plus a dense grid around the resonance.
double s_peak_db(const StateSpace& S, double wn) {
    std::vector<double> w = logspace(-1.0, 6.0, 4000);
    for (int i = 0; i <= 4000; ++i) w.push_back(wn * (0.8 + 0.4 * i / 4000.0));  // 0.01 % spacing near wn
    const auto r = freqresp(S, w);
    double m = 0.0;
    for (const auto& x : r) m = std::max(m, std::abs(x(0, 0)));
    return db(m);
}

struct Outcomes {
    double eps, ldob_dc_db, q_dc_db, q_cut, s_a, s_b, box_a, box_b;
};

Outcomes outcomes(const LoopShapingDesign& dob, const LoopShapingDesign& x) {
    const StateSpace& Gx = case_study().Gx;
    const double wn = PlantParameters{}.wn;
    Outcomes o{};
    o.eps = std::min(dob.margin.eps_max, x.margin.eps_max);
    o.ldob_dc_db = db(std::abs(evalfr(dob.Gs, {0.0, 0.0})(0, 0)));
    const StateSpace Q = q_filter(Gx, dob.K);
    o.q_dc_db = db(std::abs(evalfr(Q, {0.0, 0.0})(0, 0)));
    o.q_cut = cutoff_hz(Q);
    o.s_a = s_peak_db(dob_output_sensitivity(Gx, x.K, &dob.K, Fig3Reading::InnerLoop), wn);
    o.s_b = s_peak_db(dob_output_sensitivity(Gx, x.K, &dob.K, Fig3Reading::Classical), wn);
    o.box_a = box_abscissa(x.K, &dob.K, Fig3Reading::InnerLoop, 11, 11);
    o.box_b = box_abscissa(x.K, &dob.K, Fig3Reading::Classical, 11, 11);
    return o;
}

/// Fig. 9 for one controller (inputs [r; y]): mixed mu sweep and brute-force margin, as gen_fig9.
struct Robust {
    MuSweep sweep;
    RayMargin ray;
    double crossing_w = 0.0;  ///< |Im| of the critical closed-loop pole at the brute-force worst point
};

Robust robust(const StateSpace& controller) {
    const SecondOrderUncertainty u = fig9_uncertainty();
    const UncertainPlant up = second_order_parametric_lft(u);
    const StateSpace M = uncertain_closed_loop(up, controller);
    if (!(spectral_abscissa(M) < 0.0)) throw NumericalFailure("gen_reconstructed: nominal closed loop is unstable");
    const BlockStructure s{{{BlockType::RealScalar, 2}, {BlockType::RealScalar, 1}}};
    // 1 rad/s .. 1e5 rad/s: 120 log points plus 40 around each lightly damped mode of M, plus
    // 150 linear points over [0.6, 1.4] wn0 (the box at scale k <= 2.7 moves the plant's
    // resonance there; a closed-loop mode that the DOB has damped is not found by the mode
    // refinement, and the real-parameter mu peak is narrow): ~300 points at ~10 ms each.
    std::vector<double> w = mu_frequency_grid(M, 0.0, 5.0, 120, 0.05, 40);
    for (int i = 0; i < 150; ++i) w.push_back(u.wn * (0.6 + 0.8 * i / 149.0));
    std::sort(w.begin(), w.end());
    w.erase(std::unique(w.begin(), w.end()), w.end());
    Robust r;
    r.sweep = mu_sweep(M, s, w);
    const auto direct = [&](const VectorXd& d) {
        return spectral_abscissa(dob_closed_loop(second_order_perturbed(u, d(0), d(1)), controller));
    };
    const double k_hi = r.sweep.peak_lower > 0.0 ? 3.0 / r.sweep.peak_lower : 1e3;
    r.ray = rs_margin_bruteforce(direct, 2, 180, k_hi, 150);
    if (std::isfinite(r.ray.k_max)) {
        const VectorXcd p = balance(dob_closed_loop(second_order_perturbed(u, r.ray.worst_delta(0), r.ray.worst_delta(1)), controller)).poles();
        Index k = 0;
        for (Index i = 1; i < p.size(); ++i)
            if (p[i].real() > p[k].real()) k = i;
        r.crossing_w = std::abs(p[k].imag());
    }
    return r;
}

std::string mu_table(const std::string& name, const MuSweep& sw) {
    std::string t = "# " + name + ": f_Hz mu_upper mu_lower\n";
    for (std::size_t i = 0; i < sw.w.size(); ++i)
        t += sig(sw.w[i] / (2.0 * std::numbers::pi), 10) + " " + sig(sw.bounds[i].upper.bound, 10) + " " +
             sig(sw.bounds[i].lower.bound, 10) + "\n";
    return t;
}

/// |H(j 2 pi f)| in dB on a grid.
std::vector<double> mag_db(const StateSpace& H, const std::vector<double>& f_hz) {
    std::vector<double> w;
    for (double f : f_hz) w.push_back(2.0 * std::numbers::pi * f);
    const auto r = freqresp(H, w);
    std::vector<double> out;
    for (const auto& x : r) out.push_back(db(std::abs(x(0, 0))));
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    return run_generator(argc, argv, "gen_reconstructed", [](GeneratorContext& ctx) {
        // The reconstructed design (ours), with integral action in both weights (consistency.hpp):
        // the candidate robustly stable on the box grid with |S| <= 6 dB and Q(0) = 0 dB whose Fig. 7
        // tracking error is smallest.
        const IntegralReconstruction& ir = integral_reconstruction();
        const struct {
            const LoopShapingDesign& dob;
            const LoopShapingDesign& x;
        } r{ir.dob, ir.x->design};
        const PaperDesign& pd = paper_design();
        const CaseStudy& cs0 = case_study();
        const StateSpace K_rec_b_min = dob_controller(cs0.Gx, r.x.K, &r.dob.K, Fig3Reading::Classical);
        Outcomes rec{};
        rec.eps = ir.score.eps;
        // L_DOB has an integrator: its gain at 0.01 Hz instead of the (infinite) DC gain
        rec.ldob_dc_db = db(std::abs(evalfr(r.dob.Gs, {0.0, 2.0 * std::numbers::pi * 0.01})(0, 0)));
        rec.q_dc_db = ir.score.q_dc_db;
        rec.q_cut = ir.score.q_cut_hz;
        rec.s_a = s_peak_db(dob_output_sensitivity(cs0.Gx, r.x.K, &r.dob.K, Fig3Reading::InnerLoop), PlantParameters{}.wn);
        rec.s_b = ir.score.s_peak_db;
        rec.box_a = box_abscissa(r.x.K, &r.dob.K, Fig3Reading::InnerLoop, 11, 11);
        rec.box_b = box_abscissa_controller(K_rec_b_min, 11, 11);
        const Outcomes asp = outcomes(pd.dob, pd.x);
        const DobWeightParams& p = ir.score.params;
        const double two_pi = 2.0 * std::numbers::pi;

        std::printf("reconstructed design (ours): W_DOB1 with an integrator, 0 dB crossover %.0f Hz, roll-off at %.1f x "
                    "crossover, zero damping %.3f; %s; %zu candidates\n",
                    p.crossover_hz, p.pole_ratio, p.zeta_z, to_string(ir.x->which).c_str(), ir.candidates.size());
        std::printf("%-28s %12s %12s\n", "outcome", "reconstructed", "as printed");
        const auto line = [](const char* n, double a, double b) { std::printf("%-28s %12.4f %12.4f\n", n, a, b); };
        line("eps_max(G_s)", rec.eps, asp.eps);
        line("L_DOB DC gain [dB]", rec.ldob_dc_db, asp.ldob_dc_db);
        line("Q DC gain [dB]", rec.q_dc_db, asp.q_dc_db);
        line("Q cut-off [Hz]", rec.q_cut, asp.q_cut);
        line("S peak, reading (a) [dB]", rec.s_a, asp.s_a);
        line("S peak, reading (b) [dB]", rec.s_b, asp.s_b);
        line("box abscissa (a) [rad/s]", rec.box_a, asp.box_a);
        line("box abscissa (b) [rad/s]", rec.box_b, asp.box_b);

        nlohmann::json j;
        const auto put = [](const Outcomes& o) {
            return nlohmann::json{{"eps_max", o.eps},         {"ldob_dc_db", o.ldob_dc_db}, {"q_dc_db", o.q_dc_db},
                                  {"q_cutoff_hz", o.q_cut},   {"s_peak_db_a", o.s_a},       {"s_peak_db_b", o.s_b},
                                  {"box_abscissa_a", o.box_a}, {"box_abscissa_b", o.box_b}};
        };
        j["reconstructed"] = put(rec);
        j["as_printed"] = put(asp);
        j["reconstructed"]["parameters"] = {{"crossover_hz", p.crossover_hz}, {"pole_ratio", p.pole_ratio},
                                            {"zeta_z_dob", p.zeta_z}, {"integrator", true}};
        j["reconstructed"]["ldob_crossover_hz"] = ir.score.ldob_bw_hz;
        j["reconstructed"]["lx_crossover_hz"] = ir.score.lx_bw_hz;
        j["reconstructed"]["eps_dob"] = r.dob.margin.eps_max;
        j["reconstructed"]["eps_x"] = r.x.margin.eps_max;
        j["reconstructed"]["track_nm_sweep"] = ir.score.track_nm;
        const TransferFunction wd = family_w_dob1(p), wx = ir.x->w_x1;
        j["reconstructed"]["w_dob1"] = {{"num", wd.num}, {"den", wd.den}};
        j["reconstructed"]["w_x1"] = {{"num", wx.num}, {"den", wx.den}};

        const std::string src = "reconstructed design (ours, not the paper's)";
        const auto note = [&](double ours_printed, int d) { return "as-printed design: " + f(ours_printed, d); };
        ctx.claims.add({"recon_eps_max", src + "; Sec. 3", "eps_max(G_s) of the reconstructed weights", "", kPaperEpsMax,
                        rec.eps, 5e-4, "0.626 printed to three decimals: half a unit of the last digit",
                        Comparison::AtLeast, "reconstructed", "met",
                        "DOB channel " + f(r.dob.margin.eps_max) + ", feedback channel " + f(r.x.margin.eps_max) + "; " +
                            note(asp.eps, 4)});
        ctx.claims.add({"recon_ldob_dc_db", src + "; Sec. 3",
                        "low-frequency gain of L_DOB (20 log10), at 0.01 Hz: the DC gain is infinite (integrator in W_DOB1)", "dB",
                        3.0, rec.ldob_dc_db, 0.5, "3 dB printed as an integer: half a unit", Comparison::Within, "reconstructed",
                        "not met",
                        "integral action gives Q(0) = 1 and excludes a finite DC gain of L_DOB (consist_q0_with_ldob_3db); " +
                            note(asp.ldob_dc_db, 2) + " dB (DC)"});
        ctx.claims.add({"recon_ldob_bandwidth_hz", src + "; Sec. 3", "bandwidth of L_DOB (0 dB crossover, as ld_bandwidth_hz)", "Hz",
                        50.0, ir.score.ldob_bw_hz, 5.0, "'50Hz' read to the tens digit: half a unit", Comparison::Within,
                        "reconstructed", "not met",
                        "the selection targets the Q cut-off (recon_q_cutoff_hz), not this bandwidth"});
        ctx.claims.add({"recon_lx_crossover_hz", src + "; Sec. 3", "0 dB crossover of L_x", "Hz", 100.0, ir.score.lx_bw_hz,
                        5.0, "'100Hz' read to two significant digits: half a unit", Comparison::Within, "reconstructed",
                        "met", "imposed by the weight family (gain set at 100 Hz, integrator below)"});
        ctx.claims.add({"recon_q_dc_db", src + "; Fig. 5", "DC gain of the Q-filter", "dB", 0.0, rec.q_dc_db, 0.5,
                        "'0dB' printed as an integer: half a unit", Comparison::Within, "reconstructed", "met",
                        note(asp.q_dc_db, 2) + " dB. The integrator in W_DOB1 puts one in K_DOB, so L(0) is infinite and "
                        "Q(0) = -L(0)/(1 - L(0)) = 1 (consist_integral_q0)"});
        ctx.claims.add({"recon_q_cutoff_hz", src + "; Fig. 5", "-3 dB cut-off of the Q-filter", "Hz", 50.0, rec.q_cut, 5.0,
                        "'50Hz' read to the tens digit: half a unit", Comparison::Within, "reconstructed", "met",
                        note(asp.q_cut, 1) + " Hz; the selection prefers this cut-off, which costs tracking error "
                        "(consist_track_with_qcut50)"});
        for (auto [id, v, va, rd] : {std::tuple{"recon_s_peak_db_a", rec.s_a, asp.s_a, "(a) inner loop"},
                                     std::tuple{"recon_s_peak_db_b", rec.s_b, asp.s_b, "(b) classical"}})
            ctx.claims.add({id, src + "; Fig. 8", std::string("peak of the output sensitivity, Fig. 3 reading ") + rd, "dB",
                            4.0, v, 0.5, "'about 4dB' read as an integer: half a unit", Comparison::Within, "reconstructed",
                            "not met", note(va, 2) + " dB"});
        // reading (a) with integral action in both channels: side by side, u = K_x (y - r) + K_DOB y would
        // hold two integrators behind one output, one combination of them unobservable and at s = 0 in
        // every closed loop; dob_controller() removes that combination (remove_dc_hidden_modes), so
        // the box test sees the control law's own loop.
        for (auto [id, v, va, rd, expect] :
             {std::tuple{"recon_rs_box_a", rec.box_a, asp.box_a, "(a) inner loop", "met"},
              std::tuple{"recon_rs_box_b", rec.box_b, asp.box_b, "(b) classical (one copy of K_DOB)", "met"}})
            ctx.claims.add({id, src + "; Fig. 9",
                            std::string("max Re of the closed-loop poles over an 11x11 grid of wn +-15 %, zeta +-5 %, reading ") + rd,
                            "rad/s", -1e-6, v, 0.0,
                            "strict stability: a pole with |Re| below 1e-6 rad/s is not decided stable (eigenvalues of loops with "
                            "poles up to 1e7 rad/s, ~1e-13 relative rounding)",
                            Comparison::AtMost, "reconstructed", expect,
                            note(va, 4) + " rad/s (" + (va > 0.0 ? "unstable" : "stable") + " somewhere on the grid)" +
                                (std::string(id) == "recon_rs_box_a"
                                     ? std::string("; reading (a) with integrators in both channels, realized with one integrator: the "
                                                   "second one of the two channels side by side is unobservable at s = 0 and removed "
                                                   "(dob_controller)")
                                     : std::string())});

        // ------------------------------------------------------------ Fig. 7 conditions (40 kHz)
        //! [recon_pipeline]
        const CaseStudy& cs = case_study();
        const StateSpace& K_rec_b = K_rec_b_min;  // one copy of K_DOB (consistency.hpp: the integrator)
        const StateSpace K_rec_a = dob_controller(cs.Gx, r.x.K, &r.dob.K, Fig3Reading::InnerLoop);
        const StateSpace K_rec_0 = dob_controller(cs.Gx, r.x.K, nullptr, Fig3Reading::InnerLoop);
        const auto rt = ControllerDiscretization::ResidualizeTustin;
        const SampledDataLoop loop_rec_b(cs.Gx, discrete_controller(K_rec_b, rt).K);
        const SampledDataLoop loop_rec_a(cs.Gx, discrete_controller(K_rec_a, rt).K);
        const SampledDataLoop loop_rec_0(cs.Gx, discrete_controller(K_rec_0, rt).K);
        const SampledDataLoop loop_asp_b = sampled_loop(LoopCase::Classical);
        const SampledDataLoop loop_asp_0 = sampled_loop(LoopCase::NoDob);
        // the disturbance of Fig. 7: corner calibrated on the as-printed no-DOB loop (as gen_fig7)
        const Fig7Setup& fig7 = fig7_setup();
        const double t_ss_paper = fig7.t_steady, fc = fig7.corner_hz;
        // error window: the one of Fig. 7 (set by the as-printed loops). The reconstructed L_x has a
        // finite DC gain (slope from 1 Hz, no integrator), so its disturbance-free step error does
        // not enter a 0.1 nm band at all: its steady offset is measured and reported instead.
        const double t_ss = t_ss_paper;
        const auto step_offset = [&](const SampledDataLoop& l) {
            Scenario s0;
            s0.steps = static_cast<Index>(std::llround(2.0 / sample_time()));
            const SimulationRecord rec0 = simulate_case(l, s0);
            return std::abs(rec0.y(0, rec0.kept() - 1) - rec0.r(0, rec0.kept() - 1));
        };
        const double off_rec_b = step_offset(loop_rec_b), off_rec_0 = step_offset(loop_rec_0);
        const Scenario sc = fig7.scenario();
        const SimulationRecord s_rec_b = simulate_case(loop_rec_b, sc), s_rec_a = simulate_case(loop_rec_a, sc),
                               s_rec_0 = simulate_case(loop_rec_0, sc), s_asp_b = simulate_case(loop_asp_b, sc),
                               s_asp_0 = simulate_case(loop_asp_0, sc);
        const double e_rec_b = max_tracking_error(s_rec_b, t_ss), e_rec_a = max_tracking_error(s_rec_a, t_ss),
                     e_rec_0 = max_tracking_error(s_rec_0, t_ss), e_asp_b = max_tracking_error(s_asp_b, t_ss),
                     e_asp_0 = max_tracking_error(s_asp_0, t_ss);
        double rho_rec = 0.0;
        for (const SampledDataLoop* l : {&loop_rec_a, &loop_rec_b, &loop_rec_0}) {
            const VectorXcd ev = dense::eigenvalues(l->closed_loop().A);
            for (Index i = 0; i < ev.size(); ++i) rho_rec = std::max(rho_rec, std::abs(ev[i]));
        }
        // ------------------------------------------------------------ Fig. 9: mu and k_max
        const Robust mu_rec = robust(K_rec_b);
        const Robust mu_asp = robust(dob_controller(cs.Gx, pd.x.K, &pd.dob.K, Fig3Reading::Classical));
        //! [recon_pipeline]
        std::printf("tracking error [nm] (t >= %.4f s, corner %.4f Hz): reconstructed (b) %.4f (a) %.4f no DOB %.4f; "
                    "as printed (b) %.4f no DOB %.4f\n",
                    t_ss, fc, e_rec_b * 1e9, e_rec_a * 1e9, e_rec_0 * 1e9, e_asp_b * 1e9, e_asp_0 * 1e9);
        std::printf("crossing w: recon %.4f, printed %.4f rad/s; worst delta recon (%.4f, %.4f)\n", mu_rec.crossing_w, mu_asp.crossing_w, mu_rec.ray.worst_delta(0), mu_rec.ray.worst_delta(1));
        std::printf("mu (b): reconstructed upper %.5f lower %.5f k_max %.5f; as printed upper %.5f lower %.5f k_max %.5f\n",
                    mu_rec.sweep.peak_upper, mu_rec.sweep.peak_lower, mu_rec.ray.k_max, mu_asp.sweep.peak_upper, mu_asp.sweep.peak_lower, mu_asp.ray.k_max);

        // ------------------------------------------------------------ figure data
        // 0.1 Hz .. 10 kHz: 1201 log points plus the lightly damped poles and zeros of every plotted
        // Q and S (frequency_grid.hpp), and the resonance detail of before
        const StateSpace Qp_ss = to_ss(q_printed_tf()), Qa_ss = q_filter(cs.Gx, pd.dob.K), Qr_ss = q_filter(cs.Gx, r.dob.K);
        const StateSpace S_a0 = dob_output_sensitivity(cs.Gx, pd.x.K, nullptr, Fig3Reading::Classical),
                         S_ab = dob_output_sensitivity(cs.Gx, pd.x.K, &pd.dob.K, Fig3Reading::Classical),
                         S_r0 = dob_output_sensitivity(cs.Gx, r.x.K, nullptr, Fig3Reading::Classical),
                         S_rb = series(output_sensitivity(cs.Gx, r.dob.K), output_sensitivity(cs.Gx, r.x.K));  // S_b = S_DOB S_x
        std::vector<double> fq = to_hz(frequency_grid({&Qp_ss, &Qa_ss, &Qr_ss, &S_a0, &S_ab, &S_r0, &S_rb},
                                                      std::log10(two_pi * 0.1), std::log10(two_pi * 1e4), 1201));
        const double fres = PlantParameters{}.wn / two_pi;
        for (int i = 0; i <= 400; ++i) fq.push_back(fres * (0.8 + 0.4 * i / 400.0));  // resonance detail
        std::sort(fq.begin(), fq.end());
        fq.erase(std::unique(fq.begin(), fq.end()), fq.end());
        const auto qp = mag_db(Qp_ss, fq), qa = mag_db(Qa_ss, fq), qr = mag_db(Qr_ss, fq);
        std::string qd = "# f_Hz |Q| dB: printed Eq. (15), as-printed weights (ours), reconstructed weights (ours)\n";
        for (std::size_t i = 0; i < fq.size(); ++i) qd += sig(fq[i], 10) + " " + f(qp[i], 6) + " " + f(qa[i], 6) + " " + f(qr[i], 6) + "\n";
        ctx.write_data("recon_q.dat", qd);
        const auto sa0 = mag_db(S_a0, fq), sab = mag_db(S_ab, fq), sr0 = mag_db(S_r0, fq), srb = mag_db(S_rb, fq);
        std::string sd = "# f_Hz |S| dB (reading (b)): as printed without DOB, as printed with DOB, reconstructed without DOB, reconstructed with DOB\n";
        for (std::size_t i = 0; i < fq.size(); ++i)
            sd += sig(fq[i], 10) + " " + f(sa0[i], 6) + " " + f(sab[i], 6) + " " + f(sr0[i], 6) + " " + f(srb[i], 6) + "\n";
        ctx.write_data("recon_sens.dat", sd);
        std::string st = "# t_s  y-r [nm] (1 ms decimation): as printed without DOB, as printed (b), reconstructed without DOB, reconstructed (b)\n";
        for (Index k = 0; k < s_rec_b.kept(); k += 40)
            st += f(s_rec_b.t[static_cast<std::size_t>(k)], 5) + " " + f((s_asp_0.y(0, k) - s_asp_0.r(0, k)) * 1e9, 5) + " " +
                  f((s_asp_b.y(0, k) - s_asp_b.r(0, k)) * 1e9, 5) + " " + f((s_rec_0.y(0, k) - s_rec_0.r(0, k)) * 1e9, 5) + " " +
                  f((s_rec_b.y(0, k) - s_rec_b.r(0, k)) * 1e9, 5) + "\n";
        ctx.write_data("recon_step.dat", st);
        {
            // running max |y - r| from the window start (full rate; every 40th sample written, as recon_step.dat)
            std::vector<std::vector<double>> env;
            for (const SimulationRecord* sr : {&s_asp_0, &s_asp_b, &s_rec_0, &s_rec_b}) env.push_back(running_max_error(*sr, t_ss));
            std::string ev = "# running max |y - r| [nm] from t = " + f(t_ss, 4) +
                             " s: as printed without DOB, as printed (b), reconstructed without DOB, reconstructed (b)\n";
            for (Index k = 0; k < s_rec_b.kept(); ++k) {
                const auto kk = static_cast<std::size_t>(k);
                if (s_rec_b.t[kk] < t_ss || (k % 40 != 0 && k + 1 != s_rec_b.kept())) continue;
                ev += f(s_rec_b.t[kk], 5) + " " + f(env[0][kk] * 1e9, 5) + " " + f(env[1][kk] * 1e9, 5) + " " +
                      f(env[2][kk] * 1e9, 5) + " " + f(env[3][kk] * 1e9, 5) + "\n";
            }
            ctx.write_data("recon_envelope.dat", ev);
            // signed disturbance-free offsets (y - r after 2 s) and the step's first error
            const auto signed_offset = [&](const SampledDataLoop& l) {
                Scenario s0;
                s0.steps = static_cast<Index>(std::llround(2.0 / sample_time()));
                const SimulationRecord rec0 = simulate_case(l, s0);
                return rec0.y(0, rec0.kept() - 1) - rec0.r(0, rec0.kept() - 1);
            };
            GnuplotVars v;
            v.set("t_ss", t_ss)
                .set("corner_hz", fc)
                .set("err_printed_nodob", e_asp_0 * 1e9)
                .set("err_printed_b", e_asp_b * 1e9)
                .set("err_recon_nodob", e_rec_0 * 1e9)
                .set("err_recon_b", e_rec_b * 1e9)
                .set("offset_recon_b", signed_offset(loop_rec_b) * 1e9)
                .set("offset_recon_nodob", signed_offset(loop_rec_0) * 1e9)
                .set("offset_printed_b", signed_offset(loop_asp_b) * 1e9)
                .set("step_error_at_0", (s_rec_b.y(0, 0) - s_rec_b.r(0, 0)) * 1e9)
                .set("claim_dob_nm", kDobClaim * 1e9)
                .set("steady_band_nm", kSteadyBand * 1e9);
            ctx.write_gp_vars("recon_labels.gp", v);
        }
        ctx.write_data("recon_mu_printed.dat", mu_table("as-printed weights, reading (b)", mu_asp.sweep));
        ctx.write_data("recon_mu_recon.dat", mu_table("reconstructed weights (ours), reading (b)", mu_rec.sweep));
        j["pipeline"] = {{"corner_hz", fc},
                         {"t_from_s", t_ss},
                         {"step_offset_nm", {{"recon_b", off_rec_b * 1e9}, {"recon_nodob", off_rec_0 * 1e9}}},
                         {"track_err_nm", {{"recon_b", e_rec_b * 1e9}, {"recon_a", e_rec_a * 1e9}, {"recon_nodob", e_rec_0 * 1e9},
                                           {"printed_b", e_asp_b * 1e9}, {"printed_nodob", e_asp_0 * 1e9}}},
                         {"sampled_loop_max_abs_eig_recon", rho_rec},
                         {"mu", {{"recon_b", {{"upper", mu_rec.sweep.peak_upper}, {"lower", mu_rec.sweep.peak_lower},
                                              {"w_peak", mu_rec.sweep.w_peak_upper}, {"k_max", mu_rec.ray.k_max}}},
                                 {"printed_b", {{"upper", mu_asp.sweep.peak_upper}, {"lower", mu_asp.sweep.peak_lower},
                                                {"k_max", mu_asp.ray.k_max}}}}}};
        ctx.write_data("reconstructed.json", j.dump(2) + "\n");

        // ------------------------------------------------------------ rows
        const std::string window = "max|y - r| for t >= " + f(t_ss, 4) + " s, 10 s run at 40 kHz, disturbance corner " +
                                   f(fc, 4) + " Hz calibrated on the as-printed no-DOB loop (as Fig. 7)";
        const std::string strict_nm = "a strict bound stated in the text (less than 1 nm)";
        ctx.claims.add({"recon_tracking_error", src + "; Sec. 4, Fig. 7",
                        "steady-state tracking error with the reconstructed DOB, reading (b) of Fig. 3", "nm",
                        kDobClaim * 1e9, e_rec_b * 1e9, 0.0, strict_nm, Comparison::AtMost, "reconstructed",
                        "not met",
                        "reconstructed: (b) " + f(e_rec_b * 1e9) + " nm, (a) " + f(e_rec_a * 1e9) + " nm, without DOB " +
                            f(e_rec_0 * 1e9) + " nm; as printed: (b) " + f(e_asp_b * 1e9) + " nm, without DOB " +
                            f(e_asp_0 * 1e9) + " nm; " + window + "; max |eig| of the reconstructed 40 kHz loops (a), (b) and without DOB " +
                            f(rho_rec, 9) + "; disturbance-free step offset after 2 s: reconstructed (b) " + f(off_rec_b * 1e9) +
                            " nm, without DOB " + f(off_rec_0 * 1e9) + " nm (integral action in both channels)"});
        const std::string strict_mu = "the paper states a strict bound (SSV below 1), no rounding involved";
        ctx.claims.add({"recon_mu_peak_upper", src + "; Sec. 4, Fig. 9",
                        "peak of the mixed mu upper bound, reconstructed design, reading (b)", "", 1.0,
                        mu_rec.sweep.peak_upper, 0.0, strict_mu, Comparison::AtMost, "reconstructed",
                        "met",
                        "reconstructed " + f(mu_rec.sweep.peak_upper, 5) + " at " + f(mu_rec.sweep.w_peak_upper, 2) +
                            " rad/s; as printed " +
                            f(mu_asp.sweep.peak_upper, 5) + "; " + std::to_string(mu_rec.sweep.w.size()) + " frequencies"});
        ctx.claims.add({"recon_mu_peak_lower", src + "; Sec. 4, Fig. 9",
                        "peak of the certified mu lower bound, reconstructed design, reading (b)", "", 1.0,
                        mu_rec.sweep.peak_lower, 0.0, strict_mu, Comparison::AtMost, "reconstructed",
                        "met",
                        "reconstructed " + f(mu_rec.sweep.peak_lower, 5) + "; as printed " + f(mu_asp.sweep.peak_lower, 5)});
        ctx.claims.add({"recon_rs_margin", src + "; Sec. 4, Fig. 9",
                        "brute-force robust-stability margin k_max (box scale), reconstructed design, reading (b)", "", 1.0,
                        mu_rec.ray.k_max, 0.0, "mu < 1 (strict) is equivalent to k_max > 1; k bisected to machine precision",
                        Comparison::AtLeast, "reconstructed", "met",
                        "k_max = " + f(mu_rec.ray.k_max, 5) + ": stable for |d(wn)/wn| < " +
                            f(100.0 * kWnVariation * mu_rec.ray.k_max, 2) + " % and |d(zeta)/zeta| < " +
                            f(100.0 * kZetaVariation * mu_rec.ray.k_max, 2) + " %; as printed k_max = " + f(mu_asp.ray.k_max, 5)});
        for (auto [id, R, nm] : {std::tuple{"recon_mu_bracket", &mu_rec, "reading (b)"}}) {
            const double ik = 1.0 / R->ray.k_max;
            const double lo = R->sweep.peak_lower, hi = R->sweep.peak_upper;
            // distance of 1/k_max outside [lower, upper]; 0 when inside
            const double outside = std::max({0.0, lo - ik, ik - hi}) / ik;
            ctx.claims.add({id, src + "; Fig. 9 (invariant)",
                            std::string("relative distance of 1/k_max (brute force) outside [mu lower peak, mu upper peak], ") + nm,
                            "", 0.0, outside, 1e-6,
                            "k_max bisected to machine precision; eigenvalue sign decisions ~1e-9 relative (as the Fig. 9 brackets)",
                            Comparison::AtMost, "invariant", "holds",
                            "1/k_max = " + f(ik, 6) + " in [" + f(lo, 6) + ", " + f(hi, 6) + "]"});
        }
    });
}
