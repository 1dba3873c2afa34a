// μ against references written outside the μ code: SLICOT AB13MD's example (tests/data/slicot),
// the rank-one closed form, brute force over the Δ box of small seeded problems, badly scaled
// versions D M D⁻¹ of each (μ is invariant), and certificates that must re-evaluate to the
// bound (no inf/NaN), including the M = 6.78j, one-real-scalar case whose μ is 0.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "mu_helpers.hpp"
#include "robust/mu.hpp"
#include "slicot_data.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using cd = std::complex<double>;

namespace {

using test::BestPoints;
using test::pattern_search_min;
using test::random_complex;
using test::rank_one_mu;
using test::scalars;

using dobshape::test::kSlicotData;

/// Every returned upper certificate, re-evaluated by the public routine, gives the bound
/// (the same evaluation of the same numbers: equal to rounding of nothing, 1e-12 for safety)
void check_upper_certificate(const MatrixXcd& M, const BlockStructure& s, const MuUpperBound& u) {
    REQUIRE(std::isfinite(u.bound));
    REQUIRE(u.D.allFinite());
    REQUIRE(u.G.allFinite());
    const double re = mu_upper_from_certificate(M, s, u.D, u.G);
    REQUIRE(std::isfinite(re));
    CHECK(re <= u.bound * (1.0 + 1e-12) + 1e-300);
    CHECK(re >= u.bound * (1.0 - 1e-12));
}

/// A lower certificate: σ̄(Δ) = 1/bound and I − MΔ singular to the accuracy of a refined
/// eigenvalue (1e-9 relative to ‖M‖‖Δ‖)
void check_lower_certificate(const MatrixXcd& M, const MuLowerBound& lb) {
    if (lb.bound == 0.0) return;
    const Index n = M.rows();
    const double sd = Eigen::JacobiSVD<MatrixXcd>(lb.Delta).singularValues()(0);
    CHECK(sd * lb.bound == Approx(1.0).epsilon(1e-10));
    const double smin = Eigen::JacobiSVD<MatrixXcd>(MatrixXcd::Identity(n, n) - M * lb.Delta).singularValues()(n - 1);
    const double mn = Eigen::JacobiSVD<MatrixXcd>(M).singularValues()(0);
    CHECK(smin <= 1e-9 * std::max(1.0, mn / lb.bound));
}

/// Brute force, scalar blocks of size 1 with the last one complex: det(I − M diag(δ)) is
/// affine in every δ_i, so with δ' the real scalars (one or two) δ_n = −P(δ')/Q(δ') and
/// k(δ') = max(|δ'|∞, |δ_n|); μ = 1 / min k. The multilinear coefficients come from
/// determinants at 0/1 corners; δ' runs over a grid in x = s tan u (|u| ≤ 1.5, |x| ≤ 14/σ̄(M)),
/// then a shrinking pattern search from the best few grid points.
double brute_last_complex(const MatrixXcd& M, Index nreal) {
    const Index n = M.rows();
    const double sc = 1.0 / Eigen::JacobiSVD<MatrixXcd>(M).singularValues()(0);
    auto det = [&](const std::vector<double>& x, double last) {
        MatrixXcd D = MatrixXcd::Zero(n, n);
        for (Index i = 0; i < nreal; ++i) D(i, i) = x[static_cast<std::size_t>(i)];
        D(n - 1, n - 1) = last;
        return (MatrixXcd::Identity(n, n) - M * D).determinant();
    };
    // p(δ', δ_n) = Σ over subsets of the multilinear coefficients
    const int nc = 1 << (nreal + 1);
    std::vector<cd> coef(static_cast<std::size_t>(nc));
    for (int m = 0; m < nc; ++m) {
        // Möbius inversion over the corners below m
        cd c = 0.0;
        for (int sub = m;; sub = (sub - 1) & m) {
            std::vector<double> x(static_cast<std::size_t>(nreal));
            for (Index i = 0; i < nreal; ++i) x[static_cast<std::size_t>(i)] = (sub >> i) & 1;
            const int pc = __builtin_popcount(static_cast<unsigned>(m ^ sub));
            c += (pc % 2 ? -1.0 : 1.0) * det(x, (sub >> nreal) & 1);
            if (sub == 0) break;
        }
        coef[static_cast<std::size_t>(m)] = c;
    }
    auto k_of = [&](const std::vector<double>& x) {
        cd P = 0.0, Q = 0.0;
        double m = 0.0;
        for (Index i = 0; i < nreal; ++i) m = std::max(m, std::abs(x[static_cast<std::size_t>(i)]));
        for (int c = 0; c < nc; ++c) {
            double w = 1.0;
            for (Index i = 0; i < nreal; ++i)
                if ((c >> i) & 1) w *= x[static_cast<std::size_t>(i)];
            ((c >> nreal) & 1 ? Q : P) += w * coef[static_cast<std::size_t>(c)];
        }
        if (std::abs(Q) == 0.0) return 1e300;
        return std::max(m, std::abs(P / Q));
    };
    const int N = nreal == 1 ? 20001 : 1501;
    auto coord = [&](int i) { return sc * std::tan(-1.5 + 3.0 * i / (N - 1)); };
    BestPoints top;  // the best grid points
    std::vector<double> x(static_cast<std::size_t>(nreal));
    const int N2 = nreal == 1 ? 1 : N;
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N2; ++j) {
            x[0] = coord(i);
            if (nreal == 2) x[1] = coord(j);
            top.offer(k_of(x), x);
        }
    return 1.0 / pattern_search_min(k_of, top, [&](double) { return sc; });
}

