// The discrete loop-shaping controller (synthesis/loop_shaping_discrete.hpp) against SLICOT's
// own examples: SB10KD (D = 0) and SB10ZD (D != 0), data and printed results from
// tests/data/slicot (written outside this project). The data are read as SLICOT's example
// programs TSB10KD.f / TSB10ZD.f read them (a heading line, then N M NP and every matrix row by
// row); the printed controller (format F8.4) is compared by its FREQUENCY RESPONSE on the unit
// circle, not entrywise (state coordinates are free), with a bound derived from the printed
// precision at every point.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/hinf_norm.hpp"
#include "design.hpp"
#include "linalg/dense.hpp"
#include "lti/discretize.hpp"
#include "lti/interconnect.hpp"
#include "synthesis/loop_shaping.hpp"
#include "synthesis/ncf_discrete.hpp"
#include "test_constants.hpp"

using namespace dobshape;
using cd = std::complex<double>;

namespace {

using dobshape::test::kSlicotData;

std::string read_text(const std::string& name) {
    std::ifstream f(kSlicotData + name);
    REQUIRE(f.good());
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

/// Fortran list-directed numbers (D exponents as E).
double fortran_number(std::string t) {
    for (char& c : t)
        if (c == 'D' || c == 'd') c = 'E';
    return std::stod(t);
}

MatrixXd read_rows(std::istream& in, Index r, Index c) {
    MatrixXd M(r, c);
    for (Index i = 0; i < r; ++i)
        for (Index j = 0; j < c; ++j) {
            std::string t;
            in >> t;
            REQUIRE(!t.empty());
            M(i, j) = fortran_number(t);
        }
    return M;
}

struct Example {
    StateSpace G;
    double factor = 0.0;
};

/// TSB10KD.f / TSB10ZD.f: skip the heading, N M NP, A (N x N), B (N x M), C (NP x N) row-wise,
/// [D (NP x M) row-wise], FACTOR [TOL].
Example read_dat(const std::string& name, bool with_d) {
    std::istringstream in(read_text(name));
    std::string heading;
    std::getline(in, heading);
    Index n = 0, m = 0, p = 0;
    in >> n >> m >> p;
    REQUIRE(n > 0);
    const MatrixXd A = read_rows(in, n, n), B = read_rows(in, n, m), C = read_rows(in, p, n);
    const MatrixXd D = with_d ? read_rows(in, p, m) : MatrixXd::Zero(p, m);
    Example e;
    e.factor = read_rows(in, 1, 1)(0, 0);
    e.G = StateSpace(A, B, C, D, 1.0);  // the sample time does not enter the formulas (Octave's test: Ts = 1)
    return e;
}

/// The printed controller of a .res file: the n x n / n x p / m x n / m x p blocks after
/// "The controller state/input/output matrix AK/BK/CK" and "The controller matrix DK".
StateSpace read_res(const std::string& name, Index n, Index m, Index p) {
    const std::string t = read_text(name);
    auto block = [&](const std::string& title, Index r, Index c) {
        const std::size_t at = t.find(title);
        REQUIRE(at != std::string::npos);
        std::istringstream in(t.substr(at + title.size()));
        std::string is;
        in >> is;  // the word "is"
        return read_rows(in, r, c);
    };
    return StateSpace(block("matrix AK", n, n), block("matrix BK", n, p), block("matrix CK", m, n),
                      block("matrix DK", m, p), 1.0);
}

/// Printed precision: F8.4, so every printed entry is off by at most half a unit of the 4th decimal.
constexpr double kPrinted = 5e-5;

/// |H(z) - H_printed(z)| <= bound(z), entrywise, from the printed precision. With
/// H = Dk + Ck R Bk, R = (zI - Ak)^-1, and every entry perturbed by at most d = 5e-5:
///   dH_ij = dD_ij + sum_k dC_ik (R B)_kj + sum_k (C R)_ik dB_kj + sum_kl (C R)_ik dA_kl (R B)_lj
/// to first order, so |dH_ij| <= d (1 + a_i)(1 + b_j), a_i = ||(C R)_i,:||_1, b_j = ||(R B)_:,j||_1
/// (the sensitivity of H to each entry, summed). Beyond first order: the perturbed resolvent is
/// (I - R dA)^-1 R, larger than R by at most 1 / (1 - q), q = ||R||_2 ||dA||_2 <= ||R||_2 n d
/// (Neumann series; q < 1/2 is required), which is applied to the whole bound, and the product
/// dC R dB adds at most d^2 n ||R||_2 / (1 - q) per entry (n terms, Cauchy-Schwarz). Our
/// controller's own rounding (~1e-13 at these sizes) is covered by 1e-10 absolute.
struct Bound {
    MatrixXcd H;  ///< printed controller's response
    MatrixXd b;   ///< entrywise bound
};

Bound printed_response_bound(const StateSpace& K, cd z) {
    const Index n = K.nx();
    const MatrixXcd R = dense::PartialPivLU<MatrixXcd>(z * MatrixXcd::Identity(n, n) - K.A.cast<cd>()).inverse();
    const MatrixXcd CR = K.C.cast<cd>() * R, RB = R * K.B.cast<cd>();
    Bound out;
    out.H = K.D.cast<cd>() + CR * K.B.cast<cd>();
    const double rn = dense::JacobiSVD<MatrixXcd>(R).singularValues()(0);
    const double q = rn * static_cast<double>(n) * kPrinted;
    REQUIRE(q < 0.5);
    out.b.resize(K.ny(), K.nu());
    for (Index i = 0; i < K.ny(); ++i)
        for (Index j = 0; j < K.nu(); ++j) {
            const double a = CR.row(i).cwiseAbs().sum(), b = RB.col(j).cwiseAbs().sum();
            out.b(i, j) = (kPrinted * (1.0 + a) * (1.0 + b) + kPrinted * kPrinted * static_cast<double>(n) * rn) / (1.0 - q) +
                          1e-10;
        }
    return out;
}

MatrixXcd response(const StateSpace& K, cd z) {
    return K.D.cast<cd>() +
           K.C.cast<cd>() * dense::PartialPivLU<MatrixXcd>(z * MatrixXcd::Identity(K.nx(), K.nx()) - K.A.cast<cd>()).solve(K.B.cast<cd>());
}

/// max over 401 points theta in [0, pi] (z = e^{j theta}) of max_ij |H - H_printed| / bound.
double worst_ratio(const StateSpace& K, const StateSpace& Kp) {
    double worst = 0.0;
    for (int k = 0; k <= 400; ++k) {
        const cd z = std::polar(1.0, std::numbers::pi * k / 400.0);
        const Bound b = printed_response_bound(Kp, z);
        const MatrixXcd h = response(K, z);
        for (Index i = 0; i < h.rows(); ++i)
            for (Index j = 0; j < h.cols(); ++j) worst = std::max(worst, std::abs(h(i, j) - b.H(i, j)) / b.b(i, j));
    }
    return worst;
}

/// The properties every discrete design must have: gamma_min by the Hankel route and by the
/// bilinear route, the certified four-block norm (= the Eq. (4) norm, [M N] co-inner on the
/// circle) <= gamma, a Schur-stable closed loop (positive feedback, from the raw matrices).
void check_properties(const StateSpace& G, const DiscreteMcFarlaneGlover& k) {
    // gamma_min = (1 + lambda_max(QP))^(1/2) against the bilinear map + CAREs (independent; the
    // continuous Eq. (5) there is as well conditioned as this formula): rounding amplified by
    // the conditioning of the Riccati problems of these small examples, 1e-10 relative.
    CHECK(k.gamma_min == Approx(1.0 / eps_max_bilinear(G)).epsilon(1e-10));
    // ... and against 1/b_opt = (1 - h^2)^(-1/2) of the Hankel norm h of [N M] (same DAREs,
    // discrete Gramians). That route is ill-conditioned for large gamma_min: d(gamma)/gamma =
    // (gamma^2 - 1) dh/h, and h comes out of the Gramians to ~100 eps relative, so the allowance
    // is 1e-10 + (gamma_min^2 - 1) 100 eps (SB10ZD's example has gamma_min = 704: 1.1e-8; seen 3.6e-10).
    const double hankel_tol = 1e-10 + (k.gamma_min * k.gamma_min - 1.0) * 100.0 * std::numeric_limits<double>::epsilon();
    CHECK(k.gamma_min == Approx(k.ncf.gamma_min).epsilon(hankel_tol));
    const HinfNormResult h = hinf_norm(four_block(G, k.K));
    REQUIRE(h.ok);
    // 1e-8: rounding of the Riccati solutions and of the controller formulas
    CHECK(h.upper <= k.gamma * (1.0 + 1e-8));
    CHECK(h.lower >= k.gamma_min * (1.0 - 1e-8));  // no controller beats gamma_min
    CHECK(k.closed_loop_radius < 1.0);
    CHECK(closed_loop_spectral_radius(G, k.K) < 1.0);
    // The two routes to the third Riccati solution (the indefinite DARE of SB10KD, the closed
    // form of SB10ZD) agree: each is accurate to rounding times its conditioning (not estimated
    // here; measured 1e-14 on SB10KD and 3e-10 on SB10ZD, whose Rx + Bx'XBx has rcond 2e-8). A
    // wrong route (another solution of the DARE, a sign error) differs at O(1). Hence 1e-8.
    CHECK(k.x_routes_rel_difference <= 1e-8);
    // X solves the third DARE: relative residual at rounding level (n eps cond; seen <= 6e-13)
    CHECK(k.x_rel_residual <= 1e-10);
}

}  // namespace

TEST_CASE("SB10KD example: discrete controller (D = 0) matches SLICOT's printed controller on the unit circle",
          "[slicot][synthesis][discrete]") {
    const Example e = read_dat("SB10KD.dat", false);
    const DiscreteMcFarlaneGlover k = discrete_mcfarlane_glover(e.G, e.factor);
    CHECK(k.formula == "SB10KD");
    const StateSpace Kp = read_res("SB10KD.res", e.G.nx(), e.G.nu(), e.G.ny());
    CHECK(worst_ratio(k.K, Kp) <= 1.0);
    // SLICOT's printed controller stabilizes the plant under positive feedback too
    CHECK(closed_loop_spectral_radius(e.G, Kp) < 1.0);
    check_properties(e.G, k);
}

TEST_CASE("SB10ZD example: discrete controller (D != 0) matches SLICOT's printed controller on the unit circle",
          "[slicot][synthesis][discrete]") {
    const Example e = read_dat("SB10ZD.dat", true);
    const DiscreteMcFarlaneGlover k = discrete_mcfarlane_glover(e.G, e.factor);
    CHECK(k.formula == "SB10ZD");
    const StateSpace Kp = read_res("SB10ZD.res", e.G.nx(), e.G.nu(), e.G.ny());
    CHECK(worst_ratio(k.K, Kp) <= 1.0);
    CHECK(closed_loop_spectral_radius(e.G, Kp) < 1.0);
    check_properties(e.G, k);
}

TEST_CASE("discrete ncfsyn: weights at the plant's rate, K = W1 K_inf W2 stabilizes, gamma_min by two routes",
          "[slicot][synthesis][discrete]") {
    const Example e = read_dat("SB10KD.dat", false);
    const double Ts = e.G.Ts;
    // W1 = 2 (z - 0.5)/(z - 0.9) on both inputs (stable, minimum phase: more gain at low frequency)
    const StateSpace w(MatrixXd::Constant(1, 1, 0.9), MatrixXd::Constant(1, 1, 1.0), MatrixXd::Constant(1, 1, 0.8),
                       MatrixXd::Constant(1, 1, 2.0), Ts);
    const StateSpace W1 = append(w, w);
    const StateSpace W2 = StateSpace::gain(MatrixXd::Identity(2, 2));  // a continuous static gain: taken at Ts
    LoopShapingOptions o;
    o.gamma_factor = 1.2;
    const LoopShapingDesign d = ncfsyn(e.G, W1, W2, o);
    REQUIRE(d.discrete);
    CHECK(d.K.Ts == Ts);
    CHECK(d.K_inf.Ts == Ts);
    CHECK(d.Gs.nx() == e.G.nx() + 2);
    CHECK(d.gamma == Approx(1.2 * d.margin.gamma_min).epsilon(1e-15));
    CHECK(d.margin.eps_max * d.margin.gamma_min == Approx(1.0).epsilon(1e-15));
    check_properties(d.Gs, *d.discrete);
    CHECK(closed_loop_spectral_radius(e.G, d.K) < 1.0);
    // K = W1 K_inf W2 on the circle (W2 = I): K(z) = W1(z) K_inf(z)
    for (double th : {0.01, 0.7, 2.5}) {
        const cd z = std::polar(1.0, th);
        const MatrixXcd lhs = response(d.K, z), rhs = response(W1, z) * response(d.K_inf, z);
        // 6- and 8-state resolvents of well-conditioned matrices: 1e-10 relative
        CHECK((lhs - rhs).norm() <= 1e-10 * rhs.norm());
    }
}

TEST_CASE("discrete ncfsyn refuses weights of another sample time, continuous dynamics, unstable or non-minimum-phase "
          "weights", "[synthesis][discrete]") {
    const Example e = read_dat("SB10KD.dat", false);
    const StateSpace I2 = StateSpace::gain(MatrixXd::Identity(2, 2), e.G.Ts);
    auto w = [](double a, double c, double dd, double Ts) {
        const StateSpace s(MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, 1.0), MatrixXd::Constant(1, 1, c),
                           MatrixXd::Constant(1, 1, dd), Ts);
        return append(s, s);
    };
    CHECK_THROWS_AS(ncfsyn(e.G, w(0.9, 0.8, 2.0, 0.5), I2), InvalidArgument);   // Ts = 0.5, plant 1
    CHECK_THROWS_AS(ncfsyn(e.G, w(-1.0, 0.8, 2.0, 0.0), I2), InvalidArgument);  // continuous dynamics
    CHECK_THROWS_AS(ncfsyn(e.G, w(1.1, 0.8, 2.0, 1.0), I2), InvalidArgument);   // pole at 1.1
    // W(z) = d + c / (z - a) has its zero at z = a - c / d: 0.9 + 1.2 / 2 = 1.5
    CHECK_THROWS_AS(ncfsyn(e.G, w(0.9, -1.2, 2.0, 1.0), I2), InvalidArgument);
    LoopShapingOptions o;
    o.gamma_factor = 0.99;
    CHECK_THROWS_AS(ncfsyn(e.G, I2, I2, o), InvalidArgument);
}

