// Tests for src/linalg: balancing, ordered complex Schur form, Lyapunov/Stein equations
// and the CARE solver (the Gramians of a model are tested in test_lti.cpp).
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <limits>
#include <random>

#include "linalg/balance.hpp"
#include "linalg/care.hpp"
#include "linalg/dense.hpp"
#include "linalg/lyapunov.hpp"
#include "linalg/schur.hpp"
#include "lti/state_space.hpp"
#include "matchers.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using dobshape::test::IsNear;
using cd = std::complex<double>;

namespace {

using dobshape::test::kEps;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

MatrixXd randn(Index r, Index c, std::mt19937& rng) {
    std::normal_distribution<double> nd(0.0, 1.0);
    MatrixXd M(r, c);
    for (Index j = 0; j < c; ++j)
        for (Index i = 0; i < r; ++i) M(i, j) = nd(rng);
    return M;
}

/// Random stable matrix: Gaussian matrix shifted so that its spectral abscissa is -0.5.
MatrixXd random_stable(Index n, std::mt19937& rng) {
    MatrixXd A = randn(n, n, rng);
    const double a = dense::EigenSolver<MatrixXd>(A, false).eigenvalues().real().maxCoeff();
    A -= (a + 0.5) * MatrixXd::Identity(n, n);
    return A;
}

double sym_err(const MatrixXd& X) { return (X - X.transpose()).cwiseAbs().maxCoeff(); }

/// Independent CARE solver for cross-checks: matrix sign function of the Hamiltonian by the
/// Newton iteration Z <- (cZ + (cZ)^-1)/2 with determinant scaling c = |det Z|^(-1/2n)
/// (Byers 1987; Higham, Functions of Matrices, ch. 5). With W = sign(H), the stable
/// invariant subspace is ker(W + I): [W12; W22 + I] X = -[W11 + I; W21] (least squares).
MatrixXd care_by_sign(const MatrixXd& A, const MatrixXd& G, const MatrixXd& Q) {
    const Index n = A.rows(), N = 2 * n;
    MatrixXd Z(N, N);
    Z << A, -G, -Q, -A.transpose();
    for (int k = 0; k < 100; ++k) {
        dense::PartialPivLU<MatrixXd> lu(Z);
        double logdet = 0.0;
        for (Index i = 0; i < N; ++i) logdet += std::log(std::abs(lu.matrixLU()(i, i)));
        const double c = std::exp(-logdet / static_cast<double>(N));
        const MatrixXd Zn = 0.5 * (c * Z + lu.inverse() / c);
        const double change = (Zn - Z).lpNorm<1>();
        Z = Zn;
        if (change <= 1e-14 * Z.lpNorm<1>()) break;
    }
    const MatrixXd I = MatrixXd::Identity(n, n);
    MatrixXd L(N, n), R(N, n);
    L << Z.topRightCorner(n, n), Z.bottomRightCorner(n, n) + I;
    R << Z.topLeftCorner(n, n) + I, Z.bottomLeftCorner(n, n);
    MatrixXd X = -dense::colpiv_qr_solve(L, R);
    return 0.5 * (X + X.transpose());
}

}  // namespace

