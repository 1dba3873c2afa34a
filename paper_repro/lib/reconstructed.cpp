#include "reconstructed.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "analysis/freqresp.hpp"
#include "core/error.hpp"
#include "lti/abscissa.hpp"
#include "synthesis/dob.hpp"

namespace dobshape::paper {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}

//! [recon_weights]
TransferFunction recon_w_dob1(const ReconstructedParameters& p, const PlantParameters& g) {
    // L_DOB / G_x: low pass g wp^2/(s^2 + 2 zp wp s + wp^2) times the resonance inverse.
    const double c = p.dc_gain * p.wp * p.wp / (g.k * g.wn * g.wn);
    return TransferFunction({c, c * 2.0 * p.zeta_z * g.wn, c * g.wn * g.wn}, {1.0, 2.0 * p.zeta_p * p.wp, p.wp * p.wp});
}

TransferFunction recon_w_x1(const ReconstructedParameters& p, const PlantParameters& g) {
    // L_x / G_x with L_x = a/(s + w1) * wh^2/(s^2 + 1.4 wh s + wh^2) * (resonance ratio);
    // a is chosen so that |L_x(j wc)| = 1.
    const double wh = p.wh, w1 = p.w1;
    const Poly den = {1.0, 1.4 * wh + w1, wh * wh + 1.4 * wh * w1, w1 * wh * wh};
    const double c0 = wh * wh / (g.k * g.wn * g.wn);
    const TransferFunction unit({c0, c0 * 2.0 * p.zeta_zx * g.wn, c0 * g.wn * g.wn}, den);
    const std::complex<double> jw(0.0, p.wc);
    const double mag = std::abs(unit(jw) * plant_tf(g)(jw));
    const double c = c0 / mag;
    return TransferFunction({c, c * 2.0 * p.zeta_zx * g.wn, c * g.wn * g.wn}, den);
}
//! [recon_weights]

double cutoff_hz(const StateSpace& H) {
    const double h0 = std::abs(evalfr(H, {0.0, 0.0})(0, 0));
    const double level = h0 / std::sqrt(2.0);
    const std::vector<double> f = logspace(-2.0, 6.0, 3201);  // Hz, 400 points per decade
    std::vector<double> w(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) w[i] = kTwoPi * f[i];
    const auto r = freqresp(H, w);
    double prev = std::abs(r[0](0, 0));
    for (std::size_t i = 1; i < f.size(); ++i) {
        const double m = std::abs(r[i](0, 0));
        if (m < level) {
            // log-log interpolation between the two bracketing points
            const double t = (std::log(level) - std::log(prev)) / (std::log(m) - std::log(prev));
            return std::exp(std::log(f[i - 1]) + t * (std::log(f[i]) - std::log(f[i - 1])));
        }
        prev = m;
    }
    throw NumericalFailure("cutoff_hz: |H| does not fall 3 dB below its DC value up to 1 MHz");
}

double box_abscissa(const StateSpace& K_x, const StateSpace* K_dob, Fig3Reading reading, int n_wn, int n_zeta) {
    if (n_wn < 2 || n_zeta < 2) throw InvalidArgument("box_abscissa: need at least 2 grid points per parameter");
    return box_abscissa_controller(dob_controller(case_study().Gx, K_x, K_dob, reading), n_wn, n_zeta);
}

double box_abscissa_controller(const StateSpace& C, int n_wn, int n_zeta) {
    if (n_wn < 2 || n_zeta < 2) throw InvalidArgument("box_abscissa_controller: need at least 2 grid points per parameter");
    const PlantParameters p0;
    double worst = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < n_wn; ++i)
        for (int k = 0; k < n_zeta; ++k) {
            PlantParameters p = p0;
            p.wn = p0.wn * (1.0 - kWnVariation + 2.0 * kWnVariation * i / (n_wn - 1));
            p.zeta = p0.zeta * (1.0 - kZetaVariation + 2.0 * kZetaVariation * k / (n_zeta - 1));
            worst = std::max(worst, spectral_abscissa(dob_closed_loop(to_ss(plant_tf(p)), C)));
        }
    return worst;
}

