// gen_fig8: Fig. 8, the output sensitivity d_out -> y of Fig. 3 with and without the DOB, for
// both readings of Fig. 3 defined in synthesis/dob.hpp:
//   without DOB        S_0 = (1 - G_x K_x)^-1
//   (a) inner loop     u = K_x (y - r) + K_DOB y,           S_a = (1 - G_x K_x - G_x K_DOB)^-1
//   (b) classical DOB  u = (1 - Q)^-1 (u_x - Q G_x^-1 y),   S_b = (1 - G_x K_DOB)^-1 (1 - G_x K_x)^-1
// (K_x, K_DOB = W1 K_inf W2 of Eq. (14), positive feedback u = K y.)
//
// Writes data/fig8.dat, data/fig8.json and the ledger rows s_peak_db (reading (a), the reading
// of Sec. 3: "K_DOB ... the independent inner loop controller, and K_x as the outer
// controller"), s_peak_db_classical (reading (b)), s_lowfreq_improvement (both readings).
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "analysis/freqresp.hpp"
#include "analysis/frequency_grid.hpp"
#include "analysis/hinf_norm.hpp"
#include "design.hpp"
#include "generator.hpp"
#include "synthesis/dob.hpp"

using namespace dobshape;
using namespace dobshape::paper;
using report::Comparison;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string f(double v, int digits = 4) { return sig(v, digits); }

struct Peak {
    double db, hz;
};

Peak peak(const StateSpace& S, const char* what) {
    if (!S.is_stable()) throw NumericalFailure(std::string("gen_fig8: closed loop ") + what + " is unstable");
    const HinfNormResult h = hinf_norm(S);
    if (!h.ok) throw NumericalFailure(std::string("gen_fig8: H-inf norm of ") + what + ": " + h.failure);
    return {20.0 * std::log10(h.norm), h.peak_frequency / (2.0 * kPi)};
}

}  // namespace

