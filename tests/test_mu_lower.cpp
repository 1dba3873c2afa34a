// The μ lower bound on mixed real/complex structures of size-1 scalars against references
// written here, outside the μ code: a brute force on det(I − MΔ) evaluated by LU (not the
// library's principal minors), random sampling then pattern search; closed forms (one complex
// scalar, rank one, diagonal M); badly scaled versions D M D⁻¹; and every certificate checked
// by an SVD of I − MΔ.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <string>
#include <vector>

#include "mu_helpers.hpp"
#include "robust/mu.hpp"

using namespace dobshape;
using cd = std::complex<double>;

namespace {

using test::BestPoints;
using test::pattern_search_min;
using test::random_complex;
using test::scalars;

/// A lower certificate: Δ diagonal in the structure (real entries where the block is real),
/// σ̄(Δ) = 1/bound, I − MΔ singular to 1e-9 relative to ‖M‖‖Δ‖ (the library's own acceptance
/// threshold; an exact certificate is at ~1e-15).
void check_certificate(const MatrixXcd& M, const BlockStructure& s, const MuLowerBound& lb) {
    if (lb.bound == 0.0) return;
    const Index n = M.rows();
    REQUIRE(lb.Delta.rows() == n);
    for (Index i = 0; i < n; ++i)
        for (Index j = 0; j < n; ++j)
            if (i != j) CHECK(lb.Delta(i, j) == cd(0.0, 0.0));
    for (Index i = 0; i < n; ++i)
        if (s.blocks[static_cast<std::size_t>(i)].type == BlockType::RealScalar) CHECK(lb.Delta(i, i).imag() == 0.0);
    const double sd = Eigen::JacobiSVD<MatrixXcd>(lb.Delta).singularValues()(0);
    CHECK(sd * lb.bound == Approx(1.0).epsilon(1e-12));
    const double smin = Eigen::JacobiSVD<MatrixXcd>(MatrixXcd::Identity(n, n) - M * lb.Delta).singularValues()(n - 1);
    const double mn = Eigen::JacobiSVD<MatrixXcd>(M).singularValues()(0);
    CHECK(smin <= 1e-9 * std::max(1.0, mn / lb.bound));
}

/// Brute force, any string of size-1 scalars with at least one complex or two real ones:
/// k = max |δ_i| over the zeros of p(δ) = det(I − M diag(δ)) (LU determinants). The last
/// complex δ is affine: δ_c = −p(δ, 0)/(p(δ, 1) − p(δ, 0)); with none, the last two real ones
/// from the real quadratic of their bilinear form (four determinants). The other variables:
/// random samples (x = tan of a uniform angle, times 1/σ̄(M); complex with a uniform phase),
/// then a shrinking pattern search on the best eight. μ ≥ 1/min k (a zero was found).
double brute(const MatrixXcd& M, const std::string& code, int samples, std::mt19937& rng) {
    const Index n = M.rows();
    Index ic = -1;
    for (Index i = 0; i < n; ++i)
        if (code[static_cast<std::size_t>(i)] == 'c') ic = i;
    std::vector<Index> fr;  // free variables (a complex one counts twice: re, im)
    std::vector<bool> fim;
    Index y = -1, z = -1;
    for (Index i = 0; i < n; ++i) {
        if (i == ic) continue;
        fr.push_back(i);
        fim.push_back(false);
        if (code[static_cast<std::size_t>(i)] == 'c') {
            fr.push_back(i);
            fim.push_back(true);
        }
    }
    if (ic < 0) {
        z = fr.back();
        fr.pop_back();
        fim.pop_back();
        y = fr.back();
        fr.pop_back();
        fim.pop_back();
    }
    auto det = [&](const VectorXcd& d) { return (MatrixXcd::Identity(n, n) - M * d.asDiagonal()).determinant(); };
    auto k_of = [&](const std::vector<double>& x) {
        VectorXcd d = VectorXcd::Zero(n);
        for (std::size_t t = 0; t < fr.size(); ++t) d(fr[t]) += fim[t] ? cd(0.0, x[t]) : cd(x[t], 0.0);
        double k = d.cwiseAbs().maxCoeff();
        if (ic >= 0) {
            d(ic) = 0.0;
            const cd p0 = det(d);
            d(ic) = 1.0;
            const cd p1 = det(d) - p0;
            if (std::abs(p1) == 0.0) return 1e300;
            return std::max(k, std::abs(p0 / p1));
        }
        auto at = [&](double a, double b) {
            d(y) = a;
            d(z) = b;
            return det(d);
        };
        const cd a = at(0, 0), b = at(1, 0) - a, c = at(0, 1) - a, e = at(1, 1) - a - b - c;
        const double q0 = (a * std::conj(c)).imag(), q1 = (a * std::conj(e) + b * std::conj(c)).imag(),
                     q2 = (b * std::conj(e)).imag();
        std::vector<double> ys;
        if (q2 != 0.0) {
            const double disc = q1 * q1 - 4 * q2 * q0;
            if (disc < 0) return 1e300;
            ys = {(-q1 + std::sqrt(disc)) / (2 * q2), (-q1 - std::sqrt(disc)) / (2 * q2)};
        } else if (q1 != 0.0) {
            ys = {-q0 / q1};
        }
        double kb = 1e300;
        for (double yv : ys) {
            const cd den = c + e * yv;
            if (std::abs(den) == 0.0) continue;
            const double zv = (-(a + b * yv) / den).real();
            kb = std::min(kb, std::max({k, std::abs(yv), std::abs(zv)}));
        }
        return kb;
    };
    const double sc = 1.0 / Eigen::JacobiSVD<MatrixXcd>(M).singularValues()(0);
    std::uniform_real_distribution<double> U(-1.5, 1.5);
    BestPoints top;
    std::vector<double> x(fr.size());
    for (int it = 0; it < samples; ++it) {
        for (double& v : x) v = sc * std::tan(U(rng));
        top.offer(k_of(x), x);
    }
    return 1.0 / pattern_search_min(k_of, top, [&](double kb) { return std::min(kb, 1e3 * sc); });
}

}  // namespace

