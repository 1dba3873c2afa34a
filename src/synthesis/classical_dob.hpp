#pragma once
/// \file classical_dob.hpp
/// \brief The classical disturbance observer used as a baseline: a binomial Q-filter with a
///        time constant τ and the nominal-inverse DOB structure of Fig. 1(b).
///
/// Mathematics. The binomial Q-filter of order n and relative degree r (1 ≤ r ≤ n) is
///     Q_{n,r}(s) = Σ_{k=0}^{n−r} C(n,k) (τs)^k / (τs + 1)^n ,
/// i.e. the first n − r + 1 terms of the binomial expansion of (τs + 1)^n over (τs + 1)^n.
/// Hence Q(0) = 1 exactly (both constant terms are 1), and
///     1 − Q_{n,r}(s) = Σ_{k=n−r+1}^{n} C(n,k) (τs)^k / (τs + 1)^n ,
/// which vanishes at s = 0 to order n − r + 1. (n = 3, r = 2 is Q = (3τs + 1)/(τs + 1)^3,
/// the filter recommended for second-order plants.) |Q(jω)| depends on ωτ only, so the
/// −3 dB frequency is x_c/τ with x_c a constant of (n, r): the first ωτ at which |Q| drops to
/// 1/√2 (Q_{n,r} with r < n peaks above 1 first), the same definition as minus3db_frequency().
///
/// The classical DOB (Fig. 1(b) of the paper; u_x = K_x (y − r) from the outer controller,
/// positive feedback):
///     u = (1 − Q)⁻¹ (u_x − Q P_n⁻¹ y),
/// realizable when Q P_n⁻¹ is proper: relative degree of Q ≥ that of P_n. P_n must be
/// minimum phase (its zeros become hidden closed-loop modes). For the nominal plant G = P_n
/// the output sensitivity is S = (1 − Q)(1 − G K_x)⁻¹ and the closed-loop characteristic
/// polynomial is den(Q)·(den(G)den(K_x) − num(G)num(K_x)): the loop is nominally stable iff
/// the K_x loop is.
///
/// Usage:
/// \code
/// const double tau = binomial_q_tau_for_cutoff(3, 2, 50.0);   // −3 dB at 50 Hz
/// const Zpk Q = binomial_q_zpk(3, 2, tau);
/// const StateSpace C = classical_dob_controller(to_zpk(P_n_tf), Q, K_x);  // inputs [r; y] → u
/// \endcode
/// Cost: polynomial products of degree ≤ n + deg P_n and one sectioned realization.
/// Source: the binomial Q family and the nominal-inverse structure as in Choi et al. (2003);
/// the sensitivity and characteristic-polynomial identities above follow by direct algebra.
#include "lti/state_space.hpp"
#include "lti/transfer_function.hpp"

namespace dobshape {

/// Q_{n,r}(s) with time constant τ (see the file comment).
/// \throws InvalidArgument unless 1 ≤ r ≤ n ≤ 20 and τ is finite and > 0.
TransferFunction binomial_q(int n, int r, double tau);
/// The same filter as zeros/poles/gain with the n-fold pole at −1/τ exact (root finding on
/// (τs + 1)^n would lose about a third of the digits to the multiple root).
Zpk binomial_q_zpk(int n, int r, double tau);
/// 1 − Q_{n,r} as a transfer function from the exact difference of the coefficients
/// Σ_{k>n−r} C(n,k)(τs)^k / (τs + 1)^n (no cancellation at low frequency).
TransferFunction binomial_one_minus_q(int n, int r, double tau);

/// x_c = ω_c τ, the normalized −3 dB frequency of Q_{n,r} (first drop of |Q| to 1/√2),
/// by a logarithmic scan of x ∈ [1e-3, 1e3] and bisection to relative 1e-14.
/// \throws InvalidArgument for bad (n, r).
double binomial_q_normalized_cutoff(int n, int r);

/// τ = x_c / (2π f_c): the time constant putting the −3 dB frequency of Q_{n,r} at f_c [Hz].
/// \throws InvalidArgument for bad (n, r) or f_c not finite and > 0.
double binomial_q_tau_for_cutoff(int n, int r, double f_c_hz);

/// Relative degree (deg den − deg num) of a SISO transfer function.
int relative_degree(const TransferFunction& tf);
/// Relative degree (number of poles − number of zeros) of a zpk.
int relative_degree(const Zpk& z);

/// The classical DOB controller with inputs [r; y] and output u (positive feedback):
///     u = (1 − Q)⁻¹ [ K_x (y − r) − Q P_n⁻¹ y ].
/// Realized from zeros and poles: Q P_n⁻¹ has zeros z_Q ∪ p_P and poles p_Q ∪ z_P, and
/// (1 − Q)⁻¹ has zeros p_Q and poles the roots of den(Q) − num(Q); its poles at s = 0 are made
/// exact (the constant term is zero since Q(0) = 1, further trailing coefficients are removed
/// when they are at the rounding level of the two operands, 64 eps (|den_k| + |num_k|)).
/// \throws InvalidArgument if Q(0) ≠ 1 (relative 1e-12), Q is not strictly proper, the
///         relative degree of Q is below that of P_n, P_n has a zero with Re ≥ 0 (not minimum
///         phase), a model is discrete, or K_x is not SISO.
StateSpace classical_dob_controller(const Zpk& P_n, const Zpk& Q, const StateSpace& K_x);

}  // namespace dobshape
