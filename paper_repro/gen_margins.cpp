// gen_margins: step ③ and ④ of the paper for both channels of Eq. (12) and for the
// block-diagonal G_s: γ_min, ε_max (Eq. 5, two routes), the controllers of Eq. (14) at
// γ = 1.1 γ_min, and the achieved robust-stability norm of Eq. (4).
//
// Writes data/margins.json (all numbers) and the ledger rows eps_max, eps_max_dob,
// eps_max_x, gamma_min_dob, gamma_min_x, achieved_norm_dob, achieved_norm_x, and invariants.
#include <cmath>
#include <cstdio>
#include <string>

#include "analysis/hinf_norm.hpp"
#include "design.hpp"
#include "generator.hpp"
#include "lti/abscissa.hpp"

using namespace dobshape;
using namespace dobshape::paper;
using report::Claim;
using report::Comparison;

namespace {

std::string f(double v, int digits = 4) { return fixed(v, digits); }

std::string signed_pct(double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%+.1f", v);
    return b;
}

struct ChannelNumbers {
    double gamma_min, eps_max, eps_hankel, gamma, norm_eq4, norm_4block, cl_abscissa, res_x, res_z;
};

ChannelNumbers channel(const LoopShapingDesign& d) {
    ChannelNumbers c{};
    c.gamma_min = d.margin.gamma_min;
    c.eps_max = d.margin.eps_max;
    const LeftCoprimeFactors lcf = normalized_lcf(d.Gs, d.margin);
    c.eps_hankel = eps_max_hankel(lcf);
    c.gamma = d.gamma;
    const HinfNormResult n4 = hinf_norm(robust_stability_tf(d.Gs, d.K_inf, lcf));
    if (!n4.ok) throw NumericalFailure("H-inf norm of Eq. (4): " + n4.failure);
    const HinfNormResult nb = hinf_norm(four_block(d.Gs, d.K_inf));
    if (!nb.ok) throw NumericalFailure("H-inf norm of the four-block: " + nb.failure);
    c.norm_eq4 = n4.norm;
    c.norm_4block = nb.norm;
    c.cl_abscissa = spectral_abscissa(output_sensitivity(d.Gs, d.K_inf));
    c.res_x = d.margin.care_x.rel_residual;
    c.res_z = d.margin.care_z.rel_residual;
    return c;
}

}  // namespace