TEST_CASE("mixed mu lower bound: size-1 scalar structures against brute force", "[mu][mu_lower]") {
    std::mt19937 rng(2024);
    // the structures searched globally (grid of 0..3 dimensions), and rrrr (searched, heuristic)
    for (const std::string code : {"rr", "rc", "cc", "rrr", "rrc", "rcc", "crc", "rrrc", "rrrr"}) {
        const bool global = code != "rrrr";
        const BlockStructure s = scalars(code);
        for (int t = 0; t < 3; ++t) {
            const MatrixXcd M = random_complex(s.dim(), rng);
            const MuLowerBound lb = mu_lower(M, s);
            const double bf = brute(M, code, 20000, rng);
            const MuUpperBound ub = mu_upper_mixed(M, s);
            INFO(code << " trial " << t << ": brute force " << bf << ", lower " << lb.bound << ", upper " << ub.bound);
            CHECK(lb.exhaustive == global);
            check_certificate(M, s, lb);
            // a certified bound never exceeds μ ≤ upper (1e-9: the certificate's accuracy)
            CHECK(lb.bound <= ub.bound * (1.0 + 1e-9));
            // the brute force's zero is destabilizing, so bf ≤ μ; the search is global on these
            // structures and must reach it: both are refined to ~1e-9 relative by pattern
            // searches (measured differences ≤ 1e-15 on 15 seeded problems of each), so 1e-6.
            // rrrr (heuristic): measured gaps up to 4 % on 20 seeded problems, so 10 %
            const double tol = global ? 1e-6 : 0.1;
            if (bf > 1e-299) CHECK(lb.bound >= bf * (1.0 - tol));
            else CHECK(lb.bound == 0.0);  // no zero anywhere for the brute force either: μ = 0
        }
    }
}

