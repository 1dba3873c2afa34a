// care() on stable plants whose Riccati solutions span many decades (the "misleading
// refusal" it once gave). Before commit 8d1b3d8 such plants were refused with "U11 singular: (A, G) not
// stabilizable or (Q, A) not detectable", which is false for a stable A. The plants are
// generated here from seeds (SISO, 2-8 states: high gain, near pole-zero cancellations, poles
// spread over up to 8 decades, zpk/tf/ss forms, with and without weights), as in the search
// that found them; the seeds named below are ones the old solver refused.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "linalg/care.hpp"
#include "lti/interconnect.hpp"
#include "lti/transfer_function.hpp"
#include "synthesis/loop_shaping.hpp"
#include "synthesis/ncf.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using cd = std::complex<double>;

namespace {

using dobshape::test::kEps;

struct Plant {
    StateSpace G, W1, W2;
};

/// Seeded random stable SISO plant and weights (std::mt19937 and libstdc++'s distributions:
/// the seeds below refer to this generator with g++ 12).
Plant random_plant(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    auto logu = [&](double lo, double hi) { return std::pow(10.0, lo + (hi - lo) * U(rng)); };
    const int n = 2 + static_cast<int>(rng() % 7);
    const int kind = static_cast<int>(rng() % 4);  // 0 generic, 1 high gain, 2 near cancellation, 3 time scales
    std::vector<cd> p, z;
    const double span = kind == 3 ? 8.0 : 3.0;
    const double lo = -2.0 + 2.0 * U(rng);
    while (static_cast<int>(p.size()) < n) {
        const double w = logu(lo, lo + span);
        if (static_cast<int>(p.size()) + 2 <= n && U(rng) < 0.4) {
            double zeta = logu(-3, 0);
            if (zeta >= 1) zeta = 0.9;
            const cd q(-zeta * w, w * std::sqrt(1 - zeta * zeta));
            p.push_back(q);
            p.push_back(std::conj(q));
        } else {
            p.push_back(cd(-w, 0));
        }
    }
    const int nz = static_cast<int>(rng() % static_cast<unsigned>(n));
    while (static_cast<int>(z.size()) < nz) {
        if (kind == 2 && U(rng) < 0.7) {
            const cd q = p[rng() % p.size()];
            const double rel = logu(-8, -2);
            if (q.imag() != 0.0 && static_cast<int>(z.size()) + 2 <= nz) {
                const cd zz = q * (1.0 + rel);
                z.push_back(cd(zz.real(), std::abs(zz.imag())));
                z.push_back(cd(zz.real(), -std::abs(zz.imag())));
            } else if (q.imag() == 0.0) {
                z.push_back(q * (1.0 + rel));
            }
        } else {
            const double w = logu(lo, lo + span);
            z.push_back(cd((U(rng) < 0.8 ? -1.0 : 1.0) * w, 0.0));
        }
    }
    double k = kind == 1 ? logu(2, 9) : logu(-3, 4);
    cd dc = 1.0;
    for (const auto& v : z) dc *= -v;
    for (const auto& v : p) dc /= -v;
    k /= std::abs(dc);
    Plant pl;
    const Zpk zpk(z, p, k);
    const int form = static_cast<int>(rng() % 3);
    if (form == 0) {
        pl.G = to_ss(zpk);
    } else if (form == 1) {
        pl.G = to_ss(to_zpk(to_tf(zpk)));
    } else {
        const StateSpace s = to_ss(zpk);
        MatrixXd T = MatrixXd::Identity(s.nx(), s.nx());
        std::normal_distribution<double> nd;
        for (Index i = 0; i < T.rows(); ++i)
            for (Index j = 0; j < T.cols(); ++j) T(i, j) += 0.3 * nd(rng);
        pl.G = similarity(s, T);
    }
    if (U(rng) < 0.5) {
        const double a = logu(-2, 2), b = logu(-3, 1), k1 = logu(-1, 2);
        pl.W1 = to_ss(Zpk({cd(-a, 0)}, {cd(-b, 0)}, k1));
        const double c = logu(1, 4);
        pl.W2 = to_ss(Zpk({}, {cd(-c, 0)}, c));
    } else {
        pl.W1 = StateSpace::gain(MatrixXd::Identity(1, 1));
        pl.W2 = StateSpace::gain(MatrixXd::Identity(1, 1));
    }
    return pl;
}

StateSpace shaped(const Plant& p) { return balance(series(series(p.W1, p.G), p.W2)); }

}  // namespace

TEST_CASE("care: stable plants refused before with a false 'not stabilizable' now solve, verified", "[care]") {
    // Seeds the solver of 8d1b3d8^ refused with "U11 singular ... not stabilizable" (rcond(U11)
    // at rounding level for Z); now Z comes from the rescaled Hamiltonian.
    for (unsigned seed : {302u, 959u, 1694u}) {
        INFO("seed " << seed);
        const Plant p = random_plant(seed);
        REQUIRE(p.G.is_stable());
        const StateSpace Gs = shaped(p);
        const NcfMargin m = ncf_margin(Gs);
        const double n = static_cast<double>(Gs.nx());
        for (const CareResult* r : {&m.care_x, &m.care_z}) {
            INFO("rel_residual " << r->rel_residual << " rcond " << r->rcond_u11);
            CHECK(r->ok);
            // the acceptance level of care() for a rescaled solve: the unrefined Schur method's
            // residual on well-conditioned problems (test_linalg.cpp)
            CHECK(r->rel_residual <= 1e3 * n * kEps);
            CHECK(r->closed_loop_abscissa < 0.0);
        }
        // Independent route: ε_max from the Hankel norm of [Ñ M̃] (Gramians of the factors, no
        // Riccati equation). Observed agreement 6e-10 .. 2.3e-7 (the factors' Gramians are
        // ill-conditioned on these plants); 1e-5 keeps a factor ~40 of margin and still
        // rejects a wrong Z (which moves γ_min at the percent level or more).
        const double eh = eps_max_hankel(normalized_lcf(Gs, m));
        CHECK(std::abs(m.eps_max - eh) <= 1e-5 * eh);
        // and the whole design goes through: K stabilizes Gs (positive feedback)
        const LoopShapingDesign d = ncfsyn(p.G, p.W1, p.W2);
        CHECK(output_sensitivity(d.Gs, d.K_inf).is_stable());
    }
}

