#pragma once
/// \file forensics.hpp
/// \brief Forensics of the printed data: how far the paper's results can move within the
///        printed precision of its inputs, and what single misprints would be needed to land
///        on a printed number.
///
/// The weights of Eq. (13) are printed with two significant digits: a coefficient printed as
/// \f$ m \times 10^k \f$ with a one-decimal mantissa \f$ m \f$ stands for any value in
/// \f$ [m - 0.05,\ m + 0.05] \times 10^k \f$ (half a unit of the last printed digit). The
/// monic leading coefficient of a denominator (printed as a bare \f$ s^n \f$) is exact.
/// Nothing here changes the inputs used by the reproduction: every perturbed weight is a
/// hypothesis whose consequence is measured and reported, never adopted.
///
/// Usage:
/// \code
///   auto coeffs = forensics::printed_coefficients(w_x1_tf());
///   auto env = forensics::monte_carlo(w_x1_tf(), coeffs, case_study().Gx, 2000, 20240601);
/// \endcode
/// Cost: one NCF margin (two CAREs of order n_G + n_W) per evaluated weight.
#include <cstdint>
#include <string>
#include <vector>

#include "lti/state_space.hpp"
#include "lti/transfer_function.hpp"

namespace dobshape::paper::forensics {

/// One printed coefficient of a transfer function.
struct PrintedCoefficient {
    std::string label;       ///< e.g. "num s^2"
    bool numerator = true;   ///< numerator or denominator polynomial
    std::size_t index = 0;   ///< position in the polynomial (highest power first)
    double value = 0.0;      ///< as printed
    double half_unit = 0.0;  ///< half a unit of the last printed digit
};

/// Half a unit of the last digit of v printed with `sig` significant digits:
/// \f$ \tfrac12 10^{\lfloor \log_{10}|v| \rfloor - sig + 1} \f$.
/// \throws InvalidArgument for v = 0, a non-finite v or sig < 1.
double half_unit(double v, int sig);

/// All coefficients of w printed with `sig` significant digits (every nonzero coefficient
/// except a monic leading denominator coefficient, which is printed as a bare power of s).
std::vector<PrintedCoefficient> printed_coefficients(const TransferFunction& w, int sig = 2);

/// w with one coefficient replaced by new_value.
TransferFunction with_coefficient(const TransferFunction& w, const PrintedCoefficient& c, double new_value);

/// ε_max (Eq. 5) of the shaped channel G_s = G W1 (W2 = 1), formed exactly as ncfsyn()
/// forms it (balanced series connection). \throws NumericalFailure as ncf_margin().
double channel_eps_max(const TransferFunction& w1, const StateSpace& G);

/// Result of a Monte Carlo run over the rounding box of a set of coefficients.
struct Envelope {
    double nominal = 0.0;           ///< ε_max with the printed values
    double lo = 0.0, hi = 0.0;      ///< smallest and largest ε_max over the accepted samples
    double mean = 0.0;              ///< sample mean
    std::size_t samples = 0;        ///< samples drawn
    std::size_t rejected = 0;       ///< samples with a non-minimum-phase/unstable weight or a CARE failure
    std::vector<double> values;     ///< ε_max of each accepted sample, in draw order
};

/// A deterministic uniform draw in [0, 1) (splitmix64 of the state; 53-bit mantissa), so
/// the Monte Carlo envelope is the same on every platform and library version.
double uniform01(std::uint64_t& state);

/// Monte Carlo over the box: each coefficient uniform in value ± half_unit, independently.
Envelope monte_carlo(const TransferFunction& w1, const std::vector<PrintedCoefficient>& coeffs, const StateSpace& G,
                     std::size_t samples, std::uint64_t seed);

/// Effect of one coefficient at the two ends of its rounding interval (others as printed).
struct CoefficientEffect {
    PrintedCoefficient c;
    double eps_minus = 0.0;  ///< ε_max at value − half_unit
    double eps_plus = 0.0;   ///< ε_max at value + half_unit
    double spread() const { return eps_plus > eps_minus ? eps_plus - eps_minus : eps_minus - eps_plus; }
};

/// The interval sweep: each coefficient alone moved to both ends of its interval.
std::vector<CoefficientEffect> interval_sweep(const TransferFunction& w1, const std::vector<PrintedCoefficient>& coeffs,
                                              const StateSpace& G);

/// ε_max at the two "directed" corners of the box: every coefficient at the end that (alone)
/// raises ε_max, and every coefficient at the end that lowers it. For a near-monotone map
/// these bracket the Monte Carlo envelope from outside.
struct Corners {
    double eps_up = 0.0, eps_down = 0.0;
};
Corners directed_corners(const TransferFunction& w1, const std::vector<CoefficientEffect>& effects, const StateSpace& G);

/// ε_max at every vertex of the rounding box (2^n evaluations). ε_max is not monotone in
/// every coefficient over the box (interactions between coefficients), so the vertices are
/// enumerated rather than trusted to the directed corners.
struct VertexExtremes {
    double lo = 0.0, hi = 0.0;
    std::size_t vertices = 0, rejected = 0;
    std::vector<double> argmax;  ///< coefficient values (in coeffs order) at the largest ε_max
};
/// \throws InvalidArgument for more than 16 coefficients (65536 vertices).
VertexExtremes vertex_extremes(const TransferFunction& w1, const std::vector<PrintedCoefficient>& coeffs,
                               const StateSpace& G);

/// A single misprint hypothesis: one coefficient read with a different mantissa digit or a
/// different power of ten.
struct Misprint {
    PrintedCoefficient c;
    double read_as = 0.0;
    double eps_max = 0.0;
};

/// All one-character misprints of every coefficient (either mantissa digit replaced, or the
/// exponent ±1), evaluated; entries whose weight is invalid are skipped.
std::vector<Misprint> misprint_scan(const TransferFunction& w1, const std::vector<PrintedCoefficient>& coeffs,
                                    const StateSpace& G);


/// ε_max of a shaped plant designed in discrete time (hypothesis: the paper's 0.626 came
/// from a design at the 40 kHz sample rate of Sec. 4). Each field is one route to the same
/// number; see synthesis/ncf_discrete.hpp.
struct DiscreteEps {
    double rate_hz = 0.0;
    double eps_hankel = 0.0;    ///< (1 − ‖[Ñ M̃]‖_H²)^{1/2}, discrete Gramians of the DARE-built factors
    double eps_bilinear = 0.0;  ///< Eq. (5) on the bilinear (s = (z−1)/(z+1)) image of the sampled plant
    double eps_rho = 0.0;       ///< (1 + ρ(XZ))^{-1/2} with the two DARE solutions
    double dare_residual = 0.0; ///< larger relative residual of the two DAREs
    double normalization_error = 0.0;  ///< max ‖ÑÑ~ + M̃M̃~ − I‖ on the unit circle
};
/// ZOH discretization of Gs at rate_hz (c2d_zoh), then the discrete NCF margin.
/// 	hrows InvalidArgument for rate_hz <= 0 or a discrete Gs; NumericalFailure from the DAREs.
DiscreteEps discrete_eps_max(const StateSpace& Gs, double rate_hz);

}  // namespace dobshape::paper::forensics
