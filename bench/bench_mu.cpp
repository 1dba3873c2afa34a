// μ benchmarks: both bounds (mixed D-G upper, certified lower) and the complex D bound on
// 1000 frequencies of the paper's closed loop with the DOB (Fig. 3 reading (b)).
#include "bench.hpp"
#include "analysis/freqresp.hpp"
#include "design.hpp"
#include "robust/mu.hpp"
#include "robust/uncertainty.hpp"
#include "synthesis/dob.hpp"

using namespace dobshape;

DOBSHAPE_BENCH(mu_fig9) {
    static const StateSpace M = [] {
        const auto& cs = paper::case_study();
        const auto& pd = paper::paper_design();
        const paper::PlantParameters p0;
        const UncertainPlant up =
            second_order_parametric_lft({p0.k, p0.wn, p0.zeta, paper::kWnVariation, paper::kZetaVariation});
        return uncertain_closed_loop(up, dob_controller(cs.Gx, pd.x.K, &pd.dob.K, Fig3Reading::Classical));
    }();
    static const std::vector<double> w = logspace(0.0, 5.0, 1000);
    const BlockStructure s{{{BlockType::RealScalar, 2}, {BlockType::RealScalar, 1}}};
    const MuSweep sw = mu_sweep(M, s, w);
    bench::keep(sw);
}
