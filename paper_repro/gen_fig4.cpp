// gen_fig4: Fig. 4, singular values of (a) the shaped plant G_s = W2 G W1 of Eq. (12) (both
// channels, L_DOB and L_x) and (b) the controller K = W1 K_inf W2 of Eq. (14) (K_DOB and K_x).
// Ledger rows ld_bandwidth_hz and lx_bandwidth_hz: the loop bandwidth of the target loop
// shapes L_DOB and L_x (Sec. 3), taken as the 0 dB crossover of |L|.
//
// Writes data/fig4a.dat, data/fig4b.dat and data/fig4.json.
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "analysis/dob_analysis.hpp"
#include "analysis/freqresp.hpp"
#include "analysis/frequency_grid.hpp"
#include "analysis/hinf_norm.hpp"
#include "design.hpp"
#include "generator.hpp"
#include "lti/interconnect.hpp"

using namespace dobshape;
using namespace dobshape::paper;
using report::Comparison;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string f(double v, int digits = 4) { return sig(v, digits); }

double db(double x) { return 20.0 * std::log10(x); }

std::string list_hz(const std::vector<double>& v) {
    std::string out;
    for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + sig(v[i], 4);
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    return run_generator(argc, argv, "gen_fig4", [](GeneratorContext& ctx) {
        const PaperDesign& pd = paper_design();
        // 0.01 Hz .. 100 kHz: 1400 log points plus the refinement at the lightly damped poles and
        // zeros of every plotted curve (frequency_grid.hpp; the plant's zeta = 0.0035 peak is
        // 0.35 % wide, the log spacing alone is 1.2 %)
        const std::vector<double> w = frequency_grid({&pd.dob.Gs, &pd.x.Gs, &pd.dob.K, &pd.x.K}, std::log10(2.0 * kPi * 1e-2),
                                                     std::log10(2.0 * kPi * 1e5), 1400);
        const std::vector<double> fhz = to_hz(w);

        // (a) G_s: the channels and the singular values of the block-diagonal model.
        const FrequencyResponse fd(pd.dob.Gs), fx(pd.x.Gs);
        const Eigen::MatrixXd sv_full = FrequencyResponse(pd.full.Gs).sigma(w);
        const FrequencyResponse kd(pd.dob.K), kx(pd.x.K);
        const Eigen::MatrixXd svk_full = FrequencyResponse(pd.full.K).sigma(w);
        std::ostringstream da, dbk;
        da << "# Fig. 4(a): f_Hz |L_DOB| dB |L_x| dB sigma1(G_s) dB sigma2(G_s) dB\n";
        dbk << "# Fig. 4(b): f_Hz |K_DOB| dB |K_x| dB sigma1(K) dB sigma2(K) dB\n";
        // Block-diagonal G_s: its singular values must be the sorted channel magnitudes. The
        // block-diagonal K of the joint design (one gamma = 1.1 gamma_min(G_s) for both channels,
        // Eq. (14)) is NOT diag(K_DOB, K_x) of the per-channel designs plotted here (each channel
        // at its own gamma): that difference is reported, not checked.
        double blk = 0.0, blk_k = 0.0;
        for (std::size_t i = 0; i < w.size(); ++i) {
            const double ld = std::abs(fd.at(w[i])(0, 0)), lx = std::abs(fx.at(w[i])(0, 0));
            const double cd_ = std::abs(kd.at(w[i])(0, 0)), cx = std::abs(kx.at(w[i])(0, 0));
            const Index c = static_cast<Index>(i);
            blk = std::max(blk, std::abs(sv_full(0, c) - std::max(ld, lx)) / std::max(ld, lx));
            blk = std::max(blk, std::abs(sv_full(1, c) - std::min(ld, lx)) / std::min(ld, lx));
            blk_k = std::max(blk_k, std::abs(svk_full(0, c) - std::max(cd_, cx)) / std::max(cd_, cx));
            blk_k = std::max(blk_k, std::abs(svk_full(1, c) - std::min(cd_, cx)) / std::min(cd_, cx));
            char line[200];
            std::snprintf(line, sizeof line, "%.6e %.6f %.6f %.6f %.6f\n", fhz[i], db(ld), db(lx), db(sv_full(0, c)),
                          db(sv_full(1, c)));
            da << line;
            std::snprintf(line, sizeof line, "%.6e %.6f %.6f %.6f %.6f\n", fhz[i], db(cd_), db(cx), db(svk_full(0, c)),
                          db(svk_full(1, c)));
            dbk << line;
        }
        ctx.write_data("fig4a.dat", da.str());
        ctx.write_data("fig4b.dat", dbk.str());

        const double wlo = 2.0 * kPi * 1e-2, whi = 2.0 * kPi * 1e5;
        const double bd = gain_crossover(pd.dob.Gs, wlo, whi) / (2.0 * kPi);
        const double bx = gain_crossover(pd.x.Gs, wlo, whi) / (2.0 * kPi);
        // The achieved loops K_inf G_s, for comparison (the paper's numbers describe the targets).
        const double bd_ach = gain_crossover(series(pd.dob.Gs, pd.dob.K_inf), wlo, whi) / (2.0 * kPi);
        const double bx_ach = gain_crossover(series(pd.x.Gs, pd.x.K_inf), wlo, whi) / (2.0 * kPi);
        const double ld_dc = db(std::abs(fd.at(0.0)(0, 0)));
        // -20 dB/decade check of L_x between 1 Hz and a decade below its crossover.
        const double slope_x = (db(std::abs(fx.at(2.0 * kPi * bx / 10.0)(0, 0))) - db(std::abs(fx.at(2.0 * kPi * 1.0)(0, 0)))) /
                               std::log10(bx / 10.0);

        // Every 0 dB crossing of |L| on the grid (bisection in log f between grid points): L_DOB
        // crosses three times (down at its bandwidth, then up and down again around the mode);
        // the ledger's bandwidth is the first crossing from above (gain_crossover()).
        auto crossings = [&](const FrequencyResponse& fr) {
            std::vector<double> out;
            auto mag = [&](double wk) { return std::abs(fr.at(wk)(0, 0)); };
            for (std::size_t i = 1; i < w.size(); ++i) {
                const bool a_above = mag(w[i - 1]) > 1.0, b_above = mag(w[i]) > 1.0;
                if (a_above == b_above) continue;
                double a = w[i - 1], b = w[i];
                for (int it = 0; it < 200 && b / a > 1.0 + 1e-13; ++it) {
                    const double m = std::sqrt(a * b);
                    ((mag(m) > 1.0) == a_above ? a : b) = m;
                }
                out.push_back(std::sqrt(a * b) / (2.0 * kPi));
            }
            return out;
        };
        const std::vector<double> cross_d = crossings(fd), cross_x = crossings(fx);
        // the plotted peaks against the H-inf norms (the grid must resolve them)
        double grid_peak_d = 0.0;
        for (double wk : w) grid_peak_d = std::max(grid_peak_d, std::abs(fd.at(wk)(0, 0)));
        const HinfNormResult hd = hinf_norm(pd.dob.Gs);
        if (!hd.ok) throw NumericalFailure("gen_fig4: H-inf norm of L_DOB: " + hd.failure);
        GnuplotVars v;
        v.set("n_cross_dob", static_cast<double>(cross_d.size())).set("n_cross_x", static_cast<double>(cross_x.size()));
        for (std::size_t i = 0; i < cross_d.size(); ++i) v.set("cross_dob_" + std::to_string(i + 1), cross_d[i]);
        for (std::size_t i = 0; i < cross_x.size(); ++i) v.set("cross_x_" + std::to_string(i + 1), cross_x[i]);
        v.set("ledger_bw_dob", bd).set("ledger_bw_x", bx).set("paper_bw_dob", 50.0).set("paper_bw_x", 100.0)
            .set("peak_dob_db", db(hd.norm)).set("peak_dob_hz", hd.peak_frequency / (2.0 * kPi))
            .set("grid_peak_dob_db", db(grid_peak_d)).set("ld_dc_db", ld_dc);
        ctx.write_gp_vars("fig4_labels.gp", v);

        nlohmann::json j;
        j["ld_crossings_hz"] = cross_d;
        j["lx_crossings_hz"] = cross_x;
        j["ld_peak_db"] = db(hd.norm);
        j["ld_grid_peak_db"] = db(grid_peak_d);
        j["grid_points"] = w.size();
        j["ld_bandwidth_hz"] = bd;
        j["lx_bandwidth_hz"] = bx;
        j["ld_achieved_crossover_hz"] = bd_ach;
        j["lx_achieved_crossover_hz"] = bx_ach;
        j["ld_dc_gain_db"] = ld_dc;
        j["lx_slope_db_per_decade_1hz_to_fc_over_10"] = slope_x;
        j["block_diagonal_sigma_max_rel"] = blk;
        j["joint_K_vs_per_channel_K_max_rel"] = blk_k;
        ctx.write_data("fig4.json", j.dump(2) + "\n");
        std::printf("L_DOB: 0 dB crossover %.3f Hz (DC %.3f dB); L_x: %.3f Hz, slope %.2f dB/dec; achieved K_inf G_s: %.3f, %.3f Hz\n",
                    bd, ld_dc, bx, slope_x, bd_ach, bx_ach);

        const std::string why = " Bandwidth = 0 dB crossover of |L| (lowest crossing from above) of the target loop shape, "
                                "the shaped plant channel of Eq. (12). Why: the printed weights place the crossover there; no other usual "
                                "definition of bandwidth reaches the printed value either (forensics_bandwidth_defs_dob, "
                                "forensics_bandwidth_defs_x).";
        ctx.claims.add({"ld_bandwidth_hz", "Sec. 3, Fig. 4(a)", "bandwidth of L_DOB = W_DOB2 G_x W_DOB1 (0 dB crossover of |L_DOB|)",
                        "Hz", 50.0, bd, 5.0, "'50Hz' read as stated to the nearest 10 Hz: half a unit = 5 Hz",
                        Comparison::Within, "paper", "not reproduced",
                        "crossover " + f(bd, 4) + " Hz; L_DOB DC gain " + f(ld_dc, 3) +
                            " dB (paper: 3 dB), so the 0 dB crossover is also the -3 dB-from-DC point of the low-pass; "
                            "achieved loop K_inf L_DOB crosses at " + f(bd_ach, 4) + " Hz." + why + " |L_DOB| crosses 0 dB " +
                            std::to_string(cross_d.size()) + " times (" + list_hz(cross_d) + " Hz); this row is the first."});
        ctx.claims.add({"lx_bandwidth_hz", "Sec. 3, Fig. 4(a)", "bandwidth of L_x = W_x2 G_x W_x1 (0 dB crossover of |L_x|)", "Hz",
                        100.0, bx, 5.0, "'100Hz' read as stated to the nearest 10 Hz: half a unit = 5 Hz",
                        Comparison::Within, "paper", "not reproduced",
                        "crossover " + f(bx, 4) + " Hz; slope from 1 Hz to a decade below crossover " + f(slope_x, 3) +
                            " dB/dec (paper: -20); achieved loop K_inf L_x crosses at " + f(bx_ach, 4) + " Hz." + why});
        // Further statements of Sec. 3 about Fig. 4.
        ctx.claims.add({"lx_slope_db_per_decade", "Sec. 3, Fig. 4(a)",
                        "slope of |L_x| from 1 Hz to a decade below its crossover", "dB/dec", -20.0, slope_x, 0.5,
                        "'-20dB/decade' printed as an integer: half a unit", Comparison::Within, "paper", "reproduced",
                        "average slope " + f(slope_x, 3) + " dB/dec between 1 Hz and " + f(bx / 10.0, 3) + " Hz"});
        ctx.claims.add({"ld_dc_gain_db", "Sec. 3, Fig. 4(a)", "DC gain of L_DOB = W_DOB2 G_x W_DOB1, 20 log10 |L_DOB(0)|",
                        "dB", 3.0, ld_dc, 0.5, "'3dB' printed as an integer: half a unit", Comparison::Within, "paper",
                        "not reproduced", "see forensics_ldob_dc_gain_db10 for the power-ratio reading"});
        ctx.claims.add({"ld_bandwidth_below_lx", "Sec. 3, Fig. 4(a)",
                        "L_DOB has a lower bandwidth than L_x: ratio of the 0 dB crossovers (must be < 1)", "", 1.0,
                        bd / bx, 0.0, "a strict qualitative statement: no tolerance", Comparison::AtMost, "paper",
                        "reproduced", "crossovers " + f(bd, 4) + " Hz and " + f(bx, 4) + " Hz"});
        {
            const double kx1 = db(std::abs(evalfr(pd.x.K, {0.0, 2.0 * kPi * 0.1})(0, 0)));
            const double kx2 = db(std::abs(evalfr(pd.x.K, {0.0, 2.0 * kPi * 1.0})(0, 0)));
            const double slope_k = kx2 - kx1;  // one decade: 0.1 Hz to 1 Hz
            ctx.claims.add({"kx_lowfreq_slope_db_per_decade", "Sec. 3, Fig. 4(b)",
                            "slope of |K_x| in the low-frequency region (0.1 Hz to 1 Hz)", "dB/dec", -20.0, slope_k, 0.5,
                            "'-20dB/decade' printed as an integer: half a unit", Comparison::Within, "paper",
                            "reproduced", "|K_x| falls " + f(-slope_k, 3) + " dB over the decade 0.1..1 Hz"});
        }
        // (L_DOB only: the largest |L_x| is its DC gain, below the plotted range, not a resonance)
        for (auto [id, name, grid, h, wpk] : {std::tuple{"fig4a_peak_resolved_dob", "L_DOB", grid_peak_d, hd.norm, hd.peak_frequency}})
            ctx.claims.add({id, "Fig. 4(a)",
                            std::string("peak of |") + name + "| on the plotted grid vs its H-inf norm (the figure shows the true peak)",
                            "dB", db(h), db(grid), 0.1,
                            "0.1 dB: a third of a pixel on the figure's axes; the grid (frequency_grid.hpp) samples within "
                            "0.1 half-bandwidths of a resonance, which loses at most ~0.04 dB",
                            Comparison::Within, "invariant", "holds",
                            "grid " + f(db(grid), 5) + " dB, H-inf norm " + f(db(h), 5) + " dB at " +
                                f(wpk / (2.0 * kPi), 5) + " Hz, " +
                                std::to_string(w.size()) + " grid points"});
        ctx.claims.add({"fig4_block_diagonal_sigma", "Eq. (12), (14)",
                        "singular values of block-diagonal G_s equal the sorted channel magnitudes (max rel. diff)", "",
                        0.0, blk, 1e-7,
                        "W_x1 has poles 8 decades apart: relative rounding ~ eps x 1e8 ~ 2e-8; five times that",
                        Comparison::Within, "invariant", "holds",
                        "Fig. 4(b) plots the per-channel K_DOB, K_x (each at 1.1 gamma_min of its channel, as used for Q "
                        "and Fig. 8); the joint design of Eq. (14) (one gamma for G_s) differs by up to " +
                            f(blk_k, 3) + " relative"});
    });
}
