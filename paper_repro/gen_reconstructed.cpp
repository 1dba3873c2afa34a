// gen_reconstructed: a reconstructed design (ours, NOT the paper's), run through the same
// pipeline as the as-printed design, beside it: eps_max (Eq. 5), L_DOB DC gain and bandwidth,
// L_x crossover, the Q-filter (Eq. 10) DC gain and cut-off, the output-sensitivity peak for
// both readings of Fig. 3, and robust stability over the parameter box of Sec. 4 (wn +-15 %,
// zeta +-5 %) checked directly by closed-loop eigenvalues on a grid of the box (not mu).
//
// Writes data/reconstructed.json and the ledger rows recon_*.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "analysis/freqresp.hpp"
#include "design.hpp"
#include "generator.hpp"
#include "lti/interconnect.hpp"
#include "reconstructed.hpp"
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

}  // namespace

int main(int argc, char** argv) {
    return run_generator(argc, argv, "gen_reconstructed", [](GeneratorContext& ctx) {
        const ReconstructedDesign& r = reconstructed_design();
        const PaperDesign& pd = paper_design();
        const Outcomes rec = outcomes(r.dob, r.x);
        const Outcomes asp = outcomes(pd.dob, pd.x);
        const double two_pi = 2.0 * std::numbers::pi;
        const ReconstructedParameters& p = r.params;

        std::printf("reconstructed design (ours): fp = %.1f Hz, zeta_p = %.3f, zeta_z = %.3f (DOB); fh = %.0f Hz, "
                    "zeta_z = %.3f (x); %zu candidates, %zu failed\n",
                    p.wp / two_pi, p.zeta_p, p.zeta_z, p.wh / two_pi, p.zeta_zx, r.candidates, r.failed);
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
        j["reconstructed"]["parameters"] = {{"fp_hz", p.wp / two_pi}, {"zeta_p", p.zeta_p}, {"zeta_z_dob", p.zeta_z},
                                            {"fh_hz", p.wh / two_pi}, {"zeta_z_x", p.zeta_zx}, {"dc_gain", p.dc_gain}};
        j["reconstructed"]["ldob_cutoff_hz"] = r.ldob_cutoff_hz;
        j["reconstructed"]["lx_crossover_hz"] = r.lx_crossover_hz;
        j["reconstructed"]["eps_dob"] = r.dob.margin.eps_max;
        j["reconstructed"]["eps_x"] = r.x.margin.eps_max;
        const TransferFunction wd = recon_w_dob1(p), wx = recon_w_x1(p);
        j["reconstructed"]["w_dob1"] = {{"num", wd.num}, {"den", wd.den}};
        j["reconstructed"]["w_x1"] = {{"num", wx.num}, {"den", wx.den}};
        ctx.write_data("reconstructed.json", j.dump(2) + "\n");

        const std::string src = "reconstructed design (ours, not the paper's)";
        const auto note = [&](double ours_printed, int d) { return "as-printed design: " + f(ours_printed, d); };
        ctx.claims.add({"recon_eps_max", src + "; Sec. 3", "eps_max(G_s) of the reconstructed weights", "", kPaperEpsMax,
                        rec.eps, 5e-4, "0.626 printed to three decimals: half a unit of the last digit",
                        Comparison::AtLeast, "paper", "reproduced",
                        "DOB channel " + f(r.dob.margin.eps_max) + ", feedback channel " + f(r.x.margin.eps_max) + "; " +
                            note(asp.eps, 4)});
        ctx.claims.add({"recon_ldob_dc_db", src + "; Sec. 3", "DC gain of L_DOB (20 log10)", "dB", 3.0, rec.ldob_dc_db, 0.5,
                        "3 dB printed as an integer: half a unit", Comparison::Within, "paper", "reproduced",
                        "imposed by the weight family; " + note(asp.ldob_dc_db, 2) + " dB"});
        ctx.claims.add({"recon_ldob_bandwidth_hz", src + "; Sec. 3", "-3 dB bandwidth of L_DOB", "Hz", 50.0,
                        r.ldob_cutoff_hz, 5.0, "'50Hz' read to the tens digit: half a unit", Comparison::Within, "paper",
                        "not reproduced", "the search targets the Q cut-off, not this bandwidth"});
        ctx.claims.add({"recon_lx_crossover_hz", src + "; Sec. 3", "0 dB crossover of L_x", "Hz", 100.0, r.lx_crossover_hz,
                        5.0, "'100Hz' read to two significant digits: half a unit", Comparison::Within, "paper",
                        "reproduced", "imposed by the weight family (gain set at 100 Hz)"});
        ctx.claims.add({"recon_q_dc_db", src + "; Fig. 5", "DC gain of the Q-filter", "dB", 0.0, rec.q_dc_db, 0.5,
                        "'0dB' printed as an integer: half a unit", Comparison::Within, "paper", "not reproduced",
                        note(asp.q_dc_db, 2) + " dB. With Q = -L/(1-L) and L(0) = K_DOB G_x(0) real and negative "
                        "(stabilizing), |Q(0)| = |L(0)|/(1+|L(0)|) < 1: 0 dB needs |L(0)| >> 1, i.e. integral action, "
                        "which a DC gain of 3 dB for L_DOB excludes"});
        ctx.claims.add({"recon_q_cutoff_hz", src + "; Fig. 5", "-3 dB cut-off of the Q-filter", "Hz", 50.0, rec.q_cut, 5.0,
                        "'50Hz' read to the tens digit: half a unit", Comparison::Within, "paper", "reproduced",
                        note(asp.q_cut, 1) + " Hz"});
        for (auto [id, v, va, rd] : {std::tuple{"recon_s_peak_db_a", rec.s_a, asp.s_a, "(a) inner loop"},
                                     std::tuple{"recon_s_peak_db_b", rec.s_b, asp.s_b, "(b) classical"}})
            ctx.claims.add({id, src + "; Fig. 8", std::string("peak of the output sensitivity, Fig. 3 reading ") + rd, "dB",
                            4.0, v, 0.5, "'about 4dB' read as an integer: half a unit", Comparison::Within, "paper",
                            "not reproduced", note(va, 2) + " dB"});
        for (auto [id, v, va, rd] : {std::tuple{"recon_rs_box_a", rec.box_a, asp.box_a, "(a) inner loop"},
                                     std::tuple{"recon_rs_box_b", rec.box_b, asp.box_b, "(b) classical"}})
            ctx.claims.add({id, src + "; Fig. 9",
                            std::string("max Re of the closed-loop poles over an 11x11 grid of wn +-15 %, zeta +-5 %, reading ") + rd,
                            "rad/s", 0.0, v, 0.0, "strict stability: no tolerance (a grid check, not mu)",
                            Comparison::AtMost, "paper", "reproduced",
                            note(va, 4) + " rad/s (" + (va > 0.0 ? "unstable" : "stable") + " somewhere on the grid)"});
    });
}
