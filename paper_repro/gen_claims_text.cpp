// gen_claims_text: the checkable qualitative statements of Secs. 1, 2 and 5 that no figure
// generator covers, each computed from our results:
//  - Sec. 1 "the Q-filter's (low pass filter)": the gain of Q a decade above its cut-off;
//  - Sec. 1 "DOB may cause poor robustness ... because of an increased peak of the sensitivity
//    function": the classical binomial-Q DOB of baseline.hpp against K_x alone;
//  - Sec. 1/Sec. 5 "disturbances to the MEMS stage are reduced by the proposed DOB": the
//    Fig. 7 tracking error with the DOB relative to without (40 kHz, calibrated disturbance);
//  - Sec. 2.1 Eq. (1) G = M̃⁻¹Ñ and App. A "[M̃ Ñ] is a co-inner function" on a frequency grid;
//  - Sec. 2.1 Proposition 1 / Eq. (3), the sufficiency direction: every constant coprime-factor
//    perturbation with ‖[Δ_M Δ_N]‖ = 0.99 ε (ε = 1/γ of the design) leaves the loop stable
//    (72 directions on the circle; a sample of the allowed set, not a proof).
//
// Writes data/claims_text.json and the ledger rows text_*.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "analysis/freqresp.hpp"
#include "baseline.hpp"
#include "design.hpp"
#include "generator.hpp"
#include "lti/abscissa.hpp"
#include "lti/interconnect.hpp"
#include "reconstructed.hpp"
#include "synthesis/dob.hpp"
#include "synthesis/ncf.hpp"
#include "time_study.hpp"

using namespace dobshape;
using namespace dobshape::paper;
using report::Comparison;
using cd = std::complex<double>;

namespace {

std::string f(double v, int digits = 4) { return fixed(v, digits); }

struct NcfChecks {
    double factorization = 0.0;  ///< max |G − M̃⁻¹Ñ| / |G| on the grid
    double coinner = 0.0;        ///< max | |[Ñ M̃](jω)| − 1 | on the grid
    double worst_abscissa = -std::numeric_limits<double>::infinity();  ///< over the perturbation sample
    double radius = 0.0;         ///< ‖[Δ_M Δ_N]‖ used
    double pole_spread = 0.0;    ///< max(|p|max / |p|min, max |p|/|Re p|) of G_s: pole spread or 1/damping
    int directions = 0;
};

NcfChecks ncf_checks(const LoopShapingDesign& d) {
    NcfChecks c;
    const LeftCoprimeFactors lcf = normalized_lcf(d.Gs, d.margin);
    const std::vector<double> w = logspace(-2.0, 7.0, 1800);
    const VectorXcd p = d.Gs.poles();
    c.pole_spread = p.cwiseAbs().maxCoeff() / p.cwiseAbs().minCoeff();
    for (Index i = 0; i < p.size(); ++i) c.pole_spread = std::max(c.pole_spread, std::abs(p[i]) / std::abs(p[i].real()));
    const FrequencyResponse fg(d.Gs), fnm(lcf.NM);
    for (double wk : w) {
        const cd g = fg.at(wk)(0, 0);
        const auto nm = fnm.at(wk);
        const cd n = nm(0, 0), m = nm(0, 1);
        c.factorization = std::max(c.factorization, std::abs(g - n / m) / std::abs(g));
        c.coinner = std::max(c.coinner, std::abs(std::sqrt(std::norm(n) + std::norm(m)) - 1.0));
    }
    // Proposition 1 / Eq. (3), constant perturbations [Δ_M Δ_N] = r (cos t, sin t).
    c.radius = 0.99 / d.gamma;
    c.directions = 72;
    for (int i = 0; i < c.directions; ++i) {
        const double t = 2.0 * std::numbers::pi * i / c.directions;
        const StateSpace Np(lcf.N.A, lcf.N.B, lcf.N.C, lcf.N.D + MatrixXd::Constant(1, 1, c.radius * std::sin(t)));
        const StateSpace Mp(lcf.M.A, lcf.M.B, lcf.M.C, lcf.M.D + MatrixXd::Constant(1, 1, c.radius * std::cos(t)));
        const StateSpace Gp = series(Np, inverse(Mp));  // (M̃ + Δ_M)⁻¹ (Ñ + Δ_N)
        c.worst_abscissa = std::max(c.worst_abscissa, spectral_abscissa(feedback(Gp, d.K_inf, FeedbackSign::Positive)));
    }
    return c;
}

}  // namespace

