// Reading (a) of Fig. 3 with integrators in both channels: the controller u = K_x (y − r) + K_DOB y
// realized without the hidden mode at zero frequency that the side-by-side form carries, and the
// structured removal behind it (lti/hidden_modes.hpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <random>

#include "analysis/freqresp.hpp"
#include "case_study.hpp"
#include "consistency.hpp"
#include "linalg/dense.hpp"
#include "lti/hidden_modes.hpp"
#include "lti/interconnect.hpp"
#include "sim/sampled_data.hpp"
#include "synthesis/dob.hpp"
#include "synthesis/loop_shaping.hpp"
#include "time_study.hpp"

using namespace dobshape;
using namespace dobshape::paper;

namespace {

constexpr double kMachineEps = std::numeric_limits<double>::epsilon();

/// A random model of order n with `n_int` poles exactly at zero frequency (s = 0, or z = 1 when
/// Ts > 0) and the others stable (two decades), hidden behind a random similarity so that no
/// state is an integrator by itself. m inputs, p outputs, random D.
StateSpace random_integrating(std::mt19937& rng, Index n, Index n_int, Index m, Index p, double Ts = 0.0) {
    std::uniform_real_distribution<double> u(-1.0, 1.0), lg(0.0, 2.0), r(0.2, 0.9);
    MatrixXd A = MatrixXd::Zero(n, n);
    for (Index i = 0; i < n; ++i) {
        if (i < n_int) A(i, i) = Ts > 0.0 ? 1.0 : 0.0;
        else A(i, i) = Ts > 0.0 ? r(rng) : -std::pow(10.0, lg(rng));
    }
    const MatrixXd T = MatrixXd::NullaryExpr(n, n, [&] { return u(rng); }) + 2.0 * MatrixXd::Identity(n, n);
    const MatrixXd Ti = dense::PartialPivLU<MatrixXd>(T).inverse();
    return StateSpace(T * A * Ti, T * MatrixXd::NullaryExpr(n, m, [&] { return u(rng); }),
                      MatrixXd::NullaryExpr(p, n, [&] { return u(rng); }) * Ti,
                      MatrixXd::NullaryExpr(p, m, [&] { return u(rng); }), Ts);
}

/// The test's own PBH test at λ₀ (not dc_pbh()): smallest singular value of [A − λ₀I; C] and of
/// [A − λ₀I, B], relative to the matrix's Frobenius norm, on the realization as given.
std::pair<double, double> pbh_at(const StateSpace& G, double l0) {
    const Index n = G.nx();
    MatrixXd Mo(n + G.ny(), n), Mc(n, n + G.nu());
    Mo << G.A - l0 * MatrixXd::Identity(n, n), G.C;
    Mc << G.A - l0 * MatrixXd::Identity(n, n), G.B;
    const VectorXd so = dense::JacobiSVD<MatrixXd>(Mo).singularValues(), sc = dense::JacobiSVD<MatrixXd>(Mc).singularValues();
    return {so(so.size() - 1) / Mo.norm(), sc(sc.size() - 1) / Mc.norm()};
}

/// The complex point of frequency w: jω, or e^{jωTs}.
std::complex<double> point(double w, double Ts) {
    return Ts > 0.0 ? std::exp(std::complex<double>(0.0, w * Ts)) : std::complex<double>(0.0, w);
}

/// max over w of the deviation of the reading-(a) controller from the law evaluated from the
/// factors' own responses, [−K_x, K_x + K_DOB], relative to the larger of the two columns' sizes.
double law_mismatch_a(const StateSpace& C, const StateSpace& Kx, const StateSpace& Kd, const std::vector<double>& w) {
    double worst = 0.0;
    for (double wk : w) {
        const std::complex<double> s = point(wk, C.Ts);
        const MatrixXcd c = evalfr(C, s), kx = evalfr(Kx, s), kd = evalfr(Kd, s);
        const Index m = kx.cols();
        const MatrixXcd ur = -kx, uy = kx + kd;
        const double size = std::max({kx.norm(), kd.norm(), 1e-300});
        worst = std::max(worst, ((c.leftCols(m) - ur).norm() + (c.rightCols(m) - uy).norm()) / size);
    }
    return worst;
}

double max_re(const VectorXcd& p) {
    double m = -std::numeric_limits<double>::infinity();
    for (Index i = 0; i < p.size(); ++i) m = std::max(m, p[i].real());
    return m;
}

}  // namespace