/// Brute force for three real scalars: for δ1 on a grid, Im δ3(δ1, δ2) = 0 with δ3 a Möbius
/// function of δ2 is a real quadratic in δ2, solved exactly; k = max |δ_i|; then δ1 refined.
double brute_rrr(const MatrixXcd& M) {
    const double sc = 1.0 / Eigen::JacobiSVD<MatrixXcd>(M).singularValues()(0);
    auto k_of = [&](double x1) {
        // det(I − M diag(x1, x2, x3)) = (a + b x2) + x3 (c + d x2)
        auto det = [&](double x2, double x3) {
            MatrixXcd D = MatrixXcd::Zero(3, 3);
            D(0, 0) = x1;
            D(1, 1) = x2;
            D(2, 2) = x3;
            return (MatrixXcd::Identity(3, 3) - M * D).determinant();
        };
        const cd a = det(0, 0), b = det(1, 0) - a, c = det(0, 1) - a, d = det(1, 1) - a - b - c;
        // x3 = −(a + b x2)/(c + d x2) real ⇔ Im((a + b x2) conj(c + d x2)) = 0
        const double q0 = (a * std::conj(c)).imag(), q1 = (a * std::conj(d) + b * std::conj(c)).imag(),
                     q2 = (b * std::conj(d)).imag();
        double kb = 1e300;
        std::vector<double> roots;
        if (std::abs(q2) > 1e-300) {
            const double disc = q1 * q1 - 4.0 * q2 * q0;
            if (disc >= 0.0) {
                roots.push_back((-q1 + std::sqrt(disc)) / (2.0 * q2));
                roots.push_back((-q1 - std::sqrt(disc)) / (2.0 * q2));
            }
        } else if (std::abs(q1) > 1e-300) {
            roots.push_back(-q0 / q1);
        }
        for (double x2 : roots) {
            const cd den = c + d * x2;
            if (std::abs(den) == 0.0) continue;
            const double x3 = (-(a + b * x2) / den).real();
            kb = std::min(kb, std::max({std::abs(x1), std::abs(x2), std::abs(x3)}));
        }
        return kb;
    };
    const int N = 200001;
    double kb = 1e300, xb = 0.0;
    for (int i = 0; i < N; ++i) {
        const double x = sc * std::tan(-1.55 + 3.1 * i / (N - 1));
        const double k = k_of(x);
        if (k < kb) { kb = k; xb = x; }
    }
    for (double h = 1e-3 * sc; h > 1e-15 * sc; h *= 0.5)
        for (double sg : {-1.0, 1.0}) {
            const double k = k_of(xb + sg * h);
            if (k < kb) { kb = k; xb += sg * h; }
        }
    return 1.0 / kb;
}

/// Brute force for complex scalars: μ = max over phases of ρ(QM) (Q = diag(1, e^{jθ2}, ...)),
/// grid then pattern search.
double brute_complex(const MatrixXcd& M) {
    const Index n = M.rows();
    auto rho = [&](const std::vector<double>& th) {
        VectorXcd q(n);
        q(0) = 1.0;
        for (Index i = 1; i < n; ++i) q(i) = std::polar(1.0, th[static_cast<std::size_t>(i - 1)]);
        return Eigen::ComplexEigenSolver<MatrixXcd>(q.asDiagonal() * M, false).eigenvalues().cwiseAbs().maxCoeff();
    };
    std::vector<double> best(static_cast<std::size_t>(n - 1), 0.0), th(best.size());
    double rb = rho(best);
    const int N = 180;
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) {
            th[0] = 2.0 * M_PI * i / N;
            th[1] = 2.0 * M_PI * j / N;
            const double r = rho(th);
            if (r > rb) { rb = r; best = th; }
        }
    for (double h = 0.05; h > 1e-12; h *= 0.5)
        for (bool moved = true; moved;) {
            moved = false;
            for (std::size_t d = 0; d < best.size(); ++d)
                for (double sg : {-1.0, 1.0}) {
                    th = best;
                    th[d] += sg * h;
                    const double r = rho(th);
                    if (r > rb) { rb = r; best = th; moved = true; }
                }
        }
    return rb;
}

}  // namespace

