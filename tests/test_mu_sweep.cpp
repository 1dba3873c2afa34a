// μ sweeps where the peak is a spike narrower than the grid (real parameters), and the guards
// of the upper bound: a certificate that does not verify by the independent σ̄ test is
// refused, and lower ≤ upper at every frequency. The truth is brute force on the state space
// (closed-loop eigenvalues with the loop w = Δ z closed), not the μ code.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <fstream>
#include <random>
#include <string>

#include "analysis/freqresp.hpp"
#include "robust/mu.hpp"
#include "robust/uncertainty.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using cd = std::complex<double>;

namespace {

StateSpace read_ss(const std::string& path) {
    std::ifstream f(path);
    REQUIRE(f.good());
    long n = 0, m = 0, p = 0;
    f >> n >> m >> p;
    MatrixXd A(n, n), B(n, m), C(p, n), D(p, m);
    for (MatrixXd* X : {&A, &B, &C, &D})
        for (Index i = 0; i < X->rows(); ++i)
            for (Index j = 0; j < X->cols(); ++j) f >> (*X)(i, j);
    REQUIRE(!f.fail());
    return StateSpace(A, B, C, D);
}

const BlockStructure kFig9{{{BlockType::RealScalar, 2}, {BlockType::RealScalar, 1}}};

/// diag(δ1 I_2, δ2) for the Fig. 9 structure
MatrixXd fig9_delta(double d1, double d2) {
    MatrixXd D = MatrixXd::Zero(3, 3);
    D(0, 0) = D(1, 1) = d1;
    D(2, 2) = d2;
    return D;
}

/// Largest real part of the closed-loop eigenvalues at Δ, and the |Im| of that eigenvalue.
double abscissa(const StateSpace& M, const MatrixXd& Delta, double* w_im = nullptr) {
    const Eigen::EigenSolver<MatrixXd> es(closed_loop_a(M, Delta));
    Index k = 0;
    for (Index i = 1; i < es.eigenvalues().size(); ++i)
        if (es.eigenvalues()(i).real() > es.eigenvalues()(k).real()) k = i;
    if (w_im) *w_im = std::abs(es.eigenvalues()(k).imag());
    return es.eigenvalues()(k).real();
}

/// Brute force along the ray δ = k (-1, -1) (the worst vertex of this design): the first k
/// with an eigenvalue on the imaginary axis, bisected to machine precision, and its frequency.
/// 1/k is a lower bound on sup_ω μ (a destabilizing Δ of norm k).
double ray_crossing(const StateSpace& M, double& w_cross) {
    double a = 0.5, b = 2.0;
    REQUIRE(abscissa(M, fig9_delta(-a, -a)) < 0.0);
    REQUIRE(abscissa(M, fig9_delta(-b, -b)) > 0.0);
    for (int i = 0; i < 200; ++i) {
        const double c = 0.5 * (a + b);
        if (!(c > a && c < b)) break;
        (abscissa(M, fig9_delta(-c, -c)) < 0.0 ? a : b) = c;
    }
    abscissa(M, fig9_delta(-b, -b), &w_cross);
    return b;
}

const StateSpace& reconstructed_M() {
    static const StateSpace M = read_ss(test::kSrc + "/tests/data/mu/reconstructed_M.txt");
    return M;
}

}  // namespace

TEST_CASE("mu bounds at the crossing frequency of the reconstructed design bracket the brute-force point",
          "[mu][mu_sweep]") {
    const StateSpace& M = reconstructed_M();
    double ws = 0.0;
    const double k = ray_crossing(M, ws);
    // k bisected to machine precision; the crossing is near 433.68 rad/s, 1/k near 0.9403
    CHECK(ws == Approx(433.68).epsilon(1e-4));
    const MatrixXcd Mw = FrequencyResponse(M).at(ws);
    // the brute-force Δ is destabilizing at ws: I − M Δ singular to the eigenvalue rounding of A(Δ)
    const MatrixXcd IMD = MatrixXcd::Identity(3, 3) - Mw * fig9_delta(-k, -k).cast<cd>();
    CHECK(Eigen::JacobiSVD<MatrixXcd>(IMD).singularValues()(2) < 1e-8);
    const MuBounds b = mu_bounds(Mw, kFig9);
    // μ(M(jws)) ≥ 1/k: the upper bound may not be below it (1e-8: the residual above, relative)
    CHECK(b.upper.bound >= (1.0 / k) * (1.0 - 1e-8));
    CHECK(b.upper_complex.bound >= b.upper.bound * (1.0 - 1e-10));
    CHECK(b.lower.bound <= b.upper.bound * (1.0 + 1e-10));
    CHECK(mu_upper_certificate_check(Mw, kFig9, b.upper.D, b.upper.G, b.upper.bound) <= 1.0);
}