TEST_CASE("remove_dc_hidden_modes: removes exactly the hidden modes at s = 0 and z = 1, nothing else",
          "[lti][hidden_modes]") {
    std::mt19937 rng(20261221);
    for (double Ts : {0.0, 1e-3}) {
        const double l0 = Ts > 0.0 ? 1.0 : 0.0;
        // Two integrating SISO systems side by side into one output: one hidden mode at λ₀.
        const StateSpace a = random_integrating(rng, 4, 1, 1, 1, Ts), b = random_integrating(rng, 3, 1, 1, 1, Ts);
        const StateSpace h = hstack(a, b);  // [a b]: inputs stacked, outputs summed
        REQUIRE(pbh_at(h, l0).first < 1e3 * kMachineEps);  // the side-by-side form: unobservable at λ₀
        const DcReduction r = remove_dc_hidden_modes(h);
        CHECK(r.removed_unobservable == 1);
        CHECK(r.removed_uncontrollable == 0);
        CHECK(r.sys.nx() == h.nx() - 1);
        CHECK(r.backward_error <= r.tolerance);
        const auto [po, pc] = pbh_at(r.sys, l0);
        // what remains is seen and reached at λ₀: far above the rank tolerance (~7e-12 here)
        CHECK(po > 1e-6);
        CHECK(pc > 1e-6);
        // the dual: one input feeding both (vstack), one hidden mode the input does not reach
        const DcReduction rv = remove_dc_hidden_modes(vstack(a, b));  // common input, outputs stacked
        CHECK(rv.removed_uncontrollable == 1);
        CHECK(rv.removed_unobservable == 0);  // outputs not summed: both integrators seen
        const DcReduction rp = remove_dc_hidden_modes(parallel(a, b));  // common input, summed outputs
        CHECK(rp.removed_unobservable + rp.removed_uncontrollable == 1);
        // the transfer function is unchanged, at frequencies from well below to well above the poles
        for (double w : {1e-2, 0.1, 1.0, 30.0, 300.0}) {  // rad/s; discrete: below Nyquist (3142 rad/s)
            const std::complex<double> s = point(w, Ts);
            const MatrixXcd H = evalfr(h, s), R = evalfr(r.sys, s);
            // relative 1e-9: the kept integrator moves off λ₀ by rounding (~1e-12, orthogonal
            // change of basis of an order-7 realization with a random similarity of condition ~1e2),
            // a relative error ~1e-12/ω
            CHECK((H - R).norm() <= 1e-9 * H.norm());
        }
        // a realization without such a mode is returned bit for bit
        const DcReduction r0 = remove_dc_hidden_modes(a);
        CHECK(r0.removed_unobservable + r0.removed_uncontrollable == 0);
        CHECK(r0.sys.A == a.A);
        CHECK(r0.sys.B == a.B);
        CHECK(r0.sys.C == a.C);
        CHECK(r0.sys.D == a.D);
    }
}

