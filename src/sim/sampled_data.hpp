#pragma once
/// \file sampled_data.hpp
/// \brief Time-domain simulation of the loop of Fig. 3 (Sec. 4): a continuous plant under
///        zero-order hold with a discrete controller u = K [r; y] (positive feedback in y),
///        an output disturbance added to y, and a reference r; plus the continuous-time
///        simulation of the same loop as a cross-check.
///
/// Sampled-data loop, sample k (t_k = k Ts), plant P = (A_p, B_p, C_p, 0) discretized by ZOH:
/// \f[ y_k = C_p x_{p,k} + d_k,\quad u_k = C_c x_{c,k} + D_c [r_k; y_k],\quad
///     x_{c,k+1} = A_c x_{c,k} + B_c [r_k; y_k],\quad x_{p,k+1} = A_{pd} x_{p,k} + B_{pd} u_k. \f]
/// u_k is held over [t_k, t_{k+1}) (no computation delay, as a discretized controller assumes).
///
/// Continuous cross-check: the continuous closed loop (e.g. dob_closed_loop(G, K), inputs
/// [r; d], outputs [y; u]) driven by r and d held constant over each sample (or each of
/// `substeps` sub-intervals) is integrated *exactly* by its ZOH discretization; at the sample
/// instants it differs from the sampled-data loop only by the controller's sampling.
///
/// Exogenous signals are produced on the fly by a callback, and only every `decimation`-th
/// sample is recorded, so memory is linear in the samples kept, not in the steps taken; the
/// recursion itself allocates nothing per step.
///
/// Fast recursion (simulate()): the loop is advanced as the discrete closed loop
/// \f$ z_{k+1} = \tilde A z_k + \tilde B [r_k; d_k] \f$, \f$ [y_k; u_k] = \tilde C z_k + D [r_k; d_k] \f$,
/// in real modal coordinates \f$ x = T z \f$, \f$ \tilde A = T^{-1} A_{cl} T \f$ block diagonal
/// (1×1 blocks for real eigenvalues, \f$ [a\ b; -b\ a] \f$ for \f$ a \pm jb \f$), so each step
/// costs O(n) instead of O(n²); outputs are formed only at the recorded samples. The modal
/// basis is used only when it is well conditioned (κ(T) ≤ 1e6, so the rounding it adds stays
/// below κ·eps ≈ 2e-10 relative, far under any printed digit) and the eigen-decomposition
/// residual is at rounding level; otherwise T = I (the dense closed loop).
/// simulate_reference() is the plain sequential recursion (plant and controller updated in
/// turn) kept as the cross-check.
#include <functional>
#include <vector>

#include "lti/state_space.hpp"

namespace dobshape {

/// Fills r (reference, size ny) and d (output disturbance, size ny) for sample k.
using ExogenousInputs = std::function<void(Index k, Eigen::Ref<VectorXd> r, Eigen::Ref<VectorXd> d)>;

/// Decimated record of a simulation: column j is sample k = j·decimation (t = k Ts).
struct SimulationRecord {
    std::vector<double> t;  ///< [s]
    MatrixXd y;             ///< measured output incl. disturbance (ny × kept)
    MatrixXd u;             ///< control input (nu × kept)
    MatrixXd r;             ///< reference (ny × kept)
    MatrixXd d;             ///< output disturbance (ny × kept)
    Index kept() const { return static_cast<Index>(t.size()); }
};

/// A continuous plant under ZOH with a discrete controller (see the file comment).
class SampledDataLoop {
public:
    /// \param plant continuous, strictly proper (D = 0, else the loop is algebraic)
    /// \param controller discrete, inputs [r; y] (2 ny), outputs u (nu), e.g. the Tustin form
    ///        of dob_controller(); its Ts is the loop's sample time.
    /// \throws InvalidArgument on wrong time domains or dimensions, or D_p ≠ 0.
    SampledDataLoop(const StateSpace& plant, const StateSpace& controller);

    double sample_time() const { return Kd_.Ts; }
    const StateSpace& plant_zoh() const { return Pd_; }
    const StateSpace& controller() const { return Kd_; }

    /// The discrete closed loop, states [x_p; x_c], inputs [r; d], outputs [y; u]. Its
    /// eigenvalues decide stability (all |λ| < 1).
    StateSpace closed_loop() const;

    /// Runs `steps` samples from zero initial state.
    /// \throws InvalidArgument if steps < 1 or decimation < 1.
    SimulationRecord simulate(Index steps, const ExogenousInputs& w, Index decimation = 1) const;

    /// The same run by the plain sequential recursion (no change of coordinates; O(n²) per
    /// step). Agrees with simulate() to rounding; kept as its cross-check.
    SimulationRecord simulate_reference(Index steps, const ExogenousInputs& w, Index decimation = 1) const;

    /// True if simulate() runs in modal coordinates (false: dense closed loop, T = I).
    bool uses_modal_form() const { return modal_; }

private:
    void build_fast_recursion();

    StateSpace Pd_, Kd_;
    // Fast recursion (see the file comment): z = [real modes (nr); Re parts (npair); Im parts (npair)].
    bool modal_ = false;
    Index nr_ = 0, npair_ = 0;
    VectorXd lam_;        ///< real eigenvalues (nr), or unused when !modal_
    VectorXd pa_, pb_;    ///< pair blocks [a b; -b a] (npair each)
    MatrixXd Adense_;     ///< closed-loop A when !modal_
    MatrixXd Bt_;         ///< T^{-1} B_cl (n × 2ny)
    MatrixXd Ct_, Dcl_;   ///< C_cl T ((ny+nu) × n), D_cl
};

/// \brief Continuous-time simulation of a closed loop with inputs [r; d] (ny + ny) and outputs
/// [y; u] (ny + nu): r_k, d_k are held over [t_k, t_{k+1}), t_k = k Ts, and the loop is
/// advanced exactly by c2d_zoh at step Ts/substeps (the inputs are piecewise constant, so the
/// result is exact at every sub-step whatever the stiffness). The record holds the sample
/// instants t_k.
/// \throws InvalidArgument if the loop is not continuous, the sizes do not fit ny, or
///         Ts, steps, substeps or decimation are not positive.
SimulationRecord simulate_continuous_loop(const StateSpace& closed_loop, Index ny, double Ts, Index steps,
                                          const ExogenousInputs& w, Index decimation = 1, Index substeps = 1);

}  // namespace dobshape