TEST_CASE("mu sweep finds the highest spike although a lower spike has the largest grid value",
          "[mu][mu_sweep]") {
    const StateSpace& M = reconstructed_M();
    double ws = 0.0;
    const double ik = 1.0 / ray_crossing(M, ws);
    // the grid points of the reconstructed sweep around the two spikes (433.68 and 522.31 rad/s)
    const std::vector<double> w{432.38322147651007, 435.12416107382552, 437.86510067114097,
                                520.09287834453657, 522.83381794185201, 525.57475753916746};
    const MuSweep sw = mu_sweep(M, kFig9, w);
    // the scenario (the sweep's own values): μ is ~0.06 at the grid points beside the spike
    // at 433.68 rad/s (0.94) and the largest grid value, ~0.065 at 522.83 rad/s, is beside the
    // lower spike (0.63); refining only the largest grid value returned 0.630
    // the sweep's peak upper bound is not below the brute-force point; 1e-6: k bisected to
    // machine precision, eigenvalue sign decisions ~1e-9 relative (as the ledger's brackets)
    CHECK(sw.peak_upper >= ik * (1.0 - 1e-6));
    CHECK(sw.w_peak_upper == Approx(ws).epsilon(1e-4));
    for (const MuBounds& b : sw.bounds) CHECK(b.lower.bound <= b.upper.bound * (1.0 + 1e-8));
}

TEST_CASE("mu_upper_certificate_check verifies returned certificates and rejects a bound below them", "[mu][mu_sweep]") {
    std::mt19937 rng(16);
    std::normal_distribution<double> N(0.0, 1.0);
    const std::vector<BlockStructure> structures{
        kFig9,
        {{{BlockType::RealScalar, 1}, {BlockType::ComplexScalar, 1}, {BlockType::ComplexFull, 2}}},
        {{{BlockType::ComplexScalar, 2}, {BlockType::ComplexFull, 1}}},
    };
    for (const BlockStructure& s : structures)
        for (int t = 0; t < 5; ++t) {
            const Index n = s.dim();
            MatrixXcd M(n, n);
            for (Index i = 0; i < n; ++i)
                for (Index j = 0; j < n; ++j) M(i, j) = cd(N(rng), N(rng));
            // badly scaled as well: μ(S M S⁻¹) = μ(M) for S commuting with Δ
            VectorXd sc(n);
            for (Index i = 0; i < n; ++i) sc(i) = std::pow(10.0, 4.0 * (i % 2 ? 1.0 : -1.0));
            const auto off = [&] {
                std::vector<Index> o;
                Index a = 0;
                for (const Block& bl : s.blocks) { o.push_back(a); a += bl.size; }
                return o;
            }();
            for (std::size_t bi = 0; bi < s.blocks.size(); ++bi)
                for (Index a = 0; a < s.blocks[bi].size; ++a) sc(off[bi] + a) = sc(off[bi]);  // commutes with Δ
            const MatrixXcd Ms = sc.cast<cd>().asDiagonal() * M * sc.cwiseInverse().cast<cd>().asDiagonal();
            for (const MatrixXcd* X : {static_cast<const MatrixXcd*>(&M), &Ms}) {
                const MuUpperBound u = mu_upper_mixed(*X, s);
                INFO("structure of size " << n << ", case " << t << (X == &M ? "" : ", scaled"));
                if (u.bound == 0.0) {
                    // real μ of a complex matrix can be 0 (Fig. 9 structure): verified at 1e-12 σ̄ as the guard does
                    CHECK(s.has_real());
                    const double sm = Eigen::JacobiSVD<MatrixXcd>(*X).singularValues()(0);
                    CHECK(mu_upper_certificate_check(*X, s, u.D, u.G, 1e-12 * sm) <= 1.0);
                    continue;
                }
                CHECK(mu_upper_certificate_check(*X, s, u.D, u.G, u.bound) <= 1.0);
                // the bound is the evaluation of this very (D, G): 2 % below it the same certificate fails
                CHECK(mu_upper_certificate_check(*X, s, u.D, u.G, 0.98 * u.bound) > 1.0);
            }
        }
    CHECK_THROWS_AS(mu_upper_certificate_check(MatrixXcd::Identity(3, 3), kFig9, MatrixXcd::Identity(3, 3),
                                               MatrixXcd::Zero(3, 3), 0.0),
                    InvalidArgument);
}
