// gen_fig9: Fig. 9, robust stability against the real parameter variations of Sec. 4
// (ωn ± 15 %, ζ ± 5 %) by the structured singular value, with and without the DOB.
//
// The plant with the δ channels exposed (an exact upper LFT, Δ = diag(δ1 I2, δ2)) is closed
// with the designed controllers through dob_controller() (both readings of Fig. 3, and K_x
// alone); M(jω) is the closed loop seen by Δ. Per frequency: the mixed D–G upper bound, the
// certified lower bound, the complex D bound (parameters treated as complex), and the
// complex unstructured test for inverse multiplicative output uncertainty covering the
// parameter box, r(ω)|S(jω)| with r(ω) = max_box |G/G_δ − 1|. Ground truth: the brute-force
// margin k_max from closed-loop eigenvalues of the directly perturbed plant along rays.
//
// Writes data/fig9_{dob,inner,nodob}.dat, data/fig9.json and the ledger rows mu_peak_upper,
// mu_peak_lower, rs_margin_bruteforce, rs_margin_bruteforce_nodob, rs_worst_point and invariants.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <string>
#include <tuple>
#include <utility>

#include "analysis/freqresp.hpp"
#include "analysis/frequency_grid.hpp"
#include "design.hpp"
#include "generator.hpp"
#include "linalg/dense.hpp"
#include "lti/abscissa.hpp"
#include "lti/interconnect.hpp"
#include "robust/mu.hpp"
#include "robust/uncertainty.hpp"
#include "synthesis/dob.hpp"

using namespace dobshape;
using namespace dobshape::paper;
using report::Claim;
using report::Comparison;
using cd = std::complex<double>;

namespace {

std::string f(double v, int digits = 4) { return fixed(v, digits); }
std::string g(double v) { return sig(v, 6); }

struct LoopResult {
    std::string name;
    StateSpace controller, M;
    MuSweep sweep;
    std::vector<double> inv_cover;  // r(ω)|S(jω)| on sweep.w
    double inv_cover_peak = 0.0;
    RayMargin ray;
    double crossing_w = 0.0;        // |Im| of the critical closed-loop pole at the worst point
    double lft_mismatch = 0.0;      // max rel. difference of M's A(δ) poles vs. the direct loop (rel.)
};

/// r(ω) = max over a grid of the box of |G(jω)/G_δ(jω) − 1| (pointwise inverse multiplicative cover).
double cover_radius(const SecondOrderUncertainty& u, double w) {
    const StateSpace G0 = second_order_perturbed(u, 0.0, 0.0);
    const cd g0 = evalfr(G0, cd(0.0, w))(0, 0);
    double r = 0.0;
    const int n = 20;  // 21 x 21 grid including the vertices and edges of the box
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
            const double d1 = -1.0 + 2.0 * i / n, d2 = -1.0 + 2.0 * j / n;
            const cd gd = evalfr(second_order_perturbed(u, d1, d2), cd(0.0, w))(0, 0);
            r = std::max(r, std::abs(g0 / gd - 1.0));
        }
    return r;
}

/// The largest upper bound above 150 Hz (below 3 kHz): the secondary peak of Fig. 9 [rad/s];
/// 0 if the sweep has no point there.
double secondary_peak(const MuSweep& sw) {
    std::size_t ib = sw.w.size();
    for (std::size_t i = 0; i < sw.w.size(); ++i) {
        const double fz = sw.w[i] / (2.0 * M_PI);
        if (fz < 150.0 || fz > 3000.0) continue;
        if (ib == sw.w.size() || sw.bounds[i].upper.bound > sw.bounds[ib].upper.bound) ib = i;
    }
    return ib == sw.w.size() ? 0.0 : sw.w[ib];
}

