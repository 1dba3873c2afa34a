#include "io/result_json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "analysis/freqresp.hpp"
#include "export/sos.hpp"
#include "linalg/dense.hpp"
#include "lti/abscissa.hpp"
#include "lti/interconnect.hpp"
#include "synthesis/dob.hpp"
#include "synthesis/ncf.hpp"
#include "synthesis/ncf_discrete.hpp"

namespace dobshape::io {

namespace {

using json = nlohmann::json;

json care_json(const CareResult& c) {
    return {{"ok", c.ok},
            {"rel_residual", c.rel_residual},
            {"rcond_u11", c.rcond_u11},
            {"symmetry_error", c.symmetry_error},
            {"stable_count", c.stable_count},
            {"min_abs_real_eig", c.min_abs_real_eig},
            {"newton_iterations", c.newton_iterations},
            {"closed_loop_abscissa", c.closed_loop_abscissa}};
}

json dare_json(const DareResult& c) {
    return {{"ok", c.ok},
            {"rel_residual", c.rel_residual},
            {"rcond_u11", c.rcond_u11},
            {"rcond_r", c.rcond_r},
            {"symmetry_error", c.symmetry_error},
            {"stable_count", c.stable_count},
            {"min_circle_distance", c.min_circle_distance},
            {"newton_iterations", c.newton_iterations},
            {"closed_loop_radius", c.closed_loop_radius}};
}

double spectral_radius_of(const StateSpace& G) {
    double m = 0.0;
    const VectorXcd p = G.poles();
    for (Index i = 0; i < p.size(); ++i) m = std::max(m, std::abs(p[i]));
    return m;
}

/// JSON numbers must be finite; ±inf (e.g. a DC gain at a pole at s = 0) becomes a string.
json num(double v) { return verify::json_number(v); }

std::string fmt(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.10g", v);
    return b;
}

}  // namespace

json zpk_to_json(const Zpk& z) {
    auto roots = [](const std::vector<std::complex<double>>& r) {
        json a = json::array();
        for (const auto& x : r) a.push_back(json::array({x.real(), x.imag()}));
        return a;
    };
    return {{"z", roots(z.z)}, {"p", roots(z.p)}, {"k", z.k}};
}

DesignRun run_design(const DesignSpec& spec) {
    DesignRun r;
    r.spec = spec;
    LoopShapingOptions opt;
    opt.gamma_factor = spec.gamma_factor;
    r.design = ncfsyn(spec.plant, spec.W1, spec.W2, opt);  // a discrete plant: ncfsyn_discrete() (SB10KD/SB10ZD)
    const bool discrete = r.design.discrete.has_value();
    if (!discrete) {
        // integrators (poles at s = 0) of the weights, hence of K, and of the loop K G; counted for
        // continuous designs only (a discrete design's integrators sit at z = 1, not handled here)
        const double eps = std::numeric_limits<double>::epsilon();
        for (const StateSpace* w : {&spec.W1, &spec.W2})
            r.controller_integrators +=
                verify::poles_at_origin(*w, 1e3 * static_cast<double>(std::max<Index>(w->nx(), 1)) * eps);
        r.loop_integrators = r.controller_integrators + verify::poles_at_origin(spec.plant);
    }
    const LeftCoprimeFactors lcf = discrete ? discrete_normalized_lcf(r.design.Gs, r.design.discrete->ncf)
                                            : normalized_lcf(r.design.Gs, r.design.margin);
    r.achieved = hinf_norm(robust_stability_tf(r.design.Gs, r.design.K_inf, lcf));  // on the unit circle if discrete
    if (!r.achieved.ok) throw NumericalFailure("H-infinity norm of Eq. (4): " + r.achieved.failure);
    // balanced first (an exact similarity): K carries modes up to ~1e8 rad/s with gains ~1e10 on
    // some plants, and the unbalanced closed-loop matrix then put a stable pole at +2.45
    const StateSpace S = balance(output_sensitivity(spec.plant, r.design.K));
    r.closed_loop_abscissa = discrete ? spectral_radius_of(S) : spectral_abscissa(S);
    if (!(discrete ? r.closed_loop_abscissa < 1.0 : r.closed_loop_abscissa < 0.0))
        throw NumericalFailure(std::string("the closed loop of the plant and K is not stable (") +
                               (discrete ? "largest pole magnitude " : "largest pole real part ") +
                               std::to_string(r.closed_loop_abscissa) + ")");
    if (spec.is_siso()) {
        r.Q = q_filter(spec.plant, r.design.K);  // Eq. (10)
        r.Q_reduction = verify::reduce_checked(*r.Q);
        r.Q_min = r.Q_reduction.sys;
        r.Q_zpk = firmware::siso_zpk(*r.Q_min);
        // The zpk and the expanded polynomials are printed only when they reproduce the
        // verified state space: both are lossy for high-order or stiff Q (transmission zeros
        // near a tiny feedthrough, expansion of roots spread over decades); the ss is always
        // printed and always checked against Eqs. (9)/(10).
        r.Q_zpk_mismatch = verify::zpk_realization_mismatch(*r.Q_zpk, *r.Q_min, 1e-6).ratio;
        r.Q_zpk_verified = r.Q_zpk_mismatch <= 1.0;
        r.Q_tf_mismatch = verify::tf_realization_mismatch(to_tf(*r.Q_zpk), *r.Q_min, 1e-6).ratio;
        r.Q_tf_verified = r.Q_zpk_verified && r.Q_tf_mismatch <= 1.0;
    }
    r.verification = verify_design(r);
    // The certified achieved norm above γ is a wrong controller: refuse with the numbers.
    for (const verify::Check& c : r.verification.checks)
        if (c.name == "achieved_norm_le_gamma" && !c.passed)
            throw NumericalFailure(
                "the controller of " +
                (discrete ? std::string("SLICOT ") + r.design.discrete->formula : std::string("Eq. (14)")) +
                " at gamma = " + fmt(r.design.gamma) + " (gamma_min = " + fmt(r.design.margin.gamma_min) +
                ", gamma_factor " + fmt(spec.gamma_factor) + ") achieves a certified norm of " + fmt(r.achieved.upper) +
                " > gamma: " +
                (discrete ? std::string("(gamma^2 - 1) I - PQ is nearly singular; use a larger gamma_factor")
                          : std::string("the Riccati solutions are not accurate enough for this plant")));
    try {
        verify::require(r.verification, "design");
    } catch (const NumericalFailure& e) {
        // Discrete designs use SLICOT's regular formulas, ill-conditioned close to the optimum
        // ((gamma^2 - 1) I - PQ nearly singular): say so. (The continuous controller comes from
        // the descriptor form and has no such limit.)
        if (discrete && spec.gamma_factor < 1.0 + 1e-4)
            throw NumericalFailure(std::string(e.what()) + " (gamma_factor " + fmt(spec.gamma_factor) +
                                   " is very close to 1: the discrete controller formulas are ill-conditioned there; "
                                   "use a larger gamma_factor)");
        throw;
    }
    return r;
}

namespace {

/// The discrete counterparts of checks 1 and 2 of verify_design(): Schur stability by two
/// routes, and the residuals of the three DAREs and γ_min by the Hankel route.
void verify_discrete_loop_and_riccati(const DesignRun& r, verify::Report& v) {
    const LoopShapingDesign& d = r.design;
    const DiscreteMcFarlaneGlover& k = *d.discrete;
    // 1. Schur stability, from the raw matrices (not through interconnect.hpp).
    const double r_direct = verify::closed_loop_abscissa_direct(r.spec.plant, d.K);  // largest |z| for discrete models
    v.add("closed_loop_stable", "largest magnitude of the closed-loop poles (z-plane) of the plant with K, u = K y, "
                                "assembled directly from (A, B, C, D) of both (Schur stable: < 1)",
          r_direct, "<", 1.0);
    // The same by the interconnection route; what decides stability is the distance 1 - |z| to
    // the circle, so the two routes must agree on it to 10 % (as the continuous abscissa check).
    v.add("closed_loop_radius_routes_agree",
          "relative difference of 1 - (largest closed-loop pole magnitude) by the direct assembly and by the "
          "interconnection route (both balanced); a large difference means the poles are too ill-conditioned to "
          "decide stability",
          std::abs(r_direct - r.closed_loop_abscissa) / std::max(std::abs(1.0 - r_direct), 1e-300), "<=", 0.1);
    v.add("shaped_loop_stable", "largest magnitude of the closed-loop poles of G_s = W2 G W1 with K_inf (Schur stable: < 1)",
          verify::closed_loop_abscissa_direct(d.Gs, d.K_inf), "<", 1.0);

    // 2. The three DAREs, residuals recomputed here (dare_residual(): relative to the terms that
    //    cancel) from P, Q, X and the data they solve: 1e-6 for the reason given for the CAREs in
    //    verify_design() (a guard against a non-solution; the quality of the solutions is judged
    //    by what they produce).
    {
        const MatrixXd& A = d.Gs.A;
        const MatrixXd& B = d.Gs.B;
        const MatrixXd& C = d.Gs.C;
        const MatrixXd& D = d.Gs.D;
        const double rp = dare_residual(A, B, C.transpose() * C, d.margin.S, C.transpose() * D, d.margin.X);
        const double rq = dare_residual(A.transpose(), C.transpose(), B * B.transpose(), d.margin.R, B * D.transpose(), d.margin.Z);
        const double rx = dare_residual(A, k.Bx, C.transpose() * C, k.Rx, k.Sx, k.X);
        v.add("riccati_residual",
              "largest relative residual of the control and filter DAREs of the discrete normalized coprime factors (P, "
              "Q) and of the third, indefinite DARE of " + k.formula + " (X), recomputed from the returned matrices",
              std::max({rp, rq, rx}), "<=", 1e-6);
    }
    // gamma_min = (1 + lambda_max(QP))^(1/2) against 1/b_opt of the Hankel norm h of [N M]
    // (discrete Gramians): that route loses accuracy as gamma_min grows (d gamma / gamma =
    // (gamma^2 - 1) dh / h, h to ~100 eps), so the allowance is 1e-8 + (gamma_min^2 - 1) 1e3 eps;
    // a wrong gamma_min (another formula, a wrong Riccati solution) is off at O(1).
    const double g = d.margin.gamma_min;
    v.add("gamma_min_hankel_route",
          "relative difference of gamma_min = (1 + lambda_max(QP))^(1/2) and 1/b_opt from the Hankel norm of the "
          "discrete normalized coprime factors [N M], divided by 1e-8 + (gamma_min^2 - 1) 1e3 eps",
          std::abs(g - k.ncf.gamma_min) / g / (1e-8 + (g * g - 1.0) * 1e3 * std::numeric_limits<double>::epsilon()), "<=",
          1.0);
}

/// Checks 1 and 2 of verify_design() for a continuous design: stability and the CAREs of Eq. (6).
void verify_continuous_loop_and_riccati(const DesignRun& r, verify::Report& v) {
    const LoopShapingDesign& d = r.design;
    const DesignSpec& spec = r.spec;

    // 1. Internal stability, from the raw matrices (not through interconnect.hpp).
    const double a_direct = verify::closed_loop_abscissa_direct(spec.plant, d.K);
    v.add("closed_loop_stable", "largest real part of the closed-loop poles of the plant with K, u = K y, assembled "
                                "directly from (A, B, C, D) of both [rad/s]",
          a_direct, "<", 0.0);
    // The same abscissa by the interconnection route (run_design's closed_loop_abscissa): on
    // extreme plants (gamma_min ~ 1e8) the closed-loop poles are so ill-conditioned that the two
    // routes disagree (-4.5 against -2.2 rad/s seen), and then neither decides stability. 10 %
    // of the abscissa is far above the rounding of a well-conditioned pole (~1e-10 relative).
    v.add("closed_loop_abscissa_routes_agree",
          "relative difference of the closed-loop abscissa by the direct assembly and by the interconnection route "
          "(both balanced); a large difference means the poles are too ill-conditioned to decide stability",
          std::abs(a_direct - r.closed_loop_abscissa) / std::max(std::abs(a_direct), 1e-300), "<=", 0.1);
    v.add("shaped_loop_stable", "largest real part of the closed-loop poles of G_s = W2 G W1 with K_inf [rad/s]",
          verify::closed_loop_abscissa_direct(d.Gs, d.K_inf), "<", 0.0);

    // 2. The Riccati equations of Eq. (6), residuals recomputed here from X, Z and G_s.
    {
        const MatrixXd& A = d.Gs.A;
        const MatrixXd& B = d.Gs.B;
        const MatrixXd& C = d.Gs.C;
        const MatrixXd& D = d.Gs.D;
        const dense::LLT<MatrixXd> Sl(d.margin.S), Rl(d.margin.R);
        const MatrixXd At = A - B * Sl.solve(D.transpose() * C);
        const MatrixXd BSB = B * Sl.solve(B.transpose());
        const MatrixXd CRC = C.transpose() * Rl.solve(C);
        const MatrixXd& X = d.margin.X;
        const MatrixXd& Z = d.margin.Z;
        const MatrixXd rx = At.transpose() * X + X * At - X * BSB * X + CRC;
        const MatrixXd rz = At * Z + Z * At.transpose() - Z * CRC * Z + BSB;
        // relative to the size of the terms that cancel
        const double sx = 2 * (At.norm() * X.norm()) + (X * BSB * X).norm() + CRC.norm();
        const double sz = 2 * (At.norm() * Z.norm()) + (Z * CRC * Z).norm() + BSB.norm();
        const double res = std::max(rx.norm() / std::max(sx, 1e-300), rz.norm() / std::max(sz, 1e-300));
        // A backward-stable solve leaves a residual of order n·eps·cond relative to these terms
        // (up to ~3e-8 seen on random stiff shaped plants). This check guards against a garbage
        // solution (overflow, NaN, a non-solution: residual O(1)); whether X and Z are good
        // enough is decided by what they produce (closed-loop stability, the certified norm
        // against gamma, Q against Eqs. 9/10). Hence 1e-6.
        v.add("riccati_residual", "relative residual of the two Riccati equations of Eq. (6), recomputed from X, Z", res,
              "<=", 1e-6);
    }
}

}  // namespace

verify::Report verify_design(const DesignRun& r) {
    const LoopShapingDesign& d = r.design;
    const DesignSpec& spec = r.spec;
    const bool discrete = d.discrete.has_value();
    verify::Report v;
    if (discrete) verify_discrete_loop_and_riccati(r, v);
    else verify_continuous_loop_and_riccati(r, v);

    // 3. The achieved norm of Eq. (4): certified upper bound against gamma, and against an
    //    independent grid lower bound on the four-block realization (same norm, Appendix A).
    v.add("achieved_norm_le_gamma",
          std::string("certified upper bound of the Eq. (4) norm") + (discrete ? " on the unit circle" : "") +
              " divided by gamma (1e-8: rounding of the Riccati solutions and of " +
              (discrete ? "the " + d.discrete->formula + " formulas)" : std::string("Eq. (14))")),
          r.achieved.upper / d.gamma, "<=", 1.0 + 1e-8);
    {
        const StateSpace fb = four_block(d.Gs, d.K_inf);
        const FrequencyResponse fr(fb);
        const std::vector<double> w = verify::probe_frequencies({&fb}, 2000);
        std::vector<std::pair<double, std::size_t>> sv;
        for (std::size_t k = 0; k < w.size(); ++k) sv.emplace_back(fr.sigma_max(w[k]), k);
        std::sort(sv.rbegin(), sv.rend());
        // refine around the four best points (ternary search between their neighbours): a
        // lightly damped peak narrower than the grid spacing is found this way; then the
        // candidates (and the reported peak) are re-evaluated in long double on the original
        // realization (verify::sigma_max_long_double), so an inaccurate double evaluation can
        // neither hide a peak nor fake one
        std::vector<double> cand{r.achieved.peak_frequency};
        for (std::size_t t = 0; t < std::min<std::size_t>(4, sv.size()); ++t) {
            const std::size_t k = sv[t].second;
            double a = k > 0 ? w[k - 1] : w[k], b = k + 1 < w.size() ? w[k + 1] : w[k];
            for (int it = 0; it < 80 && b > a * (1.0 + 1e-15); ++it) {
                const double m1 = a + (b - a) / 3.0, m2 = b - (b - a) / 3.0;
                const double f1 = fr.sigma_max(m1), f2 = fr.sigma_max(m2);
                if (f1 < f2) a = m1;
                else b = m2;
            }
            cand.push_back(0.5 * (a + b));
            cand.push_back(w[k]);
        }
        double grid_max = 0.0;
        const StateSpace eq4 = robust_stability_tf(
            d.Gs, d.K_inf, discrete ? discrete_normalized_lcf(d.Gs, d.discrete->ncf) : normalized_lcf(d.Gs, d.margin));
        for (double x : cand) {
            if (!(x >= 0.0)) continue;
            grid_max = std::max(grid_max, static_cast<double>(verify::sigma_max_long_double(fb, x)));
            grid_max = std::max(grid_max, static_cast<double>(verify::sigma_max_long_double(eq4, x)));
        }
        // two evaluations of the same norm on different realizations agree to ~1e-12
        // relative on these problems; 1e-9 is the rounding allowance.
        v.add("achieved_norm_upper_vs_grid",
              std::string("largest sigma (long double, dense LU) of Eq. (4) and of the four-block [K_inf; I](I - G_s "
                          "K_inf)^-1 [I G_s] at the reported peak and at the best points of a grid refined at the poles") +
                  (discrete ? " (z = e^{j w Ts}, w in (0, pi/Ts])" : "") +
                  ", divided by the certified upper bound (must not exceed it)",
              grid_max / r.achieved.upper, "<=", 1.0 + 1e-9);
    }

    // 4. The Q-filter (SISO): the printed realization and zpk against Eq. (10) and Eq. (9)
    //    evaluated pointwise from the spec's plant and the printed K.
    if (r.Q_min) {
        const StateSpace& Q = *r.Q_min;
        // continuous: largest real part of the poles; discrete: largest magnitude (Schur: < 1)
        const auto measure = [&](std::complex<double> p) { return discrete ? std::abs(p) : p.real(); };
        double qa = -std::numeric_limits<double>::infinity();
        const VectorXcd qp = Q.poles();
        for (Index i = 0; i < qp.size(); ++i) qa = std::max(qa, measure(qp[i]));
        if (r.Q_zpk_verified)
            for (const auto& p : r.Q_zpk->p) qa = std::max(qa, measure(p));
        if (discrete)
            v.add("q_stable", "largest magnitude of the poles (z-plane) of the printed Q (state space and zpk)", qa, "<", 1.0);
        else
            v.add("q_stable", "largest real part of the poles of the printed Q (state space and zpk) [rad/s]", qa, "<", 0.0);

        const FrequencyResponse fg(spec.plant), fk(d.K), fq(Q);
        std::optional<FrequencyResponse> fn, fm;  // Ñ, M̃ of the plant for Eq. (9)
        try {
            const LeftCoprimeFactors f = discrete ? discrete_normalized_lcf(spec.plant, discrete_ncf_margin(spec.plant))
                                                  : normalized_lcf(spec.plant);
            fn.emplace(f.N);
            fm.emplace(f.M);
        } catch (const std::exception&) {
            // Eq. (9) then uses Ñ⁻¹M̃ = G⁻¹ pointwise (same identity, no factorization)
        }
        // discrete: every frequency in (0, pi/Ts] (probe_frequencies), evaluated at z = e^{j w Ts}
        const std::vector<double> w = verify::probe_frequencies({&spec.plant, &d.K, &*r.Q});
        // rounding bounds of the three evaluations (verify::evaluation_rounding_bound)
        const std::vector<double> bq = verify::evaluation_rounding_bound(Q, w);
        const std::vector<double> bg = verify::evaluation_rounding_bound(spec.plant, w);
        const std::vector<double> bk = verify::evaluation_rounding_bound(d.K, w);
        std::vector<std::complex<double>> q10(w.size()), q9(w.size());
        std::vector<double> ref_bound(w.size());
        double peak = 0.0;
        for (std::size_t k = 0; k < w.size(); ++k) {
            const std::complex<double> g = fg.at(w[k])(0, 0), kk = fk.at(w[k])(0, 0);
            if (!std::isfinite(std::abs(g)) || !std::isfinite(std::abs(kk))) {
                // A pole of K or G on the axis at this point (an integrator at w = 0): L = K G is
                // infinite, and Eq. (10) -L/(1 - L) = 1/(1 - 1/L) and Eq. (9) K(K - G^-1)^-1 =
                // 1/(1 - K^-1 G^-1) both tend to 1 exactly, provided the other factor is not 0
                // there (a zero of G at a pole of K would make W2 G W1 undetectable: refused by
                // ncfsyn). The printed Q is compared with that limit.
                const bool limit = std::abs(g) > 0.0 && std::abs(kk) > 0.0;
                q10[k] = q9[k] = limit ? 1.0 : std::numeric_limits<double>::quiet_NaN();
                ref_bound[k] = 0.0;
                if (limit) peak = std::max(peak, 1.0);
                continue;
            }
            const std::complex<double> L = kk * g;
            q10[k] = -L / (1.0 - L);  // Eq. (10)
            const std::complex<double> ninv_m =
                fn ? fm->at(w[k])(0, 0) / fn->at(w[k])(0, 0) : 1.0 / g;  // Ñ⁻¹ M̃ = G⁻¹
            q9[k] = kk / (kk - ninv_m);  // Eq. (9)
            // dQ = dL / (1 - L)^2 with dL = |K| dG + |G| dK
            ref_bound[k] = (std::abs(kk) * bg[k] + std::abs(g) * bk[k]) / std::norm(1.0 - L);
            if (std::isfinite(std::abs(q10[k]))) peak = std::max(peak, std::abs(q10[k]));
        }
        // Allowance at each point: 1e-6 relative, or 1e-9 of the peak where |Q| is tiny (a
        // relative-degree-3 Q falls far below its peak), plus the rounding bounds of evaluating
        // the printed Q and the reference from their realizations (near a zero, or where Q is
        // far below its internal signals, that is the accuracy any realization has). A wrongly
        // removed or kept mode changes Q by far more than all of these.
        auto worst = [&](auto&& printed, const std::vector<std::complex<double>>& ref, bool with_q_bound, double& at) {
            double m = 0.0;
            for (std::size_t k = 0; k < w.size(); ++k) {
                const double a = std::abs(ref[k]);
                if (!std::isfinite(a) || !std::isfinite(ref_bound[k])) continue;  // a pole on the axis
                const double allow = 1e-6 * a + 1e-9 * peak + ref_bound[k] + (with_q_bound ? bq[k] : 0.0);
                const double e = std::abs(printed(w[k]) - ref[k]) / allow;
                if (!(e <= m)) m = e, at = w[k];
            }
            return m;
        };
        double at10 = 0.0, at9 = 0.0;
        const double e10 = worst([&](double x) { return fq.at(x)(0, 0); }, q10, true, at10);
        const double e9 = worst([&](double x) { return fq.at(x)(0, 0); }, q9, true, at9);
        v.add("q_matches_eq10",
              "printed Q (state space) against Eq. (10) -KG(1 - KG)^-1 from the spec's plant and the printed K, at 0, "
              "around every pole and on a grid (at a pole of K or G on the axis, e.g. an integrator at 0, against the "
              "limit Q = 1): max |error| / (1e-6 |Q| + 1e-9 peak|Q| + evaluation rounding bounds) (worst at " +
                  fmt(at10) + " rad/s)",
              e10, "<=", 1.0);
        v.add("q_matches_eq9",
              std::string("printed Q (state space) against Eq. (9) K(K - N^-1 M)^-1 with ") +
                  (fn ? "the normalized coprime factors of the plant" : "N^-1 M = G^-1 pointwise") +
                  ": max |error| / (1e-6 |Q| + 1e-9 peak|Q| + evaluation rounding bounds) (worst at " + fmt(at9) +
                  " rad/s)",
              e9, "<=", 1.0);
        if (r.loop_integrators > 0) {
            // Integral action in the loop (a pole of K G at s = 0): Eq. (10) gives Q(0) = 1
            // exactly (1 - Q = (1 - KG)^-1 vanishes at 0). The printed Q must reproduce it to
            // the rounding bound of evaluating its realization at 0 (verify::evaluation_rounding_bound,
            // a first-order bound from the backward error of the solve), nothing looser.
            const double q0 = std::abs(fq.at(0.0)(0, 0) - 1.0);
            const double b0 = verify::evaluation_rounding_bound(Q, {0.0})[0];
            v.add("q_dc_gain_one",
                  "integral action in the loop (" + std::to_string(r.loop_integrators) +
                      " pole(s) of K G at s = 0): |Q(0) - 1| of the printed Q divided by the rounding bound of "
                      "evaluating it at 0 (Eq. (10) gives Q(0) = 1 exactly)",
                  b0 > 0.0 ? q0 / b0 : (q0 == 0.0 ? 0.0 : std::numeric_limits<double>::infinity()), "<=", 1.0);
        }
        if (r.Q_zpk_verified) {
            double atz = 0.0;
            const Zpk& z = *r.Q_zpk;
            const double ez = worst([&](double x) {
                return z(discrete ? std::polar(1.0, x * spec.Ts) : std::complex<double>(0.0, x));
            }, q9, false, atz);
            v.add("q_zpk_matches_eq9",
                  "printed Q (zeros, poles, gain) against Eq. (9): max |error| / (1e-6 |Q| + 1e-9 peak|Q| + rounding "
                  "bound of the reference) (worst at " + fmt(atz) + " rad/s)",
                  ez, "<=", 1.0);
        }
        if (r.Q_tf_verified)
            v.add("q_tf_matches_ss",
                  "printed Q polynomials num/den (Horner, with its own rounding bound) against the printed state space",
                  r.Q_tf_mismatch, "<=", 1.0);
    }
    return v;
}

json to_json(const DesignRun& r) {
    const LoopShapingDesign& d = r.design;
    json j;
    j["plant"] = {{"nu", r.spec.plant.nu()}, {"ny", r.spec.plant.ny()}, {"nx", r.spec.plant.nx()}, {"form", r.spec.plant_form}};
    j["feedback_convention"] = "positive: u = K y";
    j["gamma_factor"] = r.spec.gamma_factor;
    j["gamma_min"] = d.margin.gamma_min;
    j["eps_max"] = d.margin.eps_max;
    j["gamma"] = d.gamma;
    j["achieved_norm"] = r.achieved.norm;
    j["achieved_norm_upper"] = num(r.achieved.upper);
    j["achieved_norm_lower"] = num(r.achieved.lower);
    j["achieved_norm_peak_rad_s"] = num(r.achieved.peak_frequency);
    j["shaped_plant_order"] = d.Gs.nx();
    j["controller_integrators"] = r.controller_integrators;
    j["controller"] = ss_to_json(d.K);  // with "Ts" for a discrete design
    j["shaped_controller"] = ss_to_json(d.K_inf);
    if (d.discrete) {
        const DiscreteMcFarlaneGlover& k = *d.discrete;
        j["Ts"] = r.spec.Ts;
        j["formula"] = k.formula + (k.formula == "SB10KD" ? " (discrete, D = 0)" : " (discrete, D != 0)");
        j["closed_loop_stable"] = r.closed_loop_abscissa < 1.0;
        j["closed_loop_spectral_radius"] = r.closed_loop_abscissa;
        j["dare"] = {{"p", dare_json(k.ncf.dare_x)}, {"q", dare_json(k.ncf.dare_z)}, {"x", dare_json(k.dare_x)}};
        j["rcond"] = {{"gamma_matrix", k.rcond_gamma}, {"rx", k.rcond_rx}, {"ip_d_dk", k.rcond_ip_d_dk}, {"im_dk_d", k.rcond_im_dk_d}};
        j["x_routes_rel_difference"] = num(k.x_routes_rel_difference);
        j["gamma_min_hankel"] = k.ncf.gamma_min;
    } else {
        j["closed_loop_stable"] = r.closed_loop_abscissa < 0.0;
        j["closed_loop_abscissa"] = r.closed_loop_abscissa;
        j["care"] = {{"x", care_json(d.margin.care_x)}, {"z", care_json(d.margin.care_z)}};
    }
    if (r.spec.sample_rate_hz) j["sample_rate_hz"] = *r.spec.sample_rate_hz;
    if (r.Q) {
        const TransferFunction tf = to_tf(*r.Q_zpk);
        // DC: s = 0, or z = 1 for a discrete Q
        const double dc = std::abs(evalfr(*r.Q_min, {d.discrete ? 1.0 : 0.0, 0.0})(0, 0));
        j["Q"] = {{"equation", "Eq. (10): Q = -K G (1 - K G)^-1"}, {"ss", ss_to_json(*r.Q_min)}};
        if (r.Q_tf_verified) {
            j["Q"]["tf"] = {{"num", tf.num}, {"den", tf.den}};
        } else {
            j["Q"]["tf"] = nullptr;
            j["Q"]["tf_omitted"] = "the expanded polynomials do not reproduce the verified state space to 1e-6 "
                                   "(mismatch ratio " + fmt(r.Q_tf_mismatch) + "): use zpk or ss";
        }
        if (r.Q_zpk_verified) {
            j["Q"]["zpk"] = zpk_to_json(*r.Q_zpk);
        } else {
            j["Q"]["zpk"] = nullptr;
            j["Q"]["zpk_omitted"] = "the computed zeros do not reproduce the verified state space to 1e-6 (mismatch "
                                    "ratio " + fmt(r.Q_zpk_mismatch) + "; ill-conditioned zeros): use ss";
        }
        j["q_dc_gain_db"] = num(20.0 * std::log10(dc));
        j["q_order"] = r.Q_min->nx();
        j["q_realization_order"] = r.Q->nx();
        j["q_reduction"] = {{"proposed_order", r.Q_reduction.reduced_order},
                            {"kept", r.Q_reduction.reduction_kept},
                            {"mismatch_ratio", num(r.Q_reduction.mismatch.ratio)},
                            {"note", "minreal() result checked against the unreduced Eq. (10) realization at 0, "
                                     "around every pole and on a grid (1e-8 relative); kept = false: the unreduced "
                                     "(balanced) realization is printed"}};
        if (r.Q_zpk_verified)
            j["q_relative_degree"] = static_cast<long>(r.Q_zpk->p.size()) - static_cast<long>(r.Q_zpk->z.size());
        else
            j["q_relative_degree"] = nullptr;  // the zeros are not reliable enough to count them
    }
    j["verification"] = r.verification.to_json();
    return j;
}

}  // namespace dobshape::io
