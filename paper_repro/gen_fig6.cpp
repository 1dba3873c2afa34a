// gen_fig6: the output disturbance of Fig. 6 (Sec. 4) and the calibration of its one unknown.
//
// The paper gives only "a low frequency noise component which varies, having a maximum of
// 50nm during 10 seconds". The generator (src/sim/disturbance.hpp) is seeded white noise
// through a 2nd-order Butterworth low-pass with corner f_c, scaled to max |d| = 50 nm over
// 10 s at 40 kHz. f_c is unknown: this program sweeps it (no-DOB and DOB steady-state errors
// vs f_c, written to fig6_sweep.dat) and calibrates it on the no-DOB claim (13 nm), exactly
// as gen_fig7 does; the calibrated disturbance is written to fig6.dat.
//
// Ledger row: disturbance_max_nm (an input; checks the generator's scaling).
#include <cmath>
#include <cstdio>
#include <string>

#include "generator.hpp"
#include "time_study.hpp"

using namespace dobshape;
using namespace dobshape::paper;
using report::Comparison;

namespace {

std::string f(double v, int digits = 3) { return fixed(v, digits); }

}  // namespace

int main(int argc, char** argv) {
    return run_generator(argc, argv, "gen_fig6", [](GeneratorContext& ctx) {
        const Fig7Setup& fig7 = fig7_setup();  // window start, calibrated corner, disturbance
        const double t_ss = fig7.t_steady, fc = fig7.corner_hz;

        // --- the sweep: how the errors depend on the unknown corner --------------------
        const SampledDataLoop inner = sampled_loop(LoopCase::InnerLoop), classical = sampled_loop(LoopCase::Classical);
        // built by appends: g++ 12 -O3 with the precompiled header warns (-Warray-bounds, a false
        // positive of its std::string operator+ inlining) on "literal" + std::to_string(...) + ...
        std::string sweep = "# corner sweep of the Fig. 6 disturbance (seed ";
        sweep += std::to_string(kDisturbanceSeed);
        sweep += "); steady-state errors max|y-r| for t >= ";
        sweep += f(t_ss, 4);
        sweep += " s\n# corner_hz  err_nodob_nm  err_dob_inner_nm  err_dob_classical_nm\n";
        std::printf("corner [Hz]   no DOB [nm]   DOB (a) [nm]   DOB (b) [nm]\n");
        constexpr int n_sweep = 25;
        double rel_a0 = 0.0;  // max |e_a/e_0 - 1| over the sweep: does reading (a) lie on the no-DOB curve?
        for (int i = 0; i < n_sweep; ++i) {
            const double fcs = 0.1 * std::pow(10.0, 3.0 * i / (n_sweep - 1));  // 0.1 .. 100 Hz
            LowFrequencyDisturbance gen(disturbance_spec(fcs));
            const std::vector<double> d = gen.generate();
            Scenario s;
            s.disturbance = &d;
            s.steps = gen.samples();
            const double e0 = nodob_error_for_corner(fcs, t_ss);
            const double ea = max_tracking_error(simulate_case(inner, s), t_ss);
            const double eb = max_tracking_error(simulate_case(classical, s), t_ss);
            char line[160];
            std::snprintf(line, sizeof line, "%.6g %.6g %.6g %.6g\n", fcs, e0 * 1e9, ea * 1e9, eb * 1e9);
            sweep += line;
            rel_a0 = std::max(rel_a0, std::abs(ea / e0 - 1.0));
            std::printf("%10.4g   %11.4f   %12.4f   %12.4f\n", fcs, e0 * 1e9, ea * 1e9, eb * 1e9);
        }
        ctx.write_data("fig6_sweep.dat", sweep);

        // --- the calibrated disturbance ---------------------------------------------------
        const std::vector<double>& d = fig7.disturbance;
        double peak = 0.0;
        for (double v : d) peak = std::max(peak, std::abs(v));
        std::string out = "# Fig. 6 output disturbance: seeded white noise (seed ";  // appends: see above
        out += std::to_string(kDisturbanceSeed);
        out += ") through a 2nd-order Butterworth low-pass, corner ";
        out += f(fc, 4);
        out += " Hz (calibrated on the no-DOB 13 nm), scaled to max|d| = 50 nm over 10 s at 40 kHz\n"
               "# every 20th sample\n# t_s  d_nm\n";
        for (std::size_t k = 0; k < d.size(); k += 20) {
            char line[64];
            std::snprintf(line, sizeof line, "%.6f %.6f\n", static_cast<double>(k) * sample_time(), d[k] * 1e9);
            out += line;
        }
        ctx.write_data("fig6.dat", out);
        ctx.write_data("fig6_corner.dat", "# calibrated corner [Hz] and the no-DOB target [nm]\n" + f(fc, 6) + " " +
                                              f(kNoDobClaim * 1e9, 3) + "\n");
        ctx.write_gp_vars("fig6_labels.gp", GnuplotVars()
                                                .set("corner_hz", fc)
                                                .set("d_max_nm", peak * 1e9)
                                                .set("claim_nodob_nm", kNoDobClaim * 1e9)
                                                .set("claim_dob_nm", kDobClaim * 1e9)
                                                .set("t_ss", t_ss)
                                                .set("rel_a0", rel_a0)
                                                // on the log axis (4 decades over ~190 px) one pixel is ~5 %
                                                .set_text("overlap_a0_text",
                                                          rel_a0 < 0.05 ? "DOB (a) lies under the no-DOB curve (max difference " +
                                                                              f(100.0 * rel_a0, 1) + " %)"
                                                                        : "DOB (a) and no DOB differ by up to " +
                                                                              f(100.0 * rel_a0, 1) + " %"));
        ctx.write_data("fig6_calibration.json",
                       nlohmann::json{{"corner_hz", fc},
                                      {"seed", kDisturbanceSeed},
                                      {"steady_state_from_s", t_ss},
                                      {"steady_band_nm", kSteadyBand * 1e9},
                                      {"target_nodob_nm", kNoDobClaim * 1e9},
                                      {"max_abs_nm", peak * 1e9}}
                               .dump(2) +
                           "\n");
        std::printf("steady state from t = %.4f s; calibrated corner f_c = %.4f Hz; max|d| = %.9f nm\n", t_ss, fc,
                    peak * 1e9);

        ctx.claims.add({"disturbance_max_nm", "Sec. 4, Fig. 6", "max |d| of the output disturbance over 10 s (an input)",
                        "nm", 50.0, peak * 1e9, 50.0 * 8 * std::numeric_limits<double>::epsilon(),
                        "one multiplication by the computed scale: a few ulps of 50 nm", Comparison::Within, "input",
                        "input as printed",
                        "an input, not a result: the generator scales its realization to this peak. Spectrum unknown in "
                        "the paper; corner f_c = " +
                            f(fc, 4) + " Hz calibrated on the no-DOB 13 nm (see track_err_nodob_nm)"});
    });
}
