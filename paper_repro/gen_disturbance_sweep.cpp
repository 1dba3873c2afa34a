// gen_disturbance_sweep: how much the Fig. 7 verdict depends on the unknown disturbance.
//
// Sec. 4 pins the disturbance only by its peak (50 nm over 10 s) and by the no-DOB error
// (13 nm); its spectrum shape and its realization are our assumptions (sim/disturbance.hpp:
// Butterworth low-pass of order 2 of seeded white noise). Here every combination of
// several seeds and the filter orders 1 to 4 is recalibrated on its own to the 13 nm no-DOB error
// (calibrate_corner), and the DOB errors are computed on it: reading (a),
// reading (b) and the printed Eq. (15) Q in the classical DOB, under the Fig. 7 conditions
// otherwise (40 kHz, residualize + Tustin, the same steady-state window).
//
// usage: gen_disturbance_sweep [--seeds N] --data DIR --claims FILE   (default N = 3 seeds)
// Data: dist_sweep.dat (one line per disturbance), dist_sweep_labels.gp.
// Rows: forensics_dist_min_err_{classical,inner,printed_q}_nm (the hypothesis "some plausible
// disturbance brings the DOB error below 1 nm"), dist_sweep_calibration (calibrated).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "generator.hpp"
#include "hypotheses.hpp"
#include "time_study.hpp"

using namespace dobshape;
using namespace dobshape::paper;
using report::Comparison;
namespace hy = dobshape::paper::hypotheses;

namespace {

std::string f(double v, int digits = 3) { return fixed(v, digits); }

struct Row {
    std::uint64_t seed = 0;
    int order = 0;
    double corner_hz = 0.0, nodob = 0.0, inner = 0.0, classical = 0.0, printed_q = 0.0;  // errors [m]
};

}  // namespace

