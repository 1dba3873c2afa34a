#include "design.hpp"

namespace dobshape::paper {

const PaperDesign& paper_design() {
    static const PaperDesign d = [] {
        const CaseStudy& cs = case_study();
        LoopShapingOptions opt;
        opt.gamma_factor = kGammaFactor;
        PaperDesign p;
        p.dob = ncfsyn(cs.Gx, cs.Wdob1, cs.Wdob2, opt);
        p.x = ncfsyn(cs.Gx, cs.Wx1, cs.Wx2, opt);
        p.full = ncfsyn(cs.G, cs.W1, cs.W2, opt);
        return p;
    }();
    return d;
}

}  // namespace dobshape::paper
