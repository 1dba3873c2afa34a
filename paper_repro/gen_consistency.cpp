// gen_consistency: which of the paper's stated outcomes can hold together. A sweep (ours) over
// W_DOB1 (0 dB crossover, roll-off corner, DC gain up to integral action) and two W_x1 (printed,
// with integral action), each designed by the paper's procedure at 1.1 gamma_min and scored
// against every stated outcome (consistency.hpp). Writes the table of the maximal jointly met
// subsets (consistency_table.md, read by the walkthrough through @DATA_TABLE@), the pairwise
// counts (consistency_pairs.dat), every design (consistency_designs.dat, the trade-off figure),
// consistency.json, and the rows consist_*: the identities of the derivation checked on the
// designs (invariant) and the paper's outcome pairs tested on the sweep (forensics).
//
// Default grid: 48 designs, ~0.2 s of CPU each (design, Q analysis, H-inf norm, box grid, one 10 s
// run at 40 kHz); with the Fig. 7 calibration about 15 s of CPU, measured on a loaded 2-core machine.
// DOBSHAPE_CONSISTENCY_FULL=1 runs the full grid (2520 designs, several minutes); the rows are then
// computed on it (the expected verdicts were reviewed on the default grid; the [.slow] test
// "the full consistency grid keeps the default grid's conclusions" checks the forensics rows' sense on it).
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "analysis/freqresp.hpp"
#include "consistency.hpp"
#include "generator.hpp"
#include "lti/interconnect.hpp"
#include "synthesis/dob.hpp"
#include "time_study.hpp"

using namespace dobshape;
using namespace dobshape::paper;
using report::Comparison;

namespace {

std::string f(double v, int d = 4) { return fixed(v, d); }

std::string mark_list(unsigned m) {
    std::string s;
    for (int o = 0; o < kOutcomeCount; ++o)
        if (m >> o & 1u) s += std::string(s.empty() ? "" : ", ") + outcome_label(o);
    return s;
}

std::string describe(const DesignScore& d) {
    const std::string g = std::isfinite(d.params.dc_gain_db) ? f(d.params.dc_gain_db, 0) + " dB" : "integrator";
    return "f_c " + f(d.params.crossover_hz, 0) + " Hz, r " + f(d.params.pole_ratio, 1) + ", L_DOB(0) " + g + ", " +
           to_string(d.x);
}

/// max over w of |S_DOB(jw) - (1 - Q(jw))| / |1 - Q(jw)|: S_DOB = (1 - K G)^-1 from the loop,
/// Q from q_filter() (Eq. 10).
double s_one_minus_q(const StateSpace& G, const StateSpace& K) {
    const std::vector<double> w = logspace(-1.0, 5.0, 300);
    const auto S = freqresp(output_sensitivity(G, K), w);
    const auto Q = freqresp(q_filter(G, K), w);
    double m = 0.0;
    for (std::size_t i = 0; i < w.size(); ++i) {
        const std::complex<double> r = 1.0 - Q[i](0, 0);
        m = std::max(m, std::abs(S[i](0, 0) - r) / std::abs(r));
    }
    return m;
}

}  // namespace

