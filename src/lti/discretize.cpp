#include "lti/discretize.hpp"

#include <cmath>
#include <complex>
#include <string>

#include <unsupported/Eigen/MatrixFunctions>

#include "linalg/balance.hpp"
#include "linalg/dense.hpp"
#include "linalg/schur.hpp"
#include "lti/interconnect.hpp"

namespace dobshape {

namespace {

void require_continuous(const StateSpace& G, const char* who) {
    if (!G.is_continuous()) throw InvalidArgument(std::string(who) + ": the model must be continuous (Ts = 0)");
}

void require_sample_time(double Ts, const char* who) {
    if (!std::isfinite(Ts) || Ts <= 0.0) throw InvalidArgument(std::string(who) + ": Ts must be finite and positive");
}

/// Orthonormal real basis of span(Re U, Im U) of dimension k (U spans a conjugate-closed
/// invariant subspace, so that real span has dimension exactly k).
MatrixXd real_basis(const MatrixXcd& U, Index k) {
    const Index n = U.rows();
    MatrixXd W(n, 2 * U.cols());
    W << U.real(), U.imag();
    const MatrixXd Q = dense::colpiv_qr_q_leading(W, k);
    return Q;
}

}  // namespace

StateSpace c2d_zoh(const StateSpace& G, double Ts) {
    require_continuous(G, "c2d_zoh");
    require_sample_time(Ts, "c2d_zoh");
    const Index n = G.nx(), m = G.nu();
    if (n == 0) return StateSpace(G.A, G.B, G.C, G.D, Ts);
    // Exact power-of-two state scaling x = diag(d) z.
    const VectorXd d = balance_scaling(G.A);
    MatrixXd M = MatrixXd::Zero(n + m, n + m);
    M.topLeftCorner(n, n) = apply_balance(G.A, d) * Ts;
    M.topRightCorner(n, m) = d.cwiseInverse().asDiagonal() * G.B * Ts;
    const MatrixXd E = M.exp();
    if (!E.allFinite()) throw NumericalFailure("c2d_zoh: the matrix exponential overflowed (unstable mode with |lambda| Ts too large)");
    const MatrixXd Ad = d.asDiagonal() * E.topLeftCorner(n, n) * d.cwiseInverse().asDiagonal();
    const MatrixXd Bd = d.asDiagonal() * E.topRightCorner(n, m);
    return StateSpace(Ad, Bd, G.C, G.D, Ts);
}

StateSpace c2d_tustin(const StateSpace& G, double Ts, double prewarp_rad_s) {
    require_continuous(G, "c2d_tustin");
    require_sample_time(Ts, "c2d_tustin");
    if (!std::isfinite(prewarp_rad_s) || prewarp_rad_s < 0.0)
        throw InvalidArgument("c2d_tustin: the prewarping frequency must be finite and >= 0");
    if (prewarp_rad_s >= M_PI / Ts) throw InvalidArgument("c2d_tustin: the prewarping frequency must be below Nyquist (pi/Ts)");
    const double c = prewarp_rad_s > 0.0 ? prewarp_rad_s / std::tan(prewarp_rad_s * Ts / 2.0) : 2.0 / Ts;
    const double alpha = 1.0 / c;
    const Index n = G.nx();
    if (n == 0) return StateSpace(G.A, G.B, G.C, G.D, Ts);
    const VectorXd d = balance_scaling(G.A);
    const MatrixXd Ab = apply_balance(G.A, d);
    const MatrixXd Bb = d.cwiseInverse().asDiagonal() * G.B;
    const MatrixXd Cb = G.C * d.asDiagonal();
    const MatrixXd I = MatrixXd::Identity(n, n);
    const dense::PartialPivLU<MatrixXd> lu(I - alpha * Ab);
    // rcond estimate of I − αA: a pole at s = c makes it singular.
    const double rc = lu.rcond();
    if (!(rc > 1e3 * std::numeric_limits<double>::epsilon()))
        throw NumericalFailure("c2d_tustin: I - A/c is singular (a pole at s = c = " + std::to_string(c) + ")");
    const MatrixXd Minv = lu.solve(I);  // M = (I − αA)⁻¹, n small
    const MatrixXd Ad = Minv * (I + alpha * Ab);
    const MatrixXd MB = Minv * Bb;
    const MatrixXd CM = Cb * Minv;
    const MatrixXd Bd = 2.0 * alpha * MB;
    const MatrixXd Dd = G.D + alpha * Cb * MB;
    // back to the caller's coordinates (exact: powers of two)
    return StateSpace(d.asDiagonal() * Ad * d.cwiseInverse().asDiagonal(), d.asDiagonal() * Bd,
                      CM * d.cwiseInverse().asDiagonal(), Dd, Ts);
}

ResidualizationResult residualize_fast_modes(const StateSpace& G0, double w_cut) {
    require_continuous(G0, "residualize_fast_modes");
    if (!std::isfinite(w_cut) || w_cut <= 0.0) throw InvalidArgument("residualize_fast_modes: w_cut must be finite and positive");
    ResidualizationResult res;
    if (G0.nx() == 0) {
        res.sys = G0;
        return res;
    }
    const StateSpace G = balance(G0);
    const Index n = G.nx();
    auto is_slow = [w_cut](std::complex<double> l) { return std::abs(l) <= w_cut; };
    auto is_fast = [w_cut](std::complex<double> l) { return std::abs(l) > w_cut; };
    const OrderedSchur slow = ordered_schur_real(G.A, is_slow);
    const Index k = slow.selected;
    res.removed_poles = slow.T.diagonal().tail(n - k);
    for (Index i = 0; i < res.removed_poles.size(); ++i)
        if (!(res.removed_poles[i].real() < 0.0))
            throw InvalidArgument("residualize_fast_modes: a fast mode is not stable (Re lambda >= 0); cannot residualize");
    if (k == n) {
        res.sys = G0;
        return res;
    }
    if (k == 0) {
        // everything is fast: the model becomes its DC gain
        const MatrixXd Dr = G.D - G.C * dense::FullPivLU<MatrixXd>(G.A).solve(G.B);
        res.sys = StateSpace(MatrixXd::Zero(0, 0), MatrixXd::Zero(0, G.nu()), MatrixXd::Zero(G.ny(), 0), Dr);
        return res;
    }
    const OrderedSchur fast = ordered_schur_real(G.A, is_fast);
    if (fast.selected != n - k)
        throw NumericalFailure("residualize_fast_modes: the two Schur forms disagree on the number of fast modes");
    MatrixXd T(n, n);
    T << real_basis(slow.U.leftCols(k), k), real_basis(fast.U.leftCols(n - k), n - k);
    const dense::JacobiSVD<MatrixXd> svd(T);
    res.basis_condition = svd.singularValues()(0) / svd.singularValues()(n - 1);
    if (!(res.basis_condition < 1e10))
        throw NumericalFailure("residualize_fast_modes: slow and fast invariant subspaces are nearly parallel (condition " +
                               std::to_string(res.basis_condition) + ")");
    const dense::PartialPivLU<MatrixXd> lu(T);
    const MatrixXd At = lu.solve(G.A * T);
    const MatrixXd Bt = lu.solve(G.B);
    const MatrixXd Ct = G.C * T;
    const Index f = n - k;
    const MatrixXd Af = At.bottomRightCorner(f, f);
    const dense::PartialPivLU<MatrixXd> luf(Af);
    const MatrixXd Dr = G.D - Ct.rightCols(f) * luf.solve(Bt.bottomRows(f));
    res.sys = StateSpace(At.topLeftCorner(k, k), Bt.topRows(k), Ct.leftCols(k), Dr);
    return res;
}

}  // namespace dobshape
