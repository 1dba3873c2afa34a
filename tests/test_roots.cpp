// Issue 12, part 4: roots() of polynomials with multiple roots. The eigenvalues of the
// companion matrix split an m-fold root by about eps^(1/m); roots() refines such clusters
// into one m-fold root when the coefficients are those of a polynomial with that root to
// their own rounding. The references are the exact factors the polynomials are built from.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include "analysis/freqresp.hpp"
#include "io/result_json.hpp"
#include "io/spec.hpp"
#include "linalg/dense.hpp"
#include "lti/transfer_function.hpp"
#include "synthesis/ncf.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using cd = std::complex<double>;

namespace {

using dobshape::test::kEps;
using dobshape::test::kPi;

Poly derivative(const Poly& c, std::size_t k) {
    const std::size_t n = c.size() - 1;
    if (k > n) return {0.0};
    Poly d(n - k + 1);
    for (std::size_t i = 0; i + k <= n; ++i) {
        double f = c[i];
        for (std::size_t j = 0; j < k; ++j) f *= static_cast<double>(n - i - j);
        d[i] = f;
    }
    return d;
}

double horner(const Poly& c, double x) {
    double v = 0.0;
    for (double a : c) v = v * x + a;
    return v;
}

/// First-order error bound of an m-fold root r0 of prod(s - all) when the coefficients carry
/// a relative error n eps of B = prod(s + |all|) (their rounding when multiplied out from the
/// factors, as poly() does): the root of p^(m-1) moves by |dp^(m-1)(r0)| / |p^(m)(r0)|, with
/// p^(m)(r0) = m! prod(r0 - others) and |dp^(m-1)(r0)| <= n eps B^(m-1)(|r0|). For m = 1 this
/// is the usual condition of a simple root. The error of the root a polynomial's data
/// determine (with its multiplicity known); a method that finds the multiplicity reaches it.
double structured_bound(const std::vector<cd>& all, cd r0, std::size_t m, const std::vector<cd>& others) {
    std::vector<cd> ab;
    for (const cd& v : all) ab.emplace_back(-std::abs(v), 0.0);
    const Poly B = poly(ab);
    cd pm = 1.0;
    for (std::size_t k = 2; k <= m; ++k) pm *= static_cast<double>(k);
    for (const cd& v : others) pm *= (r0 - v);
    return static_cast<double>(all.size()) * kEps * horner(derivative(B, m - 1), std::abs(r0)) / std::abs(pm);
}

/// The m computed roots nearest r0: their largest distance to r0, and whether they are all
/// the same value (the multiplicity was found).
struct Nearest {
    double err = 0.0;
    bool equal = true;
};
Nearest nearest(const std::vector<cd>& r, cd r0, std::size_t m) {
    std::vector<cd> s = r;
    std::sort(s.begin(), s.end(), [&](const cd& a, const cd& b) { return std::abs(a - r0) < std::abs(b - r0); });
    Nearest out;
    for (std::size_t k = 0; k < m; ++k) {
        out.err = std::max(out.err, std::abs(s[k] - r0));
        out.equal = out.equal && s[k] == s[0];
    }
    return out;
}

/// Every complex root has its exact conjugate in the list (as many times as itself).
bool conjugates_exact(const std::vector<cd>& r) {
    for (const cd& v : r) {
        if (v.imag() == 0.0) continue;
        const auto a = std::count(r.begin(), r.end(), v), b = std::count(r.begin(), r.end(), std::conj(v));
        if (a != b) return false;
    }
    return true;
}

/// The plain eigenvalues of the companion matrix (what roots() refines), for showing that the
/// accuracy asserted below is not reached without the refinement.
std::vector<cd> companion_eigenvalues(const Poly& c) {
    const Index n = static_cast<Index>(c.size()) - 1;
    MatrixXd A = MatrixXd::Zero(n, n);
    for (Index j = 0; j < n; ++j) A(0, j) = -c[static_cast<std::size_t>(j + 1)] / c[0];
    for (Index i = 1; i < n; ++i) A(i, i - 1) = 1.0;
    const dense::EigenSolver<MatrixXd> es(A, false);
    std::vector<cd> r;
    for (Index i = 0; i < n; ++i) r.push_back(es.eigenvalues()[i]);
    return r;
}

}  // namespace