int main(int argc, char** argv) {
    return run_generator(argc, argv, "gen_consistency", [](GeneratorContext& ctx) {
        const char* full_env = std::getenv("DOBSHAPE_CONSISTENCY_FULL");
        const bool full = full_env != nullptr && std::string(full_env) == "1";
        const ConsistencySweep local = full ? consistency_sweep(SweepSize::Full) : ConsistencySweep{};
        const ConsistencySweep& sw = full ? local : consistency_sweep();
        const auto& D = sw.designs;
        std::size_t n_ok = 0;
        for (const auto& d : D) n_ok += d.ok ? 1 : 0;
        std::printf("consistency sweep: %zu designs, %zu designed and nominally stable\n", D.size(), n_ok);

        // ------------------------------------------------ counts: per outcome and per pair
        std::vector<std::vector<int>> pair(kOutcomeCount, std::vector<int>(kOutcomeCount, 0));
        for (const auto& d : D) {
            if (!d.ok) continue;
            for (int a = 0; a < kOutcomeCount; ++a)
                for (int b = 0; b < kOutcomeCount; ++b)
                    if (d.met[static_cast<std::size_t>(a)] && d.met[static_cast<std::size_t>(b)]) ++pair[a][b];
        }
        std::string pd = "# pairwise counts: designs meeting outcome i and outcome j (i, j in table order); labels:";
        for (int o = 0; o < kOutcomeCount; ++o) pd += std::string(" ") + outcome_label(o) + ";";
        pd += "\n";
        for (int a = 0; a < kOutcomeCount; ++a)
            for (int b = 0; b < kOutcomeCount; ++b) pd += std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(pair[a][b]) + "\n";
        ctx.write_data("consistency_pairs.dat", pd);

        // ------------------------------------------------ maximal subsets: the table
        const std::vector<unsigned> maximal = maximal_subsets(D);
        std::string tb = "| # | designs |";
        for (int o = 0; o < kOutcomeCount; ++o) tb += std::string(" ") + outcome_label(o) + " |";
        tb += " example (ours) | its tracking error [nm] |\n|---|---|";
        for (int o = 0; o < kOutcomeCount; ++o) tb += ":-:|";
        tb += "---|---|\n";
        tb += "| all | ";
        tb += std::to_string(n_ok);
        tb += " |";
        for (int o = 0; o < kOutcomeCount; ++o) {
            tb += ' ';
            tb += std::to_string(pair[o][o]);
            tb += " |";
        }
        tb += " designs meeting each outcome alone | |\n";
        nlohmann::json jmax = nlohmann::json::array();
        for (std::size_t k = 0; k < maximal.size(); ++k) {
            const unsigned m = maximal[k];
            int cnt = 0;
            const DesignScore* ex = nullptr;
            for (const auto& d : D)
                if (d.ok && (d.mask() & m) == m) {
                    ++cnt;
                    if (ex == nullptr || d.track_nm < ex->track_nm) ex = &d;
                }
            tb += "| ";
            tb += std::to_string(k + 1);
            tb += " | ";
            tb += std::to_string(cnt);
            tb += " |";
            for (int o = 0; o < kOutcomeCount; ++o) tb += (m >> o & 1u) ? " ✓ |" : " · |";
            tb += ' ';
            tb += describe(*ex);
            tb += " | ";
            tb += std::isfinite(ex->track_nm) ? f(ex->track_nm, 2) : std::string("unstable");
            tb += " |\n";
            jmax.push_back({{"outcomes", mark_list(m)}, {"size", __builtin_popcount(m)}, {"designs", cnt}});
        }
        ctx.write_data("consistency_table.md", tb);

        // ------------------------------------------------ every design (trade-off figure)
        std::string dd = "# one design a line: x_weight(0 printed, 1 integral) f_c_Hz r ldob_dc_db(999: integrator) eps "
                         "q_dc_db q_cut_Hz q_order s_peak_db box_abscissa track_nm robust(0/1) s_le_6(0/1) q0dB(0/1)\n";
        for (const auto& d : D) {
            if (!d.ok || !std::isfinite(d.track_nm)) continue;
            dd += std::to_string(static_cast<int>(d.x)) + " " + f(d.params.crossover_hz, 1) + " " + f(d.params.pole_ratio, 2) + " " +
                  (std::isfinite(d.params.dc_gain_db) ? f(d.params.dc_gain_db, 1) : std::string("999")) + " " + f(d.eps, 5) + " " +
                  f(d.q_dc_db, 5) + " " + f(d.q_cut_hz, 4) + " " + std::to_string(d.q_order) + " " + f(d.s_peak_db, 4) + " " +
                  f(d.box_abscissa, 4) + " " + f(d.track_nm, 5) + " " + (d.met[kRobust] ? "1" : "0") + " " +
                  (d.met[kSbelow6] ? "1" : "0") + " " + (d.met[kQdc] ? "1" : "0") + "\n";
        }
        ctx.write_data("consistency_designs.dat", dd);

        // ------------------------------------------------ the numbers behind the rows
        const double inf = std::numeric_limits<double>::infinity();
        double dc_res = 0.0, l0_max = -inf, int_q0 = 0.0, q0_at_3db = -inf, track_best = inf, track_cut50 = inf,
               track_robust = inf, q_order_min = inf;
        const DesignScore *best = nullptr, *best_rob = nullptr, *best_cut = nullptr;
        double kinf_lo = inf, kinf_hi = 0.0;
        int most = 0;
        unsigned most_mask = 0;
        for (const auto& d : D) {
            if (!d.ok) continue;
            const bool integral = !std::isfinite(d.params.dc_gain_db);
            if (!integral) {
                // Q(0) = -L(0)/(1 - L(0)) with L(0) real: |Q(0)| from L(0) against the measured one
                const double q_from_l = -d.l0 / (1.0 - d.l0);
                dc_res = std::max(dc_res, std::abs(std::pow(10.0, d.q_dc_db / 20.0) - std::abs(q_from_l)));
                l0_max = std::max(l0_max, d.l0);
            } else {
                int_q0 = std::max(int_q0, std::abs(d.q_dc_db));
            }
            if (d.met[kLdobDc]) {
                q0_at_3db = std::max(q0_at_3db, d.q_dc_db);
                kinf_lo = std::min(kinf_lo, d.kinf_dc);
                kinf_hi = std::max(kinf_hi, d.kinf_dc);
            }
            if (d.track_nm < track_best) { track_best = d.track_nm; best = &d; }
            if (d.met[kQcut] && d.track_nm < track_cut50) { track_cut50 = d.track_nm; best_cut = &d; }
            if (d.met[kRobust] && d.met[kSbelow6] && d.track_nm < track_robust) { track_robust = d.track_nm; best_rob = &d; }
            q_order_min = std::min(q_order_min, static_cast<double>(d.q_order));
            const int c = __builtin_popcount(d.mask());
            if (c > most) { most = c; most_mask = d.mask(); }
        }
        if (best == nullptr || best_rob == nullptr || best_cut == nullptr || !std::isfinite(q0_at_3db))
            throw NumericalFailure("gen_consistency: the sweep lacks a design class the rows need");

        // S_DOB = 1 - Q on two designs of the family (one with, one without integral action)
        const CaseStudy& cs = case_study();
        LoopShapingOptions opt;
        opt.gamma_factor = kGammaFactor;
        double s_res = 0.0, dcres2 = 0.0;
        for (const DobWeightParams& p : {DobWeightParams{100.0, 10.0, 20.0, 0.1}, DobWeightParams{200.0, 10.0, inf, 0.1}}) {
            const LoopShapingDesign d = ncfsyn(cs.Gx, to_ss(family_w_dob1(p)), to_ss(w_dob2_tf()), opt);
            s_res = std::max(s_res, s_one_minus_q(cs.Gx, d.K));
            if (std::isfinite(p.dc_gain_db)) dcres2 = std::max(dcres2, dc_identity_residual(cs.Gx, d.K));
        }
        std::printf("DC identity residual %.3g (sweep) %.3g (direct); max L(0) %.4f; integral |Q(0)| dB %.3g; "
                    "S = 1 - Q %.3g\n", dc_res, dcres2, l0_max, int_q0, s_res);
        std::printf("best tracking %.4f nm (%s); with Q cut-off 50 Hz %.4f; robust and S<=6 dB %.4f; most outcomes %d (%s)\n",
                    track_best, describe(*best).c_str(), track_cut50, track_robust, most, mark_list(most_mask).c_str());

        nlohmann::json j;
        j["designs"] = D.size();
        j["designs_ok"] = n_ok;
        j["full_grid"] = full;
        j["maximal_subsets"] = jmax;
        j["most_outcomes"] = most;
        j["track_best_nm"] = track_best;
        j["track_best_qcut_hz"] = best->q_cut_hz;
        j["track_robust_nm"] = track_robust;
        j["track_cut50_nm"] = track_cut50;
        j["q0_at_3db"] = q0_at_3db;
        j["corner_hz"] = fig7_setup().corner_hz;
        // |Q(0)| >= 10^(-0.5/20) needs |L(0)| >= q/(1 - q); at |L_DOB(0)| = 3 dB, |K_inf(0)| >= that / 10^(3/20)
        const double q_req = std::pow(10.0, -0.5 / 20.0), l_req = q_req / (1.0 - q_req), k_req = l_req / std::pow(10.0, 3.0 / 20.0);
        j["l0_required"] = l_req;
        j["kinf0_required_at_3db"] = k_req;
        j["kinf0_at_3db"] = {{"min", kinf_lo}, {"max", kinf_hi}};
        ctx.write_data("consistency.json", j.dump(2) + "\n");

        // ------------------------------------------------ rows
        const std::string src = "consistency of the stated outcomes (sweep of ours)";
        const std::string grid = std::to_string(n_ok) + " designs of the family (consistency.hpp) at 1.1 gamma_min";
        ctx.claims.add({"consist_dc_identity", src + "; Eq. (10) at s = 0 (invariant)",
                        "max over the designs without integral action of ||Q(0)| - |L(0)|/(1 - L(0))|, L = K_DOB G_x", "", 0.0,
                        std::max(dc_res, dcres2), 1e-9,
                        "Q(0) from the Q-filter analysis (dB, 17 digits) and L(0) from the series K G: a few hundred roundings on "
                        "DC gains of order 10", Comparison::AtMost, "invariant", "holds",
                        grid + "; direct evaluation on one design " + sig(dcres2, 3) + "; so |Q(0)| < 1 for every finite L(0) < 0"});
        ctx.claims.add({"consist_l0_negative", src + "; Eq. (10) at s = 0 (invariant)",
                        "largest L(0) = K_DOB(0) G_x(0) over the nominally stable designs without integral action (stable K, G: "
                        "L(0) < 1 is necessary, L(0) < 0 gives Q(0) > 0)", "", 0.0, l0_max, 0.0, "a sign: no tolerance",
                        Comparison::AtMost, "invariant", "holds", grid});
        ctx.claims.add({"consist_integral_q0", src + "; Eq. (10) at s = 0 (invariant)",
                        "largest |20 log10 |Q(0)|| over the designs with an integrator in W_DOB1 (Q(0) = 1 exactly)", "dB", 0.0,
                        int_q0, 1e-8, "Q(0) = 1 is exact; 1e-8 dB = 1e-9 relative, rounding of the DC evaluation",
                        Comparison::AtMost, "invariant", "holds", grid});
        ctx.claims.add({"consist_s_one_minus_q", src + "; Eq. (10) (invariant)",
                        "max over 0.016 Hz .. 16 kHz of |S_DOB - (1 - Q)|/|1 - Q|, S_DOB = (1 - K_DOB G_x)^-1, two designs "
                        "(with and without integral action)", "", 0.0, s_res, 1e-8,
                        "two realizations evaluated independently; |1 - Q| down to ~1e-4 at low frequency with an integrator: "
                        "~1e4 eps x conditioning", Comparison::AtMost, "invariant", "holds",
                        "so the DOB divides the no-DOB error spectrum by |1 - Q| (reading (b): S_b = S_DOB S_x)"});
        ctx.claims.add({"consist_q0_with_ldob_3db", src + "; Sec. 3 (L_DOB 3 dB) against Fig. 5 (Q 0 dB)",
                        "largest |Q(0)| among the designs whose L_DOB has a DC gain of 3 dB +- 0.5", "dB", 0.0, q0_at_3db, 0.5,
                        "'0dB' printed as an integer: half a unit", Comparison::Within, "forensics", "does not fit (not adopted)",
                        grid + ". Why: |Q(0)| = |L(0)|/(1 + |L(0)|) with L(0) = K_inf(0) L_DOB(0); 0 dB within 0.5 dB needs "
                        "|L(0)| >= " + f(l_req, 1) + ", i.e. |K_inf(0)| >= " + f(k_req, 1) + " at 3 dB; these designs give |K_inf(0)| of " +
                            f(kinf_lo, 3) + " to " + f(kinf_hi, 3)});
        ctx.claims.add({"consist_track_best", src + "; Sec. 4, Fig. 7 (13 nm -> < 1 nm)",
                        "smallest Fig. 7 tracking error with the DOB (reading (b)) over the whole sweep", "nm", 1.0, track_best, 0.0,
                        "a strict bound stated in the text (less than 1 nm)", Comparison::AtMost, "forensics",
                        "does not fit (not adopted)",
                        grid + "; best: " + describe(*best) + ", Q cut-off " + f(best->q_cut_hz, 1) + " Hz; disturbance corner " +
                            f(fig7_setup().corner_hz, 2) + " Hz calibrated as Fig. 7"});
        ctx.claims.add({"consist_track_with_qcut50", src + "; Fig. 5 (Q cut-off 50 Hz) against Sec. 4 (< 1 nm)",
                        "smallest Fig. 7 tracking error among the designs whose Q has a 50 Hz +- 5 cut-off", "nm", 1.0, track_cut50,
                        0.0, "a strict bound stated in the text (less than 1 nm)", Comparison::AtMost, "forensics",
                        "does not fit (not adopted)",
                        grid + "; best: " + describe(*best_cut) + ". Why: the DOB multiplies the error spectrum by |1 - Q|, and a "
                        "Q with a 50 Hz cut-off leaves |1 - Q| far above 1/13 at the disturbance's " +
                            f(fig7_setup().corner_hz, 1) + " Hz corner"});
        ctx.claims.add({"consist_track_robust", src + "; Sec. 4 (< 1 nm) against Fig. 8 (S <= 6 dB) and Fig. 9 (mu < 1)",
                        "smallest Fig. 7 tracking error among the designs robustly stable over the box with |S| <= 6 dB", "nm", 1.0,
                        track_robust, 0.0, "a strict bound stated in the text (less than 1 nm)", Comparison::AtMost, "forensics",
                        "does not fit (not adopted)", grid + "; best: " + describe(*best_rob) + ", Q cut-off " +
                                                          f(best_rob->q_cut_hz, 1) + " Hz"});
        ctx.claims.add({"consist_q_order", src + "; Eq. (15) (Q of order 4)",
                        "smallest order of Q (Hankel truncation at 1e-3, as q_order) over the sweep", "", 4.0, q_order_min, 0.0,
                        "an integer", Comparison::Within, "forensics", "does not fit (not adopted)",
                        grid + ". Why: Q has the order of L = K_inf G_s, twice that of G_s (4 here) less what cancels; "
                        "the weights' zeros near the resonance do not cancel it exactly"});
        ctx.claims.add({"consist_all_outcomes", src + "; Secs. 3-4 (all stated outcomes)",
                        "largest number of the 12 stated outcomes met together by one design of the sweep", "", 12.0,
                        static_cast<double>(most), 0.0, "a count", Comparison::AtLeast, "forensics",
                        "does not fit (not adopted)", grid + "; one such set: " + mark_list(most_mask)});
    });
}