// ----------------------------------------------------------------------------------------
TEST_CASE("balance_scaling equilibrates a badly scaled matrix with powers of two", "[linalg]") {
    MatrixXd A(3, 3);
    A << 1.0, 1e6, 3e8, 1e-6, 2.0, 1e3, 1e-9, 5e-4, -1.0;
    const VectorXd d = balance_scaling(A);
    for (Index i = 0; i < d.size(); ++i) {
        int e = 0;
        CHECK(std::frexp(d(i), &e) == 0.5);  // exact power of two: the scaling is exact
    }
    const MatrixXd B = apply_balance(A, d);
    // The original norm is ~3e8; balanced, every entry is within a few orders of 1.
    CHECK(B.norm() < 1e-4 * A.norm());
    // Exactness: undoing the scaling reproduces A bit for bit (powers of two).
    CHECK((d.asDiagonal() * B * d.cwiseInverse().asDiagonal() - A).cwiseAbs().maxCoeff() == 0.0);
    // Similarity: the eigenvalues are unchanged (to rounding of the eigen-solver on ||A||).
    VectorXcd la = dense::EigenSolver<MatrixXd>(A, false).eigenvalues();
    VectorXcd lb = dense::EigenSolver<MatrixXd>(B, false).eigenvalues();
    auto key = [](cd a, cd b) { return a.real() < b.real() || (a.real() == b.real() && a.imag() < b.imag()); };
    std::sort(la.data(), la.data() + la.size(), key);
    std::sort(lb.data(), lb.data() + lb.size(), key);
    // Eigen-solver error on A is ~eps*||A|| = 1e-7 absolute (unbalanced, hence the loose abs tol).
    CHECK((la - lb).cwiseAbs().maxCoeff() < 1e-6);

    // Already balanced / trivial inputs: unit scaling.
    CHECK(balance_scaling(MatrixXd::Identity(4, 4)) == VectorXd::Ones(4));
    CHECK(balance_scaling(MatrixXd(0, 0)).size() == 0);
    CHECK_THROWS_AS(balance_scaling(MatrixXd(2, 3)), InvalidArgument);
    MatrixXd bad = MatrixXd::Ones(2, 2);
    bad(0, 1) = kNaN;
    CHECK_THROWS_AS(balance_scaling(bad), InvalidArgument);
}

// ----------------------------------------------------------------------------------------
TEST_CASE("ordered_schur: M U = U T, U unitary, T triangular, selected first", "[linalg]") {
    std::mt19937 rng(12345);
    for (Index n : {1, 2, 7, 40}) {
        const MatrixXd Mr = randn(n, n, rng);
        const MatrixXcd M = Mr.cast<cd>();
        const auto s = ordered_schur(M, [](cd l) { return l.real() < 0.0; });
        const double dn = static_cast<double>(n);
        // Backward-stable QR + Givens swaps: residuals are a modest multiple of n*eps*||M||.
        CHECK((M * s.U - s.U * s.T).norm() <= 64.0 * dn * kEps * M.norm());
        CHECK((s.U.adjoint() * s.U - MatrixXcd::Identity(n, n)).norm() <= 64.0 * dn * kEps);
        CHECK(s.T.triangularView<Eigen::StrictlyLower>().toDenseMatrix().norm() == 0.0);
        const VectorXcd ev = dense::EigenSolver<MatrixXd>(Mr, false).eigenvalues();
        Index expected = 0;
        for (Index i = 0; i < n; ++i) expected += ev(i).real() < 0.0 ? 1 : 0;
        CHECK(s.selected == expected);
        for (Index i = 0; i < n; ++i) CHECK((s.T(i, i).real() < 0.0) == (i < s.selected));
        // Real-arithmetic path (RealSchur + rsf2csf + reordering): same guarantees.
        const auto sr = ordered_schur_real(Mr, [](cd l) { return l.real() < 0.0; });
        CHECK((M * sr.U - sr.U * sr.T).norm() <= 64.0 * dn * kEps * M.norm());
        CHECK((sr.U.adjoint() * sr.U - MatrixXcd::Identity(n, n)).norm() <= 64.0 * dn * kEps);
        CHECK(sr.T.triangularView<Eigen::StrictlyLower>().toDenseMatrix().norm() == 0.0);
        CHECK(sr.selected == expected);
        for (Index i = 0; i < n; ++i) CHECK((sr.T(i, i).real() < 0.0) == (i < sr.selected));
    }
    {
        // Larger real matrix with many conjugate pairs (rsf2csf on many 2x2 blocks).
        std::mt19937 rng2(99);
        const MatrixXd Mr = randn(120, 120, rng2);
        // Predicate |λ| < 5 (eigenvalues fill a disc of radius ~11); not imag > 0, which
        // real eigenvalues could flip by acquiring O(eps) imaginary parts during the swaps.
        const auto sr = ordered_schur_real(Mr, [](cd l) { return std::abs(l) < 5.0; });
        CHECK((Mr.cast<cd>() * sr.U - sr.U * sr.T).norm() <= 64.0 * 120.0 * kEps * Mr.norm());
        CHECK((sr.U.adjoint() * sr.U - MatrixXcd::Identity(120, 120)).norm() <= 64.0 * 120.0 * kEps);
        for (Index i = 0; i < 120; ++i) CHECK((std::abs(sr.T(i, i)) < 5.0) == (i < sr.selected));
    }
    // Reordering of a matrix that is already triangular, with the selected ones last.
    MatrixXcd T0 = MatrixXcd::Zero(3, 3);
    T0 << 1.0, 2.0, 3.0, 0.0, 2.0, 1.0, 0.0, 0.0, -5.0;
    const auto s = ordered_schur(T0, [](cd l) { return l.real() < 0.0; });
    CHECK(s.selected == 1);
    // |error| ~ eps*||T0||: 1e-12 is far above rounding, far below any real mistake.
    CHECK(std::abs(s.T(0, 0) - cd(-5.0, 0.0)) < 1e-12);
    CHECK((T0 * s.U - s.U * s.T).norm() <= 64.0 * 3.0 * kEps * T0.norm());
    CHECK_THROWS_AS(ordered_schur(MatrixXcd(2, 3), [](cd) { return true; }), InvalidArgument);
    MatrixXcd bad = MatrixXcd::Identity(2, 2);
    bad(1, 0) = cd(kNaN, 0.0);
    CHECK_THROWS_AS(ordered_schur(bad, [](cd) { return true; }), InvalidArgument);
}