int main(int argc, char** argv) {
    return run_generator(argc, argv, "gen_claims_text", [](GeneratorContext& ctx) {
        const CaseStudy& cs = case_study();
        const PaperDesign& pd = paper_design();

        // ---------------------------------------------------------------- Q is a low-pass filter
        const StateSpace Q = q_filter(cs.Gx, pd.dob.K);
        const double fc = cutoff_hz(Q);
        const double q0 = std::abs(evalfr(Q, {0.0, 0.0})(0, 0));
        const double q10 = std::abs(evalfr(Q, {0.0, 2.0 * std::numbers::pi * 10.0 * fc})(0, 0));
        const double q_decade_db = 20.0 * std::log10(q10 / q0);
        // the printed Eq. (15) Q, the same measure
        const StateSpace Qp = to_ss(q_printed_tf());
        const double fcp = cutoff_hz(Qp);
        const double qp_decade_db = 20.0 * std::log10(std::abs(evalfr(Qp, {0.0, 2.0 * std::numbers::pi * 10.0 * fcp})(0, 0)) /
                                                      std::abs(evalfr(Qp, {0.0, 0.0})(0, 0)));
        ctx.claims.add({"text_q_lowpass", "Sec. 1 (\"Q-filter's (low pass filter)\"), Fig. 5",
                        "gain of Q a decade above its -3 dB cut-off, relative to |Q(0)|", "dB", -20.0, q_decade_db, 0.0,
                        "a definition, no rounding: any low-pass of order >= 1 is at least 20 dB down a decade above its corner",
                        Comparison::AtMost, "paper", "reproduced",
                        "ours: cut-off " + f(fc, 2) + " Hz, " + f(q_decade_db, 2) + " dB at " + f(10.0 * fc, 1) +
                            " Hz; printed Eq. (15): cut-off " + f(fcp, 2) + " Hz, " + f(qp_decade_db, 2) + " dB"});

        // ---------------------------------------------------------------- the DOB reduces the error
        const std::vector<LoopCase> cases{LoopCase::NoDob, LoopCase::InnerLoop, LoopCase::Classical};
        const Fig7Setup& fig7 = fig7_setup();
        const double t_ss = fig7.t_steady, corner = fig7.corner_hz;
        const Scenario sc = fig7.scenario();
        double err[3];
        for (std::size_t i = 0; i < cases.size(); ++i) err[i] = max_tracking_error(simulate_case(sampled_loop(cases[i]), sc), t_ss);
        const double ratio_b = err[2] / err[0], ratio_a = err[1] / err[0];
        ctx.claims.add({"text_dob_reduces_error", "Sec. 1 and Sec. 5 (\"disturbances ... are reduced by the proposed DOB\")",
                        "steady-state tracking error with the DOB (reading (b)) divided by the error without, Fig. 7 scenario",
                        "", 1.0, ratio_b, 0.0, "a strict qualitative statement (reduced: ratio below 1), no rounding",
                        Comparison::AtMost, "paper", "reproduced",
                        "with DOB (b) " + f(err[2] * 1e9) + " nm, (a) " + f(err[1] * 1e9) + " nm (ratio " + f(ratio_a) +
                            "), without " + f(err[0] * 1e9) + " nm; reduced by " + f(100.0 * (1.0 - ratio_b), 1) +
                            " %, not to the < 1 nm of Sec. 4 (row track_err_dob_nm)"});

        // ---------------------------------------------------------------- Eq. (1), App. A, Prop. 1
        nlohmann::json j;
        j["q_lowpass"] = {{"cutoff_hz", fc}, {"decade_db", q_decade_db}, {"printed_cutoff_hz", fcp}, {"printed_decade_db", qp_decade_db}};
        j["dob_reduces_error"] = {{"err_nm", {err[0] * 1e9, err[1] * 1e9, err[2] * 1e9}}, {"corner_hz", corner}, {"t_from_s", t_ss}};
        for (auto [name, d] : {std::pair{"dob", &pd.dob}, std::pair{"x", &pd.x}}) {
            const NcfChecks c = ncf_checks(*d);
            const std::string ch = std::string(name) == "dob" ? "DOB channel" : "feedback channel";
            std::printf("%s: factorization %.3e  co-inner %.3e  worst abscissa %.4f (radius %.4f)\n", ch.c_str(), c.factorization,
                        c.coinner, c.worst_abscissa, c.radius);
            j[name] = {{"factorization_rel_error", c.factorization}, {"coinner_error", c.coinner},
                       {"prop1_radius", c.radius}, {"prop1_worst_abscissa", c.worst_abscissa}};
            const std::string sfx = std::string("_") + name;
            ctx.claims.add({"text_ncf_factorization" + sfx, "Sec. 2.1, Eq. (1) (invariant)",
                            "max over 1800 frequencies of |G_s - N/M| / |G_s|, " + ch, "", 0.0, c.factorization,
                            100.0 * std::numeric_limits<double>::epsilon() * c.pole_spread,
                            "frequency responses of a stiff, lightly damped realization: 100 eps x the larger of the pole-magnitude spread and the largest 1/damping of G_s (" +
                                sig(c.pole_spread, 3) + ")",
                            Comparison::AtMost, "invariant", "holds", "max relative error " + sig(c.factorization, 3)});
            ctx.claims.add({"text_ncf_coinner" + sfx, "Sec. 2.1 and App. A (\"[M N] is a co-inner function\") (invariant)",
                            "max over 1800 frequencies of | |[N M](jw)| - 1 |, " + ch, "", 0.0, c.coinner, 1e-9,
                            "normalization holds to the accuracy of the CARE solution Z (relative residual ~1e-16) times its conditioning; 1e-9 leaves margin",
                            Comparison::AtMost, "invariant", "holds", "max deviation " + sig(c.coinner, 3)});
            ctx.claims.add({"text_prop1_sufficiency" + sfx, "Sec. 2.1, Proposition 1 and Eq. (3)",
                            "largest closed-loop real part over constant coprime-factor perturbations with |[dM dN]| = 0.99/gamma (72 directions), G_s with K_inf, " + ch,
                            "rad/s", 0.0, c.worst_abscissa, 0.0, "strict stability: no tolerance", Comparison::AtMost, "paper",
                            "reproduced",
                            "radius " + f(c.radius) + " (gamma = " + f(d->gamma) + "); worst abscissa " + f(c.worst_abscissa, 4) +
                                " rad/s: a sample of the allowed set (constant perturbations), not a proof"});
        }

        // ---------------------------------------------------------------- a classical DOB raises the S peak
        {
            const BaselineComparison bc = baseline_comparison(false);
            const LoopNumbers& none = bc.loops.at(0);
            const LoopNumbers& classical = bc.loops.at(1);
            const double rise_db = 20.0 * std::log10(classical.s_peak / none.s_peak);
            std::string others;
            for (std::size_t i = 2; i < bc.loops.size(); ++i)
                others += "; " + bc.loops[i].name + " " + f(20.0 * std::log10(bc.loops[i].s_peak), 2) + " dB";
            ctx.claims.add({"text_classical_dob_raises_s_peak", "Sec. 1 (\"DOB may cause poor robustness ... increased peak of the sensitivity function\")",
                            "rise of the output-sensitivity peak caused by a classical DOB (binomial Q, 50 Hz, baseline.hpp) over K_x alone",
                            "dB", 0.0, rise_db, 0.0, "a strict qualitative statement (increased: rise above 0 dB), no rounding",
                            Comparison::AtLeast, "paper", "reproduced",
                            "peak |S|: " + none.name + " " + f(20.0 * std::log10(none.s_peak), 2) + " dB, " + classical.name + " " +
                                f(20.0 * std::log10(classical.s_peak), 2) + " dB (rise " + f(rise_db, 2) + " dB)" + others});
        }
        ctx.write_data("claims_text.json", j.dump(2) + "\n");
    });
}
