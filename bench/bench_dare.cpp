// DARE benchmarks: the filter and control DAREs of the discrete normalized coprime factors of
// the 40 kHz ZOH-sampled shaped plant (n = 6), and a generic n = 50 DARE.
#include <cmath>

#include "bench.hpp"
#include "design.hpp"
#include "linalg/dare.hpp"
#include "lti/discretize.hpp"
#include "synthesis/ncf_discrete.hpp"

using namespace dobshape;

DOBSHAPE_BENCH(discrete_ncf_margin_40k) {
    static const StateSpace Gd = c2d_zoh(paper::paper_design().x.Gs, 1.0 / paper::kSampleRateHz);
    const DiscreteNcfMargin m = discrete_ncf_margin(Gd);
    bench::keep(m);
}

DOBSHAPE_BENCH(dare_n50) {
    static const MatrixXd A = [] {
        MatrixXd M(50, 50);
        for (Index i = 0; i < 50; ++i)
            for (Index j = 0; j < 50; ++j) M(i, j) = 0.2 * std::sin(0.3 + 1.7 * static_cast<double>(i) + 0.9 * static_cast<double>(j * j));
        return M;
    }();
    static const MatrixXd B = MatrixXd::Ones(50, 2);
    const DareResult r = dare(A, B, MatrixXd::Identity(50, 50), MatrixXd::Identity(2, 2));
    bench::keep(r);
}