// ----------------------------------------------------------------------------------------
TEST_CASE("lyap solves A X + X A^T + Q = 0", "[linalg][lyap]") {
    std::mt19937 rng(777);
    for (Index n : {1, 5, 30}) {
        const MatrixXd A = random_stable(n, rng);
        const MatrixXd B = randn(n, 2, rng);
        const MatrixXd Q = B * B.transpose();
        const MatrixXd X = lyap(A, Q);
        // Bartels–Stewart is backward stable: the residual is O(n eps (2||A|| ||X|| + ||Q||));
        // the factor 100 covers the constants of the Schur form and the triangular solves.
        const double scale = 2.0 * A.norm() * X.norm() + Q.norm();
        CHECK((A * X + X * A.transpose() + Q).norm() <= 100.0 * static_cast<double>(n) * kEps * scale);
        CHECK(sym_err(X) == 0.0);  // symmetrized because Q is symmetric
        // Controllability Gramian of a stable system is PSD (tolerance: rounding level).
        CHECK(dense::SelfAdjointEigenSolver<MatrixXd>(X).eigenvalues().minCoeff() >= -1e3 * kEps * X.norm());
        // Non-symmetric right-hand side.
        const MatrixXd F = randn(n, n, rng);
        const MatrixXd Y = lyap(A, F);
        const double sc2 = 2.0 * A.norm() * Y.norm() + F.norm();
        CHECK((A * Y + Y * A.transpose() + F).norm() <= 100.0 * static_cast<double>(n) * kEps * sc2);
    }
    {
        // LyapunovSolver reuses one Schur form for several right-hand sides: same answers.
        const MatrixXd A = random_stable(12, rng);
        const MatrixXd Q1 = randn(12, 12, rng), Q2 = MatrixXd::Identity(12, 12);
        const LyapunovSolver L(A);
        CHECK(L.size() == 12);
        CHECK(L.solve(Q1) == lyap(A, Q1));  // identical arithmetic, bit for bit
        CHECK(L.solve(Q2) == lyap(A, Q2));
        CHECK_THROWS_AS(L.solve(MatrixXd::Identity(3, 3)), InvalidArgument);
    }
    // Scalar: a x + x a + q = 0 -> x = -q / (2a).
    CHECK_THAT(lyap(MatrixXd::Constant(1, 1, -2.0), MatrixXd::Constant(1, 1, 3.0)),
               IsNear(MatrixXd::Constant(1, 1, 0.75), 4 * kEps));  // a couple of roundings
    // Singular operator: eigenvalues +-i sum to 0.
    MatrixXd Ar(2, 2);
    Ar << 0.0, 1.0, -1.0, 0.0;
    CHECK_THROWS_AS(lyap(Ar, MatrixXd::Identity(2, 2)), NumericalFailure);
    CHECK_THROWS_AS(lyap(MatrixXd::Zero(1, 1), MatrixXd::Identity(1, 1)), NumericalFailure);
    CHECK_THROWS_AS(lyap(MatrixXd::Identity(2, 2), MatrixXd::Identity(3, 3)), InvalidArgument);
    MatrixXd bad = -MatrixXd::Identity(2, 2);
    bad(0, 1) = kNaN;
    CHECK_THROWS_AS(lyap(bad, MatrixXd::Identity(2, 2)), InvalidArgument);
    CHECK(lyap(MatrixXd(0, 0), MatrixXd(0, 0)).size() == 0);
}

