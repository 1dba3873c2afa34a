#include "analysis/dob_analysis.hpp"

#include <cmath>
#include <complex>
#include <limits>

#include "analysis/freqresp.hpp"
#include "analysis/hinf_norm.hpp"
#include "core/numeric.hpp"
#include "linalg/dense.hpp"
#include "lti/interconnect.hpp"
#include "synthesis/dob.hpp"
#include "synthesis/loop_shaping.hpp"
#include "synthesis/ncf.hpp"

namespace dobshape {

namespace {

using cd = std::complex<double>;
using numeric::kEps;  // machine epsilon (core/numeric.hpp)
constexpr double kPi = 3.14159265358979323846;

void require_siso(const StateSpace& s, const char* what) {
    if (s.nu() != 1 || s.ny() != 1) throw InvalidArgument(std::string(what) + " must be SISO");
    if (!s.is_continuous()) throw InvalidArgument(std::string(what) + " must be continuous-time");
}

/// Relative degree by Markov parameters: first k ≥ 0 with |M_k| above rounding level, where
/// M_0 = D, M_k = C A^{k−1} B, and the level is 1e3·n·eps·‖C‖‖A‖^{k−1}‖B‖ (the rounding of a
/// product of k+1 factors is bounded by ~k·eps times the product of the norms; 1e3·n leaves
/// room for the conditioning of the realization).
int markov_relative_degree(const StateSpace& s) {
    const double n = static_cast<double>(std::max<Index>(s.nx(), 1));
    if (std::abs(s.D(0, 0)) > 1e3 * kEps) return 0;
    MatrixXd v = s.B;  // A^{k−1} B
    double scale = s.B.norm() * s.C.norm();
    const double an = s.A.norm();
    for (Index k = 1; k <= s.nx(); ++k) {
        const double m = (s.C * v)(0, 0);
        if (std::abs(m) > 1e3 * n * kEps * scale) return static_cast<int>(k);
        v = s.A * v;
        scale *= an;
    }
    return -1;  // identically zero
}

/// |Q(jω)| falls to level: bisection on log ω between a (above) and b (below).
double bisect_level(const FrequencyResponse& fr, double a, double b, double level) {
    for (int it = 0; it < 200 && b / a > 1.0 + 1e-13; ++it) {
        const double m = std::sqrt(a * b);
        if (std::abs(fr.at(m)(0, 0)) > level) a = m; else b = m;
    }
    return std::sqrt(a * b);
}

/// Monic denominator and numerator (same length, highest power first) of a SISO model:
/// den = det(sI − A), num = det(sI − A + B C) − det(sI − A) + D det(sI − A)
/// (det(sI − A + BC) = det(sI − A)(1 + C (sI − A)⁻¹ B)).
void tf_coefficients(const StateSpace& s, Poly& num, Poly& den) {
    std::vector<cd> pa, pz;
    const VectorXcd ea = s.poles();
    for (Index i = 0; i < ea.size(); ++i) pa.push_back(ea(i));
    dense::EigenSolver<MatrixXd> es(s.A - s.B * s.C, false);
    for (Index i = 0; i < es.eigenvalues().size(); ++i) pz.push_back(es.eigenvalues()(i));
    den = poly(pa);
    const Poly p2 = poly(pz);
    num.assign(den.size(), 0.0);
    for (std::size_t i = 0; i < den.size(); ++i) num[i] = p2[i] - den[i] + s.D(0, 0) * den[i];
}

double sigma_max_2x2(const Eigen::Matrix2cd& M) { return dense::JacobiSVD<Eigen::Matrix2cd>(M).singularValues()(0); }

}  // namespace

QFilterAnalysis analyze_q_filter(const StateSpace& G, const StateSpace& K, const QFilterOptions& opts) {
    require_siso(G, "analyze_q_filter: G");
    require_siso(K, "analyze_q_filter: K_DOB");
    QFilterAnalysis a;
    a.Q = q_filter(G, K);
    if (!a.Q.is_stable()) throw NumericalFailure("analyze_q_filter: Q is unstable (K_DOB does not stabilize G)");
    a.minimal = minimal_realization(a.Q, opts.minimal_hsv_tol);
    const Index r = hsv_order(a.minimal.hsv, opts.reduced_hsv_tol);
    a.reduced = balanced_reduction(a.minimal.sys, r, ReductionMethod::Truncation);
    // The HSVs reported for the reduction are those of the full Q (its exact minimal part has
    // the same nonzero values); keep the full list.
    a.reduced.hsv = a.minimal.hsv;

    a.dc_gain_db = 20.0 * std::log10(std::abs(evalfr(a.Q, 0.0)(0, 0)));
    a.cutoff_hz = minus3db_frequency(a.Q) / (2.0 * kPi);

    // On the full realization of Eq. (10): its Markov parameters vanish structurally (to rounding)
    // below the relative degree, whereas a truncated model has tiny nonzero ones.
    const StateSpace Qb = balance(a.Q);
    a.relative_degree = markov_relative_degree(Qb);
    a.relative_degree_pz = static_cast<int>(Qb.nx()) - static_cast<int>(transmission_zeros(Qb).size());
    a.poles_reduced = a.reduced.sys.poles();
    a.zeros_reduced = transmission_zeros(a.reduced.sys);
    tf_coefficients(a.reduced.sys, a.num_reduced, a.den_reduced);
    return a;
}

double minus3db_frequency(const StateSpace& Q) {
    require_siso(Q, "minus3db_frequency: Q");
    if (Q.nx() == 0) return std::numeric_limits<double>::quiet_NaN();
    const FrequencyResponse fr(Q);
    const double q0 = std::abs(fr.at(0.0)(0, 0));
    const double level = q0 / std::sqrt(2.0);
    // Scan from three decades below the slowest pole to three above the fastest for the first
    // drop below |Q(0)|/√2, then bisect.
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    const VectorXcd p = Q.poles();
    for (Index i = 0; i < p.size(); ++i) {
        lo = std::min(lo, std::abs(p(i)));
        hi = std::max(hi, std::abs(p(i)));
    }
    if (!(lo > 0.0)) throw InvalidArgument("minus3db_frequency: Q has a pole at s = 0");
    const std::vector<double> grid = logspace(std::log10(lo) - 3.0, std::log10(hi) + 3.0, 2000);
    for (std::size_t i = 1; i < grid.size(); ++i)
        if (std::abs(fr.at(grid[i])(0, 0)) <= level) return bisect_level(fr, grid[i - 1], grid[i], level);
    return std::numeric_limits<double>::quiet_NaN();
}

std::vector<cd> q_eq9_pointwise(const StateSpace& G, const StateSpace& K, const std::vector<double>& w) {
    require_siso(G, "q_eq9_pointwise: G");
    require_siso(K, "q_eq9_pointwise: K_DOB");
    // The factors of G itself (the unweighted plant for which K_DOB is the controller).
    const LeftCoprimeFactors f = normalized_lcf(G);
    const FrequencyResponse fn(f.N), fm(f.M), fk(K);
    std::vector<cd> q(w.size());
    for (std::size_t i = 0; i < w.size(); ++i) {
        const cd n = fn.at(w[i])(0, 0), m = fm.at(w[i])(0, 0), k = fk.at(w[i])(0, 0);
        // Eq. (9): K (K − Ñ⁻¹ M̃)⁻¹; at a pole of K on the axis (an integrator at ω = 0) K is
        // infinite and the expression is taken in its limit (1 − K⁻¹ Ñ⁻¹ M̃)⁻¹ = 1.
        q[i] = std::isfinite(std::abs(k)) ? k / (k - m / n) : cd(1.0, 0.0);
    }
    return q;
}

Prop2Result proposition2(const TransferFunction& Gtf, const StateSpace& K, const std::vector<double>& w) {
    if (Gtf.Ts != 0.0) throw InvalidArgument("proposition2: continuous-time plant required");
    require_siso(K, "proposition2: K");
    const StateSpace G = to_ss(Gtf);
    Prop2Result res;
    res.w = w;

    // --- two-block side: [K; 1](1 − G K)⁻¹ M̃⁻¹, M̃ of G's normalized left coprime factors ---
    const LeftCoprimeFactors f = normalized_lcf(G);
    const StateSpace T2 = robust_stability_tf(G, K, f);
    const HinfNormResult h2 = hinf_norm(T2);
    if (!h2.ok) throw NumericalFailure("proposition2: two-block side: " + h2.failure);
    res.two_block_hinf = h2.norm;

    // --- four-block side from Q and G only ---
    const StateSpace Q = balance(q_filter(G, K));
    if (!Q.is_stable()) throw NumericalFailure("proposition2: Q is unstable (the loop is not stable)");
    const Poly& num = Gtf.num;
    const Poly& den = Gtf.den;
    const std::size_t dn = den.size() - 1;
    // Q1 = Q / num (stable iff num is Hurwitz), then Q G⁻¹ = Q1 · den.
    bool min_phase = true;
    for (const cd z : roots(num))
        if (z.real() >= 0.0) min_phase = false;
    res.four_block_hinf = std::numeric_limits<double>::quiet_NaN();
    res.route = "pointwise only: G has right-half-plane zeros, so Q G^-1 has no stable proper realization from Q";
    if (min_phase) {
        const StateSpace Q1 = balance(series(Q, to_ss(TransferFunction({1.0}, num))));
        // den(A) and the constant of the polynomial part; the other polynomial terms (D s^k,
        // C A^j B s^i, i ≥ 1) vanish when the relative degree of Q1 is ≥ deg den.
        const Index n1 = Q1.nx();
        MatrixXd Ak = MatrixXd::Identity(n1, n1);  // A^k
        MatrixXd Cden = MatrixXd::Zero(1, n1);
        double Dnew = 0.0;
        // D s^k (k ≥ 1) is dropped: measure |D| against the scale ‖C‖‖B‖/‖A‖ of C A⁻¹ B.
        const double an = Q1.A.norm();
        double dropped = dn >= 1 ? std::abs(Q1.D(0, 0)) / (Q1.C.norm() * Q1.B.norm() / an) : 0.0;
        for (std::size_t k = 0; k <= dn; ++k) {
            const double dk = den[dn - k];  // coefficient of s^k
            if (k == 0) Dnew += dk * Q1.D(0, 0);
            Cden += dk * Q1.C * Ak;
            Ak = Ak * Q1.A;
        }
        // Constant term Σ_{k≥1} d_k C A^{k−1} B, and the dropped Markov parameters C A^j B,
        // j ≤ dn − 2, relative to ‖C‖‖A‖^j‖B‖.
        MatrixXd v = Q1.B;  // A^{j} B
        double scale = Q1.C.norm() * Q1.B.norm();
        for (std::size_t k = 1; k <= dn; ++k) {
            const double mk = (Q1.C * v)(0, 0);  // C A^{k−1} B
            Dnew += den[dn - k] * mk;
            if (k + 1 <= dn) dropped = std::max(dropped, std::abs(mk) / scale);  // j = k−1 ≤ dn − 2
            v = Q1.A * v;
            scale *= an;
        }
        res.dropped_markov_rel = dropped;
        const StateSpace QGi(Q1.A, Q1.B, Cden, MatrixXd::Constant(1, 1, Dnew));  // Q G⁻¹
        // T4 = [−Q G⁻¹, −Q; 1 − Q, (1 − Q) G]
        const StateSpace one = StateSpace::gain(MatrixXd::Ones(1, 1));
        const StateSpace omq = parallel(one, negate(Q));
        const StateSpace row1 = hstack(negate(QGi), negate(Q));
        const StateSpace row2 = hstack(omq, series(G, omq));
        const StateSpace T4 = vstack(row1, row2);
        const HinfNormResult h4 = hinf_norm(T4);
        if (!h4.ok) throw NumericalFailure("proposition2: four-block side: " + h4.failure);
        res.four_block_hinf = h4.norm;
        res.rel_diff = std::abs(h4.norm - h2.norm) / h2.norm;
        res.route = "state space from Q and G: Q G^-1 = (Q/num)*den realized as (A, B, C den(A), sum_k d_k C A^(k-1) B)";
    }

    // --- pointwise on the grid, each side from its own ingredients ---
    const FrequencyResponse fq(Q), fk(K), fm(f.M);
    res.sigma_two.resize(w.size());
    res.sigma_four.resize(w.size());
    res.grid_max_rel_diff = 0.0;
    for (std::size_t i = 0; i < w.size(); ++i) {
        const cd s(0.0, w[i]);
        const cd g = Gtf(s), k = fk.at(w[i])(0, 0), m = fm.at(w[i])(0, 0), q = fq.at(w[i])(0, 0);
        const cd t = 1.0 / ((1.0 - g * k) * m);
        res.sigma_two[i] = std::abs(t) * std::sqrt(std::norm(k) + 1.0);
        Eigen::Matrix2cd M;
        M << -q / g, -q, 1.0 - q, (1.0 - q) * g;
        res.sigma_four[i] = sigma_max_2x2(M);
        res.grid_max_rel_diff =
            std::max(res.grid_max_rel_diff, std::abs(res.sigma_four[i] - res.sigma_two[i]) / res.sigma_two[i]);
    }
    return res;
}

double gain_crossover(const StateSpace& L, double w_lo, double w_hi, std::size_t n) {
    require_siso(L, "gain_crossover: L");
    if (!(w_lo > 0.0 && w_hi > w_lo && std::isfinite(w_hi))) throw InvalidArgument("gain_crossover: need 0 < w_lo < w_hi");
    const FrequencyResponse fr(L);
    const std::vector<double> g = logspace(std::log10(w_lo), std::log10(w_hi), std::max<std::size_t>(n, 2));
    auto above = [&](double w) { return std::abs(fr.at(w)(0, 0)) > 1.0; };
    for (std::size_t i = 1; i < g.size(); ++i) {
        if (above(g[i - 1]) && !above(g[i])) {
            double a = g[i - 1], b = g[i];
            for (int it = 0; it < 200 && b / a > 1.0 + 1e-13; ++it) {
                const double m = std::sqrt(a * b);
                if (above(m)) a = m; else b = m;
            }
            return std::sqrt(a * b);
        }
    }
    return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace dobshape
