// Tests of the LTI core: transfer functions, zpk, realization of stiff weights,
// interconnections, minimal realization, Gramians and Hankel singular values.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <limits>

#include "linalg/dense.hpp"
#include "lti/gramians.hpp"
#include "lti/interconnect.hpp"
#include "lti/transfer_function.hpp"
#include "matchers.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using dobshape::test::IsNear;
using cd = std::complex<double>;
using dobshape::test::kEps;

namespace {
// Dense evaluation C (sI - A)^-1 B + D, independent of the library's frequency response.
MatrixXcd eval_dense(const StateSpace& g, cd s) {
    const MatrixXcd M = s * MatrixXcd::Identity(g.nx(), g.nx()) - g.A.cast<cd>();
    return g.C.cast<cd>() * dense::FullPivLU<MatrixXcd>(M).solve(g.B.cast<cd>()) + g.D.cast<cd>();
}
}  // namespace

TEST_CASE("transfer function validation names what is wrong", "[lti]") {
    CHECK_THROWS_WITH(TransferFunction({}, {1.0}), Catch::Contains("numerator is empty"));
    CHECK_THROWS_WITH(TransferFunction({1.0}, {}), Catch::Contains("denominator is empty"));
    CHECK_THROWS_WITH(TransferFunction({std::nan("")}, {1.0, 1.0}), Catch::Contains("non-finite"));
    CHECK_THROWS_WITH(TransferFunction({1.0}, {0.0, 1.0}), Catch::Contains("leading coefficient"));
    CHECK_THROWS_WITH(TransferFunction({1.0, 0.0, 0.0}, {1.0, 1.0}), Catch::Contains("improper"));
    CHECK_NOTHROW(TransferFunction({0.0, 0.0, 2.0}, {1.0, 1.0}));  // leading zeros stripped
    CHECK_THROWS_AS(Zpk({cd(1, 1)}, {cd(-1, 0), cd(-2, 0)}, 1.0), InvalidArgument);  // unpaired complex zero
    CHECK_THROWS_AS(Zpk({-1.0, -2.0}, {-1.0}, 1.0), InvalidArgument);               // improper
}

TEST_CASE("roots of a stiff polynomial are accurate", "[lti]") {
    // Denominator of W_x1 (Eq. 13): roots spread from ~0.1 to ~1.2e7.
    const Poly d{1.0, 1.2e7, 2.1e11, 4.5e14, 4.5e13};
    const auto r = roots(d);
    REQUIRE(r.size() == 4);
    for (const auto& x : r) {
        // Each root satisfies p(x) ~ 0 relative to the sum of the terms' magnitudes
        // (a backward-stable residual: a small multiple of eps).
        cd v = 0.0;
        double mag = 0.0;
        for (std::size_t i = 0; i < d.size(); ++i) {
            v = v * x + d[i];
            mag = mag * std::abs(x) + std::abs(d[i]);
        }
        CHECK(std::abs(v) <= 64 * kEps * mag);
    }
    // product of the roots = constant term (Vieta), to a few eps of relative error
    cd prod = 1.0;
    for (const auto& x : r) prod *= -x;
    CHECK(std::abs(prod.real() - 4.5e13) <= 1e-12 * 4.5e13);
}

TEST_CASE("to_ss of the stiff weight W_x1 matches the polynomial ratio", "[lti]") {
    const TransferFunction w({1.3e4, 1.7e11, 6.2e12, 4.5e16}, {1.0, 1.2e7, 2.1e11, 4.5e14, 4.5e13});
    const StateSpace g = to_ss(w);
    REQUIRE(g.nx() == 4);
    REQUIRE(g.is_stable());
    for (double e = -3; e <= 9; e += 0.25) {
        const cd s(0.0, std::pow(10.0, e));
        const cd ref = w(s);
        const cd got = eval_dense(g, s)(0, 0);
        // The realization error is a modest multiple of eps times the conditioning of the
        // polynomial evaluation; 1e-9 relative leaves two orders of margin on this weight.
        CHECK(std::abs(got - ref) <= 1e-9 * std::abs(ref));
    }
}

