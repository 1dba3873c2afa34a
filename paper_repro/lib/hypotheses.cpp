#include "hypotheses.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <tuple>

#include "analysis/freqresp.hpp"
#include "analysis/frequency_grid.hpp"
#include "analysis/hinf_norm.hpp"
#include "analysis/reduction.hpp"
#include "case_study.hpp"
#include "core/error.hpp"
#include "design.hpp"
#include "linalg/dense.hpp"
#include "lti/abscissa.hpp"
#include "lti/interconnect.hpp"
#include "robust/uncertainty.hpp"
#include "synthesis/classical_dob.hpp"
#include "synthesis/dob.hpp"

namespace dobshape::paper::hypotheses {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// Half a unit of the second significant digit of c (every coefficient of Eq. (15) is printed
/// as d.d × 10^e).
double half_unit_two_digits(double c) { return 0.5 * std::pow(10.0, std::floor(std::log10(std::abs(c))) - 1.0); }

}  // namespace

//! [printed_q_controller]
StateSpace printed_q_classical_controller() {
    return classical_dob_controller(to_zpk(plant_tf()), to_zpk(q_printed_tf()), paper_design().x.K);
}
//! [printed_q_controller]

StateSpace sensitivity_of_controller(const StateSpace& controller) {
    const StateSpace cl = dob_closed_loop(case_study().Gx, controller);
    return StateSpace(cl.A, cl.B.col(1), cl.C.row(0), cl.D.block(0, 1, 1, 1), cl.Ts);
}

SensitivityNumbers sensitivity_numbers(const StateSpace& controller) {
    const CaseStudy& cs = case_study();
    const StateSpace S = sensitivity_of_controller(controller);
    if (!(spectral_abscissa(S) < 0.0)) throw NumericalFailure("sensitivity_numbers: the nominal loop is unstable");
    const StateSpace S0 = dob_output_sensitivity(cs.Gx, paper_design().x.K, nullptr, Fig3Reading::InnerLoop);
    const HinfNormResult h = hinf_norm(S);
    if (!h.ok) throw NumericalFailure("sensitivity_numbers: H-inf norm of S: " + h.failure);
    SensitivityNumbers n;
    n.peak_db = 20.0 * std::log10(h.norm);
    n.peak_hz = h.peak_frequency / kTwoPi;
    // the grid of gen_fig8 (0.1 Hz .. 10 kHz, 1500 log points, refined at lightly damped roots)
    const std::vector<double> w = frequency_grid({&S0, &S}, std::log10(kTwoPi * 0.1), std::log10(kTwoPi * 1e4), 1500);
    const FrequencyResponse fs(S), f0(S0);
    n.lowfreq_worst_db = -std::numeric_limits<double>::infinity();
    for (const double wk : w) {
        const double s = std::abs(fs.at(wk)(0, 0)), s0 = std::abs(f0.at(wk)(0, 0));
        n.f_hz.push_back(wk / kTwoPi);
        n.s_db.push_back(20.0 * std::log10(s));
        n.ratio_db.push_back(20.0 * std::log10(s / s0));
        if (wk / kTwoPi <= 50.0) n.lowfreq_worst_db = std::max(n.lowfreq_worst_db, n.ratio_db.back());
    }
    n.ratio_1hz_db = 20.0 * std::log10(std::abs(fs.at(kTwoPi)(0, 0)) / std::abs(f0.at(kTwoPi)(0, 0)));
    return n;
}

TrackingNumbers tracking_numbers(const StateSpace& controller, const Scenario& sc, double t_from, bool continuous) {
    const CaseStudy& cs = case_study();
    const SampledDataLoop loop(cs.Gx, discrete_controller(controller).K);
    TrackingNumbers t;
    t.rho = loop.closed_loop().poles().cwiseAbs().maxCoeff();
    if (!(t.rho < 1.0)) throw NumericalFailure("tracking_numbers: the 40 kHz closed loop is unstable");
    t.sd = simulate_case(loop, sc);
    t.err = max_tracking_error(t.sd, t_from);
    if (continuous) {
        const SimulationRecord ct = simulate_continuous_loop(dob_closed_loop(cs.Gx, controller), 1, sample_time(), sc.steps,
                                                             scenario_inputs(sc));
        t.err_ct = max_tracking_error(ct, t_from);
    } else {
        t.err_ct = std::numeric_limits<double>::quiet_NaN();
    }
    return t;
}

