#include "synthesis/loop_shaping_discrete.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "core/numeric.hpp"
#include "linalg/dense.hpp"
#include "lti/interconnect.hpp"
#include "synthesis/loop_shaping.hpp"

namespace dobshape {

namespace {

using numeric::kEps;  // machine epsilon (core/numeric.hpp)
/// SLICOT SB10ZD's default TOL: a matrix with 1-norm rcond below √eps is "singular to working
/// precision" (more than half of the digits of what is computed with its inverse are lost).
const double kTol = std::sqrt(kEps);

std::string fmt(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.6g", v);
    return b;
}

double norm1(const MatrixXd& M) { return M.rows() == 0 ? 0.0 : M.cwiseAbs().colwise().sum().maxCoeff(); }

/// Exact 1-norm reciprocal condition number 1 / (‖M‖₁ ‖M⁻¹‖₁) (0 if M is singular); the
/// quantity LAPACK's xGECON/xSYCON estimate (they may overestimate it, never underestimate it
/// by more than the estimator's slack), formed exactly here because the matrices are small.
double rcond1(const MatrixXd& M, MatrixXd* inverse = nullptr) {
    if (M.rows() == 0) return 1.0;
    const dense::FullPivLU<MatrixXd> lu(M);
    if (!lu.isInvertible()) return 0.0;
    const MatrixXd Mi = lu.inverse();
    if (inverse) *inverse = Mi;
    const double d = norm1(M) * norm1(Mi);
    return d > 0.0 && std::isfinite(d) ? 1.0 / d : 0.0;
}

/// V f(Λ) Vᵀ of a symmetric positive definite matrix.
MatrixXd spd_function(const MatrixXd& M, double power) {
    dense::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (M + M.transpose()));
    return es.eigenvectors() * es.eigenvalues().array().pow(power).matrix().asDiagonal() * es.eigenvectors().transpose();
}

double spectral_radius(const MatrixXd& M) {
    if (M.rows() == 0) return 0.0;
    dense::EigenSolver<MatrixXd> es(M, false);
    if (es.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
    return es.eigenvalues().cwiseAbs().maxCoeff();
}

/// Relative residual of X in X = AᵀXA + Q − (S + AᵀXB)(R + BᵀXB)⁻¹(Sᵀ + BᵀXA).
double third_residual(const MatrixXd& A, const MatrixXd& Bx, const MatrixXd& Qx, const MatrixXd& Rx, const MatrixXd& Sx,
                      const MatrixXd& X) {
    return dare_residual(A, Bx, Qx, Rx, Sx, X);
}

/// Square, Schur stable, minimum phase (zeros strictly inside the unit circle), minimal; a
/// static continuous gain is returned as the same gain at Ts.
StateSpace discrete_weight(const StateSpace& W, double Ts, const char* name) {
    const std::string n = name;
    if (W.nu() != W.ny()) throw InvalidArgument("ncfsyn: weight " + n + " must be square");
    if (W.nx() == 0) return StateSpace::gain(W.D, Ts);
    if (W.is_continuous())
        throw InvalidArgument("ncfsyn: weight " + n + " is continuous-time with dynamics; for a discrete plant (Ts = " +
                              fmt(Ts) + " s) it must be discrete with the same sample time, or a static gain");
    if (W.Ts != Ts)
        throw InvalidArgument("ncfsyn: weight " + n + " has sample time " + fmt(W.Ts) + " s, the plant " + fmt(Ts) +
                              " s (they must be equal)");
    if (!W.is_stable()) throw InvalidArgument("ncfsyn: weight " + n + " is not Schur stable (the method needs stable weights)");
    const VectorXcd z = transmission_zeros(W);
    for (Index i = 0; i < z.size(); ++i)
        if (!(std::abs(z[i]) < 1.0))
            throw InvalidArgument("ncfsyn: weight " + n +
                                  " is not minimum phase (a zero on or outside the unit circle); the method needs "
                                  "stable, minimum-phase weights");
    const MinrealResult m = minreal(W);
    if (m.sys.nx() != W.nx())
        throw InvalidArgument("ncfsyn: weight " + n + " is not minimal (" + std::to_string(W.nx() - m.sys.nx()) +
                              " uncontrollable/unobservable state(s))");
    return W;
}

}  // namespace

double closed_loop_spectral_radius(const StateSpace& G, const StateSpace& K) {
    if (G.Ts != K.Ts) throw InvalidArgument("closed_loop_spectral_radius: sample times differ");
    if (K.nu() != G.ny() || K.ny() != G.nu()) throw InvalidArgument("closed_loop_spectral_radius: K must be nu x ny of G");
    const Index n = G.nx(), nk = K.nx(), m = G.nu();
    MatrixXd E;
    const MatrixXd IDkD = MatrixXd::Identity(m, m) - K.D * G.D;
    if (!(rcond1(IDkD, &E) > kTol))
        throw NumericalFailure("closed loop: I - Dk D is singular (rcond " + fmt(rcond1(IDkD)) + "): the loop is ill-posed");
    const MatrixXd EDkC = E * K.D * G.C, ECk = E * K.C;
    MatrixXd Acl(n + nk, n + nk);
    Acl << G.A + G.B * EDkC, G.B * ECk, K.B * (G.C + G.D * EDkC), K.A + K.B * G.D * ECk;
    // a power-of-two balancing (an exact similarity) before the eigenvalues: the plant and the
    // controller may be scaled very differently
    return spectral_radius(balance(StateSpace(Acl, MatrixXd::Zero(n + nk, 0), MatrixXd::Zero(0, n + nk),
                                              MatrixXd::Zero(0, 0), G.Ts)).A);
}

//! [discrete_mcfarlane_glover]
DiscreteMcFarlaneGlover discrete_mcfarlane_glover(const StateSpace& Gs, double factor) {
    if (Gs.is_continuous()) throw InvalidArgument("discrete_mcfarlane_glover: the shaped plant must be discrete-time");
    if (Gs.nx() == 0) throw InvalidArgument("discrete_mcfarlane_glover: the shaped plant has no states");
    if (!std::isfinite(factor) || factor < 1.0)
        throw InvalidArgument("discrete_mcfarlane_glover: factor must be >= 1, got " + fmt(factor));
    const Index n = Gs.nx(), m = Gs.nu(), p = Gs.ny();
    const MatrixXd& A = Gs.A;
    const MatrixXd& B = Gs.B;
    const MatrixXd& C = Gs.C;
    const MatrixXd& D = Gs.D;
    const bool d_zero = (D.array() == 0.0).all();  // the dispatch of Octave's ncfsyn: any nonzero entry
    const MatrixXd Ip = MatrixXd::Identity(p, p), Im = MatrixXd::Identity(m, m), In = MatrixXd::Identity(n, n);

    DiscreteMcFarlaneGlover r;
    r.formula = d_zero ? "SB10KD" : "SB10ZD";
    // P and Q: the two DAREs of the normalized coprime factors (and the Hankel-norm route).
    r.ncf = discrete_ncf_margin(Gs);
    const MatrixXd& P = r.ncf.X;
    const MatrixXd& Q = r.ncf.Z;
    double lmax = 0.0;  // largest real part of the eigenvalues of QP (real and >= 0 in exact arithmetic)
    {
        dense::EigenSolver<MatrixXd> es(Q * P, false);
        if (es.info() != Eigen::Success) throw NumericalFailure("discrete_mcfarlane_glover: eigenvalues of QP did not converge");
        for (Index i = 0; i < n; ++i) lmax = std::max(lmax, es.eigenvalues()[i].real());
    }
    r.gamma_min = std::sqrt(1.0 + lmax);
    r.gamma = factor * r.gamma_min;
    const double g2 = r.gamma * r.gamma;

    const MatrixXd R1 = Ip + D * D.transpose(), R2 = Im + D.transpose() * D;
    const MatrixXd R1isqrt = spd_function(R1, -0.5), R2isqrt = spd_function(R2, -0.5);
    const MatrixXd W = R1 + C * Q * C.transpose();  // R1 + C Q Cᵀ, symmetric positive definite
    const MatrixXd Z2inv = spd_function(W, 0.5);    // Z2 = W^{-1/2}
    const MatrixXd Winv = spd_function(W, -1.0);
    const MatrixXd H = -(A * Q * C.transpose() + B * D.transpose()) * Winv;

    // Rx, Bx, Sx of the third Riccati equation (p + m columns: the first p for the output channel).
    MatrixXd Rx = MatrixXd::Zero(p + m, p + m);
    Rx.topLeftCorner(p, p) = W - g2 * Ip;
    Rx.topRightCorner(p, m) = Z2inv * R1isqrt * D;
    Rx.bottomLeftCorner(m, p) = Rx.topRightCorner(p, m).transpose();
    Rx.bottomRightCorner(m, m) = Im;
    Rx = (0.5 * (Rx + Rx.transpose())).eval();
    MatrixXd Bx(n, p + m), Sx(n, p + m);
    Bx << -H * Z2inv, B * R2isqrt;
    Sx << C.transpose() * Z2inv, C.transpose() * R1isqrt * D;
    const MatrixXd Qx = C.transpose() * C;

    // Route 1, SB10KD: the DARE with the indefinite Rx.
    DareOptions dopt;
    dopt.indefinite_r = true;
    r.dare_x = dare(A, Bx, Qx, Rx, Sx, dopt);
    // Route 2, SB10ZD: X = ((γ² − 1) I − P Q)⁻¹ γ² P.
    MatrixXd Xc;
    {
        const MatrixXd Gm = (g2 - 1.0) * In - P * Q;
        r.rcond_gamma = rcond1(Gm);
        r.closed_form_ok = r.rcond_gamma >= kTol;
        if (r.closed_form_ok) {
            Xc = dense::FullPivLU<MatrixXd>(Gm).solve(g2 * P);
            Xc = (0.5 * (Xc + Xc.transpose())).eval();
        }
    }
    if (d_zero) {
        if (!r.dare_x.ok)
            throw NumericalFailure("discrete_mcfarlane_glover (SB10KD): the third Riccati equation (indefinite Rx) at gamma = " +
                                   fmt(r.gamma) + " has no verified stabilizing solution: " + r.dare_x.failure +
                                   (factor < 1.0 + 1e-6 ? " (gamma_factor is at or very near 1: the optimum is singular)" : ""));
        r.X = r.dare_x.X;
    } else {
        if (!r.closed_form_ok)
            throw NumericalFailure("discrete_mcfarlane_glover (SB10ZD): (gamma^2 - 1) I - P Q is singular to working "
                                   "precision (rcond " + fmt(r.rcond_gamma) + " < sqrt(eps)): gamma = " + fmt(r.gamma) +
                                   " is too close to gamma_min = " + fmt(r.gamma_min));
        r.X = Xc;
    }
    r.x_routes_rel_difference = (r.dare_x.ok && r.closed_form_ok)
                                    ? (r.dare_x.X - Xc).norm() / std::max(r.X.norm(), std::numeric_limits<double>::min())
                                    : std::numeric_limits<double>::quiet_NaN();
    r.x_rel_residual = third_residual(A, Bx, Qx, Rx, Sx, r.X);
    r.Rx = Rx;
    r.Bx = Bx;
    r.Sx = Sx;
    const MatrixXd& X = r.X;

    // F = −(Rx + BxᵀXBx)⁻¹(Sxᵀ + BxᵀXA).
    const MatrixXd BxX = Bx.transpose() * X;
    MatrixXd Rxx = Rx + BxX * Bx;
    Rxx = (0.5 * (Rxx + Rxx.transpose())).eval();
    r.rcond_rx = rcond1(Rxx);
    if (!(r.rcond_rx >= kTol))
        throw NumericalFailure("discrete_mcfarlane_glover (" + r.formula + "): Rx + Bx' X Bx is singular to working precision "
                               "(rcond " + fmt(r.rcond_rx) + " < sqrt(eps))");
    const MatrixXd F = -dense::FullPivLU<MatrixXd>(Rxx).solve(Sx.transpose() + BxX * A);
    const MatrixXd F1 = F.topRows(p), F2 = F.bottomRows(m);

    // D̂k = (R2 + BᵀXB)⁻¹(BᵀXH − Dᵀ), positive definite for X ≥ 0.
    const MatrixXd BtX = B.transpose() * X;
    const dense::LLT<MatrixXd> R2x(0.5 * (R2 + BtX * B + (R2 + BtX * B).transpose()));
    if (R2x.info() != Eigen::Success)
        throw NumericalFailure("discrete_mcfarlane_glover (" + r.formula + "): R2 + B' X B is not positive definite (X is not "
                               "positive semidefinite)");
    const MatrixXd Dh = R2x.solve(BtX * H - D.transpose());
    const MatrixXd Bh = -H + B * Dh;
    const MatrixXd Ch = R2isqrt * F2 - Dh * (C + Z2inv * F1);
    const MatrixXd Ah = A + H * C + B * Ch;
    if (d_zero) {
        r.K = StateSpace(Ah, Bh, Ch, Dh, Gs.Ts);
    } else {
        MatrixXd M6i, M5i;
        r.rcond_im_dk_d = rcond1(Im + Dh * D, &M6i);
        r.rcond_ip_d_dk = rcond1(Ip + D * Dh, &M5i);
        if (!(r.rcond_im_dk_d >= kTol) || !(r.rcond_ip_d_dk >= kTol))
            throw NumericalFailure("discrete_mcfarlane_glover (SB10ZD): I + Dk D or I + D Dk is singular to working precision "
                                   "(rcond " + fmt(r.rcond_im_dk_d) + ", " + fmt(r.rcond_ip_d_dk) + " < sqrt(eps))");
        const MatrixXd Ck = M6i * Ch, Dk = M6i * Dh;
        r.K = StateSpace(Ah - Bh * D * Ck, Bh * M5i, Ck, Dk, Gs.Ts);
    }
    r.closed_loop_radius = closed_loop_spectral_radius(Gs, r.K);
    if (!(r.closed_loop_radius < 1.0))
        throw NumericalFailure("discrete_mcfarlane_glover (" + r.formula + "): the closed loop of the shaped plant and the "
                               "controller (positive feedback) is not Schur stable (spectral radius " +
                               fmt(r.closed_loop_radius) + ")");
    return r;
}
//! [discrete_mcfarlane_glover]

LoopShapingDesign ncfsyn_discrete(const StateSpace& G, const StateSpace& W1_in, const StateSpace& W2_in,
                                  const LoopShapingOptions& opts) {
    if (!std::isfinite(opts.gamma_factor) || opts.gamma_factor < 1.0)
        throw InvalidArgument("ncfsyn: gamma_factor must be >= 1 (gamma = factor * gamma_min), got " + fmt(opts.gamma_factor));
    if (G.is_continuous()) throw InvalidArgument("ncfsyn_discrete: the plant must be discrete-time (Ts > 0)");
    if (W1_in.nu() != G.nu())
        throw InvalidArgument("ncfsyn: W1 must be " + std::to_string(G.nu()) + "x" + std::to_string(G.nu()) +
                              " (plant inputs), is " + std::to_string(W1_in.ny()) + "x" + std::to_string(W1_in.nu()));
    if (W2_in.nu() != G.ny())
        throw InvalidArgument("ncfsyn: W2 must be " + std::to_string(G.ny()) + "x" + std::to_string(G.ny()) +
                              " (plant outputs), is " + std::to_string(W2_in.ny()) + "x" + std::to_string(W2_in.nu()));
    const StateSpace W1 = discrete_weight(W1_in, G.Ts, "W1");
    const StateSpace W2 = discrete_weight(W2_in, G.Ts, "W2");
    LoopShapingDesign d;
    d.Gs = balance(series(series(W1, G), W2));  // Eq. (12): Gs = W2 G W1
    if (d.Gs.nx() == 0) throw InvalidArgument("ncfsyn: the shaped plant W2 G W1 has no states (nothing to design for)");
    DiscreteMcFarlaneGlover k = discrete_mcfarlane_glover(d.Gs, opts.gamma_factor);  // steps ③, ④
    d.margin.gamma_min = k.gamma_min;
    d.margin.eps_max = 1.0 / k.gamma_min;
    d.margin.X = k.ncf.X;
    d.margin.Z = k.ncf.Z;
    d.margin.R = MatrixXd::Identity(G.ny(), G.ny()) + d.Gs.D * d.Gs.D.transpose();
    d.margin.S = MatrixXd::Identity(G.nu(), G.nu()) + d.Gs.D.transpose() * d.Gs.D;
    d.gamma = k.gamma;
    d.K_inf = k.K;
    d.K = balance(series(series(W2, d.K_inf), W1));  // step ⑤: K = W1 K∞ W2
    const double rho = closed_loop_spectral_radius(G, d.K);
    if (!(rho < 1.0))
        throw NumericalFailure("ncfsyn: the closed loop of the plant and K = W1 K_inf W2 (positive feedback) is not Schur "
                               "stable (spectral radius " + fmt(rho) + ")");
    d.discrete = std::move(k);
    return d;
}

}  // namespace dobshape