namespace {

double crossover_hz(const StateSpace& L) {
    const std::vector<double> f = logspace(-2.0, 6.0, 3201);
    std::vector<double> w(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) w[i] = kTwoPi * f[i];
    const auto r = freqresp(L, w);
    for (std::size_t i = f.size() - 1; i > 0; --i)
        if (std::abs(r[i - 1](0, 0)) >= 1.0 && std::abs(r[i](0, 0)) < 1.0) {
            const double a = std::log(std::abs(r[i - 1](0, 0))), b = std::log(std::abs(r[i](0, 0)));
            const double t = a / (a - b);
            return std::exp(std::log(f[i - 1]) + t * (std::log(f[i]) - std::log(f[i - 1])));
        }
    throw NumericalFailure("crossover_hz: |L| does not cross 0 dB");
}

ReconstructedDesign search() {
    const CaseStudy& cs = case_study();
    const StateSpace one = to_ss(w_dob2_tf());
    LoopShapingOptions opt;
    opt.gamma_factor = kGammaFactor;
    ReconstructedDesign best;
    ReconstructedParameters p;
    p.w1 = kTwoPi * 1.0;   // "-20 dB/decade from 1 Hz"
    p.wc = kTwoPi * 100.0; // "a bandwidth of 100 Hz"

    // Feedback channel: the largest eps_x over the roll-off and the zero damping.
    //! [recon_search]
    double best_x = -1.0;
    bool best_x_stable = false;
    LoopShapingDesign x_design;
    ReconstructedParameters xp = p;
    for (double fh : {1e3, 2e3, 5e3, 1e4})
        for (double zz : {0.035, 0.1, 0.3, 0.7}) {
            ReconstructedParameters q = p;
            q.wh = kTwoPi * fh;
            q.zeta_zx = zz;
            ++best.candidates;
            try {
                LoopShapingDesign d = ncfsyn(cs.Gx, to_ss(recon_w_x1(q)), one, opt);
                const bool stable = box_abscissa(d.K, nullptr, Fig3Reading::InnerLoop, 7, 3) < 0.0;
                if ((stable && !best_x_stable) || (stable == best_x_stable && d.margin.eps_max > best_x)) {
                    best_x_stable = stable;
                    best_x = d.margin.eps_max;
                    x_design = d;
                    xp = q;
                }
            } catch (const NumericalFailure&) {
                ++best.failed;
            } catch (const InvalidArgument&) {
                ++best.failed;
            }
        }
    if (best_x < 0.0) throw NumericalFailure("reconstructed_design: no feedback-channel candidate could be synthesized");

    // DOB channel: Q cut-off nearest 50 Hz among eps_dob >= 0.626, else the largest eps_dob.
    double best_score = std::numeric_limits<double>::infinity();
    int best_tier = -1;
    for (double fp : {20.0, 30.0, 40.0, 50.0, 60.0, 80.0})
        for (double zp : {0.5, 0.707, 1.0})
            for (double zz : {0.035, 0.1, 0.3, 0.7}) {
                ReconstructedParameters q = xp;
                q.wp = kTwoPi * fp;
                q.zeta_p = zp;
                q.zeta_z = zz;
                ++best.candidates;
                try {
                    LoopShapingDesign d = ncfsyn(cs.Gx, to_ss(recon_w_dob1(q)), one, opt);
                    const StateSpace Q = q_filter(cs.Gx, d.K);
                    const double fq = cutoff_hz(Q);
                    const bool meets = d.margin.eps_max >= kPaperEpsMax;
                    const bool stable = box_abscissa(x_design.K, &d.K, Fig3Reading::InnerLoop, 7, 3) < 0.0 &&
                                        box_abscissa(x_design.K, &d.K, Fig3Reading::Classical, 7, 3) < 0.0;
                    const int tier = 2 * static_cast<int>(stable) + static_cast<int>(meets);
                    const double score = meets ? std::abs(std::log(fq / 50.0)) : -d.margin.eps_max;
                    if (tier > best_tier || (tier == best_tier && score < best_score)) {
                        best_tier = tier;
                        best.box_stable = stable;
                        best_score = score;
                        best.dob = d;
                        best.params = q;
                        best.q_cutoff_hz = fq;
                        best.q_dc = std::abs(evalfr(Q, {0.0, 0.0})(0, 0));
                    }
                } catch (const NumericalFailure&) {
                    ++best.failed;
                } catch (const InvalidArgument&) {
                    ++best.failed;
                }
            }
    //! [recon_search]
    if (!std::isfinite(best_score)) throw NumericalFailure("reconstructed_design: no DOB-channel candidate could be synthesized");
    best.x = x_design;
    best.eps_max = std::min(best.dob.margin.eps_max, best.x.margin.eps_max);
    best.ldob_cutoff_hz = cutoff_hz(best.dob.Gs);
    best.lx_crossover_hz = crossover_hz(best.x.Gs);
    return best;
}

}  // namespace

const ReconstructedDesign& reconstructed_design() {
    static const ReconstructedDesign d = search();
    return d;
}

}  // namespace dobshape::paper