TEST_CASE("remove_dc_hidden_modes: a hidden Jordan chain at s = 0 is removed level by level", "[lti][hidden_modes]") {
    // x1' = x2, x2' = 0 (a double integrator) beside a first-order observable part; the output
    // sees neither x1 nor x2, so both are unobservable, and x2 is the second level of the chain.
    MatrixXd A(3, 3), B(3, 1), C(1, 3), D(1, 1);
    A << 0, 1, 0, 0, 0, 0, 0, 0, -2;
    B << 1, 1, 1;
    C << 0, 0, 3;
    D << 0.5;
    const StateSpace G(A, B, C, D);
    const DcReduction r = remove_dc_hidden_modes(G);
    CHECK(r.removed_unobservable == 2);
    REQUIRE(r.sys.nx() == 1);
    CHECK(r.sys.A(0, 0) == Approx(-2.0).epsilon(1e-14));
    CHECK(r.sys.C(0, 0) * r.sys.B(0, 0) == Approx(3.0).epsilon(1e-14));  // 3/(s + 2) + 0.5
    // uncontrollable side: the transpose (dual) system
    const DcReduction rd = remove_dc_hidden_modes(StateSpace(A.transpose(), C.transpose(), B.transpose(), D));
    CHECK(rd.removed_uncontrollable == 2);
    CHECK(rd.removed_unobservable == 0);
    // all states hidden: a static gain remains
    const DcReduction rz = remove_dc_hidden_modes(StateSpace(MatrixXd::Zero(2, 2), MatrixXd::Ones(2, 1), MatrixXd::Zero(1, 2), D));
    CHECK(rz.sys.nx() == 0);
    CHECK(rz.sys.D == D);
}

TEST_CASE("dob_controller, reading (a), seeded random factors with integrators: minimal at zero frequency, the law kept",
          "[synthesis][dob][hidden_modes]") {
    std::mt19937 rng(4711);
    const std::vector<double> w = {1e-2, 0.3, 3.0, 30.0, 300.0};  // rad/s; discrete: below Nyquist (3142 rad/s)
    for (int trial = 0; trial < 12; ++trial) {
        const double Ts = trial % 3 == 2 ? 1e-3 : 0.0;  // every third case discrete (z = 1)
        const double l0 = Ts > 0.0 ? 1.0 : 0.0;
        const Index m = trial % 2 == 0 ? 1 : 2;            // SISO and 2x2
        const Index nix = m, nid = trial % 4 == 3 ? 1 : m;  // integrators per factor (rank-deficient residue too)
        const StateSpace G = random_integrating(rng, 3, 0, m, m, Ts);  // the plant only sizes the channels here
        const StateSpace Kx = random_integrating(rng, 4, nix, m, m, Ts), Kd = random_integrating(rng, 3, nid, m, m, Ts);
        const StateSpace Ca = dob_controller(G, Kx, &Kd, Fig3Reading::InnerLoop);
        // generic residues: rank[R_x, R_DOB] = m, so nix + nid − m integrators are hidden and removed
        CHECK(Ca.nx() == Kx.nx() + Kd.nx() - (nix + nid - m));
        const auto [po, pc] = pbh_at(balance(Ca), l0);
        CHECK(po > 1e-8);  // rank tolerance ~1e-11; what is kept is seen and reached at λ₀
        CHECK(pc > 1e-8);
        // the staircase of minreal (another route): nothing hidden is left near λ₀
        for (const VectorXcd& modes : {unobservable_modes(Ca), uncontrollable_modes(Ca)})
            for (Index i = 0; i < modes.size(); ++i) CHECK(std::abs(modes[i] - l0) > 1e-6);
        // the side-by-side form, for contrast: unobservable at λ₀ to rounding
        MatrixXd E(m, 2 * m), Py(m, 2 * m);
        E << -MatrixXd::Identity(m, m), MatrixXd::Identity(m, m);
        Py << MatrixXd::Zero(m, m), MatrixXd::Identity(m, m);
        const StateSpace side = parallel(series(StateSpace::gain(E, Ts), Kx), series(StateSpace::gain(Py, Ts), Kd));
        CHECK(pbh_at(balance(side), l0).first < 1e3 * kMachineEps);
        // dc_pbh() (the library's PBH test) agrees with the test's own on both realizations
        CHECK(dc_pbh(side).observability < 1e3 * kMachineEps);
        CHECK(dc_pbh(side).controllability > 1e-8);  // side by side: reached from [r; y]
        CHECK(dc_pbh(Ca).observability > 1e-8);
        CHECK(dc_pbh(Ca).controllability > 1e-8);
        // Against the factors' own responses, relative 1e-9: the removal is an orthogonal change of
        // basis, so the kept integrator moves off λ₀ by rounding, ~n·eps·‖A‖ ≈ 1e-12 (random
        // similarities of condition ~1e2); seen at ω that is a relative error ~1e-12/ω, measured
        // ≤ 1.1e-10 at ω ≥ 1e-2 (1e-9 at 1e-3, not tested for that reason).
        CHECK(law_mismatch_a(Ca, Kx, Kd, w) < 1e-9);
    }
}

