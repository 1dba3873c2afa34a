// Accuracy of FrequencyResponse (balanced Hessenberg evaluation in double) on the seeded random
// loop-shaping closed loops of tests/hinf_random_designs.hpp, against a long-double dense LU of
// the realization as given, and agreement of hinf_norm's pole test with the model's stability.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <vector>

#include "analysis/freqresp.hpp"
#include "analysis/hinf_norm.hpp"
#include "hinf_random_designs.hpp"
#include "linalg/dense.hpp"

using namespace dobshape;

namespace {

using cl = std::complex<long double>;
using MXl = Eigen::Matrix<cl, Eigen::Dynamic, Eigen::Dynamic>;

/// G(jw) by a dense LU in complex<long double> on the realization as given (independent of
/// FrequencyResponse: no balancing, no Hessenberg form).
MXl response_ld(const StateSpace& sys, double w) {
    const Index n = sys.nx();
    MXl G = sys.D.cast<long double>().cast<cl>();
    if (n == 0) return G;
    MXl M = -sys.A.cast<long double>().cast<cl>();
    for (Index i = 0; i < n; ++i) M(i, i) += cl(0.0L, static_cast<long double>(w));
    G += sys.C.cast<long double>().cast<cl>() * dense::PartialPivLU<MXl>(M).solve(MXl(sys.B.cast<long double>().cast<cl>()));
    return G;
}

/// Frobenius-norm relative error of fr.at(w) against response_ld(sys, w).
double rel_error(const FrequencyResponse& fr, const StateSpace& sys, double w) {
    const MXl Gl = response_ld(sys, w);
    const MXl Gd = fr.at(w).cast<cl>();
    const long double den = Gl.norm();
    if (!(den > 0.0L)) return 0.0;
    return static_cast<double>((Gd - Gl).norm() / den);
}

/// Frequencies: 200 log points over the pole magnitudes +- 2 decades, w = 0, and |Im p| of every
/// pole (the resonances, where the evaluation is most ill-conditioned).
std::vector<double> test_frequencies(const StateSpace& sys) {
    const VectorXcd p = sys.poles();
    double pmin = std::numeric_limits<double>::infinity(), pmax = 0.0;
    std::vector<double> w{0.0};
    for (Index i = 0; i < p.size(); ++i) {
        const double a = std::abs(p(i));
        if (a > 0.0) pmin = std::min(pmin, a), pmax = std::max(pmax, a);
        if (p(i).imag() > 0.0) w.push_back(p(i).imag());
    }
    if (!(pmax > 0.0)) pmin = pmax = 1.0;
    const std::vector<double> g = logspace(std::log10(pmin) - 2.0, std::log10(pmax) + 2.0, 200);
    w.insert(w.end(), g.begin(), g.end());
    return w;
}

struct AccuracyStats {
    int designs = 0;
    int unstable_reported = 0;  ///< stable models whose reduced H has a pole with Re >= 0
    int hinf_unstable = 0;      ///< stable models hinf_norm reports "not stable"
    double worst = 0.0;         ///< max relative error over designs and frequencies
    std::uint32_t worst_seed = 0;
    double worst_w = 0.0;
    int above_1e6 = 0;          ///< designs with a relative error above 1e-6
};

AccuracyStats measure(const std::vector<std::uint32_t>& seeds) {
    AccuracyStats st;
    for (std::uint32_t seed : seeds) {
        const auto rd = test::random_design(seed);
        if (!rd) continue;
        ++st.designs;
        const FrequencyResponse fr(rd->T);
        double worst = 0.0, ww = 0.0;
        for (double w : test_frequencies(rd->T)) {
            const double e = rel_error(fr, rd->T, w);
            if (!(e <= worst)) worst = e, ww = w;
        }
        if (worst > 1e-6) ++st.above_1e6;
        if (!(worst <= st.worst)) st.worst = worst, st.worst_seed = seed, st.worst_w = ww;
        const VectorXcd ph = dense::EigenSolver<MatrixXd>(fr.hessenberg(), false).eigenvalues();
        bool bad = false;
        for (Index i = 0; i < ph.size(); ++i) bad = bad || !(ph(i).real() < 0.0);
        if (bad) ++st.unstable_reported;
        const HinfNormResult r = hinf_norm(rd->T);
        if (!r.ok && r.failure == "system is not stable (H∞ norm is infinite)") {
            UNSCOPED_INFO("hinf_norm reports seed " << seed << " not stable");
            ++st.hinf_unstable;
        }
    }
    return st;
}

}  // namespace

TEST_CASE("FrequencyResponse accuracy on seeded random loop-shaping closed loops", "[frequency][fr_accuracy]") {
    std::vector<std::uint32_t> seeds;
    for (std::uint32_t s = 1; s <= 60; ++s) seeds.push_back(s);
    for (std::uint32_t s : {100019u, 100022u, 100188u, 100330u, 100396u, 100403u, 100517u}) seeds.push_back(s);
    const AccuracyStats st = measure(seeds);
    CAPTURE(st.designs, st.worst, st.worst_seed, st.worst_w, st.above_1e6, st.unstable_reported, st.hinf_unstable);
    // The generator drops the seeds ncfsyn refuses (53 of 67 since the Riccati solver accepts
    // only verified residuals; the worst designs above were among those it now refuses):
    // at least 50 keep the measurement meaningful.
    CHECK(st.designs >= 50);
    // Measured with the A-only balanced Hessenberg evaluator (2026-12-15): worst relative error
    // 3.67 (seed 100396 at w = 0.047 rad/s), 11 of 61 designs above 1e-6. This is a regression
    // bound documenting a known limitation, not an accuracy claim: 5 leaves ~35 % headroom over
    // the measured worst so that a compiler's different rounding does not flip it, while any
    // further loss of accuracy (or an improvement, which should then tighten it) shows up.
    // Tried and rejected (worse worst case on these seeds): balancing [A B; C 0] first
    // (worst 27), system balancing only (27.6), 1-3 steps of iterative refinement against the
    // original realization through the Hessenberg factorization (13 .. 2e4: it diverges where
    // the reduced realization is far off, although it helps the moderately bad designs: 7 of 61
    // above 1e-6 instead of 11).
    CHECK(st.worst <= 5.0);
    CHECK(st.above_1e6 <= 11);  // measured 11 (the known-bad seeds and a few of 1..60)
    // Pole test: a stable model whose reduced Hessenberg matrix has an eigenvalue with Re >= 0
    // is reported "not stable" by hinf_norm. Measured: seed 34 only (slowest pole -0.02 +- 0.065j,
    // reduced form +0.045), the same count for both (hinf_norm tests the reduced H).
    CHECK(st.unstable_reported <= 1);
    CHECK(st.hinf_unstable <= 1);
    CHECK(st.hinf_unstable == st.unstable_reported);
}
