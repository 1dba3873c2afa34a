#include "analysis/hinf_norm.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "analysis/freqresp.hpp"
#include "core/numeric.hpp"
#include "linalg/balance.hpp"
#include "linalg/dense.hpp"

namespace dobshape {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using numeric::kEps;  // machine epsilon (core/numeric.hpp)
/// c of the generous relative imaginary-axis test (see hamiltonian_spectrum()).
constexpr double kAxisC = 1e4;
/// Backward error of the real QR algorithm per unit of dimension, in eps ||M||_F (Golub–Van
/// Loan §7.5.6 state a modest multiple of n; 10 is a generous constant).
constexpr double kBackward = 10.0;
/// Safety factor of the scaled imaginary-axis test over first-order perturbation theory.
constexpr double kSafety = 100.0;

/// What the eigenvalues of one Hamiltonian M_gamma say (see hamiltonian_spectrum()).
struct HamiltonianSpectrum {
    /// false if the test could not be carried out: R = gamma^2 I - D^T D not numerically
    /// positive definite, or the eigenvalue iteration did not converge. Nothing is certified then.
    bool ok = false;
    /// w > 0 of eigenvalues passing the *generous* relative test (candidates of the
    /// Bruinsma–Steinbuch step; a superset of the crossings in all but pathological cases).
    std::vector<double> candidates;
    /// Eigenvalues that the *scaled* perturbation test cannot exclude from the imaginary axis.
    struct Doubt {
        double w;    ///< |Im lambda| (>= 0)
        double re;   ///< |Re lambda|
        double tau;  ///< the perturbation radius kappa * ||E|| it was compared with
    };
    std::vector<Doubt> doubtful;
};

/// Spectrum of the gamma-normalized Hamiltonian of hinf_norm's doc comment for the
/// realization (A, B, C, D) at level gamma, with the two imaginary-axis tests.
///
/// Normalization. With Bn = B/sqrt(gamma), Cn = C/sqrt(gamma), Dn = D/gamma, R = I - Dn^T Dn,
/// the matrix [A + Bn R^-1 Dn^T Cn, Bn R^-1 Bn^T; -Cn^T (I + Dn R^-1 Dn^T) Cn, -(.)^T] equals
/// diag(I, gamma I)^-1 M_gamma diag(I, gamma I): same eigenvalues, blocks of comparable size for
/// every gamma. It is then balanced (exact power-of-two similarity).
///
/// Scaled (certification) test. The computed eigenvalues are exact for M + E with
/// ||E||_F <= eps ||M||_F (kBackward * 2n + cond(R)): the QR algorithm's backward error (a
/// modest multiple of the dimension 2n) plus the rounding in forming R^-1 (relative
/// cond(R) eps on the blocks; cond(R) = 1 for D = 0). To first order an exact eigenvalue mu of M
/// then has a computed eigenvalue within kappa(mu) ||E||, kappa = ||x|| ||y|| / |y^H x| its
/// condition number (x, y right and left eigenvectors; y^H = row of V^-1). An imaginary-axis
/// eigenvalue of M can therefore only be computed with |Re lambda| <= tau = kSafety kappa ||E||;
/// an eigenvalue with |Re lambda| > tau is certainly off the axis. kSafety = 100 covers the
/// first-order approximation and the error of the computed kappa itself (near a tangency two
/// crossings coalesce into a Jordan block: kappa blows up, and so does tau, so they are doubtful,
/// as they must be). A singular (non-invertible) eigenvector matrix makes every kappa infinite:
/// every eigenvalue is doubtful and nothing is certified at this level.
HamiltonianSpectrum hamiltonian_spectrum(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, const MatrixXd& D,
                                         double gamma) {
    HamiltonianSpectrum hs;
    const Index n = A.rows();
    const double sg = std::sqrt(gamma);
    const MatrixXd Bn = B / sg, Cn = C / sg;
    MatrixXd Ah, Gh, Qh;
    double cond_r = 1.0;
    if (D.isZero(0.0)) {
        Ah = A;
        Gh = Bn * Bn.transpose();
        Qh = Cn.transpose() * Cn;
    } else {
        const MatrixXd Dn = D / gamma;
        const MatrixXd R = MatrixXd::Identity(D.cols(), D.cols()) - Dn.transpose() * Dn;
        const dense::SelfAdjointEigenSolver<MatrixXd> rs(R, Eigen::EigenvaluesOnly);
        const double rmin = rs.eigenvalues().minCoeff(), rmax = rs.eigenvalues().maxCoeff();
        // R must be positive definite by more than its own rounding (~ eps ||R||).
        if (!(rmin > 4.0 * kEps * rmax)) return hs;
        cond_r = rmax / rmin;
        const dense::LLT<MatrixXd> llt(R);
        const MatrixXd DtC = Dn.transpose() * Cn;
        const MatrixXd RiDtC = llt.solve(DtC);            // R^{-1} Dn^T Cn
        Ah = A + Bn * RiDtC;
        Gh = Bn * llt.solve(Bn.transpose());
        Qh = Cn.transpose() * Cn + DtC.transpose() * RiDtC;  // Cn^T (I + Dn R^{-1} Dn^T) Cn
    }
    MatrixXd M(2 * n, 2 * n);
    M.topLeftCorner(n, n) = Ah;
    M.topRightCorner(n, n) = Gh;
    M.bottomLeftCorner(n, n) = -Qh;
    M.bottomRightCorner(n, n) = -Ah.transpose();
    if (!M.allFinite()) return hs;
    balance_in_place(M);
    const double mnorm1 = M.cwiseAbs().colwise().sum().maxCoeff();
    const double mnormf = M.norm();
    const dense::EigenSolver<MatrixXd> es(M, true);
    if (es.info() != Eigen::Success) return hs;
    const VectorXcd lam = es.eigenvalues();
    const MatrixXcd V = es.eigenvectors();  // columns normalized to unit 2-norm
    const dense::FullPivLU<MatrixXcd> vlu(V);
    MatrixXcd Vinv;
    const bool v_invertible = vlu.isInvertible();
    if (v_invertible) Vinv = vlu.inverse();
    const double e_norm = kEps * mnormf * (kBackward * static_cast<double>(2 * n) + cond_r);
    for (Index i = 0; i < lam.size(); ++i) {
        const double re = std::abs(lam(i).real()), im = lam(i).imag();
        if (im < 0.0) continue;  // +-jw pairs and conjugates: keep w >= 0
        // Generous relative test of the Bruinsma–Steinbuch step (see the mechanism note in
        // hinf_continuous): c sqrt(eps) |lambda| + 100 n eps ||M||_1.
        if (im > 0.0 &&
            re <= kAxisC * std::sqrt(kEps) * std::abs(lam(i)) + 100.0 * static_cast<double>(n) * kEps * mnorm1)
            hs.candidates.push_back(im);
        double kappa = kInf;
        if (v_invertible) {
            const double k = V.col(i).norm() * Vinv.row(i).norm();
            if (std::isfinite(k)) kappa = k;
        }
        const double tau = kSafety * kappa * e_norm;
        if (re <= tau) hs.doubtful.push_back({im, re, tau});
    }
    hs.ok = true;
    return hs;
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
    const double sigma_d = D.size() ? dense::JacobiSVD<MatrixXd>(D).singularValues()(0) : 0.0;
    if (sys.nx() == 0) {
        res.ok = true;
        res.norm = res.lower = res.upper = sigma_d;
        res.peak_frequency = 0.0;
        return res;
    }
    const MatrixXd& A = fr.hessenberg();  // balanced upper Hessenberg realization
    const MatrixXd& B = fr.input_matrix();
    const MatrixXd& C = fr.output_matrix();

    const VectorXcd poles = dense::EigenSolver<MatrixXd>(A, false).eigenvalues();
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
        // and the damped frequency |Im p|, where a lightly damped mode peaks (AB13DD uses it
        // too): a better start saves iterations, and costs one O(n^2) evaluation
        if (poles(i).imag() > 0.0) {
            const double s2 = fr.sigma_max(poles(i).imag());
            if (s2 > lb) lb = s2, w_lb = poles(i).imag();
        }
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

    // --- Bruinsma–Steinbuch iteration with a certified stop.
    //
    // Mechanism of the missed peaks (before this version). The iteration stopped ("converged")
    // as soon as no midpoint of consecutive candidates reached gamma, and reported
    // upper = gamma. That is a certificate only if every crossing j*w of M_gamma is among the
    // candidates; the candidate test was a relative threshold |Re| <= c sqrt(eps)|lambda| with
    // nothing tying it to the conditioning of the eigenvalue. On the closed loops of Eq. (4)
    // that fails: K∞ is observer-based, its states replicate the shaped plant's modes, and
    // M_gamma has clusters of nearly equal eigenvalues with condition numbers up to ~1e12
    // (kappa ||M|| ~ 1e16). Crossings belonging to such a cluster are computed far off the
    // axis. Example (tests/hinf_random_designs.hpp, seed 73, 18 states): the peak 8.3595 at
    // 1.19 rad/s has crossings computed with |Re lambda| = 0.06 = 5 % of |lambda|, 300 times the
    // threshold 1.5e-4 |lambda|; they were dropped, no midpoint of the remaining candidates
    // reached gamma, and the iteration "converged" after one step on the lower local peak
    // 8.2723 at 38.8 rad/s, reporting upper 1 % below the norm. Same mechanism on 21 of the
    // first 150 seeds (shortfalls 7e-9 .. 2e-2). Spurious candidates, the start points and
    // the midpoint choice were not the cause: every miss was a dropped crossing.
    //
    // Now: (1) candidates are the union of the generous test and the scaled perturbation test
    // (hamiltonian_spectrum()), and sigma_max is evaluated at every candidate's w as well as at
    // the midpoints; (2) when no evaluation reaches gamma, the stop is accepted only if the
    // scaled test leaves *no* eigenvalue in doubt; (3) otherwise each doubtful eigenvalue is
    // resolved by a local golden-section search around its w (a missed crossing pair or a
    // peak near a tangency lies within a few perturbation radii of it); if that finds
    // sigma_max >= gamma the iteration continues from the new lower bound, else gamma is raised
    // geometrically until the scaled test is clean. The reported upper is always a level at
    // which the test was clean.
    double br_lo = 0.0, br_hi = 0.0;  // bracket of the best midpoint (for the final polish)
    bool certified = false;
    double gamma = (1.0 + 2.0 * opts.rel_tol) * lb;
    double raise = 2.0 * opts.rel_tol;  // next relative raise of an uncertifiable level
    std::vector<double> ws;
    auto improve = [&](double s, double w, double lo, double hi) {
        if (s > lb) lb = s, w_lb = w, br_lo = lo, br_hi = hi;
    };
    for (int it = 0; it < opts.max_iter; ++it) {
        const HamiltonianSpectrum hs = hamiltonian_spectrum(A, B, C, D, gamma);
        ++res.iterations;
        // Candidates: generous ∪ doubtful (w > 0; w = 0 is no crossing since gamma > sigma(G(0)),
        // but a doubtful eigenvalue there is resolved below like any other).
        ws = hs.candidates;
        for (const auto& d : hs.doubtful)
            if (d.w > 0.0) ws.push_back(d.w);
        std::sort(ws.begin(), ws.end());
        ws.erase(std::unique(ws.begin(), ws.end()), ws.end());
        // Bruinsma–Steinbuch: the set {w : sigma_max(G(jw)) >= gamma} is a union of intervals
        // whose end points are crossings, so if every crossing is a candidate, some midpoint of
        // consecutive candidates lies inside one. The candidates themselves are evaluated too
        // (cheap, and a peak next to a near-axis eigenvalue is often right at its w).
        double best = -1.0;
        auto try_w = [&](double w, double lo, double hi) {
            const double s = fr.sigma_max(w);
            best = std::max(best, s);
            improve(s, w, lo, hi);
        };
        for (std::size_t k = 0; k < ws.size(); ++k) {
            try_w(ws[k], ws[k] * (1.0 - 1e-3), ws[k] * (1.0 + 1e-3));
            if (k + 1 < ws.size()) try_w(0.5 * (ws[k] + ws[k + 1]), ws[k], ws[k + 1]);
        }
        if (best >= gamma) {  // a new lower bound at or above the level: next level
            gamma = (1.0 + 2.0 * opts.rel_tol) * lb;
            raise = 2.0 * opts.rel_tol;
            continue;
        }
        if (!hs.ok) {  // the test could not be carried out at this level: raise it (below)
            raise *= 4.0;
            gamma *= 1.0 + raise;
            continue;
        }
        // Resolve each doubtful eigenvalue by local searches around its w: sigma_max at w and
        // golden-section searches on windows of half-width |Re lambda|, 10 |Re lambda|,
        // 1e-3 w, 0.1 w and 0.5 w (a missed crossing pair, or a peak the eigenvalue pins down
        // only roughly, lies within a few of its perturbation radii; the radius itself is
        // useless as a window when it exceeds w, hence the fixed relative widths).
        for (const auto& d : hs.doubtful) {
            improve(fr.sigma_max(d.w), d.w, d.w, d.w);
            for (double half : {d.re, 10.0 * d.re, 1e-3 * d.w, 0.1 * d.w, 0.5 * d.w}) {
                const double lo = std::max(0.0, d.w - half), hi = d.w + half;
                if (!(hi > lo) || !std::isfinite(hi)) continue;
                const auto [w, s] = golden_max([&](double x) { return fr.sigma_max(x); }, lo, hi);
                improve(s, w, lo, hi);
            }
        }
        if (lb >= gamma) {
            gamma = (1.0 + 2.0 * opts.rel_tol) * lb;
            raise = 2.0 * opts.rel_tol;
            continue;
        }
        // Every eigenvalue that the scaled test could not exclude from the axis has been
        // examined locally and nowhere reaches gamma: accept the level.
        certified = true;
        break;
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
    if (certified) {
        res.ok = true;
        // lb > gamma here would mean the polish found a value above a certified level: the
        // difference is rounding of the evaluations (the test was clean at gamma); the bounds
        // must stay ordered, so upper is the larger.
        res.upper = std::max(gamma, lb);
    } else {
        res.failure = "no certified upper bound in " + std::to_string(opts.max_iter) +
                      " Hamiltonian eigenvalue problems (eigenvalues too close to the imaginary axis to decide)";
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
        const dense::PartialPivLU<MatrixXd> lu(sys.A + I);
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
