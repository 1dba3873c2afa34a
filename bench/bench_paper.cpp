// Paper-size benchmarks of the foundation: the full synthesis of the feedback channel
// (ncfsyn: realization of Gs, two CAREs, Eq. 14, K = W1 K∞ W2) and the H∞ norm of its
// closed loop (Eq. 4).
#include "analysis/hinf_norm.hpp"
#include "bench.hpp"
#include "design.hpp"

using namespace dobshape;

DOBSHAPE_BENCH(ncfsyn_paper_x) {
    const auto& cs = paper::case_study();
    const LoopShapingDesign d = ncfsyn(cs.Gx, cs.Wx1, cs.Wx2);
    bench::keep(d);
}

DOBSHAPE_BENCH(hinfnorm_paper) {
    static const StateSpace T = [] {
        const auto& d = paper::paper_design().x;
        return robust_stability_tf(d.Gs, d.K_inf, normalized_lcf(d.Gs, d.margin));
    }();
    const HinfNormResult h = hinf_norm(T);
    bench::keep(h);
}