TEST_CASE("the issue's plant 200/((10s + 1)(0.05s + 1)^2) as tf is as accurate as zpk", "[roots]") {
    // den expanded by hand: (10s + 1)(0.0025 s^2 + 0.1 s + 1) = 0.025 s^3 + 1.0025 s^2 + 10.1 s + 1
    const Poly den{0.025, 1.0025, 10.1, 1.0};
    const std::vector<cd> r = roots(den);
    REQUIRE(r.size() == 3);
    // the double root -20 and the simple root -0.1, to the rounding of the decimal data
    const Nearest d = nearest(r, -20.0, 2);
    CHECK(d.equal);
    CHECK(d.err <= 4.0 * kEps * 20.0);
    CHECK(nearest(r, -0.1, 1).err <= 4.0 * kEps * 0.1);
    // without the refinement the double root is off by about sqrt(eps)
    CHECK(nearest(companion_eigenvalues(den), -20.0, 2).err > 1e-9 * 20.0);

    const io::DesignSpec tf = io::parse_spec_text(R"({"plant": {"tf": {"num": [200], "den": [0.025, 1.0025, 10.1, 1]}}})");
    const io::DesignSpec zk = io::parse_spec_text(R"({"plant": {"zpk": {"p": [-0.1, -20, -20], "k": 8000}}})");
    const double g_tf = ncf_margin(tf.plant).gamma_min, g_zk = ncf_margin(zk.plant).gamma_min;
    INFO("gamma_min tf " << g_tf << " zpk " << g_zk);
    // the issue: 8e-10 relative before; the two inputs are the same plant to the rounding of
    // the decimal coefficients (a few eps), which the Riccati solves amplify a little
    CHECK(std::abs(g_tf - g_zk) <= 1e-12 * g_zk);

    // the whole design (identity weights): the controllers agree in frequency response
    const io::DesignRun a = io::run_design(tf), b = io::run_design(zk);
    CHECK(std::abs(a.design.gamma - b.design.gamma) <= 1e-12 * b.design.gamma);
    for (double w : logspace(-3.0, 4.0, 29)) {
        const cd ka = evalfr(a.design.K, cd(0.0, w))(0, 0), kb = evalfr(b.design.K, cd(0.0, w))(0, 0);
        INFO("w = " << w);
        // 1e-10: gamma is 1.1 gamma_min, far from the singular L of Eq. (14), so K is as well
        // conditioned as gamma_min; measured 1e-14
        CHECK(std::abs(ka - kb) <= 1e-10 * std::abs(kb));
    }
}

