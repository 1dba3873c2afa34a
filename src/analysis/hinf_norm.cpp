#include "analysis/hinf_norm.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "analysis/freqresp.hpp"
#include "linalg/balance.hpp"

namespace dobshape {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = std::numeric_limits<double>::epsilon();
/// c of the relative imaginary-axis test (see hinf_continuous).
constexpr double kAxisC = 1e4;

/// The Hamiltonian M_gamma of hinf_norm's doc comment, for the realization (A, B, C, D).
/// \pre gamma > sigma_max(D).
MatrixXd hamiltonian(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, const MatrixXd& D, double gamma) {
    const Index n = A.rows();
    MatrixXd Ah, Gh, Qh;
    if (D.isZero(0.0)) {
        Ah = A;
        Gh = (B * B.transpose()) / (gamma * gamma);
        Qh = C.transpose() * C;
    } else {
        const MatrixXd R = gamma * gamma * MatrixXd::Identity(D.cols(), D.cols()) - D.transpose() * D;
        const Eigen::LLT<MatrixXd> llt(R);
        const MatrixXd DtC = D.transpose() * C;
        const MatrixXd RiDtC = llt.solve(DtC);               // R^{-1} D^T C
        const MatrixXd RiBt = llt.solve(B.transpose());      // R^{-1} B^T
        Ah = A + B * RiDtC;
        Gh = B * RiBt;
        Qh = C.transpose() * C + DtC.transpose() * RiDtC;    // C^T (I + D R^{-1} D^T) C
    }
    MatrixXd M(2 * n, 2 * n);
    M.topLeftCorner(n, n) = Ah;
    M.topRightCorner(n, n) = Gh;
    M.bottomLeftCorner(n, n) = -Qh;
    M.bottomRightCorner(n, n) = -Ah.transpose();
    return M;
}

/// Golden-section search for a maximum of f on [a, b]; returns (argmax, max) over all points
/// evaluated (the caller compares with what it already has).
template <class F>
std::pair<double, double> golden_max(F&& f, double a, double b) {
    const double r = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - r * (b - a), x2 = a + r * (b - a);
    double f1 = f(x1), f2 = f(x2);
    double best_x = f1 >= f2 ? x1 : x2, best_f = std::max(f1, f2);
    // sigma_max is smooth at a simple peak, so a frequency error d gives a value error of
    // order d^2: stopping at a relative width of ~sqrt(eps) leaves a value error near eps.
    for (int it = 0; it < 80 && (b - a) > 4.0 * std::sqrt(kEps) * std::max(std::abs(a), std::abs(b)); ++it) {
        if (f1 >= f2) {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - r * (b - a);
            f1 = f(x1);
            if (f1 > best_f) best_x = x1, best_f = f1;
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + r * (b - a);
            f2 = f(x2);
            if (f2 > best_f) best_x = x2, best_f = f2;
        }
    }
    return {best_x, best_f};
}

/// The continuous-time algorithm. Frequencies are those of \p sys's own time axis.
HinfNormResult hinf_continuous(const StateSpace& sys, const HinfNormOptions& opts) {
    HinfNormResult res;
    const FrequencyResponse fr(sys);
    const MatrixXd& D = fr.feedthrough();
    const double sigma_d = D.size() ? Eigen::JacobiSVD<MatrixXd>(D).singularValues()(0) : 0.0;
    if (sys.nx() == 0) {
        res.ok = true;
        res.norm = res.lower = res.upper = sigma_d;
        res.peak_frequency = 0.0;
        return res;
    }
    const MatrixXd& A = fr.hessenberg();  // balanced upper Hessenberg realization
    const MatrixXd& B = fr.input_matrix();
    const MatrixXd& C = fr.output_matrix();

    const VectorXcd poles = Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues();
    for (Index i = 0; i < poles.size(); ++i) {
        if (!(poles(i).real() < 0.0)) {
            res.failure = "system is not stable (H∞ norm is infinite)";
            res.norm = res.lower = res.upper = kInf;
            res.peak_frequency = std::abs(poles(i).imag());
            return res;
        }
    }

    // --- initial lower bound: omega = 0, infinity and each pole's natural frequency (AB13DD).
    double lb = fr.sigma_max(0.0), w_lb = 0.0;
    if (sigma_d > lb) lb = sigma_d, w_lb = kInf;
    double wmin = kInf, wmax = 0.0;
    for (Index i = 0; i < poles.size(); ++i) {
        if (poles(i).imag() < 0.0) continue;  // conjugate already seen
        const double w = std::abs(poles(i));
        wmin = std::min(wmin, w);
        wmax = std::max(wmax, w);
        const double s = fr.sigma_max(w);
        if (s > lb) lb = s, w_lb = w;
    }
    if (!(lb > 0.0)) {
        // Zero at every start point: try a grid over the poles' range before concluding G = 0.
        const double lo = std::log10(wmin) - 2.0, hi = std::log10(wmax) + 2.0;
        for (double w : logspace(lo, hi, static_cast<std::size_t>(std::ceil(5.0 * (hi - lo))) + 2)) {
            const double s = fr.sigma_max(w);
            if (s > lb) lb = s, w_lb = w;
        }
        if (!(lb > 0.0)) {
            res.ok = true;
            res.norm = res.lower = res.upper = 0.0;
            res.peak_frequency = 0.0;
            return res;
        }
    }

    // --- Bruinsma–Steinbuch iteration.
    double br_lo = 0.0, br_hi = 0.0;  // bracket of the best midpoint (for the final polish)
    bool converged = false;
    double gamma = lb;
    const Index n = sys.nx();
    std::vector<double> ws;
    for (int it = 0; it < opts.max_iter; ++it) {
        gamma = (1.0 + 2.0 * opts.rel_tol) * lb;
        MatrixXd M = hamiltonian(A, B, C, D, gamma);
        balance_in_place(M);
        const double mnorm = M.cwiseAbs().colwise().sum().maxCoeff();
        const VectorXcd lam = Eigen::EigenSolver<MatrixXd>(M, false).eigenvalues();
        ++res.iterations;
        // Relative imaginary-axis test, |Re lambda| <= c sqrt(eps) |lambda| + 100 n eps ||M||.
        // A simple eigenvalue j*w of the balanced Hamiltonian is computed by (non-structure-
        // preserving) QR with an absolute error of about eps*||M||: hence the floor. Near a
        // tangency (gamma just below or above a local peak) the crossings j*w1, j*w2 are about
        // to coalesce into a 2x2 Jordan block, and their computed real parts grow like
        // sqrt(perturbation), i.e. O(sqrt(eps)) relative to |lambda| times a conditioning
        // factor. That factor is large for stiff models: with the 1.2e7 rad/s pole mixed into
        // the resonance's coordinates, crossings at 510 rad/s came out with |Re| = 3.4e-4 =
        // 44 sqrt(eps)|lambda|. c = 1e4 (relative threshold 1.5e-4) leaves a margin of 200 over
        // that. A generous threshold is safe: every candidate is *verified* below by
        // evaluating sigma_max, and the iteration stops only when no midpoint reaches gamma,
        // so spurious candidates (e.g. eigenvalues next to a pole with zeta < 1e-4) only cost
        // O(n^2) evaluations, whereas a missed crossing would stop the iteration early.
        ws.clear();
        for (Index i = 0; i < lam.size(); ++i) {
            const double re = std::abs(lam(i).real()), im = lam(i).imag();
            if (im <= 0.0) continue;  // +-jw pairs: keep w > 0 (w = 0 cannot be a crossing: gamma > sigma(G(0)))
            const double tol =
                kAxisC * std::sqrt(kEps) * std::abs(lam(i)) + 100.0 * static_cast<double>(n) * kEps * mnorm;
            if (re <= tol) ws.push_back(im);
        }
        if (ws.empty()) {
            converged = true;
            break;
        }
        // Bruinsma–Steinbuch: the set {w : sigma_max(G(jw)) >= gamma} is a union of intervals
        // whose end points are crossings, so if any exists, some midpoint of consecutive
        // candidates lies inside one and has sigma_max >= gamma.
        std::sort(ws.begin(), ws.end());
        double best = -1.0, best_w = 0.0, blo = 0.0, bhi = 0.0;
        auto try_w = [&](double w, double lo, double hi) {
            const double s = fr.sigma_max(w);
            if (s > best) best = s, best_w = w, blo = lo, bhi = hi;
        };
        if (ws.size() == 1) {
            try_w(ws[0], ws[0] * (1.0 - 1e-3), ws[0] * (1.0 + 1e-3));
        } else {
            for (std::size_t k = 0; k + 1 < ws.size(); ++k) try_w(0.5 * (ws[k] + ws[k + 1]), ws[k], ws[k + 1]);
        }
        if (best > lb) {
            lb = best;
            w_lb = best_w;
            br_lo = blo;
            br_hi = bhi;
        }
        if (!(best >= gamma)) {
            // No midpoint reaches gamma: the candidates were eigenvalues next to the axis (or
            // crossings too close to a tangency to be resolved, i.e. gamma is above the norm to
            // within what the eigenvalue test can resolve; the polish below takes care of it).
            converged = true;
            break;
        }
    }

    // --- polish the peak with a golden-section search on sigma_max(G(jw)).
    if (opts.polish_peak && std::isfinite(w_lb) && w_lb > 0.0) {
        if (!(br_hi > br_lo) || !(w_lb >= br_lo && w_lb <= br_hi)) br_lo = w_lb * (1.0 - 1e-3), br_hi = w_lb * (1.0 + 1e-3);
        const auto [w, s] = golden_max([&](double x) { return fr.sigma_max(x); }, br_lo, br_hi);
        if (s > lb) lb = s, w_lb = w;
    }

    res.lower = lb;
    res.norm = lb;
    res.peak_frequency = w_lb;
    if (converged) {
        res.ok = true;
        res.upper = std::max(gamma, lb);
    } else {
        res.failure = "no convergence in " + std::to_string(opts.max_iter) + " iterations";
        res.upper = kInf;
    }
    return res;
}

}  // namespace

