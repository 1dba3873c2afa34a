// Tests of the discrete algebraic Riccati solver (linalg/dare.hpp) and of the discrete
// normalized-coprime-factor margin (synthesis/ncf_discrete.hpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "linalg/dare.hpp"
#include "linalg/dense.hpp"
#include "linalg/lyapunov.hpp"
#include "lti/discretize.hpp"
#include "matchers.hpp"
#include "synthesis/ncf.hpp"
#include "synthesis/ncf_discrete.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using Eigen::MatrixXd;

namespace {
using dobshape::test::kEps;

/// A deterministic, well-scaled test system (no random generator: same on every platform).
MatrixXd det_matrix(Eigen::Index r, Eigen::Index c, double seed) {
    MatrixXd M(r, c);
    for (Eigen::Index i = 0; i < r; ++i)
        for (Eigen::Index j = 0; j < c; ++j) M(i, j) = std::sin(seed + 1.7 * static_cast<double>(i) + 0.9 * static_cast<double>(j * j));
    return M;
}
}  // namespace

TEST_CASE("dare: scalar closed form", "[linalg][dare]") {
    // a^2 x - x - a^2 b^2 x^2/(r + b^2 x) + q = 0  <=>  b^2 x^2 - ((a^2-1) r + q b^2) x - q r = 0,
    // stabilizing root = the positive one.
    for (double a : {2.0, 0.5, -1.3}) {
        const double b = 0.7, q = 1.5, r = 0.4;
        const double p = (a * a - 1.0) * r + q * b * b;
        const double x = (p + std::sqrt(p * p + 4.0 * b * b * q * r)) / (2.0 * b * b);
        const DareResult res = dare(MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, b), MatrixXd::Constant(1, 1, q),
                                    MatrixXd::Constant(1, 1, r));
        REQUIRE(res.ok);
        // a few roundings in a well-conditioned scalar problem: 1e-13 relative
        CHECK(res.X(0, 0) == Approx(x).epsilon(1e-13));
        CHECK(res.closed_loop_radius < 1.0);
        CHECK(std::abs(a - b * res.K(0, 0)) == Approx(res.closed_loop_radius).epsilon(1e-13));
    }
}

TEST_CASE("dare: MIMO residual at rounding level and the Stein-equation identity", "[linalg][dare]") {
    const Eigen::Index n = 6, m = 2;
    const MatrixXd A = 0.9 * det_matrix(n, n, 0.3);  // spectral radius > 1: unstable open loop
    const MatrixXd B = det_matrix(n, m, 1.1);
    const MatrixXd Cq = det_matrix(3, n, 2.3);
    const MatrixXd Q = Cq.transpose() * Cq;
    const MatrixXd R = MatrixXd::Identity(m, m) + 0.1 * det_matrix(m, m, 4.0) * det_matrix(m, m, 4.0).transpose();
    const DareResult res = dare(A, B, Q, R);
    REQUIRE(res.ok);
    // backward-stable Schur form + Newton: residual ~ n * eps relative; 100 n eps allows the
    // conditioning of this well-posed example (rcond(U11) reported) with two orders to spare.
    CHECK(res.rel_residual <= 100.0 * static_cast<double>(n) * kEps);
    CHECK(dare_residual(A, B, Q, R, MatrixXd(), res.X) == Approx(res.rel_residual).margin(1e-18));
    CHECK((res.X - res.X.transpose()).norm() == 0.0);
    // Lyapunov form of the DARE at the stabilizing X: X = Ak^T X Ak + Q + K^T R K, Ak = A - B K.
    const MatrixXd Ak = A - B * res.K;
    const MatrixXd Xs = dlyap(Ak.transpose(), Q + res.K.transpose() * R * res.K);
    // Stein solve with rho(Ak) < 1: forward error ~ eps * cond; 1e-10 relative is generous.
    CHECK_THAT(res.X, test::IsNear(Xs, 1e-10));
    // X >= 0 for Q >= 0
    CHECK(dense::SelfAdjointEigenSolver<MatrixXd>(res.X).eigenvalues().minCoeff() > -1e-12 * res.X.norm());
}