LoopResult analyse(const std::string& name, const StateSpace* Kdob, Fig3Reading reading, const UncertainPlant& up,
                   const std::vector<double>& base_grid_exp, int n_rays) {
    const auto& cs = case_study();
    const PaperDesign& pd = paper_design();
    const SecondOrderUncertainty u = fig9_uncertainty();
    LoopResult L;
    L.name = name;
    //! [fig9_mu]
    L.controller = dob_controller(cs.Gx, pd.x.K, Kdob, reading);
    L.M = uncertain_closed_loop(up, L.controller);
    if (!(spectral_abscissa(L.M.A) < 0.0)) throw NumericalFailure(name + ": nominal closed loop is unstable");
    const BlockStructure s{{{BlockType::RealScalar, 2}, {BlockType::RealScalar, 1}}};
    // base log grid refined around the lightly damped closed-loop modes (frequency_grid.hpp)
    FrequencyGridOptions go;
    go.points_per_mode = 81;
    std::vector<double> w =
        frequency_grid(L.M, base_grid_exp[0], base_grid_exp[1], static_cast<std::size_t>(base_grid_exp[2]), go);
    // The real-parameter mu peaks are a fraction of a hertz wide: sweep again with the grid
    // refined (linear) around both peaks and around the secondary peak above 150 Hz, twice
    // (+-1 % then +-0.05 % of the peak frequency; +-5 % then +-0.2 % for the secondary one), so
    // that the plotted curves resolve the peaks, not only the golden-section point mu_sweep adds.
    auto around = [&](double wc, double rel, int n) {
        if (!(wc > 0.0)) return;
        for (int i = 0; i <= n; ++i) w.push_back(wc * (1.0 - rel + 2.0 * rel * i / n));
    };
    L.sweep = mu_sweep(L.M, s, w);
    for (const auto& [rel, rel2, n] : {std::tuple{1e-2, 5e-2, 200}, std::tuple{5e-4, 2e-3, 100}}) {
        around(L.sweep.w_peak_upper, rel, n);
        around(L.sweep.w_peak_lower, rel, n);
        around(secondary_peak(L.sweep), rel2, 2 * n);
        std::sort(w.begin(), w.end());
        w.erase(std::unique(w.begin(), w.end()), w.end());
        L.sweep = mu_sweep(L.M, s, w);
    }
    //! [fig9_mu]
    const StateSpace S = dob_output_sensitivity(cs.Gx, pd.x.K, Kdob, reading);
    const FrequencyResponse fs(S);
    for (double wk : L.sweep.w) {
        L.inv_cover.push_back(cover_radius(u, wk) * std::abs(fs.at(wk)(0, 0)));
        L.inv_cover_peak = std::max(L.inv_cover_peak, L.inv_cover.back());
    }
    //! [fig9_bruteforce]
    // ground truth from the directly perturbed plant (companion form, not the LFT)
    auto direct = [&](const VectorXd& d) {
        return spectral_abscissa(dob_closed_loop(second_order_perturbed(u, d(0), d(1)), L.controller).A);
    };
    // scan k up to 3/μ_lower_peak (the brute force itself is independent of μ; only its range is set by it)
    const double k_hi = L.sweep.peak_lower > 0.0 ? 3.0 / L.sweep.peak_lower : 1e3;
    L.ray = rs_margin_bruteforce(direct, 2, n_rays, k_hi, 150);
    //! [fig9_bruteforce]
    if (std::isfinite(L.ray.k_max)) {
        const VectorXcd p = balance(dob_closed_loop(second_order_perturbed(u, L.ray.worst_delta(0), L.ray.worst_delta(1)),
                                                    L.controller)).poles();
        Index k = 0;
        for (Index i = 1; i < p.size(); ++i)
            if (p[i].real() > p[k].real()) k = i;
        L.crossing_w = std::abs(p[k].imag());
    }
    // the LFT closed loop against the direct one at a few parameter points (closed-loop poles)
    for (double d1 : {-1.0, 0.37, 1.0})
        for (double d2 : {-1.0, 0.61, 1.0}) {
            VectorXd dv(2);
            dv << d1, d2;
            VectorXcd pa = dense::eigenvalues(closed_loop_a(L.M, up.structure_matrix(dv)));
            VectorXcd pb = balance(dob_closed_loop(second_order_perturbed(u, d1, d2), L.controller)).poles();
            // match every pole of the LFT loop to the nearest direct one; relative to |p|
            for (Index i = 0; i < pa.size(); ++i) {
                double best = std::numeric_limits<double>::infinity();
                for (Index j = 0; j < pb.size(); ++j) best = std::min(best, std::abs(pa[i] - pb[j]) / std::max(1.0, std::abs(pa[i])));
                L.lft_mismatch = std::max(L.lft_mismatch, best);
            }
        }
    return L;
}