TEST_CASE("roots: double and triple roots, complex multiple roots and roots at 0, against the factors", "[roots]") {
    struct Case {
        const char* name;
        std::vector<cd> all;
        cd r0;
        std::size_t m;
    };
    const cd c12(-1.0, 2.0);
    const std::vector<Case> cases{
        {"(s+2)^3", {-2.0, -2.0, -2.0}, -2.0, 3},
        {"(s+1.1)^2 (s+3)", {-1.1, -1.1, -3.0}, -1.1, 2},
        {"(s+0.3)^3 (s+7)(s+7.01)", {-0.3, -0.3, -0.3, -7.0, -7.01}, -0.3, 3},
        {"(s^2+2s+5)^2", {c12, std::conj(c12), c12, std::conj(c12)}, c12, 2},
        {"(s^2+2s+5)^3 (s+4)", {c12, std::conj(c12), c12, std::conj(c12), c12, std::conj(c12), -4.0}, c12, 3},
        {"s^2 (s+1)^2", {0.0, 0.0, -1.0, -1.0}, -1.0, 2},
        {"s^3 (s+2)^3", {0.0, 0.0, 0.0, -2.0, -2.0, -2.0}, -2.0, 3},
        {"s (s-3)^2 (s+1) (unstable)", {0.0, 3.0, 3.0, -1.0}, 3.0, 2},
        {"(s+1.3)^4", std::vector<cd>(4, -1.3), -1.3, 4},
        {"(s+1.3)^7", std::vector<cd>(7, -1.3), -1.3, 7},
        {"(s+1e-3)^2 (s+1e3)^2", {-1e-3, -1e-3, -1e3, -1e3}, -1e-3, 2},
        {"(s+1e-3)^2 (s+1e3)^2, the large one", {-1e-3, -1e-3, -1e3, -1e3}, -1e3, 2},
    };
    for (const Case& k : cases) {
        INFO(k.name);
        const Poly c = poly(k.all);
        const std::vector<cd> r = roots(c);
        REQUIRE(r.size() == k.all.size());
        CHECK(conjugates_exact(r));
        std::vector<cd> others;
        std::size_t skipped = 0;
        for (const cd& v : k.all)
            if (v == k.r0 && skipped < k.m) ++skipped;
            else others.push_back(v);
        const Nearest nr = nearest(r, k.r0, k.m);
        const double bound = structured_bound(k.all, k.r0, k.m, others);
        INFO("error " << nr.err << ", first-order bound " << bound);
        CHECK(nr.equal);
        // 1 eps |r0| for the rounding of the root itself; the bound for the data's
        CHECK(nr.err <= bound + kEps * std::abs(k.r0));
        // roots at 0 come out exactly
        const auto zeros = std::count(k.all.begin(), k.all.end(), cd(0.0, 0.0));
        CHECK(std::count(r.begin(), r.end(), cd(0.0, 0.0)) == zeros);
    }
}

TEST_CASE("roots: distinct close roots the coefficients resolve keep their positions", "[roots]") {
    SECTION("(s + 1)(s + 1 + d)") {
        for (double d : {1e-7, 1e-6, 1e-5, 1e-3, 1e-1}) {
            INFO("d = " << d);
            const std::vector<cd> all{-1.0, -1.0 - d};
            const std::vector<cd> r = roots(poly(all));
            REQUIRE(r.size() == 2);
            CHECK(r[0] != r[1]);
            for (std::size_t i = 0; i < 2; ++i) {
                const double bound = structured_bound(all, all[i], 1, {all[1 - i]});
                CHECK(nearest(r, all[i], 1).err <= bound + kEps);
            }
        }
    }
    SECTION("well separated roots") {
        const std::vector<cd> all{-1.0, -10.0, -100.0, cd(-3.0, 40.0), cd(-3.0, -40.0), 0.5};
        const std::vector<cd> r = roots(poly(all));
        CHECK(conjugates_exact(r));
        for (std::size_t i = 0; i < all.size(); ++i) {
            std::vector<cd> others = all;
            others.erase(others.begin() + static_cast<std::ptrdiff_t>(i));
            CHECK(nearest(r, all[i], 1).err <= structured_bound(all, all[i], 1, others) + kEps * std::abs(all[i]));
        }
    }
    SECTION("random close pairs next to other roots (seeded)") {
        std::mt19937 gen(20240612);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        int resolved = 0;
        for (int trial = 0; trial < 300; ++trial) {
            const double mag = std::pow(10.0, -1.0 + 3.0 * u(gen));
            const double d = std::pow(10.0, -6.5 + 3.5 * u(gen));  // relative separation 3e-7 .. 1e-3
            std::vector<cd> all{-mag, -mag * (1.0 + d)};
            const int extra = static_cast<int>(u(gen) * 4);
            for (int k = 0; k < extra; ++k) {
                const double m2 = std::pow(10.0, -1.0 + 3.0 * u(gen));
                if (u(gen) < 0.5) {
                    all.emplace_back(-m2, 0.0);
                } else {
                    const cd z = std::polar(m2, kPi * (0.5 + 0.45 * u(gen)));
                    all.push_back(z);
                    all.push_back(std::conj(z));
                }
            }
            const std::vector<cd> r = roots(poly(all));
            INFO("trial " << trial << " |r| " << mag << " d " << d);
            CHECK(conjugates_exact(r));
            // the pair is resolved by the data when the double root at its midpoint leaves a
            // residual p(mid) = a (d |r| / 2)^2 (a = p''(mid)/2) well above the coefficients'
            // error n eps B(|mid|): then it must stay two roots, each to its own condition
            const cd mid = -mag * (1.0 + 0.5 * d);
            std::vector<cd> ab;
            for (const cd& v : all) ab.emplace_back(-std::abs(v), 0.0);
            cd a = 1.0;
            for (std::size_t i = 2; i < all.size(); ++i) a *= (mid - all[i]);
            const double residual = std::abs(a) * std::pow(0.5 * d * mag, 2);
            if (residual <= 4.0 * static_cast<double>(all.size()) * kEps * horner(poly(ab), std::abs(mid))) continue;
            ++resolved;
            for (std::size_t i = 0; i < 2; ++i) {
                std::vector<cd> others = all;
                others.erase(others.begin() + static_cast<std::ptrdiff_t>(i));
                CHECK(nearest(r, all[i], 1).err <= structured_bound(all, all[i], 1, others) + kEps * mag);
            }
        }
        CHECK(resolved >= 250);  // the sweep is not vacuous
    }
}

