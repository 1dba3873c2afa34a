#include "linalg/care.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include "linalg/balance.hpp"
#include "linalg/lyapunov.hpp"
#include "linalg/schur.hpp"

namespace dobshape {

using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Eigen::VectorXd;
using cd = std::complex<double>;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

void check_input(const char* name, const MatrixXd& M, Index n, bool symmetric) {
    const std::string nm(name);
    if (M.rows() != n || M.cols() != n)
        throw InvalidArgument("care: " + nm + " must be " + std::to_string(n) + "x" + std::to_string(n) +
                              " (as A), got " + std::to_string(M.rows()) + "x" + std::to_string(M.cols()));
    if (!M.allFinite()) throw InvalidArgument("care: " + nm + " contains NaN or Inf");
    if (symmetric && n > 0) {
        const double scale = M.cwiseAbs().maxCoeff();
        const double asym = (M - M.transpose()).cwiseAbs().maxCoeff();
        if (asym > 1e-10 * scale)
            throw InvalidArgument("care: " + nm + " must be symmetric (max|" + nm + " - " + nm +
                                  "^T| = " + std::to_string(asym) + ", relative tolerance 1e-10)");
    }
}

struct Residual {
    double rel;
    MatrixXd R;
};

Residual residual(const MatrixXd& A, const MatrixXd& G, const MatrixXd& Q, const MatrixXd& X) {
    const MatrixXd AtX = A.transpose() * X;
    const MatrixXd XA = X * A;
    const MatrixXd XGX = X * (G * X);
    Residual r;
    r.R = AtX + XA - XGX + Q;
    const double den = AtX.norm() + XA.norm() + XGX.norm() + Q.norm();
    const double num = r.R.norm();
    r.rel = den > 0.0 ? num / den : (num > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
    return r;
}

}  // namespace

double care_residual(const MatrixXd& A, const MatrixXd& G, const MatrixXd& Q, const MatrixXd& X) {
    return residual(A, G, Q, X).rel;
}

CareResult care(const MatrixXd& A_in, const MatrixXd& G_in, const MatrixXd& Q_in, const CareOptions& opts) {
    if (A_in.rows() != A_in.cols())
        throw InvalidArgument("care: A must be square, got " + std::to_string(A_in.rows()) + "x" +
                              std::to_string(A_in.cols()));
    const Index n = A_in.rows();
    check_input("A", A_in, n, false);
    check_input("G", G_in, n, true);
    check_input("Q", Q_in, n, true);
    if (opts.newton_steps < 0) throw InvalidArgument("care: CareOptions::newton_steps must be >= 0");

    CareResult res;
    if (n == 0) {
        res.ok = true;
        res.X = MatrixXd(0, 0);
        res.rcond_u11 = 1.0;
        res.min_abs_real_eig = std::numeric_limits<double>::infinity();
        res.closed_loop_abscissa = -std::numeric_limits<double>::infinity();
        return res;
    }
    const MatrixXd& A = A_in;
    const MatrixXd G = 0.5 * (G_in + G_in.transpose());
    const MatrixXd Q = 0.5 * (Q_in + Q_in.transpose());

    // --- Hamiltonian and structure-preserving balancing -------------------------------
    // Hb = S⁻¹ H S with S = diag(D, D⁻¹) is the Hamiltonian of (D⁻¹AD, D⁻¹GD⁻¹, DQD), whose
    // stabilizing solution is Xb = D X D. D_i = 2^round((e_i − e_{n+i})/2) where 2^e is the
    // unstructured Parlett–Reinsch scaling of |H| (diagonal ignored): the closest scaling of
    // the form diag(D, D⁻¹) (up to a common factor) to the unstructured one (Benner 2001).
    VectorXd D = VectorXd::Ones(n);
    if (opts.balance) {
        MatrixXd M(2 * n, 2 * n);
        M << A.cwiseAbs(), G.cwiseAbs(), Q.cwiseAbs(), A.transpose().cwiseAbs();
        const VectorXd d = balance_scaling(M);
        for (Index i = 0; i < n; ++i) {
            const int e = std::ilogb(d(i)) - std::ilogb(d(n + i));
            D(i) = std::ldexp(1.0, static_cast<int>(std::lround(0.5 * e)));
        }
    }
    const VectorXd Di = D.cwiseInverse();
    const MatrixXd Ab = Di.asDiagonal() * A * D.asDiagonal();
    const MatrixXd Gb = Di.asDiagonal() * G * Di.asDiagonal();
    const MatrixXd Qb = D.asDiagonal() * Q * D.asDiagonal();
    MatrixXd H(2 * n, 2 * n);
    H << Ab, -Gb, -Qb, -Ab.transpose();

    // --- ordered Schur form, dichotomy check ----------------------------------------
    OrderedSchur s;
    try {
        s = ordered_schur_real(H, [](cd l) { return l.real() < 0.0; });
    } catch (const NumericalFailure& e) {
        res.failure = std::string("Hamiltonian Schur form failed: ") + e.what();
        return res;
    }
    res.stable_count = s.selected;
    // Imaginary-axis test, relative: |Re λ| ≤ 100·√eps·(1 + |λ|). A backward-stable Schur
    // form perturbs H by O(eps‖H‖). A simple eigenvalue moves O(eps·‖H‖·κ), but as the
    // stable/antistable dichotomy is lost, imaginary eigenvalues of a Hamiltonian pair up into
    // 2×2 Jordan blocks, which split by O(√eps) relative: real parts below a modest multiple
    // (100) of √eps cannot be told from such a split, the stabilizing solution would have no
    // reliable digit (‖X‖ ~ 1/|Re λ|), so we refuse. The "1 +" keeps the test meaningful for
    // eigenvalues near 0 (e.g. A = 0, Q = 0). √eps·100 ≈ 1.5e-6 is far below the damping of
    // any real plant mode (ζ = 0.0035 gives |Re λ|/|λ| = 3.5e-3).
    const double axis_tol = 100.0 * std::sqrt(kEps);
    double min_rel = std::numeric_limits<double>::infinity();
    for (Index i = 0; i < 2 * n; ++i) {
        const cd l = s.T(i, i);
        min_rel = std::min(min_rel, std::abs(l.real()) / (1.0 + std::abs(l)));
    }
    res.min_abs_real_eig = min_rel;
    if (!(min_rel > axis_tol)) {
        res.failure = "Hamiltonian has eigenvalues on the imaginary axis (no stabilizing solution)";
        return res;
    }
    if (s.selected != n) {
        res.failure = "Hamiltonian has " + std::to_string(s.selected) + " stable eigenvalues, expected " +
                      std::to_string(n) + " (no stabilizing solution)";
        return res;
    }

    // --- X = U21 U11⁻¹ ---------------------------------------------------------------
    GraphSubspace g = graph_subspace(s.U, n);
    res.rcond_u11 = g.rcond_u11;
    if (!g.ok) {
        res.failure = "U11 singular: (A, G) not stabilizable or (Q, A) not detectable (rcond(U11) = " +
                      std::to_string(res.rcond_u11) + ")";
        return res;
    }
    res.symmetry_error = g.symmetry_error;
    MatrixXd Xb = std::move(g.X);
    Xb = 0.5 * (Xb + Xb.transpose()).eval();
    auto unscale = [&](const MatrixXd& Y) -> MatrixXd {
        MatrixXd X = Di.asDiagonal() * Y * Di.asDiagonal();
        return 0.5 * (X + X.transpose());
    };
    MatrixXd X = unscale(Xb);
    Residual r = residual(A, G, Q, X);

    // --- Newton–Kleinman refinement (in the balanced coordinates) -----------------------
    // The Schur form of the closed loop Ak = Ab − Gb Xb is computed once, for the Schur-method
    // X, and reused by the later steps (a "frozen Jacobian" Newton step): Ak changes by
    // O(‖Gb‖ ‖Δ‖), which is at rounding level after the first step, so the convergence is the
    // same while the O(n³) Schur form is not recomputed. Every step is still accepted only if
    // the true residual decreases.
    if (opts.newton_steps > 0 && r.rel > 0.0) {
        try {
            const MatrixXd Ak = Ab - Gb * Xb;
            const LyapunovSolver lyap_k(Ak.transpose());  // Akᵀ Δ + Δ Ak + Rb = 0
            for (int k = 0; k < opts.newton_steps; ++k) {
                if (r.rel == 0.0) break;
                const MatrixXd Rb = D.asDiagonal() * r.R * D.asDiagonal();  // residual of (Ab, Gb, Qb) at Xb
                MatrixXd Xb_new = Xb + lyap_k.solve(Rb);
                Xb_new = 0.5 * (Xb_new + Xb_new.transpose()).eval();
                MatrixXd X_new = unscale(Xb_new);
                Residual r_new = residual(A, G, Q, X_new);
                if (!(r_new.rel < r.rel)) break;
                Xb = std::move(Xb_new);
                X = std::move(X_new);
                r = std::move(r_new);
                ++res.newton_iterations;
            }
        } catch (const NumericalFailure&) {
            // closed loop of the Schur-method X has λi + λj ≈ 0: keep the unrefined X; the
            // stability check below reports the problem.
        }
    }
    res.X = X;
    res.rel_residual = r.rel;

    // --- closed-loop stability ------------------------------------------------------------
    Eigen::EigenSolver<MatrixXd> es(Ab - Gb * Xb, false);  // similar to A − G X (by D)
    if (es.info() != Eigen::Success) {
        res.failure = "eigenvalues of the closed loop A - G X did not converge";
        return res;
    }
    res.closed_loop_abscissa = es.eigenvalues().real().maxCoeff();
    if (!(res.closed_loop_abscissa < 0.0)) {
        res.failure = "closed loop A - G X is not stable (spectral abscissa " +
                      std::to_string(res.closed_loop_abscissa) + ")";
        return res;
    }
    res.ok = true;
    return res;
}

}  // namespace dobshape