std::string table(const LoopResult& L) {
    std::string t = "# " + L.name + ": f_Hz w_rad_s mu_upper mu_lower mu_upper_complex inv_mult_cover\n";
    for (std::size_t i = 0; i < L.sweep.w.size(); ++i) {
        char b[256];
        const MuBounds& m = L.sweep.bounds[i];
        std::snprintf(b, sizeof b, "%.10e %.10e %.10e %.10e %.10e %.10e\n", L.sweep.w[i] / (2.0 * M_PI), L.sweep.w[i],
                      m.upper.bound, m.lower.bound, m.upper_complex.bound, L.inv_cover[i]);
        t += b;
    }
    return t;
}

nlohmann::json cmat(const MatrixXcd& X) {
    nlohmann::json re = nlohmann::json::array(), im = nlohmann::json::array();
    for (Index i = 0; i < X.rows(); ++i) {
        nlohmann::json r1 = nlohmann::json::array(), r2 = nlohmann::json::array();
        for (Index j = 0; j < X.cols(); ++j) {
            r1.push_back(X(i, j).real());
            r2.push_back(X(i, j).imag());
        }
        re.push_back(r1);
        im.push_back(r2);
    }
    return {{"re", re}, {"im", im}};
}

}  // namespace

int main(int argc, char** argv) {
    return run_generator(argc, argv, "gen_fig9", [](GeneratorContext& ctx) {
        const UncertainPlant up = second_order_parametric_lft(fig9_uncertainty());
        const PaperDesign& pd = paper_design();
        const std::vector<double> grid{0.0, 5.0, 500.0};  // 1 rad/s … 1e5 rad/s, 500 log points + mode refinement
        const int n_rays = 360;
        const LoopResult dob = analyse("with DOB, Fig. 3 reading (b)", &pd.dob.K, Fig3Reading::Classical, up, grid, n_rays);
        const LoopResult inner = analyse("with DOB, Fig. 3 reading (a)", &pd.dob.K, Fig3Reading::InnerLoop, up, grid, n_rays);
        const LoopResult nodob = analyse("without DOB (K_x alone)", nullptr, Fig3Reading::Classical, up, grid, n_rays);
        ctx.write_data("fig9_dob.dat", table(dob));
        ctx.write_data("fig9_inner.dat", table(inner));
        ctx.write_data("fig9_nodob.dat", table(nodob));

        nlohmann::json j;
        for (const LoopResult* L : {&dob, &inner, &nodob}) {
            const auto& sw = L->sweep;
            std::size_t iu = 0, il = 0;
            for (std::size_t i = 0; i < sw.w.size(); ++i) {
                if (sw.bounds[i].upper.bound > sw.bounds[iu].upper.bound) iu = i;
                if (sw.bounds[i].lower.bound > sw.bounds[il].lower.bound) il = i;
            }
            j[L->name] = {{"mu_peak_upper", sw.peak_upper},
                          {"mu_peak_lower", sw.peak_lower},
                          {"mu_peak_upper_complex", sw.peak_upper_complex},
                          {"w_peak_upper", sw.w_peak_upper},
                          {"w_peak_lower", sw.w_peak_lower},
                          {"inv_mult_cover_peak", L->inv_cover_peak},
                          {"k_max", L->ray.k_max},
                          {"worst_delta", {L->ray.worst_delta(0), L->ray.worst_delta(1)}},
                          {"crossing_w", L->crossing_w},
                          {"ray_evaluations", L->ray.evaluations},
                          {"lft_vs_direct_pole_mismatch", L->lft_mismatch},
                          {"grid_points", sw.w.size()},
                          {"certificate_upper_at_peak", {{"w", sw.w[iu]}, {"D", cmat(sw.bounds[iu].upper.D)}, {"G", cmat(sw.bounds[iu].upper.G)}}},
                          {"certificate_lower_at_peak", {{"w", sw.w[il]}, {"Delta", cmat(sw.bounds[il].lower.Delta)},
                                                         {"sigma_min_I_minus_M_Delta", sw.bounds[il].lower.sigma_min}}}};
        }
        ctx.write_data("fig9.json", j.dump(2) + "\n");

        // Numbers for the figure: the peaks of every bound, and what the secondary bump of the
        // upper bound above 150 Hz is (the closed-loop mode of M nearest to it).
        {
            GnuplotVars v;
            for (auto [tag, L] : {std::pair{"dob", &dob}, std::pair{"inner", &inner}, std::pair{"nodob", &nodob}}) {
                const std::string t = tag;
                v.set(t + "_up", L->sweep.peak_upper)
                    .set(t + "_lo", L->sweep.peak_lower)
                    .set(t + "_f_up", L->sweep.w_peak_upper / (2.0 * M_PI))
                    .set(t + "_f_lo", L->sweep.w_peak_lower / (2.0 * M_PI))
                    .set(t + "_kmax", L->ray.k_max);
            }
            const PlantParameters pp;
            for (auto [tag, L] : {std::pair{"dob", &dob}, std::pair{"nodob", &nodob}}) {
                const std::string t = tag;
                const double wb = secondary_peak(L->sweep);
                const auto it = std::find(L->sweep.w.begin(), L->sweep.w.end(), wb);
                if (it == L->sweep.w.end()) continue;
                const MuBounds& b = L->sweep.bounds[static_cast<std::size_t>(it - L->sweep.w.begin())];
                // the nominal closed-loop mode nearest to it, and the perturbation of the lower bound
                const VectorXcd p = balance(L->M).poles();
                Index kp = -1;
                for (Index i = 0; i < p.size(); ++i)
                    if (p[i].imag() > 0.0 && (kp < 0 || std::abs(std::abs(p[i]) - wb) < std::abs(std::abs(p[kp]) - wb))) kp = i;
                v.set(t + "_bump_f", wb / (2.0 * M_PI)).set(t + "_bump_mu", b.upper.bound).set(t + "_bump_lo", b.lower.bound);
                std::string text = "secondary peak " + f(b.upper.bound, 3) + " at " + f(wb / (2.0 * M_PI), 1) + " Hz";
                if (b.lower.bound > 0.0 && b.lower.Delta.rows() == 3) {
                    const double d1 = b.lower.Delta(0, 0).real(), d2 = b.lower.Delta(2, 2).real();
                    const double wn1 = pp.wn * (1.0 + kWnVariation * d1), z1 = pp.zeta * (1.0 + kZetaVariation * d2);
                    v.set(t + "_bump_wn_hz", wn1 / (2.0 * M_PI)).set(t + "_bump_zeta", z1).set(t + "_bump_scale", 1.0 / b.lower.bound);
                    text += ":\na real perturbation " + f(1.0 / b.lower.bound, 1) + " times the box (f_n = " +
                            f(wn1 / (2.0 * M_PI), 1) + " Hz, {/Symbol z} = " + sig(z1, 2) + ")\nputs a closed-loop pole at " +
                            f(wb / (2.0 * M_PI), 1) + " Hz";
                }
                if (kp >= 0) {
                    const double fp = std::abs(p[kp]) / (2.0 * M_PI), zp = -p[kp].real() / std::abs(p[kp]);
                    v.set(t + "_bump_pole_f", fp).set(t + "_bump_pole_zeta", zp);
                    if (zp > 0.3)
                        text += "; not a mode of the nominal loop\n(nearest: " + f(fp, 0) + " Hz, {/Symbol z} = " + f(zp, 2) + ")";
                    std::printf("%s: secondary mu peak %.5f (lower %.5f) at %.3f Hz; nearest nominal closed-loop mode %.2f Hz, zeta %.3f\n",
                                L->name.c_str(), b.upper.bound, b.lower.bound, wb / (2.0 * M_PI), fp, zp);
                }
                v.set_text(t == "dob" ? "bump_text" : "bump_text_nodob", text);
            }
            ctx.write_gp_vars("fig9_labels.gp", v);
        }

        std::printf("loop                              mu_up     mu_low    mu_C      inv-cover  k_max     1/k_max   worst delta\n");
        for (const LoopResult* L : {&dob, &inner, &nodob})
            std::printf("%-32s  %8.5f  %8.5f  %8.3f  %9.3f  %8.5f  %8.5f  (%+.4f, %+.4f)\n", L->name.c_str(), L->sweep.peak_upper,
                        L->sweep.peak_lower, L->sweep.peak_upper_complex, L->inv_cover_peak, L->ray.k_max, 1.0 / L->ray.k_max,
                        L->ray.worst_delta(0), L->ray.worst_delta(1));

        const PlantParameters p0;
        auto worst_text = [&](const LoopResult& L) {
            return "worst point delta = (" + f(L.ray.worst_delta(0)) + ", " + f(L.ray.worst_delta(1)) + "): wn = " +
                   f(p0.wn * (1.0 + kWnVariation * L.ray.worst_delta(0)), 2) + " rad/s, zeta = " +
                   g(p0.zeta * (1.0 + kZetaVariation * L.ray.worst_delta(1))) + ", closed-loop pole crosses at " +
                   f(L.crossing_w, 2) + " rad/s";
        };
        const std::string strict = "the paper states a strict bound (SSV below 1), no rounding involved";
        ctx.claims.add({"mu_peak_upper", "Sec. 4, Fig. 9", "peak over frequency of the mixed mu upper bound (D-G scalings), with DOB, Fig. 3 reading (b)",
                        "", 1.0, dob.sweep.peak_upper, 0.0, strict, Comparison::AtMost, "paper", "not reproduced",
                        "mu_upper peak " + f(dob.sweep.peak_upper, 5) + " at " + f(dob.sweep.w_peak_upper, 2) +
                            " rad/s; reading (a): " + f(inner.sweep.peak_upper, 5) + "; without DOB: " +
                            f(nodob.sweep.peak_upper, 5) + "; parameters treated as complex (D only): " +
                            f(dob.sweep.peak_upper_complex, 3) +
                            ". Why: the loop with this DOB loses stability inside the box, confirmed without mu by "
                            "closed-loop eigenvalues (rs_margin_bruteforce); without the DOB it does so earlier "
                            "(rs_margin_bruteforce_nodob), so the DOB does not cause it: the printed weights do not "
                            "give a loop robust to the stated variations"});
        ctx.claims.add({"mu_peak_lower", "Sec. 4, Fig. 9", "peak over frequency of the certified mu lower bound, with DOB, Fig. 3 reading (b)",
                        "", 1.0, dob.sweep.peak_lower, 0.0, strict, Comparison::AtMost, "paper", "not reproduced",
                        "mu_lower peak " + f(dob.sweep.peak_lower, 5) + " at " + f(dob.sweep.w_peak_lower, 2) +
                            " rad/s; reading (a): " + f(inner.sweep.peak_lower, 5) + "; without DOB: " + f(nodob.sweep.peak_lower, 5) +
                            ". Why: as mu_peak_upper (a certified destabilizing parameter point inside the box; "
                            "rs_margin_bruteforce_nodob)"});
        const std::string kreason = "mu < 1 (strict) is equivalent to k_max > 1; k bisected to machine precision";
        ctx.claims.add({"rs_margin_bruteforce", "Sec. 4, Fig. 9", "brute-force robust-stability margin k_max (box scale), with DOB, reading (b)",
                        "", 1.0, dob.ray.k_max, 0.0, kreason, Comparison::AtLeast, "paper", "not reproduced",
                        "k_max = " + f(dob.ray.k_max, 5) + " (1/k_max = " + f(1.0 / dob.ray.k_max, 5) + ") from " +
                            std::to_string(n_rays) + " rays, " + std::to_string(dob.ray.evaluations) +
                            " closed-loop eigenvalue problems: the loop stays stable for |d(wn)/wn| < " + f(100.0 * kWnVariation * dob.ray.k_max, 2) +
                            " % and |d(zeta)/zeta| < " + f(100.0 * kZetaVariation * dob.ray.k_max, 2) + " %; reading (a): k_max = " + f(inner.ray.k_max, 5) +
                            ". Why: as mu_peak_upper; K_x alone is not robustly stable either (rs_margin_bruteforce_nodob)"});
        ctx.claims.add({"rs_margin_bruteforce_nodob", "Sec. 4, Fig. 9", "brute-force margin k_max without DOB (K_x alone); the paper states RS only with the DOB",
                        "", 1.0, nodob.ray.k_max, 0.0, kreason, Comparison::AtLeast, "forensics",
                        "does not fit (not adopted)",
                        "hypothesis: K_x alone is robustly stable over the box (then the DOB would be what breaks it): k_max = " +
                            f(nodob.ray.k_max, 5) + " < 1; " + worst_text(nodob)});
        const double wtol = 1e-4;
        ctx.claims.add({"rs_worst_point", "Sec. 4, Fig. 9", "frequency of the imaginary-axis crossing at the brute-force worst point vs. the frequency of the mu lower-bound peak (with DOB, reading (b))",
                        "rad/s", dob.sweep.w_peak_lower, dob.crossing_w, wtol * dob.sweep.w_peak_lower,
                        "both searches refine by golden section to ~1e-6 relative; 100x margin (a different worst point would differ by far more)",
                        Comparison::Within, "invariant", "holds", worst_text(dob)});
        // inverse multiplicative output uncertainty, complex and unstructured (the paper's wording)
        ctx.claims.add({"inv_mult_cover_peak", "Sec. 4", "peak of r(w)|S(jw)|: complex inverse multiplicative output uncertainty with the tightest pointwise weight covering the parameter box, with DOB, reading (b)",
                        "", 1.0, dob.inv_cover_peak, 0.0, "RS test of a complex unstructured Delta: strict bound 1", Comparison::AtMost, "paper",
                        "not reproduced",
                        "peak " + f(dob.inv_cover_peak, 3) + " (reading (a): " + f(inner.inv_cover_peak, 3) + ", without DOB: " +
                            f(nodob.inv_cover_peak, 3) + "); the complex cover of the real box is conservative: compare the real mu peak " +
                            f(dob.sweep.peak_upper, 4) +
                            ". Why: the real mu already exceeds 1 (mu_peak_upper); passing this complex-cover test would imply robust stability of the box, so it cannot pass"});
        // invariants
        for (const LoopResult* L : {&dob, &inner, &nodob}) {
            const std::string sfx = L == &dob ? "" : (L == &inner ? "_inner" : "_nodob");
            double worst_gap = std::numeric_limits<double>::infinity();
            double worst_cert = 0.0, worst_cert_abs = 0.0;
            const FrequencyResponse fm(L->M);
            for (std::size_t i = 0; i < L->sweep.w.size(); ++i) {
                const MuBounds& b = L->sweep.bounds[i];
                worst_gap = std::min(worst_gap, (b.upper.bound - b.lower.bound) / std::max(b.upper.bound, 1e-300));
                if (b.lower.bound > 0.0) {
                    // residual relative to the size of the terms of I - M Delta (|Delta| = 1/lower)
                    const double mn = dense::JacobiSVD<MatrixXcd>(fm.at(L->sweep.w[i])).singularValues()(0);
                    worst_cert = std::max(worst_cert, b.lower.sigma_min / (1.0 + mn / b.lower.bound));
                    worst_cert_abs = std::max(worst_cert_abs, b.lower.sigma_min);
                }
            }
            ctx.claims.add({"mu_upper_ge_lower" + sfx, "Fig. 9", "min over the grid of (upper - lower)/upper, " + L->name, "", 0.0,
                            worst_gap, 1e-9, "eigenvalues of 3x3 Hermitian/general matrices: relative error ~ 1e3 eps", Comparison::AtLeast,
                            "invariant", "holds", "smallest relative gap " + g(worst_gap)});
            ctx.claims.add({"mu_lower_certified" + sfx, "Fig. 9", "max over the grid of sigma_min(I - M Delta)/(1 + |M||Delta|) for the lower-bound Delta, " + L->name,
                            "", 0.0, worst_cert, 1e-8, "Delta from a polished polynomial root or a refined real eigenvalue: relative residual ~ eps x conditioning of the eigenproblem",
                            Comparison::AtMost, "invariant", "holds",
                            "absolute sigma_min up to " + g(worst_cert_abs) + " where mu is tiny (|Delta| ~ 1e5)"});
            const double ik = 1.0 / L->ray.k_max;
            ctx.claims.add({"mu_bracket_upper" + sfx, "Fig. 9", "1/k_max (brute force) <= mu upper peak, " + L->name, "", L->sweep.peak_upper, ik,
                            1e-6 * ik, "k_max bisected to machine precision; eigenvalue sign decisions ~1e-9 relative", Comparison::AtMost,
                            "invariant", "holds", "1/k_max = " + f(ik, 6) + ", upper peak " + f(L->sweep.peak_upper, 6)});
            ctx.claims.add({"mu_bracket_lower" + sfx, "Fig. 9", "1/k_max (brute force) >= mu lower peak, " + L->name, "", L->sweep.peak_lower, ik,
                            1e-6 * ik, "k_max bisected to machine precision; eigenvalue sign decisions ~1e-9 relative", Comparison::AtLeast,
                            "invariant", "holds", "1/k_max = " + f(ik, 6) + ", lower peak " + f(L->sweep.peak_lower, 6)});
            ctx.claims.add({"lft_matches_direct_loop" + sfx, "Sec. 4", "max relative distance of closed-loop poles, LFT model vs. directly perturbed plant (9 parameter points), " + L->name,
                            "", 0.0, L->lft_mismatch, 1e-6,
                            "poles of a closed loop with time constants over 7 decades: eigenvalue error ~ eps x 1e7 x conditioning",
                            Comparison::AtMost, "invariant", "holds", "mismatch " + g(L->lft_mismatch)});
        }
    });
}
