#include "io/result_json.hpp"

#include <cmath>
#include <limits>

#include "analysis/freqresp.hpp"
#include "export/sos.hpp"
#include "lti/interconnect.hpp"
#include "synthesis/dob.hpp"

namespace dobshape::io {

namespace {

using json = nlohmann::json;

double abscissa(const StateSpace& G) {
    double m = -std::numeric_limits<double>::infinity();
    const VectorXcd p = G.poles();
    for (Index i = 0; i < p.size(); ++i) m = std::max(m, p[i].real());
    return m;
}

json care_json(const CareResult& c) {
    return {{"ok", c.ok},
            {"rel_residual", c.rel_residual},
            {"rcond_u11", c.rcond_u11},
            {"symmetry_error", c.symmetry_error},
            {"stable_count", c.stable_count},
            {"min_abs_real_eig", c.min_abs_real_eig},
            {"newton_iterations", c.newton_iterations},
            {"closed_loop_abscissa", c.closed_loop_abscissa}};
}

/// JSON numbers must be finite; ±inf (e.g. a DC gain at a pole at s = 0) becomes a string.
json num(double v) {
    if (std::isfinite(v)) return v;
    return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
}

}  // namespace

json zpk_to_json(const Zpk& z) {
    auto roots = [](const std::vector<std::complex<double>>& r) {
        json a = json::array();
        for (const auto& x : r) a.push_back(json::array({x.real(), x.imag()}));
        return a;
    };
    return {{"z", roots(z.z)}, {"p", roots(z.p)}, {"k", z.k}};
}

DesignRun run_design(const DesignSpec& spec) {
    DesignRun r;
    r.spec = spec;
    LoopShapingOptions opt;
    opt.gamma_factor = spec.gamma_factor;
    r.design = ncfsyn(spec.plant, spec.W1, spec.W2, opt);
    const LeftCoprimeFactors lcf = normalized_lcf(r.design.Gs, r.design.margin);
    r.achieved = hinf_norm(robust_stability_tf(r.design.Gs, r.design.K_inf, lcf));
    if (!r.achieved.ok) throw NumericalFailure("H-infinity norm of Eq. (4): " + r.achieved.failure);
    r.closed_loop_abscissa = abscissa(output_sensitivity(spec.plant, r.design.K));
    if (!(r.closed_loop_abscissa < 0.0))
        throw NumericalFailure("the closed loop of the plant and K is not stable (largest pole real part " +
                               std::to_string(r.closed_loop_abscissa) + ")");
    if (spec.is_siso()) {
        r.Q = q_filter(spec.plant, r.design.K);  // Eq. (10)
        r.Q_min = minreal(*r.Q).sys;
        r.Q_zpk = firmware::siso_zpk(*r.Q_min);
    }
    return r;
}

json to_json(const DesignRun& r) {
    const LoopShapingDesign& d = r.design;
    json j;
    j["plant"] = {{"nu", r.spec.plant.nu()}, {"ny", r.spec.plant.ny()}, {"nx", r.spec.plant.nx()}, {"form", r.spec.plant_form}};
    j["feedback_convention"] = "positive: u = K y";
    j["gamma_factor"] = r.spec.gamma_factor;
    j["gamma_min"] = d.margin.gamma_min;
    j["eps_max"] = d.margin.eps_max;
    j["gamma"] = d.gamma;
    j["achieved_norm"] = r.achieved.norm;
    j["achieved_norm_upper"] = num(r.achieved.upper);
    j["achieved_norm_peak_rad_s"] = num(r.achieved.peak_frequency);
    j["closed_loop_stable"] = r.closed_loop_abscissa < 0.0;
    j["closed_loop_abscissa"] = r.closed_loop_abscissa;
    j["shaped_plant_order"] = d.Gs.nx();
    j["controller"] = ss_to_json(d.K);
    j["shaped_controller"] = ss_to_json(d.K_inf);
    j["care"] = {{"x", care_json(d.margin.care_x)}, {"z", care_json(d.margin.care_z)}};
    if (r.spec.sample_rate_hz) j["sample_rate_hz"] = *r.spec.sample_rate_hz;
    if (r.Q) {
        const TransferFunction tf = to_tf(*r.Q_zpk);
        const double dc = std::abs(evalfr(*r.Q_min, {0.0, 0.0})(0, 0));
        j["Q"] = {{"equation", "Eq. (10): Q = -K G (1 - K G)^-1"},
                  {"tf", {{"num", tf.num}, {"den", tf.den}}},
                  {"zpk", zpk_to_json(*r.Q_zpk)},
                  {"ss", ss_to_json(*r.Q_min)}};
        j["q_dc_gain_db"] = num(20.0 * std::log10(dc));
        j["q_order"] = r.Q_min->nx();
        j["q_realization_order"] = r.Q->nx();
        j["q_relative_degree"] = static_cast<long>(r.Q_zpk->p.size()) - static_cast<long>(r.Q_zpk->z.size());
    }
    return j;
}

}  // namespace dobshape::io
