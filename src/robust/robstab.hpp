#pragma once
/// \file robstab.hpp
/// \brief Parametric robust stability for any number of named real parameters: the plant's
///        coefficients as polynomial expressions of the parameters, pulled into an upper LFT
///        with repeated real scalars, the mixed μ sweep of mu.hpp, the worst parameter
///        combination re-verified by closed-loop eigenvalues of the directly substituted plant,
///        and the stability margin as a pair of bounds (as MATLAB's `robstab` reports it).
///
/// Mathematics.
///  - Parameters. Each parameter p_i has a nominal value and a symmetric range,
///    p_i = nominal_i + half_i δ_i with δ_i real in [−1, 1] (the "modelled uncertainty").
///  - Dependence. Every entry of A, B, C, D (or every coefficient of num(s), den(s)) is an
///    expression in the parameter names with + − * ^ (non-negative integer powers), numbers,
///    parentheses, and division by a parameter-free expression: a polynomial in p, hence in
///    δ. This covers affine and multi-affine dependence (k ωn², 2 ζ ωn, m⁻¹ entered as a
///    parameter of its own). Rational dependence (a parameter in a divisor, e.g. 1/m, or a
///    parameter in the leading denominator coefficient den[0] of a tf) is refused with an
///    InvalidArgument naming the expression: write it with a parameter of its own.
///    A tf is realized in the observable canonical form, with polynomial entries because
///    den[0] is a constant.
///  - LFT. The system matrix S(δ) = [A B; C D](δ) (polynomial) is written as
///    S(δ) = N22 + N21 Δ (I − N11 Δ)⁻¹ N12, Δ = diag(δ_1 I_r1, …, δ_N I_rN): each monomial
///    c δ^e of an entry is a chain of deg(e) scalar channels (N11 strictly lower triangular
///    within the chain, hence nilpotent: every Δ is well posed), the channels sorted by
///    parameter. The repetitions r_i are then reduced one parameter at a time: with the other
///    channels left open, the LFT in δ_i alone is D + C (zI − A)⁻¹ B with z = 1/δ_i,
///    A = N11 restricted to block i, so its controllable and then its observable subspace
///    (orthonormal Krylov bases, SVD rank decisions) give an exact smaller block (Kalman
///    decomposition; the result need not be the minimal n-D realization). Exactness is
///    re-checked by an independent route (below); when the reduced model fails that check the
///    unreduced one, exact by construction, is used.
///  - Check of the LFT. At seeded random δ in the box and at its vertices (at most 64), the
///    LFT's transfer function F_u(P, Δ(δ)) at six points s = ρ e^{jπ/3} (ρ over the poles'
///    magnitudes) against the plant evaluated directly from the expressions at the physical
///    parameter values: num(s)/den(s) by Horner, or C(sI − A)⁻¹B + D from the evaluated matrices.
///  - μ. M = F_l(P, K) (positive feedback u = K y) is the closed loop seen by Δ. The sweep
///    is mu_sweep() on a grid from two decades below the smallest to one decade above the
///    largest closed-loop pole magnitude, ω = 0 included, refined around lightly damped modes
///    and twice around the peaks (as Fig. 9). Margin k* = 1/sup_ω μ(M(jω)): the largest
///    scale of the box for which every parameter combination is stable.
///  - Margin bounds. Lower: 1/(peak of the upper bound), guaranteed at every grid frequency
///    (D-G certificates); between grid points a peak narrower than the refined grid could be
///    missed, as for every frequency-gridded μ analysis. Re-checked independently: every
///    vertex of the box scaled by 0.999 × that margin (at most 1024, else seeded random ones)
///    and 512 seeded random points inside it must give a stable closed loop by eigenvalues,
///    otherwise the analysis is refused. Upper: 1/(peak of the lower bound): the lower
///    bound's Δ at the peak frequency is a real parameter combination with ‖δ‖∞ = 1/peak;
///    it is put into the directly evaluated plant, and the closed loop must have a pole at
///    j ω_peak (relative distance ≤ 1e-6) and none right of it, else the analysis is refused.
///    With one real parameter, or two with one entering once, the lower bound is exact
///    (mu.hpp); with more it is a heuristic (a valid, verified bound, not necessarily μ).
///  - Vertex search (heuristic, labelled so in the output): along the rays from δ = 0 to
///    every vertex of the box (at most 256, else seeded random ones) the first loss of
///    stability is located by a scan and bisection of closed-loop eigenvalues. Every point it
///    finds is a verified destabilizing combination, so its smallest scale is also an upper
///    bound of the margin; it equals the margin only when the worst combination is a vertex.
///
/// Usage:
/// \code
/// ParametricPlant pp = parametric_tf({{"wn", 510.5, 76.6}, {"zeta", 0.0035, 1.75e-4}},
///                                    {"7.708*wn^2"}, {"1", "2*zeta*wn", "wn^2"});
/// RobstabResult r = robstab(pp, K);          // K: y -> u, u = K y
/// // r.margin_lower, r.margin_upper, r.worst_parameters, r.sweep
/// \endcode
/// Cost: the LFT O(m³) in the number m of chain channels; the sweep as mu_sweep() on a
/// (Σ r_i)-square M, dominated by the mixed upper bound: about 1 s in all for the
/// third-order example (three parameters entering once), but ~100 ms per frequency where a
/// parameter is repeated (the paper's plant repeats ωn three times, four with the gain k a
/// parameter too: over a minute for the MEMS example of three parameters); the checks about 2000 closed-loop eigenvalue problems. Sources: Zhou, Doyle, Glover, *Robust and Optimal
/// Control* (1996) ch. 10 (LFT of parametric uncertainty); Skogestad–Postlethwaite (2005)
/// §7.7 and §8.11; MATLAB Robust Control Toolbox `robstab` (the report's wording).
#include <memory>
#include <string>
#include <vector>