TEST_CASE("roots: random polynomials with planted multiple roots (seeded)", "[roots]") {
    std::mt19937 gen(12345);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double worst = 0.0;
    for (int trial = 0; trial < 1000; ++trial) {
        const std::size_t m = 2 + static_cast<std::size_t>(u(gen) * 3);  // 2, 3 or 4
        const bool complex_root = u(gen) < 0.4;
        const double mag0 = std::pow(10.0, -1.0 + 3.0 * u(gen));
        const cd r0 = complex_root ? std::polar(mag0, kPi * (0.5 + 0.45 * u(gen))) : cd(-mag0, 0.0);
        std::vector<cd> all, others;
        for (std::size_t k = 0; k < m; ++k) {
            all.push_back(r0);
            if (complex_root) {
                all.push_back(std::conj(r0));
                others.push_back(std::conj(r0));
            }
        }
        const int extra = static_cast<int>(u(gen) * 4);
        for (int k = 0; k < extra; ++k) {
            const double mag = std::pow(10.0, -1.0 + 3.0 * u(gen));
            if (u(gen) < 0.5) {
                all.emplace_back(-mag, 0.0);
                others.push_back(all.back());
            } else {
                const cd z = std::polar(mag, kPi * (0.5 + 0.45 * u(gen)));
                for (const cd& v : {z, std::conj(z)}) {
                    all.push_back(v);
                    others.push_back(v);
                }
            }
        }
        const std::vector<cd> r = roots(poly(all));
        INFO("trial " << trial << " m " << m << " r0 " << r0);
        CHECK(conjugates_exact(r));
        const Nearest nr = nearest(r, r0, m);
        const double bound = structured_bound(all, r0, m, others);
        CHECK(nr.equal);
        CHECK(nr.err <= bound + kEps * mag0);
        worst = std::max(worst, nr.err / mag0);
    }
    // measured: all 1000 found with their multiplicity, within 0.15 of the first-order bound;
    // the worst relative error, 4.5e-11, is a complex quadruple root (two real roots nearby).
    // Without the refinement the errors are the eps^(1/m) spread, 1e-8 to 1e-4.
    INFO("worst relative error " << worst);
    CHECK(worst <= 1e-9);
}

TEST_CASE("roots: a cluster too wide to be told from distinct roots is left as computed", "[roots]") {
    // (s + 1)^30 expanded: the eigenvalues spread over 0.7 of |r|, beyond the 1e-2 up to which
    // roots() refines clusters; the spec parser then refuses the tf (see the [verify] test "a tf
    // whose roots cannot be recovered from its coefficients is refused")
    const std::vector<cd> r = roots(poly(std::vector<cd>(30, -1.0)));
    REQUIRE(r.size() == 30);
    CHECK(nearest(r, -1.0, 30).err > 0.1);
    CHECK(!nearest(r, -1.0, 30).equal);
}