HinfNormResult hinf_norm(const StateSpace& sys, const HinfNormOptions& opts) {
    if (!(opts.rel_tol >= 1e-14 && opts.rel_tol <= 0.1))
        throw InvalidArgument("hinf_norm: rel_tol must be in [1e-14, 0.1], got " + std::to_string(opts.rel_tol));
    if (opts.max_iter < 1) throw InvalidArgument("hinf_norm: max_iter must be >= 1");
    if (sys.is_continuous()) return hinf_continuous(sys, opts);

    // Discrete: stability on the unit circle, then the bilinear map z = (1 + s)/(1 - s):
    // Ac = (A + I)^{-1}(A - I), Bc = sqrt2 (A + I)^{-1} B, Cc = sqrt2 C (A + I)^{-1},
    // Dc = D - C (A + I)^{-1} B, with G_c(j nu) = G_d(e^{j theta}), nu = tan(theta/2).
    const VectorXcd p = sys.poles();
    for (Index i = 0; i < p.size(); ++i) {
        if (!(std::abs(p(i)) < 1.0)) {
            HinfNormResult res;
            res.failure = "system is not stable (H∞ norm is infinite)";
            res.norm = res.lower = res.upper = kInf;
            res.peak_frequency = std::abs(std::arg(p(i))) / sys.Ts;
            return res;
        }
    }
    const Index n = sys.nx();
    StateSpace sc;
    if (n == 0) {
        sc = StateSpace::gain(sys.D);
    } else {
        const MatrixXd I = MatrixXd::Identity(n, n);
        const Eigen::PartialPivLU<MatrixXd> lu(sys.A + I);
        const MatrixXd Fi = lu.inverse();
        const double r2 = std::sqrt(2.0);
        sc = StateSpace(lu.solve(sys.A - I), r2 * lu.solve(sys.B), r2 * sys.C * Fi, sys.D - sys.C * lu.solve(sys.B));
    }
    HinfNormResult res = hinf_continuous(sc, opts);
    if (std::isfinite(res.peak_frequency)) {
        res.peak_frequency = 2.0 * std::atan(res.peak_frequency) / sys.Ts;
    } else if (res.peak_frequency > 0.0) {
        res.peak_frequency = std::numbers::pi / sys.Ts;
    }
    return res;
}

}  // namespace dobshape