TEST_CASE("dare: cross term S equals the reduced problem", "[linalg][dare]") {
    const Eigen::Index n = 4, m = 1;
    const MatrixXd A = 0.8 * det_matrix(n, n, 0.7);
    const MatrixXd B = det_matrix(n, m, 2.2);
    const MatrixXd Cq = det_matrix(2, n, 3.1);
    const MatrixXd Dq = det_matrix(2, m, 5.0);
    // cost |C x + D u|^2 + |u|^2: Q = C^T C, S = C^T D, R = I + D^T D
    const MatrixXd Q = Cq.transpose() * Cq, S = Cq.transpose() * Dq, R = MatrixXd::Identity(m, m) + Dq.transpose() * Dq;
    const DareResult a = dare(A, B, Q, R, S);
    REQUIRE(a.ok);
    const MatrixXd Ri = dense::PartialPivLU<MatrixXd>(R).inverse();
    const DareResult b = dare(A - B * Ri * S.transpose(), B, Q - S * Ri * S.transpose(), R);
    REQUIRE(b.ok);
    // same equation after an exact algebraic reduction: rounding in the two formations, 1e-11
    CHECK_THAT(a.X, test::IsNear(b.X, 1e-11));
    CHECK(a.rel_residual <= 100.0 * static_cast<double>(n) * kEps);  // as above
}

TEST_CASE("dare: nearly singular A (sampled stiff pole) needs no inverse of A", "[linalg][dare]") {
    // ZOH of poles at -1.2e7, -0.1, and a 510 rad/s resonance at 40 kHz: eigenvalues e^-300, 1 - 2.5e-6, ...
    MatrixXd Ac = MatrixXd::Zero(4, 4);
    Ac(0, 0) = -1.2e7;
    Ac(1, 1) = -0.1;
    Ac(2, 3) = 1.0;
    Ac(3, 2) = -510.5 * 510.5;
    Ac(3, 3) = -2.0 * 0.0035 * 510.5;
    const MatrixXd Bc = MatrixXd::Ones(4, 1);
    const MatrixXd Cc = MatrixXd::Ones(1, 4) * 1e3;
    const StateSpace Gd = c2d_zoh(StateSpace(Ac, Bc, Cc, MatrixXd::Zero(1, 1)), 1.0 / 40000.0);
    const DareResult res = dare(Gd.A, Gd.B, Gd.C.transpose() * Gd.C, MatrixXd::Identity(1, 1));
    REQUIRE(res.ok);
    // 100 n eps as above; the power-of-two scaling keeps the stiff problem at rounding level
    CHECK(res.rel_residual <= 400.0 * kEps);
}

