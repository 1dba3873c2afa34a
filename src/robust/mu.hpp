#pragma once
/// \file mu.hpp
/// \brief Structured singular value μ: mixed real/complex upper bound with D and G scalings,
///        the complex-only D-scaling bound, a certified lower bound, frequency sweeps, and
///        the brute-force robust-stability margin for real parameters (Fig. 9).
///
/// Mathematics. For Δ in the block structure 𝚫 (repeated real scalars δ I_r, repeated complex
/// scalars, full complex blocks), μ(M) = 1 / min{σ̄(Δ) : Δ ∈ 𝚫, det(I − MΔ) = 0}.
///  - Upper bound (Fan–Tits–Doyle 1991): μ(M) ≤ β if there are D > 0 commuting with 𝚫 (full
///    Hermitian r×r blocks for repeated scalars, d I for full blocks) and G = Gᴴ (nonzero only
///    on the real blocks, full Hermitian r×r) with  MᴴDM + j(GM − MᴴG) − β²D ≤ 0.
///    The smallest such β² is λ_max of the pencil (MᴴDM + j(GM − MᴴG), D), minimized over
///    (D, G) (a quasiconvex generalized-eigenvalue problem), here by the method of centers
///    (Boyd and El Ghaoui 1993): with a level t above the current λ, (D, G) moves to the
///    analytic centre of {tD − A ≻ 0, D ≻ 0} (damped Newton on the log-det barrier with tr D
///    fixed; the Newton system comes from one 2n×2n Gram matrix, since every parameter enters
///    the LMI as a rank-2r term), then t moves to λ + θ(t − λ). The frame is moved to the
///    current D after every level (M̃ = Lᴴ M L⁻ᴴ, G̃ = L⁻¹ G L⁻ᴴ, D = I again), so neither the
///    Newton systems nor the rounding allowance see cond(D) (a badly scaled D M D⁻¹ gives the
///    same bound as M for cond(D) up to 1e10). Young's scaled G (D^-½ G D^-½ of a real block)
///    is kept below 1e3 (σ̄(M̃) ~ 1) by a barrier of its own, so the centre does not run out
///    along a ray of growing G. About 20 levels reach 1e-9 relative (SLICOT AB13MD, which
///    computes the same bound, agrees to ~1e-9 on random mixed problems). No LMI solver: any
///    (D, G) gives a valid bound, the optimization only decides how tight it is; the
///    returned bound is the evaluation of the returned (D, G) by mu_upper_from_certificate's
///    routine, and a certified bound of 0 stops the search (G stays finite). With G = 0 and
///    every block treated as complex the same routine gives the complex D-scaling bound
///    min σ̄(D^½ M D^-½), started from Osborne balancing.
///  - Lower bound: μ(M) = max over the unit ball of 𝚫 of the real spectral radius ρ_R(MΔ)
///    (Young–Doyle). Candidates come from the Young–Doyle power iteration on the alignment
///    conditions  M b = β a,  Mᴴ z = β w,  b = Q a,  z = Qᴴ w  (complex scalars: θ_i w_iᴴa_i ≥ 0;
///    full blocks: b_i = (|a_i|/|w_i|) w_i; real scalars: q_i = ±1 by the sign of Re(w_iᴴa_i),
///    interior only where Re(w_iᴴa_i) = 0), with the phases of a, w pinned by zᴴa > 0, bᴴw > 0
///    and the real values moved by the projected step q_i ← sat(q_i + Re(w_iᴴa_i)/(|w_i||a_i|))
///    (this step rule is ours; the fixed points are exactly the conditions above). A
///    sweep warm-starts each frequency from the previous one's vectors and Δ.
///    Every value returned is *certified*: a Δ in the structure with σ̄(Δ) = 1/bound and
///    det(I − MΔ) = 0 to rounding — Δ = Δ_u/λ for a real eigenvalue λ of MΔ_u (σ_min(I − MΔ)
///    ~1e-15 on Fig. 9), or Δ = diag(x I, y) from a polynomial root (below; σ_min ≤ 4e-9 on
///    Fig. 9, where |Δ| reaches 1e4 at frequencies with tiny μ). sigma_min reports it.
///    A converged iteration is certified locally (rotation of Δ for all-complex structures;
///    real eigenvalues of M for one real block, exact; otherwise a crossing search of Im λ
///    along each real parameter and along the phase of the complex blocks, refined by
///    regula falsi). When the iteration does not converge, or its β is not confirmed by a real
///    eigenvalue, the exhaustive scan runs instead: the whole boundary of the box in every pair
///    of real parameters (exact for two real blocks up to the scan resolution: a crossing is
///    missed only if Im λ changes sign twice between two of the 2·boundary_points samples of
///    an edge), then the phase of the complex blocks. MuOptions::exhaustive_lower forces it.
///    Honest limits: for purely real problems such as Fig. 9 (complex M, real Q) the power
///    iteration practically never converges (0 of 1000 Fig. 9 frequencies) — ρ_R(MQ) is
///    attained only where an eigenvalue crosses the real axis, which the vector iteration does
///    not find. For two real blocks, one of size 1, with nothing else (Fig. 9: δ1 I_2, δ2)
///    the fallback is first an EXACT polynomial path: det(I − M diag(x I_r, y)) = A(x) + y B(x),
///    real roots need Im(A conj B)(x) = 0 (a real polynomial of degree ≤ 2r, companion-matrix
///    roots polished by Newton), then y = −A/B, then a secant on Im λ(MΔ) in the interior
///    parameter; used at ~90 % of the Fig. 9 frequencies and equal to the exhaustive scan to
///    2e-13 relative on the whole 1000-point grid (with and without DOB). It hands over to the scan when in
///    doubt (no real root, B ≈ 0 with A ≈ 0, y not real to 1e-8). The scan itself is made cheap
///    (small fixed-capacity matrices, candidates refined largest first, regula falsi with the
///    Illinois step instead of bisection). Rank-one M (σ₂ ≤ 1e-13 σ₁), any structure: the
///    closed form μ = min_x Σ_real |Re c_i + x Im c_i| + sqrt(1 + x²) Σ_complex |c_i|,
///    c_i = b_iᴴa_i for M = a bᴴ (Young 1994; Chen, Fan, Nett 1994), exact, certified like the
///    rest. Other mixed structures: the exhaustive search grids the real values and the
///    relative phases of the complex blocks, scanning the common phase (all real: one value on
///    each facet of the box) for crossings, then coordinate ascent; the grid is complete for
///    up to two grid dimensions (e.g. three real scalars; two real, one complex; one real, two
///    complex) and reaches brute force to its resolution (~1e-3 relative measured), above that
///    it is thinned to a budget and is a heuristic, as are full blocks of size > 1 in a mixed
///    structure (a valid bound, not necessarily μ).
///  - Lower bound by structure: which results are μ and which are heuristic
///    (MuLowerBound::exhaustive reports it for each result).
///    Exact: M of rank one, any structure (closed form, Young 1994; Chen, Fan, Nett 1994); one
///    real block alone (the largest real eigenvalue of M in modulus); two real blocks, one of
///    size 1, when the polynomial path above succeeds.
///    Exhaustive to a stated grid resolution (mu_lower_scalar.cpp), always run for them:
///    structures of size-1 scalars (real scalars, complex scalars, 1×1 full blocks), at most 6
///    blocks, with a search grid of at most 3 dimensions. p(δ) = det(I − M diag(δ)) is
///    multilinear, p = Σ_S (−1)^|S| det(M[S,S]) δ^S (principal minors of M balanced by powers
///    of two, invariant under diagonal scaling). With a complex scalar e (m_r real, m_c complex
///    blocks): μ = max ρ_R(QM) over q_i ∈ [−1, 1] and unit phases (Young, Newlin, Doyle); for
///    δ = t u, δ_e = w, p = A(t) + w B(t) and |w| = t is the real polynomial equation
///    |A(t)|² = t²|B(t)|²; μ = max over u of 1/(its smallest positive root). Grid dimension
///    m_r + m_c − 1 (rc, cc: 1; rrc, rcc, ccc: 2; rrrc, rrcc: 3), 401 / 41 / 13 points per
///    dimension for g = 1 / 2 / 3 (4001 / 201 / 41 with MuOptions::exhaustive_lower), the best 4
///    (12) basins refined by a projected pattern search to 1e-11 in q and the phases. All real
///    (m_r ≥ 2): μ = 1/min ‖δ‖∞ over the real zeros of p, the last two δ from a real quadratic
///    (one δ when M is real): grid dimension m_r − 2, global for rr (no grid: the roots) and
///    rrr (x = s tan u, 4001 points; 40001 with exhaustive_lower; s from a certified bound when
///    there is one), then a pattern search with random directions (the minimum sits on a ridge
///    of the ∞-norm). Limit: a maximum whose basin is narrower than about two grid steps can
///    be missed; on 15 seeded random problems of each of rc, rrc, rcc, crc, rrrc, rrr the bound
///    equals an independent brute force to 1e-15 relative (tests/test_mu_lower.cpp).
///    Heuristic (exhaustive = false): every other structure — all real with four or five real
///    scalars (or three with a real M; the same search runs, up to 4 % below brute force
///    measured), repeated scalars other than the cases above, full blocks of size > 1, more
///    blocks or grid dimensions: the power iteration, local certification and the boundary
///    scans above; a valid bound that may lie below μ.
///    Every Δ kept, by every path, is checked before it is returned: σ_min(I − MΔ) ≤ 1e-9
///    max(1, ‖M‖_F ‖Δ‖) (an SVD; forming I − MΔ rounds at ~n eps ‖M‖‖Δ‖, and Δ comes from an
///    eigenvalue real to 1e-10); a candidate that fails is dropped and the best verified one kept.
///  - Sweeps: lower bounds at all frequencies first (warm-started), then the upper bounds,
///    warm-started from the previous frequency's (D, G) (the coarse smoothing levels are then
///    skipped) and stopped once upper − lower ≤ gap_tol·(peak lower) (the relative gap gap_tol
///    at the peak, the same absolute accuracy elsewhere) or upper ≤ upper_floor_rel·peak; the
///    complex D bound likewise stops at the gap to a certified lower bound of the complexified
///    problem (power iteration certified by rotating Δ; on the Fig. 9 sweep it converges at
///    ~27 % of the frequencies, elsewhere the phase-scan fallback gives the same value to 1e-15).
///    The grid local maxima of the upper bound are then refined by golden section (see
///    mu_sweep). Guards: every returned upper certificate is re-verified by an independent
///    route (mu_upper_certificate_check) and lower ≤ upper is checked at every frequency;
///    either failure throws instead of returning a bound that is not certified.
/// Usage:
/// \code
/// BlockStructure s{{{BlockType::RealScalar, 2}, {BlockType::RealScalar, 1}}};
/// MuBounds b = mu_bounds(M_jw, s);     // b.upper.bound, b.upper.D, b.upper.G, b.lower.Delta
/// MuSweep sw = mu_sweep(Mss, s, mu_frequency_grid(Mss, -1, 6, 400));
/// \endcode
/// Cost (3×3 M of Fig. 9, one core): lower bound ~0.1 ms per frequency on the polynomial path
/// (mostly the power iteration), ~0.5 ms where the boundary scan runs (≈100–400 3×3 complex
/// eigenproblems); upper bounds about 20 levels of the method of centers, a few Newton steps
/// each (fewer from a neighbouring frequency's certificate, or when the bound reaches the
/// lower bound). make bench: mu_fig9 is the whole 1000-frequency sweep.
/// Sources: M. K. H. Fan, A. L. Tits, J. C. Doyle, IEEE TAC 36 (1991) 25–38; P. M. Young,
/// M. P. Newlin, J. C. Doyle, Int. J. Robust Nonlinear Control 5 (1995); P. M. Young, J. C. Doyle,
/// IEEE TAC 42 (1997) 123–128; A. Packard, J. C. Doyle, Automatica 29 (1993) 71–109.
#include <functional>
#include <vector>

