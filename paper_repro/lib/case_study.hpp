#pragma once
/// \file case_study.hpp
/// \brief The paper's case study, defined once: plant G_x (Eq. 11), weights (Eq. 13),
///        the printed Q-filter (Eq. 15) and the 40 kHz sample rate (Sec. 4).
///
/// Every generator, test and benchmark uses these definitions. The numbers are exactly as
/// printed; nothing here is tuned.
#include "lti/state_space.hpp"
#include "lti/transfer_function.hpp"

namespace dobshape::paper {

/// Parameters of Eq. (11): G_x(s) = k wn^2 / (s^2 + 2 zeta wn s + wn^2).
struct PlantParameters {
    double k = 7.708;      ///< DC gain
    double wn = 510.5;     ///< natural frequency [rad/s]
    double zeta = 0.0035;  ///< damping ratio
};

/// G_x of Eq. (11).
TransferFunction plant_tf(const PlantParameters& p = {});
/// W_DOB1 of Eq. (13) (pre-filter of the DOB channel).
TransferFunction w_dob1_tf();
/// W_DOB2 = 1 of Eq. (13).
TransferFunction w_dob2_tf();
/// W_x1 of Eq. (13) (pre-filter of the feedback channel; poles near 0.1 and 1.2e7 rad/s).
TransferFunction w_x1_tf();
/// W_x2 = 1 of Eq. (13).
TransferFunction w_x2_tf();
/// The Q-filter as printed in Eq. (15) (the paper's result, for comparison only).
TransferFunction q_printed_tf();

/// Sample rate of the simulations of Sec. 4 [Hz].
inline constexpr double kSampleRateHz = 40000.0;
/// One track [m] (Sec. 4).
inline constexpr double kTrackPitch = 100e-9;
/// ε_max printed in Sec. 3.
inline constexpr double kPaperEpsMax = 0.626;
/// γ = kGammaFactor · γ_min (step ④, Sec. 3).
inline constexpr double kGammaFactor = 1.1;
/// Relative parameter variations of Sec. 4 (Fig. 9): ωn within ±15 %, ζ within ±5 %.
inline constexpr double kWnVariation = 0.15;
inline constexpr double kZetaVariation = 0.05;

}  // namespace dobshape::paper
namespace dobshape {
struct SecondOrderUncertainty;  // robust/uncertainty.hpp
}  // namespace dobshape
namespace dobshape::paper {

/// The uncertainty box of Sec. 4 (Fig. 9) around plant \p p of Eq. (11): ωn within ±kWnVariation,
/// ζ within ±kZetaVariation, relative to the nominal values (include robust/uncertainty.hpp to use it).
SecondOrderUncertainty fig9_uncertainty(const PlantParameters& p = {});

/// The two channels of Eq. (12) as state-space models.
struct CaseStudy {
    StateSpace Gx;              ///< Eq. (11)
    StateSpace Wdob1, Wdob2;    ///< Eq. (13), DOB channel
    StateSpace Wx1, Wx2;        ///< Eq. (13), feedback channel
    StateSpace G, W1, W2;       ///< Eq. (12): G = diag(Gx, Gx), W1 = diag(Wdob1, Wx1), W2 = diag(Wdob2, Wx2)
};

/// The case study, realized once (thread-safe static).
const CaseStudy& case_study();

}  // namespace dobshape::paper