int main(int argc, char** argv) {
    int n_seeds = 3;
    std::vector<char*> rest{argv[0]};
    for (int i = 1; i < argc; ++i) {
        if (std::string(argv[i]) == "--seeds" && i + 1 < argc) {
            char* end = nullptr;
            const long v = std::strtol(argv[++i], &end, 10);
            if (end == nullptr || *end != '\0' || v < 1 || v > 1000) {
                std::fprintf(stderr, "gen_disturbance_sweep: --seeds needs an integer in 1..1000\n");
                return 2;
            }
            n_seeds = static_cast<int>(v);
        } else {
            rest.push_back(argv[i]);
        }
    }
    return run_generator(static_cast<int>(rest.size()), rest.data(), "gen_disturbance_sweep", [n_seeds](GeneratorContext& ctx) {
        // the steady-state window of Fig. 7 (settling_time of the three paper loops, as fig7_setup)
        const double t_ss = settling_time({LoopCase::NoDob, LoopCase::InnerLoop, LoopCase::Classical}, kSteadyBand, kSettleHorizon);
        const SampledDataLoop la = sampled_loop(LoopCase::InnerLoop), lb = sampled_loop(LoopCase::Classical);
        const SampledDataLoop lq(case_study().Gx, discrete_controller(hy::printed_q_classical_controller()).K);
        const SampledDataLoop l0 = sampled_loop(LoopCase::NoDob);
        // the calibration stops when the no-DOB error is within rel_tol of 13 nm
        const double rel_tol = 1e-6;
        std::vector<Row> rows;
        for (int order : {1, 2, 3, 4})
            for (int is = 0; is < n_seeds; ++is) {
                Row r;
                r.seed = kDisturbanceSeed + static_cast<std::uint64_t>(is);
                r.order = order;
                r.corner_hz = calibrate_corner(kNoDobClaim, t_ss, r.seed, order, rel_tol, 0.5, 200.0, 6);
                LowFrequencyDisturbance gen(disturbance_spec(r.corner_hz, r.seed, order));
                const std::vector<double> d = gen.generate();
                Scenario sc;
                sc.disturbance = &d;
                sc.steps = gen.samples();
                r.nodob = max_tracking_error(simulate_case(l0, sc), t_ss);
                r.inner = max_tracking_error(simulate_case(la, sc), t_ss);
                r.classical = max_tracking_error(simulate_case(lb, sc), t_ss);
                r.printed_q = max_tracking_error(simulate_case(lq, sc), t_ss);
                std::printf("seed %llu order %d: corner %.4f Hz  no DOB %.4f  (a) %.4f  (b) %.4f  printed Q %.4f nm\n",
                            static_cast<unsigned long long>(r.seed), order, r.corner_hz, r.nodob * 1e9, r.inner * 1e9,
                            r.classical * 1e9, r.printed_q * 1e9);
                rows.push_back(r);
            }

        std::string dat = "# disturbance sweep: each disturbance recalibrated to the 13 nm no-DOB error; window t >= " + f(t_ss, 4) +
                          " s, 40 kHz\n# index seed order corner_Hz err_nodob_nm err_inner_nm err_classical_nm err_printed_q_nm\n";
        for (std::size_t i = 0; i < rows.size(); ++i) {
            char line[240];
            std::snprintf(line, sizeof line, "%zu %llu %d %.6f %.6f %.6f %.6f %.6f\n", i, static_cast<unsigned long long>(rows[i].seed),
                          rows[i].order, rows[i].corner_hz, rows[i].nodob * 1e9, rows[i].inner * 1e9, rows[i].classical * 1e9,
                          rows[i].printed_q * 1e9);
            dat += line;
        }
        ctx.write_data("dist_sweep.dat", dat);

        auto range = [&](double Row::*m) {
            double lo = std::numeric_limits<double>::infinity(), hi = -lo;
            for (const Row& r : rows) {
                lo = std::min(lo, r.*m);
                hi = std::max(hi, r.*m);
            }
            return std::pair{lo, hi};
        };
        const auto [c_lo, c_hi] = range(&Row::corner_hz);
        const auto [a_lo, a_hi] = range(&Row::inner);
        const auto [b_lo, b_hi] = range(&Row::classical);
        const auto [q_lo, q_hi] = range(&Row::printed_q);
        double cal_dev = 0.0;
        for (const Row& r : rows) cal_dev = std::max(cal_dev, std::abs(r.nodob - kNoDobClaim));

        GnuplotVars v;
        v.set("n_dist", static_cast<double>(rows.size())).set("n_seeds", n_seeds).set("t_ss", t_ss)
            .set("corner_lo", c_lo).set("corner_hi", c_hi)
            .set("a_lo", a_lo * 1e9).set("a_hi", a_hi * 1e9).set("b_lo", b_lo * 1e9).set("b_hi", b_hi * 1e9)
            .set("q_lo", q_lo * 1e9).set("q_hi", q_hi * 1e9)
            .set("claim_dob_nm", kDobClaim * 1e9).set("claim_nodob_nm", kNoDobClaim * 1e9);
        ctx.write_gp_vars("dist_sweep_labels.gp", v);
        // the Fig. 7 disturbance itself (seed kDisturbanceSeed, order 2), for the page's comparison with gen_fig7
        double def_corner = std::numeric_limits<double>::quiet_NaN(), def_classical = def_corner;
        for (const Row& r : rows)
            if (r.seed == kDisturbanceSeed && r.order == 2) {
                def_corner = r.corner_hz;
                def_classical = r.classical * 1e9;
            }
        ctx.write_data("dist_sweep.json", nlohmann::json{{"disturbances", rows.size()},
                                                         {"default_corner_hz", def_corner}, {"default_classical_nm", def_classical},
                                                         {"corner_hz_min", c_lo}, {"corner_hz_max", c_hi},
                                                         {"inner_min_nm", a_lo * 1e9}, {"inner_max_nm", a_hi * 1e9},
                                                         {"classical_min_nm", b_lo * 1e9}, {"classical_max_nm", b_hi * 1e9},
                                                         {"printed_q_min_nm", q_lo * 1e9}, {"printed_q_max_nm", q_hi * 1e9}}
                                                  .dump(2) + "\n");

        const std::string conds = std::to_string(rows.size()) + " disturbances (seeds " + std::to_string(kDisturbanceSeed) + ".." +
                                  std::to_string(kDisturbanceSeed + static_cast<std::uint64_t>(n_seeds) - 1) +
                                  " x Butterworth order 1 to 4, 50 nm peak over 10 s), each with its corner recalibrated so that the "
                                  "no-DOB error is 13 nm (corners " + f(c_lo, 3) + ".." + f(c_hi, 3) + " Hz); window t >= " +
                                  f(t_ss, 4) + " s, 40 kHz, residualize + Tustin";
        const std::string hyp = "hypothesis: a plausible disturbance (another seed or spectrum order, same 13 nm without DOB) brings "
                                "the DOB error below 1 nm: ";
        const std::string strict = "a strict bound stated in the text (less than 1 nm), as track_err_dob_nm";
        ctx.claims.add({"forensics_dist_min_err_classical_nm", "Sec. 4, Fig. 7 (forensics, ours)",
                        "smallest steady-state error with DOB, reading (b), over the recalibrated disturbances", "nm", kDobClaim * 1e9,
                        b_lo * 1e9, 0.0, strict, Comparison::AtMost, "forensics", "does not fit (not adopted)",
                        hyp + "range " + f(b_lo * 1e9) + ".." + f(b_hi * 1e9) + " nm; " + conds});
        ctx.claims.add({"forensics_dist_min_err_inner_nm", "Sec. 4, Fig. 7 (forensics, ours)",
                        "smallest steady-state error with DOB, reading (a), over the recalibrated disturbances", "nm", kDobClaim * 1e9,
                        a_lo * 1e9, 0.0, strict, Comparison::AtMost, "forensics", "does not fit (not adopted)",
                        hyp + "range " + f(a_lo * 1e9) + ".." + f(a_hi * 1e9) + " nm; " + conds});
        ctx.claims.add({"forensics_dist_min_err_printed_q_nm", "Sec. 4, Fig. 7 (forensics, ours)",
                        "smallest steady-state error with the printed Eq. (15) Q in the classical DOB over the recalibrated disturbances",
                        "nm", kDobClaim * 1e9, q_lo * 1e9, 0.0, strict, Comparison::AtMost, "forensics", "does not fit (not adopted)",
                        hyp + "range " + f(q_lo * 1e9) + ".." + f(q_hi * 1e9) + " nm; " + conds});
        ctx.claims.add({"dist_sweep_calibration", "Sec. 4, Fig. 7", "largest |no-DOB error - 13 nm| over the recalibrated disturbances",
                        "nm", 0.0, cal_dev * 1e9, rel_tol * kNoDobClaim * 1e9,
                        "the calibration's stopping rule: within 1e-6 relative of 13 nm", Comparison::Within, "calibrated", "calibrated",
                        "CALIBRATED, not a test: " + conds});
    });
}