//! [robust_numbers]
RobustNumbers robust_numbers(const StateSpace& controller, std::size_t n_base, int n_rays) {
    const SecondOrderUncertainty u = fig9_uncertainty();
    const UncertainPlant up = second_order_parametric_lft(u);
    const StateSpace M = uncertain_closed_loop(up, controller);
    if (!(spectral_abscissa(M) < 0.0)) throw NumericalFailure("robust_numbers: the nominal loop is unstable");
    const BlockStructure s{{{BlockType::RealScalar, 2}, {BlockType::RealScalar, 1}}};
    FrequencyGridOptions go;
    go.points_per_mode = 81;
    std::vector<double> w = frequency_grid(M, 0.0, 5.0, n_base, go);  // 1 .. 1e5 rad/s
    RobustNumbers r;
    r.sweep = mu_sweep(M, s, w);
    // the real-parameter peaks are a fraction of a hertz wide: refine the grid around them once
    // (+-1 %, 201 points; mu_sweep then refines each peak by golden section)
    for (const auto& [rel, n] : {std::tuple{1e-2, 200}}) {
        for (const double wc : {r.sweep.w_peak_upper, r.sweep.w_peak_lower})
            if (wc > 0.0)
                for (int i = 0; i <= n; ++i) w.push_back(wc * (1.0 - rel + 2.0 * rel * i / n));
        std::sort(w.begin(), w.end());
        w.erase(std::unique(w.begin(), w.end()), w.end());
        r.sweep = mu_sweep(M, s, w);
    }
    auto direct = [&](const VectorXd& d) { return spectral_abscissa(dob_closed_loop(second_order_perturbed(u, d(0), d(1)), controller)); };
    const double k_hi = r.sweep.peak_lower > 0.0 ? 3.0 / r.sweep.peak_lower : 1e3;
    r.ray = rs_margin_bruteforce(direct, 2, n_rays, k_hi, 150);
    return r;
}
//! [robust_numbers]

//! [integral_variants]
std::vector<WeightVariant> integral_w_dob1_variants() {
    const TransferFunction w = w_dob1_tf();  // (4.5e5 s^2 + 1.6e7 s + 1.1e11) / (1.8e6 s^2 + 1.4e9 s + 4.6e11)
    const Poly& n = w.num;
    const Poly& d = w.den;
    std::vector<WeightVariant> v;
    v.push_back({"a0_zero",
                 "denominator constant term 4.6e11 set to 0: one printed coefficient changed, poles 0 and -1.4e9/1.8e6 rad/s, "
                 "numerator and the gain above the pole pair unchanged",
                 TransferFunction(n, {d[0], d[1], 0.0})});
    const double pmag = std::sqrt(d[2] / d[0]);  // |p| of the printed pole pair
    v.push_back({"pair_to_s_s_plus_p",
                 "the complex pole pair replaced by s (s + |p|), |p| = " + std::to_string(pmag) +
                     " rad/s the magnitude of the printed pair: the 'slowest pole' of the pair moved to 0, the other kept at |p|",
                 TransferFunction(n, {d[0], d[0] * pmag, 0.0})});
    for (const double a : {1.0, 10.0, 100.0}) {
        // W_DOB1 (s + a)/s: numerator times (s + a), denominator times s
        Poly nn(n.size() + 1, 0.0), dd(d.size() + 1, 0.0);
        for (std::size_t i = 0; i < n.size(); ++i) {
            nn[i] += n[i];
            nn[i + 1] += a * n[i];
        }
        for (std::size_t i = 0; i < d.size(); ++i) dd[i] = d[i];
        const std::string as = a == 1.0 ? "1" : (a == 10.0 ? "10" : "100");
        v.push_back({"pi_a_" + as,
                     "the printed W_DOB1 times (s + " + as + ")/s: the textbook integral-action factor, W_DOB1 changed only below about " +
                         as + " rad/s",
                     TransferFunction(nn, dd)});
    }
    return v;
}
//! [integral_variants]

CoefficientMatch q_coefficients_against_printed(const StateSpace& Qm) {
    if (Qm.nu() != 1 || Qm.ny() != 1) throw InvalidArgument("q_coefficients_against_printed: SISO Q only");
    const TransferFunction qp = q_printed_tf();
    const Poly& pn = qp.num;   // b1, b0
    const Poly& pdn = qp.den;  // 1, a3, a2, a1, a0
    const Index np = static_cast<Index>(pdn.size() - 1);
    CoefficientMatch m;
    if (Qm.nx() < np) return m;
    if (Qm.D(0, 0) != 0.0) throw InvalidArgument("q_coefficients_against_printed: Q must be strictly proper");
    // order 4 as it is, or its balanced truncation (D stays 0: truncation keeps the feedthrough)
    const StateSpace q4 = Qm.nx() == np ? Qm : balanced_reduction(Qm, np, ReductionMethod::Truncation).sys;
    std::vector<std::complex<double>> pa, pz;
    const VectorXcd ea = q4.poles();
    for (Index i = 0; i < ea.size(); ++i) pa.push_back(ea(i));
    // den = det(sI - A); num = det(sI - A + BC) - det(sI - A) (D = 0)
    dense::EigenSolver<MatrixXd> es(q4.A - q4.B * q4.C, false);
    for (Index i = 0; i < es.eigenvalues().size(); ++i) pz.push_back(es.eigenvalues()(i));
    m.den4 = poly(pa);
    const Poly pzp = poly(pz);
    m.num4.assign(m.den4.size(), 0.0);
    for (std::size_t i = 0; i < m.den4.size(); ++i) m.num4[i] = pzp[i] - m.den4[i];
    const std::size_t nd = m.den4.size();
    m.worst_half_units = 0.0;
    for (std::size_t i = 1; i < pdn.size(); ++i)
        m.worst_half_units = std::max(m.worst_half_units, std::abs(m.den4[i] - pdn[i]) / half_unit_two_digits(pdn[i]));
    for (std::size_t i = 0; i < pn.size(); ++i)
        m.worst_half_units =
            std::max(m.worst_half_units, std::abs(m.num4[nd - pn.size() + i] - pn[i]) / half_unit_two_digits(pn[i]));
    m.formed = true;
    return m;
}


}  // namespace dobshape::paper::hypotheses