TEST_CASE("SLICOT AB13MD example: the mixed upper bound equals the printed value", "[mu][slicot]") {
    const auto t = test::slicot::tokens_after_heading(kSlicotData + "AB13MD.dat");
    std::size_t pos = 0;
    const int n = std::stoi(t[pos++]), m = std::stoi(t[pos++]);
    std::vector<int> nblock, itype;
    for (int i = 0; i < m; ++i) nblock.push_back(std::stoi(t[pos++]));
    for (int i = 0; i < m; ++i) itype.push_back(std::stoi(t[pos++]));
    MatrixXcd Z(n, n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {  // "(re,im)" with Fortran D exponents, row by row
            std::string w = t[pos++];
            for (char& ch : w)
                if (ch == 'D' || ch == 'd') ch = 'e';
            const auto comma = w.find(',');
            Z(i, j) = cd(std::stod(w.substr(1, comma - 1)), std::stod(w.substr(comma + 1, w.size() - comma - 2)));
        }
    BlockStructure s;
    // AB13MD: ITYPE 1 = real (scalar), 2 = complex (a full block of size NBLOCK)
    for (int i = 0; i < m; ++i)
        s.blocks.push_back({itype[static_cast<std::size_t>(i)] == 1 ? BlockType::RealScalar : BlockType::ComplexFull,
                            nblock[static_cast<std::size_t>(i)]});
    // printed result: "0.4174753408D+02", ten significant digits
    std::ifstream res(kSlicotData + "AB13MD.res");
    std::string line, printed;
    while (std::getline(res, line))
        if (line.find("D+") != std::string::npos || line.find("D-") != std::string::npos) printed = line;
    for (char& ch : printed)
        if (ch == 'D') ch = 'e';
    const double ref = std::stod(printed);
    REQUIRE(ref == Approx(41.7475).epsilon(1e-5));
    MuOptions o;
    o.gap_tol = 1e-10;  // minimize fully: AB13MD minimizes the same bound
    const MuBounds b = mu_bounds(Z, s, o);
    INFO("AB13MD " << ref << ", ours upper " << b.upper.bound << ", lower " << b.lower.bound);
    // both minimize the same D-G bound (Fan-Tits-Doyle); half a unit of the 10th digit is
    // 5e-9 relative, the optimizers agree to ~1e-10: 1e-8 relative
    CHECK(b.upper.bound == Approx(ref).epsilon(1e-8));
    CHECK(b.lower.bound <= ref * (1.0 + 1e-12));
    check_upper_certificate(Z, s, b.upper);
    check_lower_certificate(Z, b.lower);
}

TEST_CASE("rank-one mu is exact for real, complex and mixed structures (closed form)", "[mu]") {
    std::mt19937 rng(17);
    std::normal_distribution<double> N(0.0, 1.0);
    const std::vector<BlockStructure> structures{
        scalars("rrr"), scalars("rrc"), scalars("rc"), scalars("ccc"), scalars("rcrc"),
        {{{BlockType::RealScalar, 2}, {BlockType::ComplexFull, 2}, {BlockType::RealScalar, 1}}},
        {{{BlockType::ComplexScalar, 2}, {BlockType::RealScalar, 1}}}};
    for (const BlockStructure& s : structures)
        for (int t = 0; t < 5; ++t) {
            const Index n = s.dim();
            VectorXcd a(n), b(n);
            for (Index i = 0; i < n; ++i) {
                a(i) = cd(N(rng), N(rng));
                b(i) = cd(N(rng), N(rng));
            }
            const MatrixXcd M = a * b.adjoint();
            const double mu = rank_one_mu(a, b, s);
            const MuBounds r = mu_bounds(M, s);
            INFO("n = " << n << ", trial " << t << ": closed form " << mu << ", lower " << r.lower.bound << ", upper " << r.upper.bound);
            CHECK(r.lower.converged);  // the closed form, not a search
            // the closed form to the accuracy of its 1-D minimization (1e-10 relative)
            CHECK(r.lower.bound == Approx(mu).epsilon(1e-9));
            CHECK(r.upper.bound >= mu * (1.0 - 1e-9));
            // D-G is lossless for rank one (Young 1994); where the infimum needs a singular D
            // (three or more real scalars) the method of centers stays above it by up to 4.8e-4
            // relative (measured; AB13MD: 4e-4 to 3e-2 on such matrices): 1e-3
            CHECK(r.upper.bound <= mu * (1.0 + 1e-3));
            check_lower_certificate(M, r.lower);
            check_upper_certificate(M, s, r.upper);
        }
}

void brute_force_cases(unsigned seed, int scale) {
    std::mt19937 rng(seed);
    MuOptions ex;
    ex.exhaustive_lower = true;
    struct Case {
        std::string code;
        int trials;
    };
    double worst_gap_default = 0.0, worst_gap_ex = 0.0, worst_gap_upper = 0.0;
    for (const Case& c : std::vector<Case>{{"rc", 2}, {"rrc", 1}, {"rrr", 2}, {"ccc", 1}}) {
        const BlockStructure s = scalars(c.code);
        for (int t = 0; t < c.trials * scale; ++t) {
            const MatrixXcd M = random_complex(s.dim(), rng);
            double bf;
            if (c.code == "rrr") bf = brute_rrr(M);
            else if (c.code == "ccc") bf = brute_complex(M);
            else bf = brute_last_complex(M, static_cast<Index>(c.code.size()) - 1);
            const MuBounds d = mu_bounds(M, s);
            const MuLowerBound e = mu_lower(M, s, ex);
            INFO(c.code << " trial " << t << ": brute force " << bf << ", lower " << d.lower.bound << " (exhaustive "
                        << e.bound << "), upper " << d.upper.bound);
            // brute force is a min over a grid refined by pattern search: a destabilizing Δ
            // found, so bf ≤ μ ≤ upper up to determinant rounding (1e-9)
            CHECK(bf <= d.upper.bound * (1.0 + 1e-9));
            // every certified lower bound is ≤ μ; the brute-force minimum is refined to ~1e-9
            CHECK(d.lower.bound <= bf * (1.0 + 1e-6));
            CHECK(e.bound <= bf * (1.0 + 1e-6));
            // the exhaustive mode on these small structures (grid of 48 per dimension, crossing
            // scans, coordinate ascent) reaches brute force to the grid resolution: measured
            // gaps up to 7e-4 relative (three real scalars), so 1e-3
            CHECK(e.bound >= bf * (1.0 - 1e-3));
            check_lower_certificate(M, d.lower);
            check_lower_certificate(M, e);
            check_upper_certificate(M, s, d.upper);
            worst_gap_default = std::max(worst_gap_default, 1.0 - d.lower.bound / bf);
            worst_gap_ex = std::max(worst_gap_ex, 1.0 - e.bound / bf);
            worst_gap_upper = std::max(worst_gap_upper, d.upper.bound / bf - 1.0);
        }
    }
    WARN("worst relative gaps to brute force: default lower " << worst_gap_default << ", exhaustive lower "
                                                             << worst_gap_ex << ", upper " << worst_gap_upper);
}

TEST_CASE("brute force over the Delta box brackets the bounds on small random problems", "[mu]") {
    brute_force_cases(4242, 1);
}

TEST_CASE("brute force over the Delta box, more seeded problems", "[mu][.slow]") {
    brute_force_cases(4242, 3);
}

TEST_CASE("badly scaled problems D M D^-1 (cond(D) up to 1e10) give the same mu", "[mu]") {
    std::mt19937 rng(8);
    MuOptions o;
    o.gap_tol = 1e-9;  // minimize (nearly) fully so that the comparison is of the bound, not of where it stopped
    for (const std::string code : {"ccc", "rrc", "rc", "rrr", "rcc"}) {
        const BlockStructure s = scalars(code);
        const Index n = s.dim();
        const MatrixXcd M = random_complex(n, rng);
        const MuBounds b0 = mu_bounds(M, s, o);
        for (double c : {1e3, 1e6, 1e10}) {
            VectorXd d(n);
            for (Index i = 0; i < n; ++i) d(i) = std::pow(c, static_cast<double>(i) / static_cast<double>(n - 1));
            const MatrixXcd Ms = d.asDiagonal() * M * d.cwiseInverse().asDiagonal();
            const MuBounds b = mu_bounds(Ms, s, o);
            INFO(code << ", cond(D) = " << c << ": upper " << b.upper.bound << " vs " << b0.upper.bound << ", lower "
                      << b.lower.bound << " vs " << b0.lower.bound);
            // μ(D M D⁻¹) = μ(M); both bounds are minimized in scaled coordinates: 1e-6 relative
            CHECK(b.upper.bound == Approx(b0.upper.bound).epsilon(1e-6));
            CHECK(b.lower.bound == Approx(b0.lower.bound).epsilon(1e-6));
            check_upper_certificate(Ms, s, b.upper);
            check_lower_certificate(Ms, b.lower);
        }
    }
}

TEST_CASE("3x3 with entries 1e-5..1e5 and three complex scalars: upper bound tight, against brute force", "[mu]") {
    std::mt19937 rng(31);
    const MatrixXcd M0 = random_complex(3, rng);
    VectorXd d(3);
    d << 1.0, std::pow(10.0, 2.5), 1e5;  // entries of D M D⁻¹ from ~1e-5 to ~1e5
    const MatrixXcd M = d.asDiagonal() * M0 * d.cwiseInverse().asDiagonal();
    const BlockStructure s = scalars("ccc");
    const double bf = brute_complex(M0);  // μ is invariant under D: brute force on the unscaled M
    const MuBounds b = mu_bounds(M, s);
    INFO("brute force " << bf << ", upper " << b.upper.bound << ", lower " << b.lower.bound);
    CHECK(b.upper.bound >= bf * (1.0 - 1e-9));
    CHECK(b.upper.bound <= bf * (1.0 + 2e-4));  // stops at gap_tol = 1e-4 from the lower bound
    CHECK(b.lower.bound == Approx(bf).epsilon(1e-6));
    check_upper_certificate(M, s, b.upper);
}

TEST_CASE("mu = 0 certificates stay finite: M = 6.78j with one real scalar", "[mu]") {
    const BlockStructure s = scalars("r");
    MatrixXcd M(1, 1);
    M(0, 0) = cd(0.0, 6.78);
    const MuBounds b = mu_bounds(M, s);
    CHECK(b.upper.bound == 0.0);  // the certificate proves μ = 0 exactly (λ_max < 0)
    CHECK(b.lower.bound == 0.0);
    check_upper_certificate(M, s, b.upper);
    // the same for a repeated real scalar and a matrix with no real eigenvalue
    std::mt19937 rng(5);
    const MatrixXcd T = random_complex(3, rng);
    VectorXcd l(3);
    l << cd(1.0, 1.0), cd(-3.0, 0.5), cd(0.2, 4.0);
    const MatrixXcd M3 = T * l.asDiagonal() * T.inverse();
    const BlockStructure s3{{{BlockType::RealScalar, 3}}};
    const MuBounds b3 = mu_bounds(M3, s3);
    CHECK(b3.lower.bound == 0.0);
    check_upper_certificate(M3, s3, b3.upper);
    CHECK(b3.upper.bound <= 1e-3 * Eigen::JacobiSVD<MatrixXcd>(M3).singularValues()(0));
}

TEST_CASE("mixed upper bound equals SLICOT AB13MD's on seeded random problems", "[mu]") {
    // tests/data/mu/ab13md_random.txt: 24 random complex matrices (3x3 to 8x8; alternating,
    // all-real and random patterns of real and complex 1x1 scalars) and the bound SLICOT AB13MD
    // computed for each (see tests/data/mu/README.md). Both compute the same D-G bound; ours
    // was measured within 4.2e-9 relative of AB13MD's on such problems (either side: both stop
    // short of the infimum by their own tolerances), so 1e-7, 25x that
    std::ifstream in(test::kSrc + "/tests/data/mu/ab13md_random.txt");
    REQUIRE(in.good());
    std::string line;
    int cases = 0;
    double worst = 0.0;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream head(line);
        Index n = 0;
        std::string codes;
        double ab = 0.0;
        head >> n >> codes >> ab;
        REQUIRE(n == static_cast<Index>(codes.size()));
        MatrixXcd M(n, n);
        for (Index i = 0; i < n; ++i) {
            REQUIRE(std::getline(in, line));
            std::istringstream row(line);
            for (Index j = 0; j < n; ++j) {
                double re = 0.0, im = 0.0;
                row >> re >> im;
                M(i, j) = cd(re, im);
            }
            REQUIRE(!row.fail());
        }
        const BlockStructure s = scalars(codes);
        const MuUpperBound u = mu_upper_mixed(M, s);
        INFO("case " << cases << ": " << codes << ", AB13MD " << ab << ", ours " << u.bound);
        CHECK(std::abs(u.bound / ab - 1.0) <= 1e-7);
        check_upper_certificate(M, s, u);
        worst = std::max(worst, std::abs(u.bound / ab - 1.0));
        ++cases;
    }
    CHECK(cases == 24);
    WARN("worst relative difference to AB13MD: " << worst);
}
