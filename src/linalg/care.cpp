#include "linalg/care.hpp"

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
using Eigen::VectorXcd;
using Eigen::VectorXd;
using cd = std::complex<double>;

namespace {

using numeric::kEps;  // machine epsilon (core/numeric.hpp)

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

/// Spectral abscissa max Re λ(M); +inf when the eigenvalue iteration fails.
double abscissa(const MatrixXd& M) {
    dense::EigenSolver<MatrixXd> es(M, false);
    if (es.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
    return es.eigenvalues().real().maxCoeff();
}

/// M = Mᵀ positive semidefinite to rounding: λ_min(M) ≥ −n·eps·‖M‖_F (a product B Bᵀ or
/// Cᵀ C formed in floating point has eigenvalue errors of that order).
bool is_psd(const MatrixXd& M) {
    const double nm = M.norm();
    if (nm == 0.0) return true;
    const double lmin = dense::SelfAdjointEigenSolver<MatrixXd>(M, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
    return lmin >= -static_cast<double>(M.rows()) * kEps * nm;
}

/// Newton–Kleinman iteration with the exact line search of Benner & Byers (1998) from a
/// stabilizing X (A − G X stable): N solves (A − GX)ᵀ N + N (A − GX) + R(X) = 0, and since
/// R(X + tN) = (1 − t) R(X) − t² N G N exactly, t ∈ [0, 2] minimizes
/// f(t) = ‖(1 − t) R − t² V‖_F², V = N G N (a quartic: its minimizer is a root of a cubic).
/// With G ≥ 0 and a stabilizing start the iterates stay stabilizing and converge to the
/// stabilizing solution (Kleinman 1968; Benner & Byers 1998, Thm. 5), quadratically near it;
/// far from it (X = 0 for a stable A with a huge solution) the line search avoids the slow,
/// overshooting first steps of the plain iteration. Every step is checked anyway: the loop stops
/// at a non-stabilizing iterate, when the residual stops decreasing, or after max_steps.
/// Returns the best iterate and its residual (in these coordinates).
struct NewtonRun {
    MatrixXd X;
    double rel = std::numeric_limits<double>::infinity();
    int steps = 0;
    std::string stop = "step limit reached";  ///< why the iteration stopped
};
NewtonRun newton_line_search(const MatrixXd& A, const MatrixXd& G, const MatrixXd& Q, MatrixXd X, int max_steps) {
    NewtonRun best;
    Residual r = residual(A, G, Q, X);
    best.X = X;
    best.rel = r.rel;
    for (int k = 0; k < max_steps && r.rel > 0.0; ++k) {
        const MatrixXd Ak = A - G * X;
        if (!(abscissa(Ak) < 0.0)) {
            best.stop = "iterate not stabilizing";
            break;
        }
        MatrixXd N;
        try {
            N = LyapunovSolver(Ak.transpose()).solve(r.R);
        } catch (const NumericalFailure& e) {
            best.stop = e.what();
            break;
        }
        N = 0.5 * (N + N.transpose()).eval();
        const MatrixXd V = N * G * N;
        const double a = r.R.squaredNorm(), b = (r.R.cwiseProduct(V)).sum(), c = V.squaredNorm();
        auto f = [&](double t) { return a * (1 - t) * (1 - t) - 2 * b * (1 - t) * t * t + c * t * t * t * t; };
        // f'(t) = 4c t³ + 6b t² + (2a − 4b) t − 2a; candidates: its real roots in [0, 2], and 1.
        double t = 1.0, ft = f(1.0);
        if (c > 0.0) {
            Eigen::Matrix3d comp = Eigen::Matrix3d::Zero();  // companion of t³ + p2 t² + p1 t + p0
            comp(0, 0) = -6.0 * b / (4.0 * c);
            comp(0, 1) = -(2.0 * a - 4.0 * b) / (4.0 * c);
            comp(0, 2) = 2.0 * a / (4.0 * c);
            comp(1, 0) = 1.0;
            comp(2, 1) = 1.0;
            dense::EigenSolver<Eigen::Matrix3d> es(comp, false);
            if (es.info() == Eigen::Success)
                for (Index i = 0; i < 3; ++i) {
                    const cd z = es.eigenvalues()(i);
                    if (std::abs(z.imag()) > 1e-8 * (1.0 + std::abs(z))) continue;
                    const double ti = std::clamp(z.real(), 0.0, 2.0);
                    if (f(ti) < ft) {
                        t = ti;
                        ft = f(ti);
                    }
                }
        }
        MatrixXd Xn = X + t * N;
        Xn = 0.5 * (Xn + Xn.transpose()).eval();
        Residual rn = residual(A, G, Q, Xn);
        if (!(rn.rel < r.rel)) {
            best.stop = "residual stopped decreasing";
            break;
        }
        X = std::move(Xn);
        r = std::move(rn);
        ++best.steps;
        best.X = X;
        best.rel = r.rel;
    }
    return best;
}

/// %.3g formatting (std::to_string prints 1e-17 as "0.000000").
std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

std::string fmt(cd v) {
    return v.imag() == 0.0 ? fmt(v.real()) : fmt(v.real()) + (v.imag() < 0.0 ? " - " : " + ") + fmt(std::abs(v.imag())) + "i";
}

/// Steps allowed to the Newton–Kleinman recovery (each one n×n Schur form). From X = 0 the
/// line-search iteration needs about log₂ of the ratio between the first iterate (the
/// observability-Gramian-like Lyapunov solution) and X, then a few quadratic steps; 100 covers
/// a ratio of 2^90 and costs ~100 n³-sized solves only on this rare path.
constexpr int kRecoverySteps = 100;

/// Residual acceptance of an unrescaled Schur solve (after its Newton refinement) and of the
/// Newton–Kleinman fallback of care(): relative residual ≤ √eps ≈ 1.5e-8. A backward-stable
/// solve leaves a relative residual of about eps·κ(H) (the Hamiltonian's eigenvector
/// conditioning); on stiff, high-gain shaped plants that floor is 1e-12..1e-8 and Newton
/// cannot lower it (its Lyapunov solves carry the same conditioning; observed on the seeded
/// suite of test_care_scaling.cpp). Above √eps the equation is satisfied to fewer than half
/// the digits: that is no longer rounding of a good solution but a Schur basis spoiled by
/// ill-conditioning (a relative residual of 1.1e-4 was once accepted), so it is refused.
const double kAcceptTol = std::sqrt(kEps);

/// Extra Schur forms allowed for rescaling an ill-conditioned U11 (care()): one normally
/// suffices (the diagonal of X is then ≤ 1 up to the estimate's error); a second one corrects
/// an estimate taken from a U11 with rcond at rounding level.
constexpr int kRescalePasses = 2;

/// The reason for an unusable U11, checked rather than assumed. For G ≥ 0 (and no
/// imaginary-axis Hamiltonian eigenvalues, checked before) the stabilizing solution exists iff
/// (A, G) is stabilizable; only the eigenvalues with Re λ ≥ 0 can violate that (a stable A is
/// trivially stabilizable), so the PBH test is run on those alone.
std::string u11_failure(const MatrixXd& A, const MatrixXd& G, double rcond, bool g_psd, bool a_stable,
                        const std::string& tried) {
    const std::string rc = "rcond(U11) = " + fmt(rcond);
    const std::string attempts = tried.empty() ? "" : " (verified recovery failed: " + tried + ")";
    if (!g_psd)
        return "U11 singular (" + rc +
               "): no stabilizing solution, or one too ill-conditioned to compute (G is indefinite, so "
               "stabilizability does not decide it)" + attempts;
    const Index n = A.rows();
    std::string why;
    if (a_stable) {
        why = "A is stable, so (A, G) is stabilizable and (Q, A) detectable";
    } else {
        dense::EigenSolver<MatrixXd> es(A, false);
        MatrixXcd M(n, 2 * n);
        MatrixXd AG(n, 2 * n);
        AG << A, G;
        const double scale = AG.norm();
        double worst = std::numeric_limits<double>::infinity();
        Index unstable = 0;
        for (Index i = 0; i < n && es.info() == Eigen::Success; ++i) {
            const cd l = es.eigenvalues()(i);
            // Re λ ≥ −100√eps(1 + |λ|): the Hamiltonian's imaginary-axis tolerance, so a
            // marginal mode is tested too.
            if (l.real() < -100.0 * std::sqrt(kEps) * (1.0 + std::abs(l))) continue;
            ++unstable;
            M << A.cast<cd>() - l * MatrixXcd::Identity(n, n), G.cast<cd>();
            const double smin = dense::JacobiSVD<MatrixXcd>(M).singularValues()(n - 1) / scale;
            // 100√eps: a computed eigenvalue of a defective/ill-conditioned mode is off by up to
            // O(√eps) relative, which is what σ_min then shows for an exactly unreached mode.
            if (smin <= 100.0 * std::sqrt(kEps))
                return "U11 singular (" + rc + "): (A, G) is not stabilizable: the eigenvalue " + fmt(l) +
                       " of A is not reached by G (PBH: sigma_min([A - lambda I, G]) = " + fmt(smin) +
                       " relative to ||[A G]||)" + attempts;
            worst = std::min(worst, smin);
        }
        why = "the PBH test finds all " + std::to_string(unstable) +
              " eigenvalue(s) of A with Re >= 0 reached by G (smallest relative sigma_min " + fmt(worst) +
              "), so (A, G) is stabilizable";
    }
    const double decades = rcond > 0.0 ? -std::log10(rcond) : 16.0;
    return "the stabilizing Riccati solution is too ill-conditioned to compute to verified accuracy: " + rc +
           " (the balanced solution's scale spans about " + fmt(std::round(decades)) + (rcond > 0.0 ? "" : "+") +
           " decades); " + why + ", so this is not a stabilizability failure" + attempts;
}

}  // namespace

double care_residual(const MatrixXd& A, const MatrixXd& G, const MatrixXd& Q, const MatrixXd& X) {
    return residual(A, G, Q, X).rel;
}

namespace {

/// The Schur-method solve of care() (balancing, rescaling passes, Newton refinement, checks);
/// D_out receives the initial structure-preserving balancing (for the fallback of care()).
CareResult care_schur(const MatrixXd& A_in, const MatrixXd& G_in, const MatrixXd& Q_in, const CareOptions& opts,
                      VectorXd& D_out) {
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
    D_out = D;
    // Rescaling passes (see the end of the loop): at most kRescalePasses extra Schur forms.
    VectorXd Di;
    MatrixXd Ab, Gb, Qb;
    OrderedSchur s;
    GraphSubspace g;
    const bool semidefinite = is_psd(G) && is_psd(Q);
    // A stable and G, Q ≥ 0: the stabilizing solution exists, so a failed eigenvalue split is a
    // rounding artefact and must not be reported as non-existence (care() then falls back).
    const bool exists = semidefinite && abscissa(A) < 0.0;
    bool rescaled = false;  // X came from a rescaled Hamiltonian: must pass the residual test
    VectorXd D_prev;
    OrderedSchur s_prev;
    GraphSubspace g_prev;
    Index stable_prev = 0;
    double minrel_prev = 0.0;
    auto restore_previous = [&] {
        D = D_prev;
        Di = D.cwiseInverse();
        Ab = Di.asDiagonal() * A * D.asDiagonal();
        Gb = Di.asDiagonal() * G * Di.asDiagonal();
        Qb = D.asDiagonal() * Q * D.asDiagonal();
        s = std::move(s_prev);
        g = std::move(g_prev);
        res.rcond_u11 = g.rcond_u11;
        res.stable_count = stable_prev;
        res.min_abs_real_eig = minrel_prev;
        res.failure.clear();
    };
    for (int pass = 0;; ++pass) {
        Di = D.cwiseInverse();
        Ab = Di.asDiagonal() * A * D.asDiagonal();
        Gb = Di.asDiagonal() * G * Di.asDiagonal();
        Qb = D.asDiagonal() * Q * D.asDiagonal();
        MatrixXd H(2 * n, 2 * n);
        H << Ab, -Gb, -Qb, -Ab.transpose();

        // --- ordered Schur form, dichotomy check ----------------------------------------
        try {
            s = ordered_schur_real(H, [](cd l) { return l.real() < 0.0; });
        } catch (const NumericalFailure& e) {
            res.failure = std::string("Hamiltonian Schur form failed: ") + e.what();
            if (pass > 0) {  // a rescaled H lost the dichotomy: keep the previous pass
                restore_previous();
                rescaled = pass > 1;
                break;
            }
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
            res.failure = exists ? "Hamiltonian eigenvalue within the imaginary-axis tolerance (min |Re| / (1 + |lambda|) = " +
                                       fmt(min_rel) + "), a rounding artefact since A is stable"
                                 : "Hamiltonian has eigenvalues on the imaginary axis (no stabilizing solution)";
            if (pass > 0) {  // a rescaled H lost the dichotomy: keep the previous pass
                restore_previous();
                rescaled = pass > 1;
                break;
            }
            return res;
        }
        if (s.selected != n) {
            res.failure = "Hamiltonian has " + std::to_string(s.selected) + " computed stable eigenvalues, expected " +
                          std::to_string(n) +
                          (exists ? " (a rounding artefact since A is stable)" : " (no stabilizing solution)");
            if (pass > 0) {  // a rescaled H lost the dichotomy: keep the previous pass
                restore_previous();
                rescaled = pass > 1;
                break;
            }
            return res;
        }

        g = graph_subspace(s.U, n);
        res.rcond_u11 = g.rcond_u11;
        if (g.ok || pass >= kRescalePasses || !(g.rcond_u11 > 0.0) || !semidefinite) break;
        // --- U11 ill-conditioned: rescale the state so that X gets a diagonal ≤ 1 -------------
        // The singular values of U11 are 1/√(1 + λ²) over the eigenvalues λ of the balanced
        // solution Xb, so a tiny rcond(U11) says Xb has huge eigenvalues: the balancing of H
        // equalizes the entries of H, not the scale of X (a high-gain plant, a slow, strongly
        // observable but weakly controllable mode). For G, Q ≥ 0, Xb ≥ 0, and with E = diag(Xb)^{-1/2}
        // the matrix E Xb E has unit diagonal, so all its eigenvalues are ≤ trace = n and
        // rcond(U11) ≥ 1/√(1 + n²). Xb is only known from the ill-conditioned U11, but its diagonal
        // to within a modest factor suffices; entries ≤ 4 are left alone (they cannot make U11
        // ill-conditioned). Powers of two keep the scaling exact; D ← E D is the new balancing.
        {
            const MatrixXcd U11 = s.U.topLeftCorner(n, n), U21 = s.U.bottomLeftCorner(n, n);
            const MatrixXd X0 = dense::PartialPivLU<MatrixXcd>(U11.transpose()).solve(U21.transpose()).transpose().real();
            const VectorXd D_before = D;
            bool changed = false;
            for (Index i = 0; i < n; ++i) {
                const double xi = std::abs(X0(i, i));
                if (!std::isfinite(xi) || !(xi > 4.0)) continue;
                D(i) = std::ldexp(D(i), -static_cast<int>(std::lround(0.5 * std::log2(xi))));
                changed = true;
            }
            if (!changed) break;
            rescaled = true;
            D_prev = D_before;
            s_prev = s;
            g_prev = g;
            stable_prev = res.stable_count;
            minrel_prev = res.min_abs_real_eig;
        }
    }  // rescaling passes

    // --- X = U21 U11⁻¹ ---------------------------------------------------------------
    auto unscale = [&](const MatrixXd& Y) -> MatrixXd {
        MatrixXd X = Di.asDiagonal() * Y * Di.asDiagonal();
        return 0.5 * (X + X.transpose());
    };
    // A recovered solution counts as verified at the residual level the Schur method itself
    // reaches without refinement (≤ 1e3·n·eps observed and tested, test_linalg.cpp).
    const double verified_tol = 1e3 * static_cast<double>(n) * kEps;
    MatrixXd Xb;
    if (g.ok) {
        res.symmetry_error = g.symmetry_error;
        Xb = std::move(g.X);
        Xb = 0.5 * (Xb + Xb.transpose()).eval();
    } else {
        // rcond(U11) ≤ 16·n·eps. With U11ᴴU11 + U21ᴴU21 = I the singular values of U11 are
        // 1/√(1 + λ²) over the eigenvalues λ of X: a (nearly) singular U11 means either that no
        // stabilizing solution exists, or only that X is huge or spans many decades (a nearly
        // uncontrollable, strongly observable slow mode, a high-gain plant): then
        // X = U21 U11⁻¹ has no reliable digit in its large directions, but the solution is
        // well defined and can be computed another way. Two verified recoveries:
        //  (a) the Schur candidate itself, if A − G X is stable, refined by Newton–Kleinman
        //      (which converges from any stabilizing start when G ≥ 0);
        //  (b) for a stable A and G ≥ 0, Newton–Kleinman from X = 0 (stabilizing since A is):
        //      Kleinman's theorem guarantees convergence to the stabilizing solution.
        // Either is accepted only with a small residual and a stable A − G X (checked below).
        std::string tried;
        auto attempt = [&](const MatrixXd& X0, const char* what) -> bool {
            if (!X0.allFinite() || !(abscissa(Ab - Gb * X0) < 0.0)) return false;
            NewtonRun nr = newton_line_search(Ab, Gb, Qb, X0, kRecoverySteps);
            const double rel = care_residual(A, G, Q, unscale(nr.X));
            tried += std::string(tried.empty() ? "" : "; ") + what + ": relative residual " + fmt(rel) +
                     " after " + std::to_string(nr.steps) + " steps";
            if (!(rel <= verified_tol) || !(abscissa(Ab - Gb * nr.X) < 0.0)) return false;
            Xb = std::move(nr.X);
            res.newton_iterations = nr.steps;
            return true;
        };
        bool recovered = false;
        if (g.rcond_u11 > 0.0) {
            const MatrixXcd U11 = s.U.topLeftCorner(n, n), U21 = s.U.bottomLeftCorner(n, n);
            MatrixXd X0 = dense::PartialPivLU<MatrixXcd>(U11.transpose()).solve(U21.transpose()).transpose().real();
            X0 = 0.5 * (X0 + X0.transpose()).eval();
            recovered = attempt(X0, "schur (ill-conditioned U11) + newton-kleinman");
        }
        const bool g_psd = is_psd(Gb);  // (Q need not be ≥ 0 for the recovery from X = 0)
        const bool a_stable = abscissa(Ab) < 0.0;
        if (!recovered && g_psd && a_stable)
            recovered = attempt(MatrixXd::Zero(n, n), "newton-kleinman from X = 0 (A stable)");
        if (!recovered) {
            res.failure = u11_failure(Ab, Gb, g.rcond_u11, g_psd, a_stable, tried);
            return res;
        }
    }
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
    dense::EigenSolver<MatrixXd> es(Ab - Gb * Xb, false);  // similar to A − G X (by D)
    if (es.info() != Eigen::Success) {
        res.failure = "eigenvalues of the closed loop A - G X did not converge";
        return res;
    }
    res.closed_loop_abscissa = es.eigenvalues().real().maxCoeff();
    if (!(res.closed_loop_abscissa < 0.0)) {
        // For a stable A with G ≥ 0 a stabilizing solution always exists, so this is then a
        // loss of accuracy, not a property of the problem: say so.
        res.failure = "closed loop A - G X is not stable (spectral abscissa " + fmt(res.closed_loop_abscissa) +
                      ", relative residual " + fmt(res.rel_residual) + ", rcond(U11) = " + fmt(res.rcond_u11) + ")" +
                      (semidefinite && abscissa(Ab) < 0.0
                           ? ": A is stable, so the stabilizing solution exists; the computed one is inaccurate "
                             "(the Riccati equation is too ill-conditioned for the Schur method)"
                           : "");
        return res;
    }
    // Residual acceptance on every path: kAcceptTol = √eps for a plain Schur solve (see its
    // comment: above it the Schur vectors lost digits to an ill-conditioned Hamiltonian; a
    // relative residual of 1.1e-4 was once accepted with a well-conditioned U11), and
    // verified_tol = 1e3·n·eps for a rescaled one (as before, the level it was tested at).
    // Refine by Newton–Kleinman with exact line search from this X (stabilizing, just checked;
    // it converges to the stabilizing solution from any stabilizing start when G ≥ 0, and every
    // step is checked otherwise), and accept only at verified_tol with A − G X still stable.
    const double accept_tol = rescaled ? verified_tol : kAcceptTol;
    if (!(res.rel_residual <= accept_tol)) {
        NewtonRun nr = newton_line_search(Ab, Gb, Qb, Xb, kRecoverySteps);
        const MatrixXd Xn = unscale(nr.X);
        const Residual rn = residual(A, G, Q, Xn);
        const double abs_n = abscissa(Ab - Gb * nr.X);
        if (rn.rel <= accept_tol && abs_n < 0.0) {
            res.X = Xn;
            res.rel_residual = rn.rel;
            res.closed_loop_abscissa = abs_n;
            res.newton_iterations += nr.steps;
            res.ok = true;
            return res;
        }
        res.failure = "the stabilizing Riccati solution is too ill-conditioned to compute to verified accuracy: "
                      "relative residual " + fmt(res.rel_residual) + " of the Schur method, " + fmt(rn.rel) +
                      " after " + std::to_string(nr.steps) + " Newton-Kleinman line-search steps, > " +
                      fmt(accept_tol) + " (rcond(U11) = " + fmt(res.rcond_u11) + ")" +
                      (semidefinite && abscissa(Ab) < 0.0 ? "; A is stable, so this is not a stabilizability failure" : "");
        return res;
    }
    if (rescaled && !(res.rel_residual <= verified_tol)) {
        res.failure = "the stabilizing Riccati solution is too ill-conditioned to compute to verified accuracy: "
                      "relative residual " + fmt(res.rel_residual) + " > " + fmt(verified_tol) +
                      " after rescaling (rcond(U11) = " + fmt(res.rcond_u11) + ")" +
                      (semidefinite && abscissa(Ab) < 0.0 ? "; A is stable, so this is not a stabilizability failure" : "");
        return res;
    }
    res.ok = true;
    return res;
}

}  // namespace

CareResult care(const MatrixXd& A_in, const MatrixXd& G_in, const MatrixXd& Q_in, const CareOptions& opts) {
    VectorXd D;
    CareResult res = care_schur(A_in, G_in, Q_in, opts, D);
    if (res.ok || A_in.rows() == 0) return res;
    // --- stable A, G, Q ≥ 0: the stabilizing solution exists --------------------------------
    // (A stable makes (A, G) stabilizable and (Q, A) detectable.) Any refusal of the Schur
    // method is then a loss of accuracy, not a property of the problem: its eigenvalue split
    // decides Re λ ≷ 0 on a Hamiltonian whose eigenvalues of small modulus (slow modes of a
    // stiff plant, |λ| below eps·‖H‖) carry absolute errors larger than themselves, so
    // "on the imaginary axis" or "N stable eigenvalues" can be rounding artefacts. Newton–
    // Kleinman from X = 0 (stabilizing since A is) with exact line search needs no eigenvalue
    // split: Kleinman's theorem gives monotone convergence to the stabilizing solution.
    // Accepted only at the verified residual level with A − G X stable; otherwise refused
    // with the true reason.
    const Index n = A_in.rows();
    const MatrixXd G = 0.5 * (G_in + G_in.transpose());
    const MatrixXd Q = 0.5 * (Q_in + Q_in.transpose());
    if (!is_psd(G) || !is_psd(Q) || D.size() != n) return res;
    const VectorXd Di = D.cwiseInverse();
    const MatrixXd Ab = Di.asDiagonal() * A_in * D.asDiagonal();
    const MatrixXd Gb = Di.asDiagonal() * G * Di.asDiagonal();
    const MatrixXd Qb = D.asDiagonal() * Q * D.asDiagonal();
    dense::EigenSolver<MatrixXd> esA(Ab, false);
    if (esA.info() != Eigen::Success) return res;
    if (!(esA.eigenvalues().real().maxCoeff() < 0.0)) {
        // A was found stable in the given coordinates (care_schur) but not after balancing: a
        // mode at rounding level from the axis, whose sign double precision cannot settle.
        if (res.failure.find("rounding artefact") != std::string::npos)
            res.failure = "the stabilizing Riccati solution is too ill-conditioned to compute to verified accuracy: the "
                          "slowest mode of A is stable in the given coordinates but has Re lambda = " +
                          fmt(esA.eigenvalues().real().maxCoeff()) + " after balancing, so its sign is at rounding level (" +
                          res.failure + ")";
        return res;
    }
    // Stiffness of A relative to its norm: a mode with |λ| ≲ eps·‖A‖ carries an absolute error
    // (eps·‖A‖) as large as itself in H, in the Lyapunov solves and in the stability checks.
    const double slow = esA.eigenvalues().cwiseAbs().minCoeff() / Ab.norm();
    const double verified_tol = kAcceptTol;  // as an unrescaled Schur solve (see kAcceptTol)
    const NewtonRun nr = newton_line_search(Ab, Gb, Qb, MatrixXd::Zero(n, n), kRecoverySteps);
    MatrixXd X = Di.asDiagonal() * nr.X * Di.asDiagonal();
    X = 0.5 * (X + X.transpose()).eval();
    const double rel = care_residual(A_in, G, Q, X);
    const double ab = abscissa(Ab - Gb * nr.X);
    if (rel <= verified_tol && ab < 0.0) {
        CareResult ok = res;
        ok.ok = true;
        ok.failure.clear();
        ok.X = X;
        ok.rel_residual = rel;
        ok.closed_loop_abscissa = ab;
        ok.newton_iterations = nr.steps;
        return ok;
    }
    const std::string schur = res.failure;
    res.failure = "the stabilizing Riccati solution is too ill-conditioned to compute to verified accuracy: A is "
                  "stable and G, Q >= 0, so it exists; the Schur method failed (" + schur +
                  ") and Newton-Kleinman from X = 0 reached relative residual " + fmt(rel) + " after " +
                  std::to_string(nr.steps) + " steps" + (ab < 0.0 ? "" : " with A - G X not stable") + " (> " +
                  fmt(verified_tol) + "; stopped: " + nr.stop + "); slowest mode of A: min |lambda| / ||A|| = " +
                  fmt(slow) + (slow < 1e3 * static_cast<double>(n) * kEps
                                   ? ", below 1e3 n eps: its sign and the Hamiltonian's stable/antistable split are not "
                                     "resolvable in double precision"
                                   : "");
    return res;
}

}  // namespace dobshape