TEST_CASE("dlyap solves A X A^T - X + Q = 0", "[linalg][lyap]") {
    std::mt19937 rng(4242);
    for (Index n : {1, 6, 30}) {
        MatrixXd A = randn(n, n, rng);
        const double rho = dense::EigenSolver<MatrixXd>(A, false).eigenvalues().cwiseAbs().maxCoeff();
        A *= 0.9 / rho;  // spectral radius 0.9
        const MatrixXd B = randn(n, 2, rng);
        const MatrixXd Q = B * B.transpose();
        const MatrixXd X = dlyap(A, Q);
        // Backward stable: residual O(n eps (||A||^2 ||X|| + ||X|| + ||Q||)), constant 100 as for lyap.
        const double scale = (A.norm() * A.norm() + 1.0) * X.norm() + Q.norm();
        CHECK((A * X * A.transpose() - X + Q).norm() <= 100.0 * static_cast<double>(n) * kEps * scale);
        CHECK(sym_err(X) == 0.0);
    }
    // Scalar: a^2 x - x + q = 0 -> x = q / (1 - a^2).
    CHECK_THAT(dlyap(MatrixXd::Constant(1, 1, 0.5), MatrixXd::Constant(1, 1, 3.0)),
               IsNear(MatrixXd::Constant(1, 1, 4.0), 8 * kEps));  // a few roundings
    CHECK_THROWS_AS(dlyap(MatrixXd::Identity(2, 2), MatrixXd::Identity(2, 2)), NumericalFailure);
    CHECK_THROWS_AS(dlyap(MatrixXd::Identity(2, 2), MatrixXd::Identity(2, 3)), InvalidArgument);
}

// ----------------------------------------------------------------------------------------
TEST_CASE("care: scalar analytic cases", "[linalg][care]") {
    auto m1 = [](double v) { return MatrixXd::Constant(1, 1, v); };
    {
        const CareResult r = care(m1(0.0), m1(1.0), m1(1.0));
        REQUIRE(r.ok);
        CHECK_THAT(r.X, IsNear(m1(1.0), 8 * kEps));  // a few roundings in Schur + solve
        CHECK(r.stable_count == 1);
        CHECK(r.closed_loop_abscissa < 0.0);
    }
    for (double a : {-3.0, 0.5, 2.0, 1e4}) {
        const double g = 2.0, q = 5.0;
        const double sq = std::sqrt(a * a + g * q);
        const double x = a > 0.0 ? (a + sq) / g : q / (-a + sq);  // (a + sq)/g without cancellation
        const CareResult r = care(m1(a), m1(g), m1(q));
        REQUIRE(r.ok);
        // Relative condition of x is O(1) for these values; 1e-13 allows the Schur form's
        // O(eps |H|) error with |H| up to 1e4.
        CHECK_THAT(r.X, IsNear(m1(x), 1e-13));
        CHECK(r.closed_loop_abscissa == Approx(-std::sqrt(a * a + g * q)).epsilon(1e-12));
    }
}