TEST_CASE("care: a seeded suite of stable plants is never refused with a false reason", "[care]") {
    // 60 plants (seeds 1..60; the old solver refused seed 17 with "not stabilizable" and seed 33
    // with "closed loop not stable"; both still fail, now with the true reason: the computed
    // solution is inaccurate, A being stable). Every plant is stable, so (A, G) is stabilizable and (Q, A)
    // detectable for both equations of Eq. (6): a refusal may say the solution is too
    // ill-conditioned to verify, never that the plant is not stabilizable/detectable.
    int solved = 0;
    for (unsigned seed = 1; seed <= 60; ++seed) {
        INFO("seed " << seed);
        const Plant p = random_plant(seed);
        if (!p.G.is_stable()) continue;
        const StateSpace Gs = shaped(p);
        try {
            const NcfMargin m = ncf_margin(Gs);
            ++solved;
            CHECK(m.care_x.closed_loop_abscissa < 0.0);
            CHECK(m.care_z.closed_loop_abscissa < 0.0);
            CHECK(m.gamma_min >= 1.0);
        } catch (const NumericalFailure& e) {
            const std::string msg = e.what();
            INFO(msg);
            CHECK(msg.find("not stabilizable") == std::string::npos);
            CHECK(msg.find("not detectable") == std::string::npos);
        }
    }
    CHECK(solved >= 55);  // observed 58 of 60 with this generator
}

// The unstabilizable example (PBH names the unreached eigenvalue) is in test_linalg.cpp.

TEST_CASE("care: 400 seeded stable plants: no false claim of non-existence, solved ones verified", "[care]") {
    // Every plant is stable, so for both equations of Eq. (6) the stabilizing solution exists.
    // Before this change 2 of these 400 were refused with "N stable eigenvalues, expected M (no
    // stabilizing solution)" or "on the imaginary axis" (6 more with "closed loop not stable"),
    // and some accepted with a relative residual up to 0.28. Now a refusal must give the true reason (too ill-conditioned to
    // verify), and an accepted solution has residual <= sqrt(eps) (care()'s acceptance bound,
    // kAcceptTol) and a stable closed loop.
    int solved = 0, refused = 0;
    for (unsigned seed = 1; seed <= 400; ++seed) {
        INFO("seed " << seed);
        const Plant p = random_plant(seed);
        REQUIRE(p.G.is_stable());
        try {
            const NcfMargin m = ncf_margin(shaped(p));
            ++solved;
            for (const CareResult* r : {&m.care_x, &m.care_z}) {
                CHECK(r->rel_residual <= std::sqrt(kEps));
                CHECK(r->closed_loop_abscissa < 0.0);
            }
        } catch (const NumericalFailure& e) {
            ++refused;
            const std::string msg = e.what();
            INFO(msg);
            CHECK(msg.find("no stabilizing solution") == std::string::npos);
            CHECK(msg.find("not stabilizable") == std::string::npos);
            CHECK(msg.find("not detectable") == std::string::npos);
            CHECK(msg.find("on the imaginary axis") == std::string::npos);
            CHECK(msg.find("too ill-conditioned") != std::string::npos);
        }
    }
    INFO("solved " << solved << ", refused " << refused);
    CHECK(solved >= 375);  // observed 384 of 400 with this generator
}

TEST_CASE("care: survey of 2000 seeded stable plants (counts by outcome)", "[.care_survey]") {
    int solved = 0, split = 0, axis = 0, cl = 0, illcond = 0, stabil = 0, other = 0, unstable = 0;
    for (unsigned seed = 1; seed <= 2000; ++seed) {
        const Plant p = random_plant(seed);
        if (!p.G.is_stable()) {
            ++unstable;
            continue;
        }
        try {
            const NcfMargin m = ncf_margin(shaped(p));
            ++solved;
        } catch (const std::exception& e) {
            const std::string msg = e.what();
            if (msg.find("stable eigenvalues, expected") != std::string::npos) ++split;
            else if (msg.find("imaginary axis") != std::string::npos) ++axis;
            else if (msg.find("closed loop A - G X is not stable") != std::string::npos) ++cl;
            else if (msg.find("too ill-conditioned") != std::string::npos) ++illcond;
            else if (msg.find("not stabilizable") != std::string::npos) ++stabil;
            else ++other;
            WARN("seed " << seed << ": " << msg);
        }
    }
    WARN("solved " << solved << ", split " << split << ", axis " << axis << ", closed loop " << cl
                   << ", too ill-conditioned " << illcond << ", not stabilizable " << stabil << ", other " << other
                   << ", unstable plant " << unstable);
}
