#include "sim/disturbance.hpp"

#include <cmath>

#include "lti/discretize.hpp"
#include "lti/interconnect.hpp"

namespace dobshape {

namespace {

bool positive_finite(double v) { return std::isfinite(v) && v > 0.0; }

/// Butterworth low-pass with unit DC gain, corner wc [rad/s], in controllable form.
StateSpace butterworth(int order, double wc) {
    if (order == 1) {
        return StateSpace((MatrixXd(1, 1) << -wc).finished(), (MatrixXd(1, 1) << wc).finished(),
                          (MatrixXd(1, 1) << 1.0).finished(), MatrixXd::Zero(1, 1));
    }
    if (order == 2) {
        // wc² / (s² + √2 wc s + wc²), states [x; x'/wc] (scaled to keep entries ~ wc)
        MatrixXd A(2, 2), B(2, 1), C(1, 2);
        A << 0.0, wc, -wc, -std::sqrt(2.0) * wc;
        B << 0.0, wc;
        C << 1.0, 0.0;
        return StateSpace(A, B, C, MatrixXd::Zero(1, 1));
    }
    // order 3..8: the poles wc e^{jθ} on the Butterworth circle as a cascade of sections
    // wc² / (s² + 2 ζ_k wc s + wc²), ζ_k = sin((2k − 1) π / (2 n)), k = 1..⌊n/2⌋, and for odd n
    // one first-order section wc / (s + wc); every section has unit DC gain
    const auto section = [wc](double zeta) {
        MatrixXd A(2, 2), B(2, 1), C(1, 2);
        A << 0.0, wc, -wc, -2.0 * zeta * wc;
        B << 0.0, wc;
        C << 1.0, 0.0;
        return StateSpace(A, B, C, MatrixXd::Zero(1, 1));
    };
    const int n = order;
    StateSpace F = n % 2 == 1 ? butterworth(1, wc) : section(std::sin(M_PI / (2.0 * n)));
    for (int k = n % 2 == 1 ? 1 : 2; k <= n / 2; ++k) F = series(F, section(std::sin((2.0 * k - 1.0) * M_PI / (2.0 * n))));
    return F;
}

}  // namespace

LowFrequencyDisturbance::LowFrequencyDisturbance(const DisturbanceSpec& spec) : spec_(spec) {
    if (!positive_finite(spec.corner_hz)) throw InvalidArgument("LowFrequencyDisturbance: corner_hz must be finite and > 0");
    if (!positive_finite(spec.duration_s)) throw InvalidArgument("LowFrequencyDisturbance: duration_s must be finite and > 0");
    if (!positive_finite(spec.sample_time)) throw InvalidArgument("LowFrequencyDisturbance: sample_time must be finite and > 0");
    if (!positive_finite(spec.max_abs)) throw InvalidArgument("LowFrequencyDisturbance: max_abs must be finite and > 0");
    if (spec.order < 1 || spec.order > 8) throw InvalidArgument("LowFrequencyDisturbance: order must be 1..8");
    if (spec.corner_hz >= 0.5 / spec.sample_time)
        throw InvalidArgument("LowFrequencyDisturbance: the corner must be below the Nyquist frequency");
    n_ = static_cast<Index>(std::llround(spec.duration_s / spec.sample_time));
    if (n_ < 2) throw InvalidArgument("LowFrequencyDisturbance: the horizon must hold at least 2 samples");
    filter_ = c2d_zoh(butterworth(spec.order, 2.0 * M_PI * spec.corner_hz), spec.sample_time);
    x_.resize(filter_.nx());
    x_next_.resize(filter_.nx());
    // first pass: the peak of the unit-noise output over the horizon
    reset();
    double peak = 0.0;
    for (Index k = 0; k < n_; ++k) peak = std::max(peak, std::abs(next_unscaled()));
    if (!(peak > 0.0)) throw NumericalFailure("LowFrequencyDisturbance: the filtered noise is identically zero");
    scale_ = spec.max_abs / peak;
    reset();
}

void LowFrequencyDisturbance::reset() {
    rng_.seed(spec_.seed);
    x_.setZero();
    have_spare_ = false;
}

double LowFrequencyDisturbance::normal() {
    if (have_spare_) {
        have_spare_ = false;
        return spare_;
    }
    // two uniforms in (0, 1] from the top 53 bits
    constexpr double two53 = 9007199254740992.0;
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) / two53;
    const double u2 = static_cast<double>(rng_() >> 11) / two53;
    const double rad = std::sqrt(-2.0 * std::log(u1));
    spare_ = rad * std::sin(2.0 * M_PI * u2);
    have_spare_ = true;
    return rad * std::cos(2.0 * M_PI * u2);
}

double LowFrequencyDisturbance::next_unscaled() {
    // output at k from the state at k (D = 0), then advance with the held noise sample
    const double y = filter_.C.row(0).dot(x_);
    const double w = normal();
    x_next_.noalias() = filter_.A * x_;
    x_next_ += filter_.B.col(0) * w;
    x_.swap(x_next_);
    return y;
}

double LowFrequencyDisturbance::next() { return scale_ * next_unscaled(); }

std::vector<double> LowFrequencyDisturbance::generate() {
    reset();
    std::vector<double> d(static_cast<std::size_t>(n_));
    for (auto& v : d) v = next();
    return d;
}

}  // namespace dobshape