int main(int argc, char** argv) {
    return run_generator(argc, argv, "gen_fig8", [](GeneratorContext& ctx) {
        const PaperDesign& pd = paper_design();
        const CaseStudy& cs = case_study();
        const StateSpace& Kx = pd.x.K;
        const StateSpace& Kd = pd.dob.K;
        const StateSpace S0 = dob_output_sensitivity(cs.Gx, Kx, nullptr, Fig3Reading::InnerLoop);
        const StateSpace Sa = dob_output_sensitivity(cs.Gx, Kx, &Kd, Fig3Reading::InnerLoop);
        const StateSpace Sb = dob_output_sensitivity(cs.Gx, Kx, &Kd, Fig3Reading::Classical);
        const Peak p0 = peak(S0, "without DOB"), pa = peak(Sa, "(a) inner loop"), pb = peak(Sb, "(b) classical");

        // 0.1 Hz .. 10 kHz: 1500 log points plus the lightly damped poles and zeros of the three
        // sensitivities (the plant's mode is a notch of every S: frequency_grid.hpp)
        const std::vector<double> wgrid =
            frequency_grid({&S0, &Sa, &Sb}, std::log10(2.0 * kPi * 0.1), std::log10(2.0 * kPi * 1e4), 1500);
        const std::vector<double> fhz = to_hz(wgrid);
        const FrequencyResponse f0(S0), fa(Sa), fb(Sb);
        std::ostringstream dat;
        dat << "# Fig. 8: output sensitivity d_out -> y. f_Hz |S| dB: without DOB, (a) inner loop, (b) classical DOB; "
               "then 20 log10 |S_DOB/S_noDOB| for (a), (b)\n";
        // Low-frequency claim: on f <= 50 Hz the DOB must lower |S| at every grid point.
        double worst_a = -1e300, worst_b = -1e300;  // max over f <= 50 Hz of 20 log10(|S_dob|/|S_0|)
        double at1_a = 0.0, at1_b = 0.0;
        Peak ratio_a{-1e300, 0.0}, ratio_b{-1e300, 0.0};  // max over the grid of 20 log10 |S_dob/S_0|
        double diff_a0 = 0.0;                              // max | |S_a| - |S_0| | in dB (curves on top of each other?)
        double diff_a0_away = 0.0;                         // the same more than 20 % away from the plant's mode
        const double f_mode = PlantParameters{}.wn / (2.0 * kPi);
        for (const double fz : fhz) {
            const double w = 2.0 * kPi * fz;
            const double s0 = std::abs(f0.at(w)(0, 0)), sa = std::abs(fa.at(w)(0, 0)), sb = std::abs(fb.at(w)(0, 0));
            const double ra = 20.0 * std::log10(sa / s0), rb = 20.0 * std::log10(sb / s0);
            char line[200];
            std::snprintf(line, sizeof line, "%.8e %.6f %.6f %.6f %.6f %.6f\n", fz, 20.0 * std::log10(s0), 20.0 * std::log10(sa),
                          20.0 * std::log10(sb), ra, rb);
            dat << line;
            if (fz <= 50.0) {
                worst_a = std::max(worst_a, ra);
                worst_b = std::max(worst_b, rb);
            }
            if (ra > ratio_a.db) ratio_a = {ra, fz};
            if (rb > ratio_b.db) ratio_b = {rb, fz};
            diff_a0 = std::max(diff_a0, std::abs(ra));
            if (std::abs(fz / f_mode - 1.0) > 0.2) diff_a0_away = std::max(diff_a0_away, std::abs(ra));
        }
        {
            const double w1 = 2.0 * kPi;
            const double s0 = std::abs(f0.at(w1)(0, 0));
            at1_a = 20.0 * std::log10(std::abs(fa.at(w1)(0, 0)) / s0);
            at1_b = 20.0 * std::log10(std::abs(fb.at(w1)(0, 0)) / s0);
        }
        ctx.write_data("fig8.dat", dat.str());

        nlohmann::json j;
        j["peak_db"] = {{"without", p0.db}, {"inner_loop", pa.db}, {"classical", pb.db}};
        j["peak_hz"] = {{"without", p0.hz}, {"inner_loop", pa.hz}, {"classical", pb.hz}};
        j["lowfreq_worst_ratio_db"] = {{"inner_loop", worst_a}, {"classical", worst_b}};
        j["ratio_at_1hz_db"] = {{"inner_loop", at1_a}, {"classical", at1_b}};
        j["ratio_peak_db"] = {{"inner_loop", ratio_a.db}, {"classical", ratio_b.db}};
        j["ratio_peak_hz"] = {{"inner_loop", ratio_a.hz}, {"classical", ratio_b.hz}};
        j["grid_points"] = fhz.size();
        ctx.write_data("fig8.json", j.dump(2) + "\n");
        // Reading (a) on top of the no-DOB curve? Said on the figure when the largest difference is
        // below 0.5 dB: the |S| axis spans 85 dB over ~300 px, so 0.5 dB is under two pixels.
        const double overlap_thr_db = 0.5;
        GnuplotVars v;
        v.set("peak_nodob", p0.db).set("peak_nodob_hz", p0.hz)
            .set("peak_a", pa.db).set("peak_a_hz", pa.hz)
            .set("peak_b", pb.db).set("peak_b_hz", pb.hz)
            .set("ratio_peak_a", ratio_a.db).set("ratio_peak_a_hz", ratio_a.hz)
            .set("ratio_peak_b", ratio_b.db).set("ratio_peak_b_hz", ratio_b.hz)
            .set("paper_peak_db", 4.0).set("spec_db", 6.0)
            .set("diff_a0_db", diff_a0).set("overlap_threshold_db", overlap_thr_db)
            .set("diff_a0_away_db", diff_a0_away)
            .set_text("overlap_a0_text",
                      diff_a0 < overlap_thr_db
                          ? "reading (a) lies under the no-DOB curve: they differ by at most " + sig(diff_a0, 2) + " dB"
                          : (diff_a0_away < overlap_thr_db
                                 ? "reading (a) lies under the no-DOB curve except within 20 % of the plant's mode (" +
                                       sig(f_mode, 3) + " Hz):\nthey differ by at most " + sig(diff_a0_away, 2) +
                                       " dB elsewhere, " + sig(diff_a0, 2) + " dB near the mode"
                                 : "reading (a) and no DOB differ by up to " + sig(diff_a0, 3) + " dB"));
        ctx.write_gp_vars("fig8_labels.gp", v);
        std::printf("peaks: without %.3f dB @ %.1f Hz, (a) %.3f dB @ %.1f Hz, (b) %.3f dB @ %.1f Hz\n", p0.db, p0.hz,
                    pa.db, pa.hz, pb.db, pb.hz);
        std::printf("below 50 Hz worst |S_dob/S_0|: (a) %.3f dB, (b) %.3f dB; at 1 Hz: (a) %.2f dB, (b) %.2f dB\n",
                    worst_a, worst_b, at1_a, at1_b);

        const std::string about = "'about 4dB': read as 4 dB to the nearest dB, half a unit = 0.5 dB";
        ctx.claims.add({"s_peak_db", "Sec. 4, Fig. 8",
                        "peak of the output sensitivity |S| with DOB, reading (a) of Fig. 3 (inner loop, u = K_x(y-r) + K_DOB y)",
                        "dB", 4.0, pa.db, 0.5, about, Comparison::Within, "paper", "not reproduced",
                        "(a) " + f(pa.db, 4) + " dB at " + f(pa.hz, 4) + " Hz; (b) classical " + f(pb.db, 4) +
                            " dB at " + f(pb.hz, 4) + " Hz; without DOB " + f(p0.db, 4) + " dB at " + f(p0.hz, 4) +
                            " Hz. Why: no tested hypothesis gives about 4 dB: K_x alone peaks at " + f(p0.db, 3) +
                            " dB and the DOB of the printed weights adds " + f(pa.db - p0.db, 3) + " dB (a), " +
                            f(pb.db - p0.db, 3) + " dB (b)"});
        ctx.claims.add({"s_peak_db_classical", "Sec. 4, Fig. 8",
                        "peak of |S| with DOB, reading (b) of Fig. 3 (classical DOB, u = (1-Q)^-1(u_x - Q G^-1 y))", "dB",
                        4.0, pb.db, 0.5, about, Comparison::Within, "paper", "not reproduced",
                        "(b) " + f(pb.db, 4) + " dB at " + f(pb.hz, 4) + " Hz; without DOB " + f(p0.db, 4) +
                            " dB. Why: as s_peak_db: the DOB adds " + f(pb.db - p0.db, 3) + " dB to the peak of K_x alone; about 4 dB "
                            "would need " + f(4.0 - p0.db, 3) + " dB; no tested hypothesis explains it"});
        // The other reading of "peak of sensitivity about 4 dB": the rise of |S| the DOB causes,
        // peak over frequency of |S_DOB/S_noDOB| (the lower panel of Fig. 8).
        for (auto [id, r, rd] : {std::tuple{"s_ratio_peak_db", ratio_a, "(a) inner loop"},
                                 std::tuple{"s_ratio_peak_db_classical", ratio_b, "(b) classical"}})
            ctx.claims.add({id, "Sec. 4, Fig. 8",
                            std::string("peak over 0.1 Hz..10 kHz of 20 log10 |S_DOB/S_noDOB| (the rise of |S| caused by the "
                                        "DOB), reading ") + rd + " of Fig. 3",
                            "dB", 4.0, r.db, 0.5, about, Comparison::Within, "forensics",
                            "does not fit (not adopted)",
                            "hypothesis: the 'about 4 dB' read as the DOB's rise of |S| instead of the peak of |S| itself (s_peak_db): " +
                                f(r.db, 4) + " dB at " + f(r.hz, 4) + " Hz, on a " + std::to_string(fhz.size()) +
                                "-point grid refined at the lightly damped poles and zeros (frequency_grid)"});
        ctx.claims.add({"s_peak_within_6db", "Sec. 4", "peak |S| with DOB (worse of readings (a), (b)) meets the 6 dB specification",
                        "dB", 6.0, std::max(pa.db, pb.db), 0.0, "a bound stated in the text, no rounding",
                        Comparison::AtMost, "paper", "reproduced", ""});
        ctx.claims.add({"s_lowfreq_improvement", "Sec. 4, Fig. 8",
                        "max over 0.1..50 Hz of 20 log10(|S_DOB|/|S_noDOB|), worse of readings (a) and (b): < 0 means "
                        "the DOB improves the sensitivity everywhere below 50 Hz",
                        "dB", 0.0, std::max(worst_a, worst_b), 0.0, "a qualitative statement: strict, no tolerance",
                        Comparison::AtMost, "paper", "reproduced",
                        "holds only in the strict sense; the size of the improvement is in these numbers. Worst below 50 Hz: (a) " + f(worst_a, 3) + " dB, (b) " + f(worst_b, 3) + " dB; at 1 Hz: (a) " +
                            f(at1_a, 3) + " dB, (b) " + f(at1_b, 3) + " dB"});
    });
}