#include "lti/state_space.hpp"
#include "robust/mu.hpp"
#include "robust/uncertainty.hpp"

namespace dobshape {

/// One uncertain real parameter: p = nominal + half · δ, δ in [−1, 1].
struct UncertainParameter {
    std::string name;      ///< an identifier: a letter or '_', then letters, digits, '_'
    double nominal = 0.0;  ///< centre of the range
    double half = 0.0;     ///< half-width of the range, > 0
};

/// A polynomial expression of the parameters (parsed once; see the file comment for the
/// grammar). Evaluates numerically at physical parameter values and expands to a polynomial
/// in the normalized δ.
class ParamExpression {
public:
    struct Node;
    /// \throws InvalidArgument with the position for a syntax error, an unknown name, a power
    ///         that is not an integer in [0, 16], or division by an expression of a parameter.
    static ParamExpression parse(const std::string& text, const std::vector<UncertainParameter>& params);
    /// A constant.
    static ParamExpression constant(double v);
    /// The value at physical parameter values p (one per parameter).
    double evaluate(const VectorXd& p) const;
    /// True if the expression does not depend on any parameter.
    bool is_constant() const;
    const std::string& text() const { return text_; }
    std::shared_ptr<const Node> root() const { return root_; }

private:
    std::shared_ptr<const Node> root_;
    std::string text_;
};

/// A continuous plant whose coefficients are expressions of the parameters.
struct ParametricPlant {
    std::vector<UncertainParameter> params;
    std::string form;  ///< "tf" or "ss"
    std::vector<ParamExpression> num, den;                     ///< tf: highest power first
    std::vector<std::vector<ParamExpression>> A, B, C, D;      ///< ss: rows of expressions
    Index nx() const;
    Index nu() const;
    Index ny() const;
    /// Physical parameter values at normalized δ.
    VectorXd physical(const VectorXd& delta) const;
    /// The plant evaluated directly at physical values p: tf → to_ss(num(p)/den(p)), ss → the
    /// evaluated matrices. The independent route for every check.
    StateSpace at(const VectorXd& p) const;
    /// G(s) evaluated directly at physical values p (Horner for tf, a linear solve for ss).
    MatrixXcd response(const VectorXd& p, std::complex<double> s) const;
};

/// A tf plant. \throws InvalidArgument (den empty or den[0] not a nonzero constant, improper,
///         bad names) naming the field ("num[0]", "den[1]").
ParametricPlant parametric_tf(const std::vector<UncertainParameter>& params, const std::vector<std::string>& num,
                              const std::vector<std::string>& den);
/// An ss plant from rows of expressions. \throws InvalidArgument naming the field ("A[1][0]").
ParametricPlant parametric_ss(const std::vector<UncertainParameter>& params,
                              const std::vector<std::vector<std::string>>& A, const std::vector<std::vector<std::string>>& B,
                              const std::vector<std::vector<std::string>>& C, const std::vector<std::vector<std::string>>& D);

/// The LFT of a parametric plant and its check against direct substitution.
struct ParametricLft {
    UncertainPlant up;            ///< P with inputs [w; u], outputs [z; y]; repetitions per parameter
    Index chain_channels = 0;     ///< Σ r_i before the reduction
    bool reduced = false;         ///< the reduced model passed the check (else the chains are used)
    int check_points = 0;         ///< parameter points of the check
    double check_max_rel_error = 0.0;  ///< largest relative difference of the transfer functions
};

/// Relative tolerance of the LFT check: transfer functions evaluated by two routes at points
/// away from the poles; each is a linear solve with a matrix of condition number up to ~1e7
/// (pole magnitudes spanning decades, lightly damped modes), so eps × 1e7 ~ 2e-9, with margin.
inline constexpr double kLftCheckTol = 1e-6;

/// The LFT of the file comment. \throws NumericalFailure if neither the reduced nor the chain
///         model reproduces the plant to kLftCheckTol.
ParametricLft parametric_lft(const ParametricPlant& pp, unsigned seed = 1);

/// The closed-loop A matrix of a plant G and a controller K with u = K y (positive feedback),
/// formed directly. \throws NumericalFailure if I − D_K D is singular.
MatrixXd closed_loop_matrix(const StateSpace& G, const StateSpace& K);

struct RobstabOptions {
    std::size_t base_points = 300;  ///< log points of the base grid
    int vertex_rays = 256;          ///< at most this many rays of the vertex search
    int sample_points = 512;        ///< random points of the guaranteed-margin check
    unsigned seed = 1;
    MuOptions mu;
};

/// The verified worst combination (from the lower bound at its peak).
struct RobstabWorst {
    bool found = false;
    VectorXd delta;            ///< normalized, ‖δ‖∞ = 1/peak_lower
    VectorXd parameters;       ///< physical values
    double w = 0.0;            ///< frequency of the lower-bound peak [rad/s]
    std::complex<double> critical_pole;  ///< the directly evaluated closed-loop pole nearest j w
    double pole_distance_rel = 0.0;      ///< |pole − j w| / max(1, w)
    double abscissa = 0.0;               ///< max Re of all closed-loop poles at δ [rad/s]
};

struct RobstabVertexSearch {
    int rays = 0;
    bool exhaustive = false;      ///< every vertex was a ray (2^N ≤ vertex_rays)
    double k_min = 0.0;           ///< smallest destabilizing scale found (+inf: none up to k_hi)
    double k_hi = 0.0;            ///< the scan's range
    VectorXd delta;               ///< the destabilizing δ at k_min
    long evaluations = 0;
};

struct RobstabResult {
    ParametricLft lft;
    StateSpace M;                 ///< closed loop seen by Δ (inputs w, outputs z)
    BlockStructure structure;
    double nominal_abscissa = 0.0;  ///< max Re of the nominal closed-loop poles (direct route) [rad/s]
    MuSweep sweep;
    double margin_lower = 0.0;    ///< 1/peak_upper: guaranteed (on the grid)
    double margin_upper = 0.0;    ///< 1/peak_lower: a verified destabilizing combination (+inf if none)
    RobstabWorst worst;
    RobstabVertexSearch vertex;
    int sample_points = 0;        ///< points of the guaranteed-margin check (all stable)
    double sample_scale = 0.0;    ///< their box scale
    double sample_max_abscissa = 0.0;  ///< largest closed-loop real part among them [rad/s]
    bool lower_exact = false;     ///< the lower bound is exact for this structure (one parameter, or two with one of size 1)
};

/// The analysis of the file comment for the plant and the controller K (y → u, u = K y).
/// \throws InvalidArgument for a discrete K or wrong dimensions; NumericalFailure if the
///         nominal closed loop is unstable, or if any check of the file comment fails.
RobstabResult robstab(const ParametricPlant& pp, const StateSpace& K, const RobstabOptions& o = {});

}  // namespace dobshape
