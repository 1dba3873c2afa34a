#pragma once
/// \file disturbance.hpp
/// \brief The output disturbance of Fig. 6: seeded low-frequency noise with a prescribed peak.
///
/// The paper (Sec. 4) says only: "a low frequency noise component which varies, having a
/// maximum of 50 nm during 10 seconds". Its spectrum is not given, so this generator makes
/// the one unknown explicit:
///
///   d_k = s · (F w)_k,  w_k ~ N(0, 1) i.i.d. (held over each sample),
///   F(s) = Butterworth low-pass of order 1..8 (default 2) with corner ω_c = 2π f_c, discretized by ZOH,
///   s chosen so that max_k |d_k| over the horizon equals max_abs exactly (50 nm),
///
/// starting from rest (d_0 = 0). The corner f_c is a parameter: callers sweep it and say
/// which value they use (and whether it was calibrated).
///
/// Reproducibility: the normal deviates come from std::mt19937_64 (fully specified by the C++
/// standard) through a Box–Muller transform written here (std::normal_distribution is
/// implementation-defined), so a seed gives the same sequence on every conforming platform.
///
/// Usage:
/// \code
/// DisturbanceSpec spec; spec.corner_hz = 2.0; spec.seed = 7;
/// LowFrequencyDisturbance dist(spec);     // one pass to find the scale
/// for (Index k = 0; k < dist.samples(); ++k) use(dist.next());
/// \endcode
/// Cost: two passes of O(N) (scale, then use), N = duration/Ts; memory O(1) when streamed.
#include <cstdint>
#include <random>
#include <vector>

#include "lti/state_space.hpp"

namespace dobshape {

struct DisturbanceSpec {
    double corner_hz = 1.0;           ///< corner frequency f_c of the low-pass [Hz]
    int order = 2;                    ///< Butterworth order: 1..8
    double max_abs = 50e-9;           ///< max |d| over the horizon [m] (Sec. 4: 50 nm)
    double duration_s = 10.0;         ///< horizon [s] (Sec. 4: 10 s)
    double sample_time = 1.0 / 40000; ///< [s] (Sec. 4: 40 kHz)
    std::uint64_t seed = 1;
};

class LowFrequencyDisturbance {
public:
    /// \throws InvalidArgument for a non-positive or non-finite corner, duration, sample time
    ///         or peak, an order outside 1..8, a corner at or above Nyquist, or fewer than
    ///         2 samples; NumericalFailure if the filtered noise is identically zero.
    explicit LowFrequencyDisturbance(const DisturbanceSpec& spec);

    /// Number of samples in the horizon: round(duration / Ts) (sample k at t = k Ts).
    Index samples() const { return n_; }
    const DisturbanceSpec& spec() const { return spec_; }
    /// The low-pass F after ZOH discretization (unit DC gain), for inspection.
    const StateSpace& filter() const { return filter_; }
    /// The factor s applied to the unit-noise filter output.
    double scale() const { return scale_; }
    /// Restart the stream from the seed.
    void reset();
    /// The next sample d_k (k = 0, 1, ...); past the horizon the noise simply continues.
    double next();
    /// All samples of the horizon (restarts the stream first; leaves it at the end).
    std::vector<double> generate();

private:
    double next_unscaled();
    double normal();

    DisturbanceSpec spec_;
    StateSpace filter_;  ///< ZOH low-pass, unit DC gain
    Index n_ = 0;
    double scale_ = 1.0;
    std::mt19937_64 rng_;
    VectorXd x_, x_next_;
    bool have_spare_ = false;
    double spare_ = 0.0;
};

}  // namespace dobshape
