// q_filter (Eq. (9)/(10)) realized from a single copy of K G: order, D term and frequency
// response against the former two-copy realization −(I − KG)⁻¹ series K G.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <limits>

#include "analysis/dob_analysis.hpp"
#include "analysis/freqresp.hpp"
#include "case_study.hpp"
#include "design.hpp"
#include "linalg/dense.hpp"
#include "lti/interconnect.hpp"
#include "synthesis/dob.hpp"

using namespace dobshape;

namespace {

/// The former realization (two copies of K G): Q = −(I − KG)⁻¹ · K G, order 2 (nx(K) + nx(G)).
StateSpace q_filter_two_copies(const StateSpace& G, const StateSpace& K) {
    const StateSpace KG = series(G, K);
    const Index m = G.nu();
    const StateSpace Sin = feedback(StateSpace::gain(MatrixXd::Identity(m, m), G.Ts), KG, FeedbackSign::Positive);
    return negate(series(Sin, KG));
}

/// Q(jω) by a dense LU solve of (jωI − A) x = B (independent of FrequencyResponse's
/// Hessenberg path).
std::complex<double> q_direct(const StateSpace& Q, double w) {
    using cd = std::complex<double>;
    const MatrixXcd M = cd(0.0, w) * MatrixXcd::Identity(Q.nx(), Q.nx()) - Q.A.cast<cd>();
    return (Q.C.cast<cd>() * dense::PartialPivLU<MatrixXcd>(M).solve(Q.B.cast<cd>()))(0, 0) + Q.D(0, 0);
}

/// max over the grid of |Q1 − Q2| / |Q2|, both by q_direct.
double max_rel_diff(const StateSpace& Q1, const StateSpace& Q2, const std::vector<double>& w) {
    double m = 0.0;
    for (double wi : w) {
        const std::complex<double> a = q_direct(Q1, wi), b = q_direct(Q2, wi);
        m = std::max(m, std::abs(a - b) / std::abs(b));
    }
    return m;
}

/// max over the grid of |FrequencyResponse(Q) − q_direct(Q)| / |q_direct(Q)|.
double max_rel_diff_fr(const StateSpace& Q, const std::vector<double>& w) {
    const FrequencyResponse f(Q);
    double m = 0.0;
    for (double wi : w) {
        const std::complex<double> b = q_direct(Q, wi);
        m = std::max(m, std::abs(f.at(wi)(0, 0) - b) / std::abs(b));
    }
    return m;
}

}  // namespace

TEST_CASE("q_filter: one copy of K G, same response as the two-copy form", "[synthesis][dob][qfilter]") {
    const auto& cs = paper::case_study();
    const auto& pd = paper::paper_design();
    // 0.1 rad/s .. 1e8 rad/s: beyond the fastest pole of either controller (W_x1's 1.2e7 rad/s).
    const std::vector<double> w = logspace(-1.0, 8.0, 2000);
    struct Case {
        const char* name;
        const StateSpace* K;
    };
    for (const Case c : {Case{"DOB channel (Eq. 15)", &pd.dob.K}, Case{"x channel", &pd.x.K}}) {
        INFO(c.name);
        const StateSpace Q = q_filter(cs.Gx, *c.K);
        const StateSpace Q2 = q_filter_two_copies(cs.Gx, *c.K);
        CHECK(Q.nx() == c.K->nx() + cs.Gx.nx());
        CHECK(Q2.nx() == 2 * Q.nx());
        // K G is strictly proper (G_x is), so D = −(1 − 0)⁻¹ · 0 is exactly zero: no tolerance.
        CHECK(Q.D(0, 0) == 0.0);
        const double d = max_rel_diff(Q, Q2, w);
        const double dfr = max_rel_diff_fr(Q, w);
        INFO("max relative difference new vs old " << d << ", FrequencyResponse vs dense LU (new) " << dfr);
        // Two realizations of one rational function, each evaluated by a backward-stable dense
        // LU solve: relative error eps times the conditioning of (jωI − A) relative to |Q|.
        // Measured ≤ 3.2e-13 (worst in the x channel at 0.3 rad/s, where the 1.2e7 rad/s pole
        // of W_x1 and the 0.1 rad/s pole meet); 1e-10 is the stated target with that margin.
        CHECK(d <= 1e-10);
        // The Hessenberg path on the one-copy realization agrees with the dense solve (measured
        // ≤ 1.4e-13). On the two-copy realization it did not: up to 0.13 relative at 1e8 rad/s
        // (|Q| ≈ 1e-18) and 8.6e-9 at 0.1 rad/s in the x channel — one more reason for one copy.
        CHECK(dfr <= 1e-10);
    }
}

TEST_CASE("q_filter: paper channel order, DC gain and relative degree as before", "[synthesis][dob][qfilter]") {
    const auto& cs = paper::case_study();
    const auto& pd = paper::paper_design();
    const QFilterAnalysis qa = analyze_q_filter(cs.Gx, pd.dob.K);
    // Sec. 3, Eq. (15): the printed Q has order 8 and relative degree 3 (integers, exact).
    CHECK(qa.minimal.sys.nx() == 8);
    CHECK(qa.relative_degree == 3);
    CHECK(qa.relative_degree_pz == 3);
    // minreal keeps an already minimal realization as it is, so the structural zeros
    // C B = C A B = 0 (relative degree 3) stay exact and no spurious zeros appear.
    const StateSpace Qm = minreal(qa.Q).sys;
    CHECK(Qm.nx() == 8);
    CHECK((Qm.C * Qm.B)(0, 0) == 0.0);
    CHECK((Qm.C * Qm.A * Qm.B)(0, 0) == 0.0);
    CHECK(transmission_zeros(Qm).size() == 5);
    // DC gain: the two realizations agree to rounding (|Q(0)| ≈ 0.31, conditioning O(1)).
    const double dc2 = std::abs(evalfr(q_filter_two_copies(cs.Gx, pd.dob.K), 0.0)(0, 0));
    CHECK(std::abs(std::pow(10.0, qa.dc_gain_db / 20.0) - dc2) <= 1e-12 * dc2);
}

TEST_CASE("q_filter: x-channel realization order is nx(K_x) + nx(G_x), minimal after minreal", "[synthesis][dob][qfilter]") {
    const auto& cs = paper::case_study();
    const auto& pd = paper::paper_design();
    const StateSpace Q = q_filter(cs.Gx, pd.x.K);
    const MinrealResult mr = minreal(Q);
    // no more states than one copy of K_x G_x (the two-copy form kept all 2(nx(K)+nx(G)))
    CHECK(mr.sys.nx() <= pd.x.K.nx() + cs.Gx.nx());
    CHECK(mr.sys.nx() >= 1);
    CHECK_THROWS_AS(q_filter(cs.G, pd.x.K), InvalidArgument);
}