#include "lti/state_space.hpp"

namespace dobshape {

enum class BlockType {
    RealScalar,     ///< δ I_size, δ real
    ComplexScalar,  ///< δ I_size, δ complex
    ComplexFull,    ///< a full complex size × size block
};

struct Block {
    BlockType type = BlockType::ComplexFull;
    Index size = 1;
};

/// A block-diagonal structure; the blocks occupy consecutive rows/columns of Δ.
struct BlockStructure {
    std::vector<Block> blocks;
    Index dim() const;
    bool has_real() const;
    bool has_complex() const;
    /// The same structure with every real scalar made complex (for the complex-only bound).
    BlockStructure complexified() const;
    /// \throws InvalidArgument for an empty structure or a block size < 1.
    void validate() const;
};

/// Upper-bound certificate: β = bound, with MᴴDM + j(GM − MᴴG) − β²D ≤ 0. β² includes a
/// bound on the rounding error of evaluating the pencil in the coordinates of D (M̃ = Lᴴ M L⁻ᴴ,
/// D = LLᴴ block Cholesky: ~ n eps κ² (‖M̃‖² + ‖G̃‖‖M̃‖), κ the conditioning inside a block of L,
/// 1 for scalars of size 1), so a certificate stays valid, and tight, when D is ill conditioned.
struct MuUpperBound {
    double bound = 0.0;
    MatrixXcd D;   ///< Hermitian positive definite, commutes with Δ
    MatrixXcd G;   ///< Hermitian, nonzero only on real blocks (zero for the complex bound)
    double lmi_max_eig = 0.0;  ///< λ_max(D^-½(MᴴDM + j(GM − MᴴG) − β²D)D^-½) at the returned β (≤ ~0)
    int iterations = 0;
};

/// Lower-bound certificate: Δ in the structure, σ̄(Δ) = 1/bound, det(I − MΔ) ≈ 0.
struct MuLowerBound {
    double bound = 0.0;
    MatrixXcd Delta;           ///< zero when no destabilizing Δ was found (bound = 0)
    double sigma_min = 0.0;    ///< σ_min(I − MΔ) (0 for an exact certificate)
    bool converged = false;    ///< power iteration converged and its β was confirmed by the certificate
    bool fallback = false;     ///< the exhaustive boundary scan was run (no convergence, or requested)
    bool exact_polynomial = false;  ///< two real blocks (one of size 1): the exact polynomial path was used
    int iterations = 0;        ///< power-iteration steps, all starts
    VectorXcd power_b, power_z;  ///< final power-iteration vectors (warm start for a neighbouring frequency)
    /// the search behind the bound covered all of Δ's unit ball, so bound = μ (to the stated
    /// resolution): the rank-one closed form, one real block alone, the two-real-block
    /// polynomial path, or the elimination search of size-1 scalar structures (see the list of
    /// exact and heuristic structures above). false: a local search, a valid bound that may lie below μ.
    bool exhaustive = false;
};

struct MuOptions {
    int max_scaling_iterations = 200;  ///< upper bound: levels of the method of centers (about 20 reach 1e-9)
    /// stop the upper-bound optimization once upper ≤ (1 + gap_tol) · lower (lower known)
    double gap_tol = 1e-4;
    int power_iterations = 60;  ///< per start
    int power_starts = 3;       ///< cold starts (one fewer when warm-started)
    int certify_points = 12;    ///< intervals of the local crossing search per real parameter / per 2π of phase
    int boundary_points = 48;   ///< scan points per box edge / per 2π of phase (exhaustive scan)
    /// run the exhaustive search at every call (the reference search: exact to the scan/grid
    /// resolution for the small structures named above, a heuristic beyond; the default runs a
    /// coarser one only when the power iteration does not converge to a certified value).
    /// Structures of size-1 scalars run their elimination search at every call, on the finer
    /// grids with this option; MuLowerBound::exhaustive says which results are μ.
    bool exhaustive_lower = false;
    /// mu_sweep only: stop the upper-bound optimization at a frequency once the bound is below
    /// upper_floor_rel × (the largest lower bound of the sweep); such points keep a valid but
    /// not minimized certificate (the peak, all that a robust-stability test reads, is
    /// unaffected; fewer Newton steps on the Fig. 9 sweep). 0 minimizes everywhere.
    double upper_floor_rel = 1e-3;
    unsigned seed = 1;
};

struct MuBounds {
    MuUpperBound upper;          ///< mixed D–G bound
    MuUpperBound upper_complex;  ///< complex D bound (every block complex)
    MuLowerBound lower;
};

/// Mixed upper bound. \p warm (optional) starts from a previous certificate (D, G).
MuUpperBound mu_upper_mixed(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o = {},
                            const MuUpperBound* warm = nullptr, double lower_known = 0.0);
/// Complex D-scaling upper bound (real blocks treated as complex), Osborne start.
MuUpperBound mu_upper_complex(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o = {},
                              const MuUpperBound* warm = nullptr);
/// Certified lower bound; \p warm (optional) is a previous result (e.g. the neighbouring
/// frequency of a sweep) whose vectors and Δ start one power iteration.
MuLowerBound mu_lower(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o = {},
                      const MuLowerBound* warm = nullptr);
/// All three at one frequency (lower first, so the upper optimization can stop at the gap).
/// \throws NumericalFailure if the lower bound exceeds an upper bound (1e-8 relative plus
///         10 σ_min(I − MΔ) of the lower certificate: both are certified, so this is a bug).
MuBounds mu_bounds(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o = {});

/// Re-evaluates an upper certificate: the smallest β with MᴴDM + j(GM − MᴴG) ≤ β²D.
/// \throws InvalidArgument if D is not positive definite or the blocks do not commute.
double mu_upper_from_certificate(const MatrixXcd& M, const BlockStructure& s, const MatrixXcd& D, const MatrixXcd& G);

/// The independent check of an upper certificate at a given β, by another route than
/// mu_upper_from_certificate (Young's σ̄ form of the Fan–Tits–Doyle condition, with the
/// symmetric square root S = D^½ by eigendecomposition, X̂ = S M S⁻¹, Ĝ = S⁻¹ G S⁻¹ and a
/// singular value): σ̄((X̂ − jĜ)(β²I + Ĝ²)^-½) ≤ 1 ⟺ MᴴDM + j(GM − MᴴG) ≤ β²D. Returns
/// (σ̄ − 1) divided by its rounding allowance (~ 64 (n + 4) eps cond(D block) ‖X̂ − jĜ‖ ‖(β²I + Ĝ²)^-½‖):
/// ≤ 1 means that β is verified, +inf that D is not positive definite. Every bound returned by
/// mu_upper_mixed, mu_upper_complex, mu_bounds and mu_sweep has passed it (or the call throws
/// NumericalFailure: a certificate that does not verify is refused, never returned).
/// \throws InvalidArgument on dimensions or unless β > 0 is finite.
double mu_upper_certificate_check(const MatrixXcd& M, const BlockStructure& s, const MatrixXcd& D, const MatrixXcd& G,
                                  double beta);

/// Frequency grid: n_base log points in [10^lo, 10^hi] plus, around every pole of \p sys with
/// damping below \p damping_threshold, n_mode points spread over ± 30 half-bandwidths
/// (|Re p|) around |Im p| (denser at the centre). Sorted, duplicates removed.
std::vector<double> mu_frequency_grid(const StateSpace& sys, double lo_exp, double hi_exp, std::size_t n_base,
                                      double damping_threshold = 0.05, std::size_t n_mode = 60);

struct MuSweep {
    std::vector<double> w;
    std::vector<MuBounds> bounds;
    double peak_upper = 0.0, peak_lower = 0.0, peak_upper_complex = 0.0;
    double w_peak_upper = 0.0, w_peak_lower = 0.0;
};

/// Bounds at every grid frequency of M(jω), then golden-section refinement between the
/// neighbours of the largest grid upper bound, of every other grid local maximum of the upper
/// bound (real-parameter μ can have several spikes narrower than the grid spacing, and the
/// highest need not sit beside the largest grid value) except those below the floor
/// (upper_floor_rel) or rising above their lower neighbour by no more than the stopping gap
/// gap_tol·(peak lower), and of the largest grid lower bound (refined points are appended
/// and the result re-sorted). The peak is the largest value over the grid and the refined
/// points: a spike with no local maximum of the grid beside it can still be missed, which
/// is what a brute-force margin (rs_margin_bruteforce) checks independently.
/// \throws NumericalFailure when an upper certificate does not verify
///         (mu_upper_certificate_check) or a lower bound exceeds an upper bound.
MuSweep mu_sweep(const StateSpace& M, const BlockStructure& s, const std::vector<double>& w, const MuOptions& o = {});

/// Brute-force robust-stability margin for real parameters: the largest k such that
/// abscissa(δ) < 0 for every δ with ‖δ‖∞ ≤ k, found along rays from δ = 0 through the
/// boundary of the unit box (first sign change on a scan of k ∈ (0, k_hi], then bisection),
/// the worst ray refined by golden section. For Fig. 9, μ_peak = 1/k_max.
struct RayMargin {
    double k_max = 0.0;      ///< +inf if no instability up to k_hi on any ray
    VectorXd worst_delta;    ///< δ at k_max on the worst ray
    long evaluations = 0;
};
/// \param abscissa  max Re of the closed-loop eigenvalues at δ (n_params entries)
/// \throws InvalidArgument unless n_params is 1 or 2, n_rays ≥ 4, k_hi > 0;
///         NumericalFailure if the nominal point is unstable.
RayMargin rs_margin_bruteforce(const std::function<double(const VectorXd&)>& abscissa, Index n_params, int n_rays,
                               double k_hi, int n_scan = 60);

}  // namespace dobshape