int main(int argc, char** argv) {
    return run_generator(argc, argv, "gen_margins", [](GeneratorContext& ctx) {
        //! [margins_design]
        const PaperDesign& pd = paper_design();
        const ChannelNumbers dob = channel(pd.dob), x = channel(pd.x), full = channel(pd.full);
        //! [margins_design]

        nlohmann::json j;
        auto put = [&](const char* name, const ChannelNumbers& c, const LoopShapingDesign& d) {
            j[name] = {{"gamma_min", c.gamma_min},     {"eps_max", c.eps_max},       {"eps_max_hankel", c.eps_hankel},
                       {"gamma", c.gamma},             {"achieved_norm", c.norm_eq4}, {"four_block_norm", c.norm_4block},
                       {"closed_loop_abscissa", c.cl_abscissa}, {"care_residual_x", c.res_x},
                       {"care_residual_z", c.res_z},   {"shaped_plant_order", d.Gs.nx()},
                       {"controller_order", d.K.nx()}};
        };
        put("dob", dob, pd.dob);
        put("x", x, pd.x);
        put("Gs", full, pd.full);
        ctx.write_data("margins.json", j.dump(2) + "\n");

        std::printf("channel   gamma_min   eps_max   eps_max(Hankel)   gamma     ||Eq.4||_inf   ||4-block||_inf\n");
        for (auto [name, c] : {std::pair{"DOB", dob}, std::pair{"x", x}, std::pair{"G_s", full}})
            std::printf("%-8s  %9.6f  %8.6f  %15.6f  %8.6f  %12.6f  %14.6f\n", name, c.gamma_min, c.eps_max,
                        c.eps_hankel, c.gamma, c.norm_eq4, c.norm_4block);

        const std::string printed = "0.626 printed to three decimals: half a unit of the last digit";
        const double pe = kPaperEpsMax;
        ctx.claims.add({"eps_max", "Sec. 3, Eq. (5)", "maximum stability margin eps_max of G_s (Eq. 12)", "", pe,
                        full.eps_max, 5e-4, printed, Comparison::Within, "paper", "not reproduced",
                        "eps_max(G_s) = min over the two channels = " + f(full.eps_max) + " (" +
                            signed_pct(100.0 * (full.eps_max - pe) / pe) +
                            " % from 0.626), set by the feedback channel; the DOB channel alone gives " +
                            f(dob.eps_max) + ". Computed from the weights exactly as printed. Why: tested and not adopted: the rounding "
                            "envelope of the printed coefficients (forensics_eps_rounding_range_gs), a design at 40 kHz "
                            "(forensics_eps_max_discrete_40k), gamma/eps confusions (forensics_gamma_eps_confusion); one "
                            "misprint of W_x1 would fit (forensics_misprint_x)."});
        // For block-diagonal G_s, eps_max(G_s) = min of the channels: the printed 0.626 says
        // every channel has eps_max >= 0.626 (and gamma_min <= 1/0.626).
        const std::string implied = "implied by the printed 0.626 for block-diagonal G_s (eps_max(G_s) = min of channels)";
        ctx.claims.add({"eps_max_dob", "Sec. 3, Eq. (5)", "eps_max of the DOB channel W_DOB2 G_x W_DOB1", "", pe,
                        dob.eps_max, 5e-4, implied + "; half a unit of the printed last digit", Comparison::AtLeast,
                        "forensics", "hypothesis fits", "hypothesis: the printed 0.626 is met by the DOB channel on its own (the K_DOB design): " + f(dob.eps_max) +
                            " >= 0.626; G_s as printed is set by the feedback channel (eps_max)"});
        ctx.claims.add({"eps_max_x", "Sec. 3, Eq. (5)", "eps_max of the feedback channel W_x2 G_x W_x1", "", pe, x.eps_max,
                        5e-4, implied + "; half a unit of the printed last digit", Comparison::AtLeast, "forensics",
                        "does not fit (not adopted)", "hypothesis: the feedback channel on its own reaches 0.626: " + f(x.eps_max) + " < 0.626"});
        ctx.claims.add({"gamma_min_dob", "Sec. 3, Eq. (5)", "gamma_min = 1/eps_max of the DOB channel", "", 1.0 / pe,
                        dob.gamma_min, 5e-4 / (pe * pe), implied + "; the eps tolerance mapped through 1/eps",
                        Comparison::AtMost, "forensics", "hypothesis fits", "as eps_max_dob, through gamma_min = 1/eps_max: DOB channel gamma_min = " + f(dob.gamma_min)});
        ctx.claims.add({"gamma_min_x", "Sec. 3, Eq. (5)", "gamma_min = 1/eps_max of the feedback channel", "", 1.0 / pe,
                        x.gamma_min, 5e-4 / (pe * pe), implied + "; the eps tolerance mapped through 1/eps",
                        Comparison::AtMost, "forensics", "does not fit (not adopted)", "as eps_max_x, through gamma_min = 1/eps_max: feedback channel gamma_min = " + f(x.gamma_min)});
        ctx.claims.add({"eps_max_above_quarter", "Sec. 3", "eps_max of G_s exceeds 0.25 (suitable for sub-optimal design)",
                        "", 0.25, full.eps_max, 0.0, "a bound stated in the text, no rounding", Comparison::AtLeast,
                        "paper", "reproduced", "eps_max(G_s) = " + f(full.eps_max)});
        // Invariants: must hold whatever the paper says.
        const std::string hinf_tol = "H-inf norm computed to relative 1e-10; 1e-8 relative leaves margin";
        for (auto [id, c] : {std::pair{"achieved_norm_dob", dob}, std::pair{"achieved_norm_x", x}})
            ctx.claims.add({id, "Eq. (4), step 4", "||[K;I](I-G_s K)^-1 M^-1||_inf <= gamma (K = K_inf, gamma = 1.1 gamma_min)",
                            "", c.gamma, c.norm_eq4, 1e-8 * c.gamma, hinf_tol, Comparison::AtMost, "invariant",
                            "holds",
                            "achieved " + f(c.norm_eq4, 6) + " vs gamma " + f(c.gamma, 6)});
        for (auto [id, c] : {std::pair{"eps_routes_agree_dob", dob}, std::pair{"eps_routes_agree_x", x}})
            ctx.claims.add({id, "Eq. (5)", "eps_max by (1+rho(XZ))^-1/2 vs by the Hankel norm of [N M]", "", c.eps_max,
                            c.eps_hankel, 1e-7,
                            "Gramians of factors with time constants over 8 decades: relative error ~ eps * 1e8 ~ 2e-8; five times that",
                            Comparison::Within, "invariant", "holds", ""});
        for (auto [id, c] : {std::pair{"four_block_equals_eq4_dob", dob}, std::pair{"four_block_equals_eq4_x", x}})
            ctx.claims.add({id, "Eq. (4), App. A", "||Eq. (4)||_inf equals the four-block norm ([M N] co-inner)", "",
                            c.norm_eq4, c.norm_4block, 1e-8 * c.norm_eq4, hinf_tol, Comparison::Within, "invariant",
                            "holds", ""});
        for (auto [id, c] : {std::pair{"closed_loop_stable_dob", dob}, std::pair{"closed_loop_stable_x", x}})
            ctx.claims.add({id, "Eq. (14)", "max Re of the nominal closed-loop poles (G_s with K_inf, u = K y)", "rad/s",
                            0.0, c.cl_abscissa, 0.0, "strict stability: no tolerance", Comparison::AtMost, "invariant",
                            "holds", ""});
    });
}