TEST_CASE("to_ss handles real, complex, biproper and static cases", "[lti]") {
    const TransferFunction w1({4.5e5, 1.6e7, 1.1e11}, {1.8e6, 1.4e9, 4.6e11});  // W_DOB1, complex zeros/poles
    const TransferFunction w2({2.0, 3.0}, {1.0, 5.0, 6.0});                      // real poles, real zero
    const TransferFunction w3({3.0}, {1.0});                                     // static gain
    const TransferFunction w4({1.0, 0.0}, {1.0, 2.0, 1.0, 0.5});                // zero at the origin
    for (const auto& w : {w1, w2, w3, w4}) {
        const StateSpace g = to_ss(w);
        CHECK(static_cast<std::size_t>(g.nx()) == w.order());
        for (double e = -2; e <= 7; e += 0.5) {
            const cd s(0.0, std::pow(10.0, e));
            // well-conditioned sections: 1e-11 relative
            CHECK(std::abs(eval_dense(g, s)(0, 0) - w(s)) <= 1e-11 * std::abs(w(s)) + 1e-300);
        }
    }
}

TEST_CASE("interconnections match the algebra of their transfer functions", "[lti]") {
    const TransferFunction a({1.0, 2.0}, {1.0, 3.0, 5.0}), b({2.0}, {1.0, 7.0});
    const StateSpace A = to_ss(a), B = to_ss(b);
    const cd s(0.3, 2.0);
    const cd ta = a(s), tb = b(s);
    // The loops below are small and well conditioned: 1e-12 relative.
    auto near = [](cd x, cd y) { return std::abs(x - y) <= 1e-12 * std::max(1.0, std::abs(y)); };
    CHECK(near(eval_dense(series(A, B), s)(0, 0), ta * tb));
    CHECK(near(eval_dense(parallel(A, B), s)(0, 0), ta + tb));
    CHECK(near(eval_dense(negate(A), s)(0, 0), -ta));
    CHECK(near(eval_dense(feedback(A, B, FeedbackSign::Negative), s)(0, 0), ta / (1.0 + ta * tb)));
    CHECK(near(eval_dense(feedback(A, B, FeedbackSign::Positive), s)(0, 0), ta / (1.0 - ta * tb)));
    const MatrixXcd ap = eval_dense(append(A, B), s);
    CHECK(near(ap(0, 0), ta));
    CHECK(near(ap(1, 1), tb));
    CHECK(std::abs(ap(0, 1)) == 0.0);
    const MatrixXcd vs = eval_dense(vstack(A, B), s), hs = eval_dense(hstack(A, B), s);
    CHECK(near(vs(1, 0), tb));
    CHECK(near(hs(0, 1), tb));
    // biproper inverse
    const StateSpace C = to_ss(TransferFunction({2.0, 1.0}, {1.0, 4.0}));
    CHECK(near(eval_dense(inverse(C), s)(0, 0), cd(1.0) / eval_dense(C, s)(0, 0)));
    CHECK_THROWS_AS(inverse(A), NumericalFailure);  // strictly proper: no proper inverse
    CHECK_THROWS_AS(series(A, append(A, B)), InvalidArgument);
    CHECK_THROWS_AS(series(A, StateSpace::gain(MatrixXd::Ones(1, 1), 0.1)), InvalidArgument);
}

TEST_CASE("feedback with a direct term keeps the algebraic loop right", "[lti]") {
    const StateSpace A = to_ss(TransferFunction({2.0, 1.0}, {1.0, 4.0}));  // biproper
    const StateSpace K = StateSpace::gain(MatrixXd::Constant(1, 1, 0.25));
    const cd s(0.0, 3.0);
    const cd ta = eval_dense(A, s)(0, 0);
    CHECK(std::abs(eval_dense(feedback(A, K, FeedbackSign::Positive), s)(0, 0) - ta / (1.0 - 0.25 * ta)) <=
          1e-12 * std::abs(ta));
    // I - D1 D2 = 1 - 2 * 0.5 = 0: ill-posed
    CHECK_THROWS_AS(feedback(A, StateSpace::gain(MatrixXd::Constant(1, 1, 0.5)), FeedbackSign::Positive),
                    NumericalFailure);
}