TEST_CASE("care: random MIMO system, residual at rounding level, cross-check with sign function",
          "[linalg][care]") {
    std::mt19937 rng(20240607);
    const Index n = 30;
    const MatrixXd A = random_stable(n, rng);
    const MatrixXd B = randn(n, 2, rng);
    const MatrixXd C = randn(2, n, rng);
    const MatrixXd G = B * B.transpose();
    const MatrixXd Q = C.transpose() * C;
    const CareResult r = care(A, G, Q);
    REQUIRE(r.ok);
    INFO("rel_residual = " << r.rel_residual << ", rcond = " << r.rcond_u11);
    // A backward-stable Schur method plus Newton refinement gives a relative residual of a
    // small multiple of n*eps; 10*n*eps leaves room for the constants.
    CHECK(r.rel_residual <= 10.0 * static_cast<double>(n) * kEps);
    CHECK(r.stable_count == n);
    CHECK(r.closed_loop_abscissa < 0.0);
    CHECK(sym_err(r.X) == 0.0);
    CHECK(r.symmetry_error < 1e-8);  // U11^H U21 is Hermitian up to rounding times cond(U11)
    CHECK(r.min_abs_real_eig > 0.0);
    // X >= 0 since G, Q >= 0 (to rounding relative to ||X||).
    CHECK(dense::SelfAdjointEigenSolver<MatrixXd>(r.X).eigenvalues().minCoeff() >= -1e-12 * r.X.norm());

    // Independent method: matrix sign function. Its accuracy is limited by the conditioning
    // of the Newton iteration (~cond(H) eps), so 1e-8 relative is a generous but meaningful bound.
    const MatrixXd Xs = care_by_sign(A, G, Q);
    CHECK((r.X - Xs).norm() <= 1e-8 * r.X.norm());

    // Without balancing and without refinement the answer is the same to the same level.
    CareOptions o;
    o.balance = false;
    o.newton_steps = 0;
    const CareResult r0 = care(A, G, Q, o);
    REQUIRE(r0.ok);
    CHECK(r0.newton_iterations == 0);
    CHECK((r0.X - r.X).norm() <= 1e-8 * r.X.norm());  // same conditioning argument
    CHECK(r0.rel_residual <= 1e3 * static_cast<double>(n) * kEps);  // unrefined Schur: larger constants
}

TEST_CASE("care: badly scaled plant (poles 1e-1 .. 1.2e7 rad/s, zeta = 0.0035 resonance)", "[linalg][care]") {
    // Decoupled diagonal case with an exact answer per entry: x_i = q_i / (-a_i + sqrt(a_i^2 + g_i q_i)).
    {
        const VectorXd a = (VectorXd(6) << -0.1, -1.0, -1e2, -1e4, -1e6, -1.2e7).finished();
        const VectorXd g = (VectorXd(6) << 1.0, 1e-2, 1e3, 1e-6, 1e8, 1.0).finished();
        const VectorXd q = (VectorXd(6) << 1.0, 1e4, 1e-3, 1e6, 1.0, 1e10).finished();
        const CareResult r = care(a.asDiagonal().toDenseMatrix(), g.asDiagonal().toDenseMatrix(),
                                  q.asDiagonal().toDenseMatrix());
        REQUIRE(r.ok);
        for (Index i = 0; i < a.size(); ++i) {
            const double x = q(i) / (-a(i) + std::sqrt(a(i) * a(i) + g(i) * q(i)));
            INFO("i = " << i << " x = " << r.X(i, i) << " exact = " << x);
            // Each decoupled entry is well conditioned; with balancing every entry is accurate
            // relative to itself despite the 1e17 spread: 1e-12 relative (a few thousand ulps).
            CHECK(std::abs(r.X(i, i) - x) <= 1e-12 * x);
        }
    }
    // Coupled plant: fast actuator pole 1.2e7, slow 0.1, resonance 510 rad/s with zeta 0.0035,
    // written in badly scaled physical coordinates (T = diag(...)), X' = T^T X T exactly.
    const double w = 510.0, z = 0.0035;
    MatrixXd A0 = MatrixXd::Zero(5, 5);
    A0(0, 0) = -1.2e7;
    A0(1, 1) = -0.1;
    A0.block(2, 2, 2, 2) << 0.0, 1.0, -w * w, -2.0 * z * w;
    A0(4, 4) = -30.0;
    A0(1, 0) = 1.0;  // couplings so the problem does not decouple
    A0(3, 0) = 1.0;
    A0(4, 2) = 1.0;
    MatrixXd B0(5, 2);
    B0 << 1.2e7, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0;
    MatrixXd C0(2, 5);
    C0 << 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0;
    const MatrixXd G0 = B0 * B0.transpose();
    const MatrixXd Q0 = C0.transpose() * C0;
    const CareResult r0 = care(A0, G0, Q0);
    REQUIRE(r0.ok);
    INFO("rel_residual = " << r0.rel_residual);
    // Relative residual at rounding level despite ||H|| ~ 1e14 (20*n*eps).
    CHECK(r0.rel_residual <= 100.0 * kEps);
    CHECK(r0.closed_loop_abscissa < 0.0);

    const VectorXd t = (VectorXd(5) << 3e-4, 7e2, 1.3e-3, 0.9, 5e3).finished();
    const MatrixXd T = t.asDiagonal();
    const MatrixXd Ti = t.cwiseInverse().asDiagonal();
    const MatrixXd A1 = Ti * A0 * T, G1 = Ti * G0 * Ti, Q1 = T * Q0 * T;
    const CareResult r1 = care(A1, G1, Q1);
    REQUIRE(r1.ok);
    const MatrixXd Xexp = T * r0.X * T;
    // Compare entrywise on the natural scale of a PSD matrix, sqrt(X_ii X_jj): the scaled
    // problem must be solved as accurately as the unscaled one. Observed ~2e-16 with balancing
    // and Newton refinement, ~3e-9 without balancing; 1e-12 leaves four orders of margin for
    // cond(CARE)*eps (resonance with zeta = 0.0035) while still detecting lost balancing.
    for (Index i = 0; i < 5; ++i)
        for (Index j = 0; j < 5; ++j) {
            const double sc = std::sqrt(std::abs(Xexp(i, i) * Xexp(j, j)));
            INFO("i=" << i << " j=" << j);
            CHECK(std::abs(r1.X(i, j) - Xexp(i, j)) <= 1e-12 * sc);
        }
    CHECK(r1.rel_residual <= 100.0 * kEps);  // as above
}

