// Benchmarks of the frequency-domain work: the 10 000-point frequency response of the x-channel
// shaped plant, and the numeric work of gen_fig4, gen_fig5 and gen_fig8 (the paper's design is
// computed once, outside the timing; file output is not timed).
#include <cmath>
#include <complex>
#include <vector>

#include "analysis/dob_analysis.hpp"
#include "analysis/freqresp.hpp"
#include "analysis/hinf_norm.hpp"
#include "bench.hpp"
#include "design.hpp"
#include "lti/interconnect.hpp"
#include "synthesis/dob.hpp"

namespace {

using namespace dobshape;
constexpr double kTwoPi = 6.283185307179586;

const std::vector<double>& grid_10k() {
    static const std::vector<double> w = logspace(-1.0, 6.0, 10000);
    return w;
}

std::vector<double> hz_grid(double lo, double hi, std::size_t n) {
    std::vector<double> w = logspace(lo, hi, n);
    for (double& x : w) x *= kTwoPi;
    return w;
}

}  // namespace

// 10 000 log-spaced points of G_s,x = W_x2 G_x W_x1 (6 states, stiff), reduction included,
// by the SISO batch path (one workspace, no per-point allocation).
DOBSHAPE_BENCH(freqresp_10k) {
    const auto& pd = paper::paper_design();
    const FrequencyResponse fr(pd.x.Gs);
    static std::vector<std::complex<double>> g;
    fr.evaluate_siso(grid_10k(), g);
    double acc = 0.0;
    for (const auto& z : g) acc += std::norm(z);
    bench::keep(acc);
}

// The same points one at a time through at() (one result matrix allocated per point).
DOBSHAPE_BENCH(freqresp_10k_at) {
    const auto& pd = paper::paper_design();
    const FrequencyResponse fr(pd.x.Gs);
    double acc = 0.0;
    for (double w : grid_10k()) acc += std::norm(fr.at(w)(0, 0));
    bench::keep(acc);
}

// gen_fig4 + gen_fig5 + gen_fig8 numerics.
DOBSHAPE_BENCH(figures_freq) {
    const auto& pd = paper::paper_design();
    const auto& cs = paper::case_study();
    // Fig. 4
    const std::vector<double> w4 = hz_grid(-2.0, 5.0, 1400);
    bench::keep(FrequencyResponse(pd.full.Gs).sigma(w4));
    bench::keep(FrequencyResponse(pd.full.K).sigma(w4));
    bench::keep(gain_crossover(pd.dob.Gs, kTwoPi * 1e-2, kTwoPi * 1e5));
    bench::keep(gain_crossover(pd.x.Gs, kTwoPi * 1e-2, kTwoPi * 1e5));
    // Fig. 5
    const std::vector<double> w5 = hz_grid(-1.0, 4.0, 1200);
    const QFilterAnalysis qa = analyze_q_filter(cs.Gx, pd.dob.K);
    bench::keep(FrequencyResponse(qa.Q).sigma(w5));
    bench::keep(q_eq9_pointwise(cs.Gx, pd.dob.K, w5));
    bench::keep(proposition2(paper::plant_tf(), pd.dob.K, w5).rel_diff);
    // Fig. 8
    const std::vector<double> w8 = hz_grid(-1.0, 4.0, 1500);
    for (const StateSpace* kd : {static_cast<const StateSpace*>(nullptr), &pd.dob.K})
        for (auto rd : {Fig3Reading::InnerLoop, Fig3Reading::Classical}) {
            const StateSpace S = dob_output_sensitivity(cs.Gx, pd.x.K, kd, rd);
            bench::keep(FrequencyResponse(S).sigma(w8));
            bench::keep(hinf_norm(S).norm);
        }
}