TEST_CASE("dob_controller, reading (a), integral action in both channels: no hidden mode, the closed loop stable",
          "[reconstructed][dob][hidden_modes]") {
    const CaseStudy& cs = case_study();
    const XChannel& xc = x_channel(XWeight::Integral);
    const LoopShapingDesign d = family_dob_design({60.0, 10.0, std::numeric_limits<double>::infinity(), 0.1});
    const StateSpace& Kx = xc.design.K;
    const StateSpace Ca = dob_controller(cs.Gx, Kx, &d.K, Fig3Reading::InnerLoop);
    // one integrator per channel, one in the controller: one state fewer than side by side
    CHECK(Ca.nx() == Kx.nx() + d.K.nx() - 1);
    const auto [po, pc] = pbh_at(balance(Ca), 0.0);
    CHECK(po > 1e-9);  // measured ~1e-7 (stiff: poles from 1 to 1.2e7 rad/s); the rank tolerance is ~7e-12
    CHECK(pc > 1e-9);
    // the law from the factors' own responses (relative 1e-8, as for reading (b): products of
    // responses of realizations with poles from 0.1 to 1.2e7 rad/s)
    CHECK(law_mismatch_a(Ca, Kx, d.K, {0.01, 1.0, 30.0, 500.0, 2e3, 5e4}) < 1e-8);
    // closed loop: stable (before, the side-by-side form left a pole at s = 0 exactly)
    const StateSpace cl = dob_closed_loop(cs.Gx, Ca);
    CHECK(cl.nx() == cs.Gx.nx() + Ca.nx());
    CHECK(max_re(cl.poles()) < 0.0);
    // second route: S_a = (1 − G K_x − G K_DOB)⁻¹ of the realization against the factors' responses
    const StateSpace Sa = dob_output_sensitivity(cs.Gx, Kx, &d.K, Fig3Reading::InnerLoop);
    for (double wk : {0.1, 10.0, 300.0, 2e3}) {
        const std::complex<double> s(0.0, wk);
        const std::complex<double> g = evalfr(cs.Gx, s)(0, 0), kx = evalfr(Kx, s)(0, 0), kd = evalfr(d.K, s)(0, 0);
        const std::complex<double> sa = 1.0 / (1.0 - g * kx - g * kd);
        CHECK(std::abs(evalfr(Sa, s)(0, 0) - sa) <= 1e-8 * std::abs(sa));
    }
    // third route: the same controller at 40 kHz (residualize + Tustin, as Fig. 7): every
    // eigenvalue of the sampled-data loop inside the unit circle
    const DiscreteController dc = discrete_controller(Ca);
    const SampledDataLoop loop(cs.Gx, dc.K);
    const VectorXcd ev = dense::eigenvalues(loop.closed_loop().A);
    for (Index i = 0; i < ev.size(); ++i) CHECK(std::abs(ev[i]) < 1.0);
    // and at 40 kHz the controller is minimal at z = 1 too (Tustin maps s = 0 to z = 1)
    const auto [pdo, pdc] = pbh_at(balance(dc.K), 1.0);
    CHECK(pdo > 1e-12);
    CHECK(pdc > 1e-12);
    // why: the two channels side by side keep both integrators, one combination of which u does
    // not see; it is a closed-loop pole at s = 0 whatever the plant
    MatrixXd E(1, 2), Py(1, 2);
    E << -1.0, 1.0;
    Py << 0.0, 1.0;
    const StateSpace side = parallel(series(StateSpace::gain(E), Kx), series(StateSpace::gain(Py), d.K));
    const VectorXcd p2 = dob_closed_loop(cs.Gx, side).poles();
    double nearest0 = std::numeric_limits<double>::infinity();
    for (Index i = 0; i < p2.size(); ++i) nearest0 = std::min(nearest0, std::abs(p2[i]));
    CHECK(nearest0 < 1e-6);
}
