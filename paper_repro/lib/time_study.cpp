#include "time_study.hpp"

#include <cmath>
#include <map>
#include <mutex>

#include "design.hpp"
#include "lti/discretize.hpp"
#include "synthesis/dob.hpp"

namespace dobshape::paper {

std::string to_string(LoopCase c) {
    switch (c) {
        case LoopCase::NoDob: return "no_dob";
        case LoopCase::InnerLoop: return "dob_inner_loop";
        case LoopCase::Classical: return "dob_classical";
    }
    return "?";
}

std::string to_string(ControllerDiscretization m) {
    switch (m) {
        case ControllerDiscretization::ResidualizeTustin: return "residualize_tustin";
        case ControllerDiscretization::Tustin: return "tustin";
        case ControllerDiscretization::Zoh: return "zoh";
    }
    return "?";
}

double sample_time() { return 1.0 / kSampleRateHz; }

const StateSpace& continuous_controller(LoopCase c) {
    static std::mutex mu;
    static std::map<LoopCase, StateSpace> cache;
    const std::lock_guard<std::mutex> lock(mu);
    auto it = cache.find(c);
    if (it != cache.end()) return it->second;
    const CaseStudy& cs = case_study();
    const PaperDesign& pd = paper_design();
    StateSpace K;
    switch (c) {
        case LoopCase::NoDob: K = dob_controller(cs.Gx, pd.x.K, nullptr, Fig3Reading::InnerLoop); break;
        case LoopCase::InnerLoop: K = dob_controller(cs.Gx, pd.x.K, &pd.dob.K, Fig3Reading::InnerLoop); break;
        case LoopCase::Classical: K = dob_controller(cs.Gx, pd.x.K, &pd.dob.K, Fig3Reading::Classical); break;
    }
    return cache.emplace(c, K).first->second;
}

DiscreteController discrete_controller(LoopCase c, ControllerDiscretization m) {
    return discrete_controller(continuous_controller(c), m);
}

//! [discrete_controller]
DiscreteController discrete_controller(const StateSpace& K, ControllerDiscretization m) {
    const double Ts = sample_time();
    DiscreteController d;
    switch (m) {
        case ControllerDiscretization::ResidualizeTustin: {
            const ResidualizationResult r = residualize_fast_modes(K, M_PI / Ts);
            d.K = c2d_tustin(r.sys, Ts);
            d.residualized_poles = r.removed_poles;
            break;
        }
        case ControllerDiscretization::Tustin: d.K = c2d_tustin(K, Ts); break;
        case ControllerDiscretization::Zoh: d.K = c2d_zoh(K, Ts); break;
    }
    return d;
}
//! [discrete_controller]

SampledDataLoop sampled_loop(LoopCase c, ControllerDiscretization m) {
    return SampledDataLoop(case_study().Gx, discrete_controller(c, m).K);
}

ExogenousInputs scenario_inputs(const Scenario& s) {
    const double track = s.track;
    const std::vector<double>* dist = s.disturbance;
    if (dist != nullptr && static_cast<Index>(dist->size()) < s.steps)
        throw InvalidArgument("scenario_inputs: the disturbance is shorter than the scenario");
    return [track, dist](Index k, Eigen::Ref<VectorXd> r, Eigen::Ref<VectorXd> d) {
        r(0) = track;
        d(0) = dist != nullptr ? (*dist)[static_cast<std::size_t>(k)] : 0.0;
    };
}

SimulationRecord simulate_case(const SampledDataLoop& loop, const Scenario& s, Index decimation) {
    return loop.simulate(s.steps, scenario_inputs(s), decimation);
}

SimulationRecord simulate_case_continuous(LoopCase c, const Scenario& s, Index decimation) {
    const StateSpace cl = dob_closed_loop(case_study().Gx, continuous_controller(c));
    return simulate_continuous_loop(cl, 1, sample_time(), s.steps, scenario_inputs(s), decimation);
}

double max_tracking_error(const SimulationRecord& rec, double t_from) {
    double e = 0.0;
    for (Index j = 0; j < rec.kept(); ++j)
        if (rec.t[static_cast<std::size_t>(j)] >= t_from) e = std::max(e, std::abs(rec.y(0, j) - rec.r(0, j)));
    return e;
}

std::vector<double> running_max_error(const SimulationRecord& rec, double t_from) {
    std::vector<double> out(static_cast<std::size_t>(rec.kept()), 0.0);
    double e = 0.0;
    for (Index j = 0; j < rec.kept(); ++j) {
        if (rec.t[static_cast<std::size_t>(j)] >= t_from) e = std::max(e, std::abs(rec.y(0, j) - rec.r(0, j)));
        out[static_cast<std::size_t>(j)] = e;
    }
    return out;
}

double settling_time(const SampledDataLoop& loop, double band, double horizon_s) {
    Scenario s;
    s.steps = static_cast<Index>(std::llround(horizon_s / sample_time()));
    const SimulationRecord rec = simulate_case(loop, s);
    for (Index j = rec.kept() - 1; j >= 0; --j)
        if (std::abs(rec.y(0, j) - rec.r(0, j)) > band) {
            if (j == rec.kept() - 1) throw NumericalFailure("settling_time: the step error never enters the band");
            return rec.t[static_cast<std::size_t>(j + 1)];
        }
    return 0.0;
}

double settling_time(const std::vector<LoopCase>& cases, double band, double horizon_s) {
    double t_settle = 0.0;
    for (LoopCase c : cases) t_settle = std::max(t_settle, settling_time(sampled_loop(c), band, horizon_s));
    return t_settle;
}

DisturbanceSpec disturbance_spec(double corner_hz, std::uint64_t seed, int order) {
    DisturbanceSpec spec;
    spec.corner_hz = corner_hz;
    spec.seed = seed;
    spec.order = order;
    spec.sample_time = sample_time();
    spec.max_abs = 50e-9;    // Sec. 4: "a maximum of 50nm"
    spec.duration_s = 10.0;  // Sec. 4: "during 10 seconds"
    return spec;
}

double nodob_error_for_corner(double corner_hz, double t_from, std::uint64_t seed, int order) {
    static const SampledDataLoop loop = sampled_loop(LoopCase::NoDob);
    LowFrequencyDisturbance gen(disturbance_spec(corner_hz, seed, order));
    const std::vector<double> d = gen.generate();
    Scenario s;
    s.disturbance = &d;
    s.steps = gen.samples();
    return max_tracking_error(simulate_case(loop, s), t_from);
}

double calibrate_corner(double target, double t_from, std::uint64_t seed, int order, double rel_tol, double f_lo, double f_hi,
                        int n_scan) {
    if (!(target > 0.0) || !(rel_tol > 0.0) || !(f_lo > 0.0) || !(f_hi > f_lo) || n_scan < 1)
        throw InvalidArgument("calibrate_corner: need target > 0, rel_tol > 0, 0 < f_lo < f_hi and n_scan >= 1");
    auto fn = [&](double logf) { return nodob_error_for_corner(std::exp(logf), t_from, seed, order) - target; };
    double a = std::log(f_lo), fa = fn(a);
    for (int i = 1; i <= n_scan; ++i) {
        double b = std::log(f_lo) + (std::log(f_hi) - std::log(f_lo)) * i / n_scan;
        double fb = fn(b);
        if ((fa <= 0.0) != (fb <= 0.0)) {
            int side = 0;
            for (int it = 0; it < 60; ++it) {
                const double c = (a * fb - b * fa) / (fb - fa);
                const double fc = fn(c);
                if (std::abs(fc) <= rel_tol * target) return std::exp(c);
                if ((fc <= 0.0) == (fb <= 0.0)) {
                    b = c;
                    fb = fc;
                    if (side == -1) fa *= 0.5;
                    side = -1;
                } else {
                    a = c;
                    fa = fc;
                    if (side == 1) fb *= 0.5;
                    side = 1;
                }
            }
            throw NumericalFailure("calibrate_corner: regula falsi did not converge in 60 steps");
        }
        a = b;
        fa = fb;
    }
    throw NumericalFailure("calibrate_corner: no corner in the scanned range gives the target error");
}

Scenario Fig7Setup::scenario() const {
    Scenario sc;
    sc.disturbance = &disturbance;
    sc.steps = static_cast<Index>(disturbance.size());
    return sc;
}

const Fig7Setup& fig7_setup() {
    static const Fig7Setup setup = [] {
        Fig7Setup st;
        st.t_steady = settling_time({LoopCase::NoDob, LoopCase::InnerLoop, LoopCase::Classical}, kSteadyBand, kSettleHorizon);
        st.corner_hz = calibrate_corner(kNoDobClaim, st.t_steady);
        LowFrequencyDisturbance gen(disturbance_spec(st.corner_hz));
        st.disturbance = gen.generate();
        if (static_cast<Index>(st.disturbance.size()) != gen.samples())
            throw NumericalFailure("fig7_setup: the disturbance generator returned the wrong number of samples");
        return st;
    }();
    return setup;
}

}  // namespace dobshape::paper