TEST_CASE("care: failures are reported, not returned as garbage", "[linalg][care]") {
    SECTION("eigenvalues on the imaginary axis") {
        MatrixXd A(2, 2);
        A << 0.0, 1.0, -1.0, 0.0;
        const CareResult r = care(A, MatrixXd::Zero(2, 2), MatrixXd::Zero(2, 2));
        CHECK_FALSE(r.ok);
        CHECK_THAT(r.failure, Catch::Contains("imaginary axis"));
        CHECK(r.min_abs_real_eig < 1e-10);  // exactly-imaginary eigenvalues, rounding only
    }
    SECTION("not stabilizable: unstable mode not reached by G") {
        MatrixXd A(2, 2);
        A << 1.0, 0.0, 0.0, -1.0;
        MatrixXd G = MatrixXd::Zero(2, 2);
        G(1, 1) = 1.0;
        const CareResult r = care(A, G, MatrixXd::Identity(2, 2));
        CHECK_FALSE(r.ok);
        CHECK_THAT(r.failure, Catch::Contains("U11 singular"));
        // the PBH test names the unreached eigenvalue
        CHECK_THAT(r.failure, Catch::Contains("not stabilizable") && Catch::Contains("eigenvalue 1 "));
    }
    SECTION("malformed input throws InvalidArgument") {
        const MatrixXd I2 = MatrixXd::Identity(2, 2);
        MatrixXd nanA = I2;
        nanA(1, 0) = kNaN;
        CHECK_THROWS_AS(care(nanA, I2, I2), InvalidArgument);
        CHECK_THROWS_AS(care(I2, nanA, I2), InvalidArgument);  // also not symmetric, NaN first
        MatrixXd nanQ = I2;
        nanQ(0, 0) = kNaN;
        CHECK_THROWS_AS(care(I2, I2, nanQ), InvalidArgument);
        CHECK_THROWS_AS(care(I2, MatrixXd::Identity(3, 3), I2), InvalidArgument);
        CHECK_THROWS_AS(care(MatrixXd::Identity(2, 3), I2, I2), InvalidArgument);
        CHECK_THROWS_AS(care(I2, I2, MatrixXd::Identity(2, 3)), InvalidArgument);
        MatrixXd asym = I2;
        asym(0, 1) = 0.5;
        CHECK_THROWS_WITH(care(I2, I2, asym), Catch::Contains("Q must be symmetric"));
        CareOptions o;
        o.newton_steps = -1;
        CHECK_THROWS_AS(care(I2, I2, I2, o), InvalidArgument);
    }
    SECTION("empty problem") {
        const CareResult r = care(MatrixXd(0, 0), MatrixXd(0, 0), MatrixXd(0, 0));
        CHECK(r.ok);
        CHECK(r.X.size() == 0);
    }
}