TEST_CASE("mixed mu lower bound: closed forms (one complex scalar, diagonal M, rank one)", "[mu][mu_lower]") {
    std::mt19937 rng(99);
    // diagonal M with size-1 scalar blocks: μ = max over the blocks of |m_ii| (complex) or
    // |m_ii| where m_ii is real (real block), else 0
    {
        MatrixXcd M = MatrixXcd::Zero(3, 3);
        M(0, 0) = cd(0.0, 5.0);  // real block, imaginary entry: no real δ destabilizes
        M(1, 1) = cd(-2.0, 0.0);
        M(2, 2) = cd(1.0, 1.0);
        const MuLowerBound lb = mu_lower(M, scalars("rrc"));
        CHECK(lb.exhaustive);
        CHECK(lb.bound == Approx(2.0).epsilon(1e-12));  // the real −2 beats |1 + j| = 1.414
        check_certificate(M, scalars("rrc"), lb);
        M(0, 0) = cd(-3.0, 0.0);
        M(1, 1) = cd(0.5, 0.1);
        const MuLowerBound lc = mu_lower(M, scalars("rcc"));
        CHECK(lc.bound == Approx(3.0).epsilon(1e-12));  // the real block's real −3
        check_certificate(M, scalars("rcc"), lc);
    }
    // M = diag(6.78j, 0) with two real scalars: p(δ) = 1 − 6.78j δ1 has no real zero, μ = 0
    {
        MatrixXcd M = MatrixXcd::Zero(2, 2);
        M(0, 0) = cd(0.0, 6.78);
        const MuLowerBound lb = mu_lower(M, scalars("rr"));
        CHECK(lb.bound == 0.0);
        CHECK(lb.exhaustive);
    }
    // rank one, mixed: the closed form μ = min_x Σ_real |Re c + x Im c| + sqrt(1+x²) Σ_complex |c|
    for (const std::string code : {"rrc", "rcr", "rrrc"}) {
        const BlockStructure s = scalars(code);
        const Index n = s.dim();
        VectorXcd a = random_complex(n, rng).col(0), b = random_complex(n, rng).col(0);
        const MatrixXcd M = a * b.adjoint();
        std::vector<cd> c(static_cast<std::size_t>(n));
        for (Index i = 0; i < n; ++i) c[static_cast<std::size_t>(i)] = std::conj(b(i)) * a(i);
        auto phi = [&](double x) {
            double v = 0.0;
            for (Index i = 0; i < n; ++i)
                v += code[static_cast<std::size_t>(i)] == 'r' ? std::abs(c[static_cast<std::size_t>(i)].real() + x * c[static_cast<std::size_t>(i)].imag())
                                                             : std::sqrt(1.0 + x * x) * std::abs(c[static_cast<std::size_t>(i)]);
            return v;
        };
        double mu = 1e300;
        for (int i = 1; i < 400000; ++i) mu = std::min(mu, phi(std::tan(-M_PI / 2 + M_PI * i / 400000)));
        for (Index i = 0; i < n; ++i)
            if (code[static_cast<std::size_t>(i)] == 'r' && c[static_cast<std::size_t>(i)].imag() != 0.0)
                mu = std::min(mu, phi(-c[static_cast<std::size_t>(i)].real() / c[static_cast<std::size_t>(i)].imag()));
        const MuLowerBound lb = mu_lower(M, s);
        INFO(code << ": closed form " << mu << ", lower " << lb.bound);
        CHECK(lb.exhaustive);
        // the scan of the convex φ on 4e5 points: ~1e-9 relative at a smooth minimum
        CHECK(lb.bound == Approx(mu).epsilon(1e-8));
        check_certificate(M, s, lb);
    }
}

TEST_CASE("mixed mu lower bound: badly scaled D M D^-1 gives the same bound", "[mu][mu_lower]") {
    std::mt19937 rng(77);
    for (const std::string code : {"rc", "rrc", "rrr", "rcc", "rrrc"}) {
        const BlockStructure s = scalars(code);
        const Index n = s.dim();
        const MatrixXcd M = random_complex(n, rng);
        const MuLowerBound l0 = mu_lower(M, s);
        REQUIRE(l0.exhaustive);
        for (double c : {1e3, 1e6, 1e10}) {
            VectorXd d(n);
            for (Index i = 0; i < n; ++i) d(i) = std::pow(c, static_cast<double>(i) / static_cast<double>(n - 1));
            const MatrixXcd Ms = d.asDiagonal() * M * d.cwiseInverse().asDiagonal();
            const MuLowerBound l = mu_lower(Ms, s);
            INFO(code << ", cond(D) = " << c << ": lower " << l.bound << " vs " << l0.bound);
            // μ(D M D⁻¹) = μ(M); the search runs on the power-of-two balanced matrix, whose
            // principal minors equal M's to rounding: the same minimum to the accuracy of the
            // pattern search (1e-9 relative, measured), so 1e-7
            CHECK(l.exhaustive);
            CHECK(l.bound == Approx(l0.bound).epsilon(1e-7));
            check_certificate(Ms, s, l);
        }
    }
}

TEST_CASE("mixed mu lower bound: structures beyond the elimination grid are reported heuristic", "[mu][mu_lower]") {
    std::mt19937 rng(3);
    // rrcc: a 3-D grid (global); rrrcc: 4-D, beyond; five real scalars: the k form with a
    // 3-D grid (heuristic); a repeated real scalar with a complex one: not of size-1 scalars
    const MatrixXcd M4 = random_complex(4, rng);
    CHECK(mu_lower(M4, scalars("rrcc")).exhaustive);
    const MatrixXcd M5 = random_complex(5, rng);
    for (const std::string code : {"rrrcc", "rrrrr"}) {
        const MuLowerBound l5 = mu_lower(M5, scalars(code));
        CHECK_FALSE(l5.exhaustive);
        check_certificate(M5, scalars(code), l5);
    }
    const BlockStructure rep{{{BlockType::RealScalar, 2}, {BlockType::ComplexScalar, 1}}};
    const MatrixXcd M3 = random_complex(3, rng);
    CHECK_FALSE(mu_lower(M3, rep).exhaustive);
}