TEST_CASE("dare: no stabilizing solution is reported, ncf margin throws NumericalFailure", "[linalg][dare]") {
    // uncontrollable unstable mode
    MatrixXd A(2, 2);
    A << 2.0, 0.0, 0.0, 0.5;
    MatrixXd B(2, 1);
    B << 0.0, 1.0;
    const DareResult r1 = dare(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
    CHECK_FALSE(r1.ok);
    CHECK_FALSE(r1.failure.empty());
    // unobservable mode on the unit circle (Q = 0, a = 1): pencil eigenvalue at 1
    const DareResult r2 = dare(MatrixXd::Constant(1, 1, 1.0), MatrixXd::Constant(1, 1, 1.0), MatrixXd::Zero(1, 1),
                               MatrixXd::Identity(1, 1));
    CHECK_FALSE(r2.ok);
    // the discrete NCF margin turns the failure into an exception
    const StateSpace bad(A, B, MatrixXd::Constant(1, 2, 1.0), MatrixXd::Zero(1, 1), 1e-3);
    CHECK_THROWS_AS(discrete_ncf_margin(bad), NumericalFailure);
    // malformed input
    CHECK_THROWS_AS(dare(A, B, MatrixXd::Identity(3, 3), MatrixXd::Identity(1, 1)), InvalidArgument);
    CHECK_THROWS_AS(dare(A, B, MatrixXd::Identity(2, 2), -MatrixXd::Identity(1, 1)), InvalidArgument);
    CHECK_THROWS_AS(discrete_ncf_margin(StateSpace(A, B, MatrixXd::Ones(1, 2), MatrixXd::Zero(1, 1))), InvalidArgument);
}

TEST_CASE("discrete NCF margin: normalized factors, Hankel and bilinear routes agree", "[synthesis][dare]") {
    // lightly damped second-order plant with DC gain 7.7 sampled at 5 kHz
    const double wn = 510.5, z = 0.0035, k = 7.708;
    MatrixXd Ac(2, 2);
    Ac << 0.0, 1.0, -wn * wn, -2.0 * z * wn;
    MatrixXd Bc(2, 1);
    Bc << 0.0, k * wn * wn;
    const StateSpace G(Ac, Bc, (MatrixXd(1, 2) << 1.0, 0.0).finished(), MatrixXd::Zero(1, 1));
    const StateSpace Gd = c2d_zoh(G, 1.0 / 5000.0);
    const DiscreteNcfMargin m = discrete_ncf_margin(Gd);
    // Ñ Ñ~ + M̃ M̃~ = I on the circle up to rounding in the DARE and the 64 resolvent solves
    CHECK(m.normalization_error <= 1e-10);
    // two independent routes (DARE + discrete Gramians vs bilinear map + CAREs): agreement to
    // rounding amplified by the conditioning of the two Riccati problems, 1e-9 relative
    CHECK(m.eps_max == Approx(eps_max_bilinear(Gd)).epsilon(1e-9));
    // the discrete analogue of Eq. (5): (1 + rho(XZ))^(-1/2) (observed to hold here; same 1e-9)
    CHECK(m.eps_max == Approx(1.0 / std::sqrt(1.0 + m.rho_xz)).epsilon(1e-9));
    // the bilinear model reproduces the discrete response: G_c(j tan(theta/2)) = G_d(e^{j theta})
    const StateSpace Gc = bilinear_to_continuous(Gd);
    for (double th : {0.01, 0.3, 2.0}) {
        using Cd = std::complex<double>;
        const Cd zz = std::polar(1.0, th), s(0.0, std::tan(0.5 * th));
        const Cd gd = (Gd.D.cast<Cd>() + Gd.C.cast<Cd>() * dense::PartialPivLU<MatrixXcd>(zz * Eigen::MatrixXcd::Identity(2, 2) - Gd.A.cast<Cd>()).inverse() * Gd.B.cast<Cd>())(0, 0);
        const Cd gc = (Gc.D.cast<Cd>() + Gc.C.cast<Cd>() * dense::PartialPivLU<MatrixXcd>(s * Eigen::MatrixXcd::Identity(2, 2) - Gc.A.cast<Cd>()).inverse() * Gc.B.cast<Cd>())(0, 0);
        // 2x2 resolvents near a resonance with peak ~1/(2 zeta): 1e-10 relative
        CHECK(std::abs(gd - gc) <= 1e-10 * std::abs(gd));
    }
    // as the sample rate grows the discrete margin approaches the continuous Eq. (5) value
    const double ec = ncf_margin(G).eps_max;
    const double e1 = discrete_ncf_margin(c2d_zoh(G, 1e-4)).eps_max, e2 = discrete_ncf_margin(c2d_zoh(G, 1e-5)).eps_max;
    CHECK(std::abs(e2 - ec) < std::abs(e1 - ec));
    // ZOH error is first order in Ts: ten times faster sampling, ~ten times closer (5 to 20 allowed)
    CHECK(std::abs(e1 - ec) / std::abs(e2 - ec) > 5.0);
    CHECK(std::abs(e1 - ec) / std::abs(e2 - ec) < 20.0);
}

TEST_CASE("dare with an indefinite R: scalar closed form, near-singular R refused", "[linalg][dare]") {
    // x = a^2 x - (a b x)^2 / (r + b^2 x) + q with a = 0.5, b = q = 1, r = -8:
    // x^2 - 7x + 8 = 0, x = (7 -+ sqrt(17)) / 2; the stabilizing one is (7 - sqrt(17)) / 2
    // (closed loop a - b k = 0.61; the other root gives 1.64).
    const MatrixXd a = MatrixXd::Constant(1, 1, 0.5), one = MatrixXd::Constant(1, 1, 1.0), r = MatrixXd::Constant(1, 1, -8.0);
    CHECK_THROWS_AS(dare(a, one, one, r), InvalidArgument);  // R < 0 without the option
    DareOptions o;
    o.indefinite_r = true;
    const DareResult res = dare(a, one, one, r, MatrixXd(), o);
    REQUIRE(res.ok);
    const double x = 0.5 * (7.0 - std::sqrt(17.0));
    CHECK(std::abs(res.X(0, 0) - x) <= 16 * kEps * x);  // a scalar equation: a few eps
    CHECK(res.closed_loop_radius < 1.0);
    CHECK(res.rcond_r == 1.0);
    // an indefinite 2x2 R, with one input duplicated at the opposite sign weight: R = diag(1, -1e-9)
    // has rcond 1e-9 < sqrt(eps) and is refused with a reason, not solved
    const MatrixXd B2 = MatrixXd::Ones(1, 2);
    MatrixXd R2 = MatrixXd::Zero(2, 2);
    R2(0, 0) = 1.0;
    R2(1, 1) = -1e-9;
    const DareResult bad = dare(a, B2, one, R2, MatrixXd(), o);
    CHECK_FALSE(bad.ok);
    CHECK(bad.failure.find("singular") != std::string::npos);
    // the definite path is unchanged by the option: same X for R > 0
    const DareResult d1 = dare(a, one, one, one), d2 = dare(a, one, one, one, MatrixXd(), o);
    REQUIRE(d1.ok);
    REQUIRE(d2.ok);
    CHECK(std::abs(d1.X(0, 0) - d2.X(0, 0)) <= 4 * kEps * d1.X(0, 0));
}
