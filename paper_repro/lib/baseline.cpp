#include "baseline.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include "analysis/dob_analysis.hpp"
#include "analysis/freqresp.hpp"
#include "analysis/hinf_norm.hpp"
#include "case_study.hpp"
#include "core/error.hpp"
#include "design.hpp"
#include "linalg/dense.hpp"
#include "lti/abscissa.hpp"
#include "robust/mu.hpp"
#include "robust/uncertainty.hpp"
#include "synthesis/classical_dob.hpp"
#include "synthesis/dob.hpp"
#include "time_study.hpp"

namespace dobshape::paper {

namespace {

/// d_out → y of dob_closed_loop (inputs [r; d_out], outputs [y; u]).
StateSpace sensitivity_of(const StateSpace& cl) {
    return StateSpace(cl.A, cl.B.col(1), cl.C.row(0), cl.D.block(0, 1, 1, 1));
}

}  // namespace

BaselineComparison baseline_comparison(bool with_rs, int n_rays) {
    const CaseStudy& cs = case_study();
    const PaperDesign& pd = paper_design();
    BaselineComparison b;
    b.tau = binomial_q_tau_for_cutoff(kBaselineOrder, kBaselineRelDegree, kBaselineCutoffHz);
    b.Qc = binomial_q(kBaselineOrder, kBaselineRelDegree, b.tau);
    const double two_pi = 2.0 * std::numbers::pi;
    b.Qc_zpk = binomial_q_zpk(kBaselineOrder, kBaselineRelDegree, b.tau);
    b.qc_cutoff_hz = minus3db_frequency(to_ss(b.Qc_zpk)) / two_pi;
    b.q_ls_cutoff_hz = minus3db_frequency(q_filter(cs.Gx, pd.dob.K)) / two_pi;

    const SecondOrderUncertainty unc = fig9_uncertainty();
    // ωn(1 + 0.15 k δ1) reaches 0 at k = 1/0.15 ≈ 6.7: scan below that.
    b.rs_k_hi = 0.9 / kWnVariation;

    auto add = [&](const std::string& name, const StateSpace& C) {
        LoopNumbers L;
        L.name = name;
        L.controller = C;
        const StateSpace cl = dob_closed_loop(cs.Gx, C);
        L.abscissa = spectral_abscissa(cl.A);
        if (!(L.abscissa < 0.0)) throw NumericalFailure(name + ": nominal closed loop is unstable");
        L.S = sensitivity_of(cl);
        const HinfNormResult h = hinf_norm(L.S);
        if (!h.ok) throw NumericalFailure(name + ": H-inf norm of S: " + h.failure);
        L.s_peak = h.norm;
        L.s_peak_hz = h.peak_frequency / two_pi;
        const FrequencyResponse fr(L.S);
        L.s_1hz = std::abs(fr.at(two_pi * 1.0)(0, 0));
        L.s_10hz = std::abs(fr.at(two_pi * 10.0)(0, 0));
        if (with_rs) {
            auto direct = [&](const VectorXd& d) {
                return spectral_abscissa(dob_closed_loop(second_order_perturbed(unc, d(0), d(1)), C).A);
            };
            L.rs_k_max = rs_margin_bruteforce(direct, 2, n_rays, b.rs_k_hi, 60).k_max;
        } else {
            L.rs_k_max = std::numeric_limits<double>::quiet_NaN();
        }
        b.loops.push_back(L);
    };
    add("K_x alone", dob_controller(cs.Gx, pd.x.K, nullptr, Fig3Reading::Classical));
    add("classical DOB (binomial Q)", classical_dob_controller(to_zpk(plant_tf()), b.Qc_zpk, pd.x.K));
    add("loop-shaping DOB, reading (b)", dob_controller(cs.Gx, pd.x.K, &pd.dob.K, Fig3Reading::Classical));
    add("loop-shaping DOB, reading (a)", dob_controller(cs.Gx, pd.x.K, &pd.dob.K, Fig3Reading::InnerLoop));
    return b;
}

BaselineTimeStudy baseline_time_study(const StateSpace& classical_controller) {
    const CaseStudy& cs = case_study();
    BaselineTimeStudy ts;
    const Fig7Setup& fig7 = fig7_setup();  // the same window, corner and disturbance as gen_fig7
    ts.t_steady = fig7.t_steady;
    ts.corner_hz = fig7.corner_hz;
    const Scenario sc = fig7.scenario();

    auto run = [&](const std::string& name, const StateSpace& Kc) {
        BaselineTimeLoop L;
        L.name = name;
        const DiscreteController dc = discrete_controller(Kc);
        L.controller_order = dc.K.nx();
        const SampledDataLoop loop(cs.Gx, dc.K);
        L.rho = loop.closed_loop().poles().cwiseAbs().maxCoeff();
        if (!(L.rho < 1.0)) throw NumericalFailure(name + ": the 40 kHz closed loop is unstable");
        L.settle_s = settling_time(loop, kSteadyBand, kSettleHorizon);
        L.sd = simulate_case(loop, sc);
        const StateSpace cl = dob_closed_loop(cs.Gx, Kc);
        L.ct = simulate_continuous_loop(cl, 1, sample_time(), sc.steps, scenario_inputs(sc));
        L.err = max_tracking_error(L.sd, ts.t_steady);
        L.err_ct = max_tracking_error(L.ct, ts.t_steady);
        // the bound of gen_fig7: half a sample of lag times the sensitivity peak (<= 2, the
        // 6 dB specification of Sec. 4), |y_sd − y_ct| <= 2 max_k |y_ct[k+1] − y_ct[k]|
        double dy = 0.0;
        for (Index j = 0; j < L.sd.kept(); ++j) L.agree = std::max(L.agree, std::abs(L.sd.y(0, j) - L.ct.y(0, j)));
        for (Index j = 0; j + 1 < L.ct.kept(); ++j) dy = std::max(dy, std::abs(L.ct.y(0, j + 1) - L.ct.y(0, j)));
        L.agree_tol = 2.0 * dy;
        ts.loops.push_back(std::move(L));
    };
    run("K_x alone", continuous_controller(LoopCase::NoDob));
    run("loop-shaping DOB, reading (b)", continuous_controller(LoopCase::Classical));
    run("loop-shaping DOB, reading (a)", continuous_controller(LoopCase::InnerLoop));
    run("classical DOB (binomial Q)", classical_controller);
    return ts;
}

}  // namespace dobshape::paper
