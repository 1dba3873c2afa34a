#include "linalg/dare.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <string>

#include "core/numeric.hpp"
#include "linalg/balance.hpp"
#include "linalg/dense.hpp"
#include "linalg/lyapunov.hpp"
#include "linalg/schur.hpp"

namespace dobshape {

using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using cd = std::complex<double>;

namespace {

using numeric::kEps;  // machine epsilon (core/numeric.hpp)

void check_matrix(const char* name, const MatrixXd& M, Index rows, Index cols, bool symmetric) {
    const std::string nm(name);
    if (M.rows() != rows || M.cols() != cols)
        throw InvalidArgument("dare: " + nm + " must be " + std::to_string(rows) + "x" + std::to_string(cols) + ", got " +
                              std::to_string(M.rows()) + "x" + std::to_string(M.cols()));
    if (!M.allFinite()) throw InvalidArgument("dare: " + nm + " contains NaN or Inf");
    if (symmetric && rows > 0) {
        const double scale = M.cwiseAbs().maxCoeff();
        const double asym = (M - M.transpose()).cwiseAbs().maxCoeff();
        // Same tolerance as care(): loose enough for products such as C^T C formed in floating
        // point, tight enough to catch a wrong matrix.
        if (asym > 1e-10 * scale)
            throw InvalidArgument("dare: " + nm + " must be symmetric (max|" + nm + " - " + nm +
                                  "^T| = " + std::to_string(asym) + ", relative tolerance 1e-10)");
    }
}

struct DareResidual {
    double rel = 0.0;
    MatrixXd R;  ///< the residual matrix
    MatrixXd K;  ///< (R + BᵀXB)⁻¹(BᵀXA + Sᵀ)
    bool ok = true;
};

DareResidual residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& S,
                  const MatrixXd& X) {
    DareResidual r;
    const MatrixXd XA = X * A, XB = X * B;
    const MatrixXd AtXA = A.transpose() * XA;
    MatrixXd T = A.transpose() * XB;  // AᵀXB + S
    if (S.size() > 0) T += S;
    const MatrixXd W = R + B.transpose() * XB;
    const dense::PartialPivLU<MatrixXd> lu(W);
    r.K = lu.solve(T.transpose());
    const MatrixXd TK = T * r.K;
    r.R = AtXA - X - TK + Q;
    const double den = AtXA.norm() + X.norm() + TK.norm() + Q.norm();
    const double num = r.R.norm();
    r.ok = r.R.allFinite();
    r.rel = !r.ok ? std::numeric_limits<double>::infinity()
                  : (den > 0.0 ? num / den : (num > 0.0 ? std::numeric_limits<double>::infinity() : 0.0));
    return r;
}

double spectral_radius(const MatrixXd& M) {
    if (M.rows() == 0) return 0.0;
    dense::EigenSolver<MatrixXd> es(M, false);
    if (es.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
    return es.eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace

double dare_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& S,
                     const MatrixXd& X) {
    return residual(A, B, Q, R, S, X).rel;
}

DareResult dare(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q_in, const MatrixXd& R_in, const MatrixXd& S,
                const DareOptions& opts) {
    if (A.rows() != A.cols())
        throw InvalidArgument("dare: A must be square, got " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()));
    const Index n = A.rows();
    const Index m = B.cols();
    check_matrix("A", A, n, n, false);
    check_matrix("B", B, n, m, false);
    check_matrix("Q", Q_in, n, n, true);
    check_matrix("R", R_in, m, m, true);
    if (S.size() > 0) check_matrix("S", S, n, m, false);
    if (opts.newton_steps < 0) throw InvalidArgument("dare: DareOptions::newton_steps must be >= 0");
    const MatrixXd Q = 0.5 * (Q_in + Q_in.transpose());
    const MatrixXd R = 0.5 * (R_in + R_in.transpose());
    DareResult res;
    // R⁻¹ M: Cholesky for R > 0; for an indefinite R (opts.indefinite_r) the symmetric
    // eigendecomposition R = V Λ Vᵀ, which also gives rcond_r = min|λ| / max|λ|.
    dense::LLT<MatrixXd> Rl;
    dense::SelfAdjointEigenSolver<MatrixXd> Re;
    if (!opts.indefinite_r) {
        Rl.compute(R);
        if (m > 0 && Rl.info() != Eigen::Success) throw InvalidArgument("dare: R must be symmetric positive definite");
    } else if (m > 0) {
        Re.compute(R);
        if (Re.info() != Eigen::Success) {
            res.failure = "eigendecomposition of the indefinite R failed";
            return res;
        }
        const VectorXd al = Re.eigenvalues().cwiseAbs();
        res.rcond_r = al.maxCoeff() > 0.0 ? al.minCoeff() / al.maxCoeff() : 0.0;
        // √eps: see dare.hpp (the reduced data would keep less than half of their digits).
        if (!(res.rcond_r > std::sqrt(kEps))) {
            char b[32];
            std::snprintf(b, sizeof b, "%.3g", res.rcond_r);
            res.failure = std::string("R is (nearly) singular: min|lambda(R)| / max|lambda(R)| = ") + b +
                          " <= sqrt(eps) (the reduction with R^-1 would lose more than half of the digits)";
            return res;
        }
    }
    const auto r_solve = [&](const MatrixXd& Mx) -> MatrixXd {
        if (!opts.indefinite_r) return Rl.solve(Mx);
        const MatrixXd& V = Re.eigenvectors();
        return V * Re.eigenvalues().cwiseInverse().asDiagonal() * (V.transpose() * Mx);
    };

    if (n == 0) {
        res.ok = true;
        res.X = MatrixXd(0, 0);
        res.K = MatrixXd(m, 0);
        res.rcond_u11 = res.rcond_cayley = 1.0;
        res.min_circle_distance = std::numeric_limits<double>::infinity();
        return res;
    }

    // --- reduced data: Ã = A − B R⁻¹ Sᵀ, G = B R⁻¹ Bᵀ, Q̃ = Q − S R⁻¹ Sᵀ ---------------
    MatrixXd At = A, Qt = Q, G = MatrixXd::Zero(n, n);
    if (m > 0) {
        G = B * r_solve(B.transpose());
        G = 0.5 * (G + G.transpose()).eval();
        if (S.size() > 0) {
            At -= B * r_solve(S.transpose());
            Qt -= S * r_solve(S.transpose());
            Qt = 0.5 * (Qt + Qt.transpose()).eval();
        }
    }

    // --- structure-preserving power-of-two scaling (as care()): Ab = D⁻¹ÃD, Gb = D⁻¹GD⁻¹,
    // Qb = DQ̃D; the scaled equation has the solution Xb = D X D.
    VectorXd D = VectorXd::Ones(n);
    if (opts.balance) {
        MatrixXd Mabs(2 * n, 2 * n);
        Mabs << At.cwiseAbs(), G.cwiseAbs(), Qt.cwiseAbs(), At.transpose().cwiseAbs();
        const VectorXd d = balance_scaling(Mabs);
        for (Index i = 0; i < n; ++i) {
            const int e = std::ilogb(d(i)) - std::ilogb(d(n + i));
            D(i) = std::ldexp(1.0, static_cast<int>(std::lround(0.5 * e)));
        }
    }
    const VectorXd Di = D.cwiseInverse();
    const MatrixXd Ab = Di.asDiagonal() * At * D.asDiagonal();
    const MatrixXd Gb = Di.asDiagonal() * G * Di.asDiagonal();
    const MatrixXd Qb = D.asDiagonal() * Qt * D.asDiagonal();

    // --- pencil 𝓛 − λ𝓜 and its Cayley transform ---------------------------------------
    MatrixXd L(2 * n, 2 * n), M(2 * n, 2 * n);
    L << Ab, MatrixXd::Zero(n, n), -Qb, MatrixXd::Identity(n, n);
    M << MatrixXd::Identity(n, n), Gb, MatrixXd::Zero(n, n), Ab.transpose();
    // θ = 0 first (real arithmetic). The solve with 𝓛 + 𝓜 loses log10(1/rcond) digits; below
    // 1e-8 more than half of them are gone, so the rotated transform θ = π/2 (whose singular
    // point λ = −j is a different eigenvalue) is tried and the better conditioned one is kept.
    const dense::PartialPivLU<MatrixXd> lu0(L + M);
    double rcond = lu0.rcond();
    MatrixXcd Hc;
    bool real_path = true;
    if (!(rcond > 1e-8)) {
        const cd c(0.0, 1.0);
        const MatrixXcd Lc = L.cast<cd>(), Mc = M.cast<cd>();
        const dense::PartialPivLU<MatrixXcd> lu1(Lc + c * Mc);
        if (lu1.rcond() > rcond) {
            rcond = lu1.rcond();
            Hc = lu1.solve(Lc - c * Mc);
            real_path = false;
            res.cayley_angle = 0.5 * 3.14159265358979323846;
        }
    }
    res.rcond_cayley = rcond;
    // 16·(2n)·eps: the solve would have no reliable digit (as the U11 test below).
    if (!(rcond > 32.0 * static_cast<double>(n) * kEps)) {
        res.failure = "Cayley transform of the symplectic pencil is singular for both angles (rcond " +
                      std::to_string(rcond) + ")";
        return res;
    }

    OrderedSchur s;
    try {
        const auto stable = [](cd mu) { return mu.real() < 0.0; };
        s = real_path ? ordered_schur_real(lu0.solve(L - M), stable) : ordered_schur(Hc, stable);
    } catch (const NumericalFailure& e) {
        res.failure = std::string("Schur form of the transformed pencil failed: ") + e.what();
        return res;
    }
    res.stable_count = s.selected;
    // Unit-circle test, relative, on μ: |Re μ| ≤ √eps·(1 + |μ|). When the dichotomy is lost,
    // eigenvalue pairs (λ, 1/λ̄) on the circle form 2×2 Jordan blocks that rounding splits by
    // O(√eps) relative, so closer than √eps they cannot be told apart. The threshold is 100×
    // smaller than care()'s on purpose: a sampled plant puts its slow modes ωTs from the
    // circle (Re μ ≈ −ωTs/2: 0.1 rad/s at 40 kHz gives 1.25e-6, below care()'s 1.5e-6), and
    // these are genuine, well-separated simple eigenvalues. Wrong calls are still caught by the
    // U11, residual and closed-loop checks below.
    const double circle_tol = std::sqrt(kEps);
    double min_rel = std::numeric_limits<double>::infinity();
    for (Index i = 0; i < 2 * n; ++i) {
        const cd mu = s.T(i, i);
        min_rel = std::min(min_rel, std::abs(mu.real()) / (1.0 + std::abs(mu)));
    }
    res.min_circle_distance = min_rel;
    if (!(min_rel > circle_tol)) {
        res.failure = "symplectic pencil has eigenvalues on the unit circle (no stabilizing solution)";
        return res;
    }
    if (s.selected != n) {
        res.failure = "symplectic pencil has " + std::to_string(s.selected) + " eigenvalues inside the unit circle, expected " +
                      std::to_string(n) + " (no stabilizing solution)";
        return res;
    }

    // --- X = U21 U11⁻¹ ---------------------------------------------------------------------
    GraphSubspace g = graph_subspace(s.U, n);
    res.rcond_u11 = g.rcond_u11;
    if (!g.ok && opts.indefinite_r) {
        char rc[32];
        std::snprintf(rc, sizeof rc, "%.3g", res.rcond_u11);
        res.failure = std::string("U11 singular (rcond(U11) = ") + rc +
                      "): the stable deflating subspace of the pencil is not a graph, so there is no stabilizing "
                      "solution for this indefinite R (for an H-infinity Riccati equation: gamma is not achieved)";
        return res;
    }
    if (!g.ok) {
        // Checked, not assumed: (A, B) is stabilizable iff every eigenvalue of Ã = A − B R⁻¹ Sᵀ
        // with |λ| ≥ 1 is reached by G = B R⁻¹ Bᵀ (PBH on [Ã − λI, G]; R > 0 so G has the
        // range of B, and the feedback − R⁻¹ Sᵀ does not change stabilizability); only those
        // eigenvalues can violate it, so the test is run on them alone.
        char rc[32];
        std::snprintf(rc, sizeof rc, "%.3g", res.rcond_u11);
        dense::EigenSolver<MatrixXd> es(At, false);
        MatrixXcd P(n, 2 * n);
        MatrixXd AG(n, 2 * n);
        AG << At, G;
        const double scale = AG.norm() > 0.0 ? AG.norm() : 1.0;
        Index outside = 0;
        double worst = std::numeric_limits<double>::infinity();
        for (Index i = 0; i < n && es.info() == Eigen::Success; ++i) {
            const cd l = es.eigenvalues()(i);
            // |λ| ≥ 1 − 100√eps: the circle tolerance of care()'s PBH test (a computed
            // eigenvalue of an ill-conditioned mode is off by O(√eps) relative), so a marginal
            // mode is tested too.
            if (std::abs(l) < 1.0 - 100.0 * std::sqrt(kEps)) continue;
            ++outside;
            P << At.cast<cd>() - l * MatrixXcd::Identity(n, n), G.cast<cd>();
            const double smin = dense::JacobiSVD<MatrixXcd>(P).singularValues()(n - 1) / scale;
            // 100√eps: what σ_min shows for an exactly unreached mode whose computed
            // eigenvalue is off by O(√eps) (as care()).
            if (smin <= 100.0 * std::sqrt(kEps)) {
                char lb[64];
                std::snprintf(lb, sizeof lb, "%.3g%+.3gi", l.real(), l.imag());
                char sb[32];
                std::snprintf(sb, sizeof sb, "%.3g", smin);
                res.failure = std::string("U11 singular (rcond(U11) = ") + rc +
                              "): (A, B) is not stabilizable: the eigenvalue " + lb +
                              " of A - B R^-1 S^T (|lambda| >= 1) is not reached by B (PBH: sigma_min([A - lambda I, "
                              "B R^-1 B^T]) = " + sb + " relative)";
                return res;
            }
            worst = std::min(worst, smin);
        }
        char wb[32];
        std::snprintf(wb, sizeof wb, "%.3g", worst);
        res.failure = std::string("the stabilizing Riccati solution is too ill-conditioned to compute to verified "
                                  "accuracy: rcond(U11) = ") + rc + "; the PBH test finds all " +
                      std::to_string(outside) + " eigenvalue(s) of A - B R^-1 S^T with |lambda| >= 1 reached by B" +
                      (outside > 0 ? std::string(" (smallest relative sigma_min ") + wb + ")" : std::string()) +
                      ", so (A, B) is stabilizable and this is not a stabilizability failure";
        return res;
    }
    res.symmetry_error = g.symmetry_error;
    MatrixXd Xb = std::move(g.X);
    MatrixXd X = Di.asDiagonal() * Xb * Di.asDiagonal();
    X = 0.5 * (X + X.transpose()).eval();
    const MatrixXd Sz = S.size() > 0 ? S : MatrixXd::Zero(n, m);
    DareResidual r = residual(A, B, Q, R, Sz, X);

    // --- Newton (Hewer) refinement: A_kᵀ Δ A_k − Δ + 𝓡(X) = 0, X ← X + Δ ------------------
    for (int k = 0; k < opts.newton_steps && r.ok && r.rel > 0.0; ++k) {
        try {
            const MatrixXd Ak = A - B * r.K;
            MatrixXd Xn = X + dlyap(Ak.transpose(), r.R);
            Xn = 0.5 * (Xn + Xn.transpose()).eval();
            DareResidual rn = residual(A, B, Q, R, Sz, Xn);
            if (!(rn.rel < r.rel)) break;
            X = std::move(Xn);
            r = std::move(rn);
            ++res.newton_iterations;
        } catch (const NumericalFailure&) {
            break;  // closed loop of the current X is not Schur stable: the check below reports it
        }
    }
    res.X = X;
    res.K = r.K;
    res.rel_residual = r.rel;

    // --- closed-loop Schur stability ---------------------------------------------------------
    res.closed_loop_radius = spectral_radius(A - B * r.K);
    if (!(res.closed_loop_radius < 1.0)) {
        res.failure = "closed loop A - B K is not Schur stable (spectral radius " + std::to_string(res.closed_loop_radius) + ")";
        return res;
    }
    // Indefinite R: accepted only with a verified residual (√eps, as care()'s acceptance: a
    // backward-stable solve of a reasonably conditioned equation leaves ~n·eps; a residual
    // above √eps means the solution has lost half its digits and is refused, not used).
    if (opts.indefinite_r && !(res.rel_residual <= std::sqrt(kEps))) {
        char b[32];
        std::snprintf(b, sizeof b, "%.3g", res.rel_residual);
        res.failure = std::string("relative residual ") + b + " > sqrt(eps) with an indefinite R (the solution is not verified)";
        return res;
    }
    res.ok = true;
    return res;
}

}  // namespace dobshape
