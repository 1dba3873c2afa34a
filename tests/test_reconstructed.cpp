// Tests of the reconstructed weight family (paper_repro/lib/reconstructed.hpp): the stated
// intent it imposes by construction, checked numerically.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "case_study.hpp"
#include "core/error.hpp"
#include "reconstructed.hpp"

using namespace dobshape;
using namespace dobshape::paper;

namespace {
ReconstructedParameters sample_params() {
    const double tp = 2.0 * std::numbers::pi;
    ReconstructedParameters p;
    p.wp = tp * 50.0;
    p.zeta_p = 0.707;
    p.zeta_z = 0.1;
    p.zeta_zx = 0.3;
    p.w1 = tp * 1.0;
    p.wc = tp * 100.0;
    p.wh = tp * 5000.0;
    return p;
}
}  // namespace

TEST_CASE("reconstructed weights impose the stated DC gain and crossover", "[reconstructed]") {
    const ReconstructedParameters p = sample_params();
    const TransferFunction g = plant_tf();
    // L_DOB(0) = g = 10^(3/20): polynomial evaluation, relative 1e-13 (a few roundings).
    const std::complex<double> zero(0.0, 0.0);
    CHECK(std::abs(recon_w_dob1(p)(zero) * g(zero)) == Approx(std::pow(10.0, 3.0 / 20.0)).epsilon(1e-13));
    // |L_x(j wc)| = 1 by the choice of a: relative 1e-12 (Horner at |s| ~ 6e2 on coefficients up to 1e15).
    const std::complex<double> jwc(0.0, p.wc);
    CHECK(std::abs(recon_w_x1(p)(jwc) * g(jwc)) == Approx(1.0).epsilon(1e-12));
    // The weights are proper, stable and minimum phase (poles and zeros in the open left half plane).
    for (const TransferFunction& w : {recon_w_dob1(p), recon_w_x1(p)}) {
        const Zpk z = to_zpk(w);
        for (const auto& r : z.p) CHECK(r.real() < 0.0);
        for (const auto& r : z.z) CHECK(r.real() < 0.0);
    }
}

TEST_CASE("cutoff_hz of a first-order low pass", "[reconstructed]") {
    // 1/(s/w0 + 1) with w0 = 2 pi 10 Hz: the -3 dB point is exactly 10 Hz; the log-log
    // interpolation on a 400-per-decade grid is accurate to ~1e-4 relative.
    const double w0 = 2.0 * std::numbers::pi * 10.0;
    CHECK(cutoff_hz(to_ss(TransferFunction({w0}, {1.0, w0}))) == Approx(10.0).epsilon(1e-3));
}

TEST_CASE("box_abscissa rejects a degenerate grid", "[reconstructed]") {
    const StateSpace k = StateSpace::gain(MatrixXd::Constant(1, 1, -0.1));
    CHECK_THROWS_AS(box_abscissa(k, nullptr, Fig3Reading::InnerLoop, 1, 3), InvalidArgument);
}