TEST_CASE("minreal removes exact uncontrollable and unobservable parts", "[lti]") {
    const StateSpace A = to_ss(TransferFunction({1.0}, {1.0, 1.0}));
    // parallel connection of a system with itself has order 2 but degree 1
    const StateSpace P = parallel(A, A);
    const MinrealResult m = minreal(P);
    CHECK(m.sys.nx() == 1);
    CHECK(m.removed_uncontrollable + m.removed_unobservable == 1);
    const cd s(0.0, 1.7);
    CHECK(std::abs(eval_dense(m.sys, s)(0, 0) - 2.0 / (s + 1.0)) <= 1e-13);
    // a pole-zero cancellation (s+2)/((s+2)(s+3)) realized by series: order 2 -> 1
    const StateSpace S = series(to_ss(TransferFunction({1.0, 2.0}, {1.0, 3.0})), to_ss(TransferFunction({1.0}, {1.0, 2.0})));
    CHECK(minreal(S).sys.nx() == 1);
    // a minimal system is left alone
    CHECK(minreal(to_ss(TransferFunction({1.0, 2.0}, {1.0, 3.0, 5.0}))).sys.nx() == 2);
}

TEST_CASE("balance is an exact power-of-two similarity", "[lti]") {
    const StateSpace g = to_ss(TransferFunction({1.3e4, 1.7e11, 6.2e12, 4.5e16}, {1.0, 1.2e7, 2.1e11, 4.5e14, 4.5e13}));
    const StateSpace b = balance(g);
    const cd s(0.0, 100.0);
    CHECK(std::abs(eval_dense(b, s)(0, 0) - eval_dense(g, s)(0, 0)) <= 1e-12 * std::abs(eval_dense(g, s)(0, 0)));
    CHECK_THROWS_AS(StateSpace(MatrixXd::Ones(2, 2), MatrixXd::Ones(3, 1), MatrixXd::Ones(1, 2), MatrixXd::Ones(1, 1)),
                    InvalidArgument);
}

TEST_CASE("gramians and Hankel singular values", "[lti][gramians]") {
    // 1/(s+1): P = Q = 1/2, sigma = 1/2.
    const StateSpace g1(MatrixXd::Constant(1, 1, -1.0), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1),
                        MatrixXd::Zero(1, 1));
    const Gramians gr = gramians(g1);
    CHECK_THAT(gr.P, IsNear(MatrixXd::Constant(1, 1, 0.5), 4 * kEps));  // a couple of roundings
    CHECK_THAT(gr.Q, IsNear(MatrixXd::Constant(1, 1, 0.5), 4 * kEps));
    const VectorXd h1 = hankel_singular_values(g1);
    REQUIRE(h1.size() == 1);
    CHECK(h1(0) == Approx(0.5).epsilon(1e-14));  // sqrt and eigen-decompositions: few ulps

    // 1/((s+1)(s+2)) in a realization with a non-minimal (uncontrollable) third state:
    // sigma = sqrt(eig(P Q)) of the minimal part, plus an exact 0 (semidefinite Gramian).
    MatrixXd A(3, 3);
    A << -1.0, 1.0, 0.0, 0.0, -2.0, 0.0, 0.0, 0.0, -3.0;
    MatrixXd B(3, 1);
    B << 0.0, 1.0, 0.0;
    MatrixXd C(1, 3);
    C << 1.0, 0.0, 1.0;
    const StateSpace g2(A, B, C, MatrixXd::Zero(1, 1));
    const VectorXd h2 = hankel_singular_values(g2);
    const Gramians gg = gramians(g2);
    dense::EigenSolver<MatrixXd> es(gg.P * gg.Q, false);
    VectorXd ref = es.eigenvalues().real().cwiseMax(0.0).cwiseSqrt();
    std::sort(ref.data(), ref.data() + ref.size(), [](double a, double b) { return a > b; });
    REQUIRE(h2.size() == 3);
    // Well-conditioned 3x3 problem: agreement to 1e-12 relative to sigma_1 (sqrt of a
    // rounding-level eigenvalue of P Q is ~1e-8, hence the absolute tolerance for sigma_3).
    CHECK(std::abs(h2(0) - ref(0)) <= 1e-12 * ref(0));
    CHECK(std::abs(h2(1) - ref(1)) <= 1e-12 * ref(0));
    CHECK(h2(2) <= 1e-7 * ref(0));
    CHECK(h2(0) >= h2(1));
    CHECK(h2(1) >= h2(2));
    CHECK(h2.allFinite());

    // Unstable or discrete models are refused.
    const StateSpace un(MatrixXd::Constant(1, 1, 1.0), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1),
                        MatrixXd::Zero(1, 1));
    CHECK_THROWS_AS(gramians(un), NumericalFailure);
    const StateSpace dis(MatrixXd::Constant(1, 1, 0.5), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1),
                         MatrixXd::Zero(1, 1), 0.1);
    CHECK_THROWS_AS(hankel_singular_values(dis), NumericalFailure);
}
