#include "consistency.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>

#include "analysis/dob_analysis.hpp"
#include "analysis/freqresp.hpp"
#include "analysis/hinf_norm.hpp"
#include "core/error.hpp"
#include "design.hpp"
#include "linalg/dense.hpp"
#include "lti/abscissa.hpp"
#include "lti/interconnect.hpp"
#include "reconstructed.hpp"
#include "synthesis/dob.hpp"
#include "time_study.hpp"

namespace dobshape::paper {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

LoopShapingDesign family_dob_design(const DobWeightParams& p) {
    LoopShapingOptions opt;
    opt.gamma_factor = kGammaFactor;
    return ncfsyn(case_study().Gx, to_ss(family_w_dob1(p)), to_ss(w_dob2_tf()), opt);
}

//! [family_w_dob1]
TransferFunction family_w_dob1(const DobWeightParams& p, const PlantParameters& g) {
    if (!(p.crossover_hz > 0.0) || !(p.pole_ratio > 0.0) || !(p.zeta_z > 0.0))
        throw InvalidArgument("family_w_dob1: crossover, pole ratio and zero damping must be positive");
    const double wc = kTwoPi * p.crossover_hz, wp = p.pole_ratio * wc;
    double wi = 0.0;  // integrator
    if (std::isfinite(p.dc_gain_db)) {
        const double g0 = std::pow(10.0, p.dc_gain_db / 20.0);
        const double d = g0 * g0 * wp * wp - wc * wc - wp * wp;
        if (!(d > 0.0))
            throw InvalidArgument("family_w_dob1: DC gain " + std::to_string(p.dc_gain_db) +
                                  " dB too small for the corner ratio (needs g0 > sqrt(1 + 1/r^2))");
        wi = wc * std::sqrt((wc * wc + wp * wp) / d);
    }
    const Poly num = {1.0, 2.0 * p.zeta_z * g.wn, g.wn * g.wn};
    const Poly den = {1.0, wi + wp, wi * wp};
    const TransferFunction unit(num, den);
    const std::complex<double> jwc(0.0, wc);
    const double c = 1.0 / std::abs(unit(jwc) * plant_tf(g)(jwc));
    return TransferFunction({c * num[0], c * num[1], c * num[2]}, den);
}
//! [family_w_dob1]

std::string to_string(XWeight x) { return x == XWeight::Printed ? "printed W_x1" : "W_x1 with integral action"; }

namespace {
XChannel make_x_channel(XWeight which) {
    const CaseStudy& cs = case_study();
    XChannel xc;
    xc.which = which;
    if (which == XWeight::Printed) {
        xc.w_x1 = w_x1_tf();
        xc.design = paper_design().x;
    } else {
        // recon_w_x1 with w1 = 0: L_x = a/s * roll-off * resonance inverse, 0 dB at 100 Hz;
        // roll-off and zero damping: the largest eps_x among box-stable candidates.
        LoopShapingOptions opt;
        opt.gamma_factor = kGammaFactor;
        const StateSpace one = to_ss(w_x2_tf());
        double best = -1.0;
        for (double fh : {1e3, 2e3, 5e3, 1e4})
            for (double zz : {0.035, 0.1, 0.3, 0.7}) {
                ReconstructedParameters q;
                q.w1 = 0.0;
                q.wc = kTwoPi * 100.0;
                q.wh = kTwoPi * fh;
                q.zeta_zx = zz;
                try {
                    const TransferFunction w = recon_w_x1(q);
                    LoopShapingDesign d = ncfsyn(cs.Gx, to_ss(w), one, opt);
                    if (!(box_abscissa(d.K, nullptr, Fig3Reading::InnerLoop, 7, 3) < 0.0)) continue;
                    if (d.margin.eps_max > best) {
                        best = d.margin.eps_max;
                        xc.design = d;
                        xc.w_x1 = w;
                    }
                } catch (const NumericalFailure&) {
                } catch (const InvalidArgument&) {
                }
            }
        if (best < 0.0) throw NumericalFailure("x_channel: no box-stable W_x1 with integral action");
    }
    xc.crossover_hz = gain_crossover(xc.design.Gs, 1.0, 1e6) / kTwoPi;
    return xc;
}
}  // namespace

const XChannel& x_channel(XWeight which) {
    static const XChannel printed = make_x_channel(XWeight::Printed);
    static const XChannel integral = make_x_channel(XWeight::Integral);
    return which == XWeight::Printed ? printed : integral;
}

const char* outcome_label(int o) {
    static const char* const l[kOutcomeCount] = {"eps_max", "L_DOB(0)", "L_DOB bw", "L_x bw", "Q(0)",  "Q cut-off",
                                                 "Q order", "Q rel.deg", "S ~4 dB", "S<=6 dB", "e<1 nm", "mu<1"};
    return (o >= 0 && o < kOutcomeCount) ? l[o] : "?";
}

const char* outcome_statement(int o) {
    static const char* const l[kOutcomeCount] = {
        "eps_max(G_s) >= 0.626 (printed to three decimals: -5e-4)",
        "DC gain of L_DOB = 3 dB (+-0.5 dB, printed as an integer)",
        "0 dB crossover of L_DOB = 50 Hz (+-5 Hz)",
        "0 dB crossover of L_x = 100 Hz (+-5 Hz)",
        "DC gain of Q = 0 dB (+-0.5 dB)",
        "-3 dB cut-off of Q = 50 Hz (+-5 Hz)",
        "order of Q = 4 (Hankel truncation at 1e-3, as row q_order)",
        "relative degree of Q = 3",
        "peak of |S| (reading (b)) about 4 dB (+-0.5 dB)",
        "peak of |S| (reading (b)) <= 6 dB",
        "Fig. 7 tracking error with the DOB (reading (b)) < 1 nm",
        "robustly stable over wn +-15 %, zeta +-5 % (mu < 1; closed-loop eigenvalues on a grid of the box)"};
    return (o >= 0 && o < kOutcomeCount) ? l[o] : "?";
}

unsigned DesignScore::mask() const {
    unsigned m = 0;
    for (int o = 0; o < kOutcomeCount; ++o)
        if (met[static_cast<std::size_t>(o)]) m |= 1u << o;
    return m;
}

//! [score_design]
DesignScore score_design(const DobWeightParams& p, XWeight x, int box_n) {
    DesignScore s;
    s.params = p;
    s.x = x;
    try {
        const CaseStudy& cs = case_study();
        const XChannel& xc = x_channel(x);
        const TransferFunction w = family_w_dob1(p);
        const LoopShapingDesign d = family_dob_design(p);
        const bool integral = !std::isfinite(p.dc_gain_db);
        s.eps_dob = d.margin.eps_max;
        s.eps_x = xc.design.margin.eps_max;
        s.eps = std::min(s.eps_dob, s.eps_x);
        const std::complex<double> zero(0.0, 0.0);
        s.ldob_dc_db = integral ? kInf : 20.0 * std::log10(std::abs(w(zero) * plant_tf()(zero)));
        s.ldob_bw_hz = gain_crossover(d.Gs, 1.0, 1e6) / kTwoPi;
        s.lx_bw_hz = xc.crossover_hz;
        s.kinf_dc = std::abs(evalfr(d.K_inf, zero)(0, 0));
        s.l0 = integral ? -kInf : evalfr(series(d.K, cs.Gx), zero)(0, 0).real();
        const StateSpace C = dob_controller(cs.Gx, xc.design.K, &d.K, Fig3Reading::Classical);
        // nominal stability by two routes: the loop of G and the controller (one copy of K_DOB), and the two
        // channel loops whose characteristic polynomials multiply to it (dob.hpp, reading (b))
        const double a_loop = spectral_abscissa(dob_closed_loop(cs.Gx, C));
        const double a_chan = std::max(spectral_abscissa(output_sensitivity(cs.Gx, d.K)),
                                       spectral_abscissa(output_sensitivity(cs.Gx, xc.design.K)));
        if (!(a_loop < 0.0) || !(a_chan < 0.0)) {
            s.failure = "nominal closed loop unstable (max Re " + std::to_string(a_loop) + ", channels " +
                        std::to_string(a_chan) + ")";
            return s;
        }
        const QFilterAnalysis qa = analyze_q_filter(cs.Gx, d.K);
        s.q_dc_db = qa.dc_gain_db;
        s.q_cut_hz = qa.cutoff_hz;
        s.q_order = static_cast<int>(qa.reduced.order);
        s.q_reldeg = qa.relative_degree;
        const HinfNormResult hs = hinf_norm(series(output_sensitivity(cs.Gx, d.K), output_sensitivity(cs.Gx, xc.design.K)));
        if (!hs.ok) {
            s.failure = "sensitivity norm: " + hs.failure;
            return s;
        }
        s.s_peak_db = 20.0 * std::log10(hs.norm);
        s.box_abscissa = box_abscissa_controller(C, box_n, 5);
        const SampledDataLoop loop(cs.Gx, discrete_controller(C).K);
        const VectorXcd ev = dense::eigenvalues(loop.closed_loop().A);
        double rho = 0.0;
        for (Index i = 0; i < ev.size(); ++i) rho = std::max(rho, std::abs(ev[i]));
        if (!(rho < 1.0)) {
            s.track_nm = kInf;
        } else {
            const Fig7Setup& f7 = fig7_setup();
            s.track_nm = max_tracking_error(simulate_case(loop, f7.scenario()), f7.t_steady) * 1e9;
        }
        s.ok = true;
    } catch (const NumericalFailure& e) {
        s.failure = e.what();
        return s;
    } catch (const InvalidArgument& e) {
        s.failure = e.what();
        return s;
    }
    auto& m = s.met;
    m[kEpsMax] = s.eps >= kPaperEpsMax - 5e-4;
    m[kLdobDc] = std::abs(s.ldob_dc_db - 3.0) <= 0.5;
    m[kLdobBw] = std::abs(s.ldob_bw_hz - 50.0) <= 5.0;
    m[kLxBw] = std::abs(s.lx_bw_hz - 100.0) <= 5.0;
    m[kQdc] = std::abs(s.q_dc_db) <= 0.5;
    m[kQcut] = std::abs(s.q_cut_hz - 50.0) <= 5.0;
    m[kQorder] = s.q_order == 4;
    m[kQreldeg] = s.q_reldeg == 3;
    m[kSabout4] = std::abs(s.s_peak_db - 4.0) <= 0.5;
    m[kSbelow6] = s.s_peak_db <= 6.0;
    m[kTrack] = s.track_nm < 1.0;
    m[kRobust] = s.box_abscissa < 0.0;
    return s;
}
//! [score_design]

namespace {
ConsistencySweep run_sweep(SweepSize size) {
    ConsistencySweep sw;
    const double inf = kInf;
    if (size == SweepSize::Default) {
        sw.crossover_hz = {30.0, 50.0, 100.0, 200.0};
        sw.pole_ratio = {2.0, 10.0};
        sw.dc_gain_db = {3.0, 20.0, inf};
        sw.zeta_z = {0.1};
        sw.x_weights = {XWeight::Printed, XWeight::Integral};
    } else {
        sw.crossover_hz = {20.0, 30.0, 40.0, 50.0, 60.0, 80.0, 100.0, 150.0, 200.0, 300.0};
        sw.pole_ratio = {1.5, 2.0, 3.0, 5.0, 10.0, 30.0};
        sw.dc_gain_db = {3.0, 6.0, 10.0, 20.0, 30.0, 40.0, inf};
        sw.zeta_z = {0.035, 0.1, 0.3};
        sw.x_weights = {XWeight::Printed, XWeight::Integral};
    }
    for (XWeight x : sw.x_weights)
        for (double fc : sw.crossover_hz)
            for (double r : sw.pole_ratio)
                for (double g : sw.dc_gain_db)
                    for (double z : sw.zeta_z) sw.designs.push_back(score_design({fc, r, g, z}, x));
    return sw;
}
}  // namespace

const ConsistencySweep& consistency_sweep() {
    static const ConsistencySweep s = run_sweep(SweepSize::Default);
    return s;
}

ConsistencySweep consistency_sweep(SweepSize size) { return run_sweep(size); }

const IntegralReconstruction& integral_reconstruction() {
    static const IntegralReconstruction r = [] {
        IntegralReconstruction out;
        int best = -1;
        const auto rank = [](const DesignScore& d) { return std::pair{d.met[kQcut] ? 0 : 1, d.track_nm}; };
        for (double fc : {40.0, 50.0, 60.0, 80.0, 100.0, 200.0, 300.0})
            for (double ratio : {2.0, 5.0, 10.0}) {
                out.candidates.push_back(score_design({fc, ratio, kInf, 0.1}, XWeight::Integral));
                const DesignScore& d = out.candidates.back();
                if (!d.ok || !d.met[kRobust] || !d.met[kSbelow6] || !d.met[kQdc]) continue;
                if (best < 0 || rank(d) < rank(out.candidates[static_cast<std::size_t>(best)]))
                    best = static_cast<int>(out.candidates.size()) - 1;
            }
        if (best < 0) throw NumericalFailure("integral_reconstruction: no candidate is robustly stable with |S| <= 6 dB");
        out.score = out.candidates[static_cast<std::size_t>(best)];
        out.dob = family_dob_design(out.score.params);
        out.x = &x_channel(XWeight::Integral);
        return out;
    }();
    return r;
}

std::vector<unsigned> maximal_subsets(const std::vector<DesignScore>& designs) {
    std::vector<unsigned> masks;
    for (const DesignScore& d : designs)
        if (d.ok) masks.push_back(d.mask());
    std::sort(masks.begin(), masks.end());
    masks.erase(std::unique(masks.begin(), masks.end()), masks.end());
    std::vector<unsigned> out;
    for (unsigned m : masks) {
        bool contained = false;
        for (unsigned o : masks)
            if (o != m && (o & m) == m) contained = true;
        if (!contained) out.push_back(m);
    }
    std::stable_sort(out.begin(), out.end(),
                     [](unsigned a, unsigned b) { return __builtin_popcount(a) > __builtin_popcount(b); });
    return out;
}

double dc_identity_residual(const StateSpace& G, const StateSpace& K_dob) {
    const std::complex<double> zero(0.0, 0.0);
    const std::complex<double> q = evalfr(q_filter(G, K_dob), zero)(0, 0);
    const std::complex<double> l = evalfr(series(K_dob, G), zero)(0, 0);
    return std::abs(q + l / (1.0 - l));
}

}  // namespace dobshape::paper