TEST_CASE("discrete controller at gamma_factor = 1 (the optimum): refused or certified, never garbage",
          "[synthesis][discrete]") {
    for (const char* f : {"SB10KD.dat", "SB10ZD.dat"}) {
        const Example e = read_dat(f, std::string(f) == "SB10ZD.dat");
        try {
            const DiscreteMcFarlaneGlover k = discrete_mcfarlane_glover(e.G, 1.0);
            const HinfNormResult h = hinf_norm(four_block(e.G, k.K));
            REQUIRE(h.ok);
            CHECK(h.upper <= k.gamma * (1.0 + 1e-6));  // at the optimum the formulas lose digits: 1e-6
        } catch (const NumericalFailure& ex) {
            CHECK(std::string(ex.what()).find("gamma") != std::string::npos);
        }
    }
}

TEST_CASE("discrete design of the paper's DOB shaped plant sampled at 40 kHz (ZOH)", "[synthesis][discrete]") {
    const LoopShapingDesign& c = paper::paper_design().dob;
    const StateSpace Gd = c2d_zoh(c.Gs, 1.0 / paper::kSampleRateHz);
    const DiscreteMcFarlaneGlover k = discrete_mcfarlane_glover(Gd, 1.1);
    CHECK(k.closed_loop_radius < 1.0);
    const HinfNormResult h = hinf_norm(four_block(Gd, k.K));
    REQUIRE(h.ok);
    CHECK(h.upper <= k.gamma * (1.0 + 1e-8));
    // gamma_min against the bilinear route (CAREs on the Tustin-equivalent continuous model);
    // the stiff sampled plant (a fast pole at z = e^-300) costs digits in both routes: 1e-8
    CHECK(k.gamma_min == Approx(1.0 / eps_max_bilinear(Gd)).epsilon(1e-8));
    // the sampled margin is close to the continuous one (40 kHz is far above the loop's bandwidth)
    CHECK(k.gamma_min == Approx(c.margin.gamma_min).epsilon(0.05));
}
