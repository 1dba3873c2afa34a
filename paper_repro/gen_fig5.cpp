// gen_fig5: Fig. 5 and Eq. (15), the DOB Q-filter Q = −K_DOB G_x (1 − K_DOB G_x)⁻¹ (Eq. 10)
// from the paper's design, against the printed Eq. (15); Eq. (9) from the normalized
// coprime factors of G_x (the unweighted plant: K_DOB is its controller); Eq. (8) back;
// the Hankel singular values behind "the degree of the Q-filter is 4"; Proposition 2.
//
// Writes data/fig5.dat (f, |Q| and phase: ours, printed Eq. (15), our order-reduced Q,
// Eq. (9)), data/fig5_prop2.dat (σ̄ of both sides of Proposition 2), data/fig5.json (numbers),
// and the ledger rows q_dc_gain_db, q_cutoff_hz, q_order, q_relative_degree, q_coefficients,
// prop2_identity and invariants.
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/dob_analysis.hpp"
#include "analysis/freqresp.hpp"
#include "analysis/frequency_grid.hpp"
#include "design.hpp"
#include "generator.hpp"
#include "linalg/dense.hpp"
#include "synthesis/dob.hpp"

using namespace dobshape;
using namespace dobshape::paper;
using report::Claim;
using report::Comparison;
using cd = std::complex<double>;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = std::numeric_limits<double>::epsilon();

std::string f(double v, int digits = 4) { return sig(v, digits); }

std::string roots_text(const VectorXcd& r) {
    std::string s;
    for (Index i = 0; i < r.size(); ++i) {
        if (r(i).imag() < 0.0) continue;  // one of each conjugate pair
        if (!s.empty()) s += ", ";
        s += f(r(i).real(), 4);
        if (r(i).imag() > 0.0) s += " +/- j" + f(r(i).imag(), 4);
    }
    return s;
}

/// Phase in degrees, unwrapped along the grid (continuous from the first point).
std::vector<double> unwrapped_phase_deg(const std::vector<cd>& h) {
    std::vector<double> p(h.size());
    double prev = 0.0;
    for (std::size_t i = 0; i < h.size(); ++i) {
        double a = std::arg(h[i]) * 180.0 / kPi;
        if (i > 0) {
            while (a - prev > 180.0) a -= 360.0;
            while (a - prev < -180.0) a += 360.0;
        }
        p[i] = prev = a;
    }
    return p;
}

/// Half a unit of the last printed digit of a coefficient printed with two significant digits
/// (every coefficient of Eq. (15) is printed as d.d × 10^e).
double half_unit_two_digits(double c) { return 0.5 * std::pow(10.0, std::floor(std::log10(std::abs(c))) - 1.0); }

}  // namespace

int main(int argc, char** argv) {
    return run_generator(argc, argv, "gen_fig5", [](GeneratorContext& ctx) {
        const PaperDesign& pd = paper_design();
        const CaseStudy& cs = case_study();
        const StateSpace& K = pd.dob.K;  // K_DOB = W_DOB1 K_DOB∞ W_DOB2, for G_x
        const QFilterAnalysis qa = analyze_q_filter(cs.Gx, K);
        const TransferFunction qp = q_printed_tf();
        const double printed_cutoff_hz = minus3db_frequency(to_ss(qp)) / (2.0 * kPi);

        // --- frequency data (Fig. 5: 0.1 Hz .. 10 kHz) ---
        // 0.1 Hz .. 10 kHz: 1200 log points plus the lightly damped poles and zeros of our Q, the
        // printed Q, K_DOB and the plant (frequency_grid.hpp; the notch of Q is 0.35 % wide)
        const StateSpace qp_ss = to_ss(qp);
        const std::vector<double> w = frequency_grid({&qa.Q, &qp_ss, &K, &cs.Gx}, std::log10(2.0 * kPi * 0.1),
                                                     std::log10(2.0 * kPi * 1e4), 1200);
        const std::vector<double> fhz = to_hz(w);
        const FrequencyResponse fq(qa.Q), fr(qa.reduced.sys), fg(cs.Gx), fk(K);
        std::vector<cd> q10(w.size()), qpr(w.size()), qred(w.size()), kk(w.size()), gg(w.size());
        for (std::size_t i = 0; i < w.size(); ++i) {
            q10[i] = fq.at(w[i])(0, 0);
            qpr[i] = qp(cd(0.0, w[i]));
            qred[i] = fr.at(w[i])(0, 0);
            kk[i] = fk.at(w[i])(0, 0);
            gg[i] = fg.at(w[i])(0, 0);
        }
        const std::vector<cd> q9 = q_eq9_pointwise(cs.Gx, K, w);
        const auto ph10 = unwrapped_phase_deg(q10), phpr = unwrapped_phase_deg(qpr), phred = unwrapped_phase_deg(qred),
                   ph9 = unwrapped_phase_deg(q9);
        auto db = [](cd z) { return 20.0 * std::log10(std::abs(z)); };
        std::ostringstream dat;
        dat << "# Fig. 5: Q-filter. f_Hz |Q|dB(Eq.10) phase_deg |Q|dB(printed Eq.15) phase_deg "
               "|Q|dB(reduced order " << qa.reduced.order << ") phase_deg |Q|dB(Eq.9) phase_deg\n";
        // Eq. (9) vs Eq. (10), and Eq. (8) back, pointwise; the conditioning of both is that of
        // forming 1 − K G: (1 + |K G|)/|1 − K G|.
        double err9 = 0.0, err8 = 0.0, cond = 1.0;
        for (std::size_t i = 0; i < w.size(); ++i) {
            char line[256];
            std::snprintf(line, sizeof line, "%.6e %.6f %.4f %.6f %.4f %.6f %.4f %.6f %.4f\n", fhz[i], db(q10[i]), ph10[i],
                          db(qpr[i]), phpr[i], db(qred[i]), phred[i], db(q9[i]), ph9[i]);
            dat << line;
            err9 = std::max(err9, std::abs(q9[i] - q10[i]) / std::abs(q10[i]));
            const cd k8 = k_dob_from_q(MatrixXcd::Constant(1, 1, q10[i]), MatrixXcd::Constant(1, 1, gg[i]))(0, 0);
            err8 = std::max(err8, std::abs(k8 - kk[i]) / std::abs(kk[i]));
            const cd kg = kk[i] * gg[i];
            cond = std::max(cond, (1.0 + std::abs(kg)) / std::abs(1.0 - kg));
        }
        ctx.write_data("fig5.dat", dat.str());

        // --- Proposition 2 on the same grid ---
        const Prop2Result p2 = proposition2(plant_tf(), K, w);
        std::ostringstream d2;
        d2 << "# Proposition 2: f_Hz sigma_max dB of [K;1](1-GK)^-1 M^-1 and of [-QG^-1, -Q; 1-Q, (1-Q)G]\n";
        for (std::size_t i = 0; i < w.size(); ++i) {
            char line[128];
            std::snprintf(line, sizeof line, "%.6e %.8f %.8f\n", fhz[i], 20.0 * std::log10(p2.sigma_two[i]),
                          20.0 * std::log10(p2.sigma_four[i]));
            d2 << line;
        }
        ctx.write_data("fig5_prop2.dat", d2.str());

        // --- coefficient-by-coefficient comparison with Eq. (15) (monic denominators) ---
        // Printed: num = b1 s + b0, den = s^4 + a3 s^3 + a2 s^2 + a1 s + a0.
        const Poly& pn = qp.num;  // {4.9e8, 3.1e11}
        const Poly& pdn = qp.den; // {1, 3.3e3, 4.7e6, 2.1e9, 3.1e11}
        double worst = std::numeric_limits<double>::quiet_NaN();
        std::string coef_note;
        // Our exact minimal Q has more states than the printed 4, so the coefficient comparison
        // uses the order-4 balanced truncation of it (error bound 2 x tail of the HSVs, reported).
        const Index np = static_cast<Index>(pdn.size() - 1);
        const bool same_order = qa.minimal.order >= np;
        ReductionResult q4;
        Poly n4, d4;
        if (same_order) {
            q4 = balanced_reduction(qa.minimal.sys, np, ReductionMethod::Truncation);
            std::vector<cd> pa, pz;
            const VectorXcd ea = q4.sys.poles();
            for (Index i = 0; i < ea.size(); ++i) pa.push_back(ea(i));
            dense::EigenSolver<MatrixXd> es(q4.sys.A - q4.sys.B * q4.sys.C, false);
            for (Index i = 0; i < es.eigenvalues().size(); ++i) pz.push_back(es.eigenvalues()(i));
            // den = det(sI - A); num = det(sI - A + BC) - det(sI - A)   (D = 0 after truncation)
            d4 = poly(pa);
            const Poly pzp = poly(pz);
            n4.assign(d4.size(), 0.0);
            for (std::size_t i = 0; i < d4.size(); ++i) n4[i] = pzp[i] - d4[i];
            worst = 0.0;
            const std::size_t nd = d4.size();
            std::vector<std::pair<double, double>> pairs;  // (ours, printed)
            for (std::size_t i = 1; i < pdn.size(); ++i) pairs.push_back({d4[i], pdn[i]});
            for (std::size_t i = 0; i < pn.size(); ++i) pairs.push_back({n4[nd - pn.size() + i], pn[i]});
            const char* names[] = {"a3", "a2", "a1", "a0", "b1", "b0"};
            for (std::size_t i = 0; i < pairs.size(); ++i) {
                const double r = std::abs(pairs[i].first - pairs[i].second) / half_unit_two_digits(pairs[i].second);
                worst = std::max(worst, r);
                coef_note += std::string(i ? "; " : "") + names[i] + " " + f(pairs[i].first, 3) + " vs " +
                             f(pairs[i].second, 2) + " (" + f(r, 3) + " half-units)";
            }
            coef_note += "; our s^3, s^2 numerator terms " + f(n4[1], 3) + ", " + f(n4[2], 3) +
                         " (printed 0); order-4 truncation error bound " + f(q4.error_bound, 3) +
                         ", poles " + roots_text(q4.sys.poles());
        } else {
            coef_note = "reduced order " + std::to_string(qa.reduced.order) + " differs from the printed 4: no coefficient match";
        }
        const auto pz_printed = to_zpk(qp);
        VectorXcd pp(static_cast<Index>(pz_printed.p.size())), zp(static_cast<Index>(pz_printed.z.size()));
        for (std::size_t i = 0; i < pz_printed.p.size(); ++i) pp(static_cast<Index>(i)) = pz_printed.p[i];
        for (std::size_t i = 0; i < pz_printed.z.size(); ++i) zp(static_cast<Index>(i)) = pz_printed.z[i];

        std::string hsv_text;
        for (Index i = 0; i < qa.minimal.hsv.size(); ++i) hsv_text += (i ? ", " : "") + f(qa.minimal.hsv(i), 3);

        nlohmann::json j;
        j["dc_gain_db"] = qa.dc_gain_db;
        j["cutoff_hz"] = qa.cutoff_hz;
        j["cutoff_hz_printed_eq15"] = printed_cutoff_hz;
        j["order_realized"] = qa.Q.nx();
        j["order_minimal"] = qa.minimal.order;
        j["order_reduced"] = qa.reduced.order;
        j["staircase_removed"] = qa.minimal.staircase_removed;
        j["minimal_hsv_tol"] = qa.minimal.tolerance;
        j["reduced_error_bound"] = qa.reduced.error_bound;
        j["hsv"] = std::vector<double>(qa.minimal.hsv.data(), qa.minimal.hsv.data() + qa.minimal.hsv.size());
        j["relative_degree_markov"] = qa.relative_degree;
        j["relative_degree_pole_zero"] = qa.relative_degree_pz;
        j["num_reduced"] = qa.num_reduced;
        j["den_reduced"] = qa.den_reduced;
        j["poles_reduced"] = roots_text(qa.poles_reduced);
        j["zeros_reduced"] = roots_text(qa.zeros_reduced);
        j["poles_printed"] = roots_text(pp);
        j["zeros_printed"] = roots_text(zp);
        j["eq9_vs_eq10_max_rel"] = err9;
        j["eq8_max_rel"] = err8;
        j["conditioning_1_minus_KG"] = cond;
        j["prop2"] = {{"two_block_hinf", p2.two_block_hinf}, {"four_block_hinf", p2.four_block_hinf},
                      {"rel_diff", p2.rel_diff}, {"grid_max_rel_diff", p2.grid_max_rel_diff},
                      {"dropped_markov_rel", p2.dropped_markov_rel}, {"route", p2.route}};
        ctx.write_data("fig5.json", j.dump(2) + "\n");
        {
            // Numbers for the figure: |Q(0)| ours and printed, the cut-offs, and the notch of our Q
            // (its lightly damped zeros) beside the plant's mode and K_DOB's lightly damped roots.
            GnuplotVars v;
            v.set("q_dc_ours_db", qa.dc_gain_db)
                .set("q_dc_ours", std::pow(10.0, qa.dc_gain_db / 20.0))
                .set("q_dc_printed", std::abs(qp.num.back() / qp.den.back()))
                .set("q_dc_printed_db", 20.0 * std::log10(std::abs(qp.num.back() / qp.den.back())))
                .set("q_cutoff_ours_hz", qa.cutoff_hz)
                .set("q_cutoff_printed_hz", printed_cutoff_hz)
                .set("paper_cutoff_hz", 50.0);
            const PlantParameters p0;
            v.set("plant_mode_hz", p0.wn / (2.0 * kPi)).set("plant_zeta", p0.zeta);
            const std::vector<LightlyDampedRoot> qz = lightly_damped_roots(qa.minimal.sys, 0.05, true);
            const LightlyDampedRoot* notch = nullptr;
            for (const LightlyDampedRoot& r : qz)
                if (r.is_zero && (!notch || r.damping() < notch->damping())) notch = &r;
            if (notch) {
                v.set("notch_hz", std::abs(notch->s) / (2.0 * kPi)).set("notch_zeta", notch->damping());
                // depth on the grid: |Q| at the notch relative to the DC gain
                double qmin = std::numeric_limits<double>::infinity();
                for (std::size_t i = 0; i < w.size(); ++i)
                    if (std::abs(w[i] / std::abs(notch->s) - 1.0) < 0.05) qmin = std::min(qmin, std::abs(q10[i]));
                v.set("notch_db", 20.0 * std::log10(qmin));
                // Q = -K_DOB G_x/(1 - K_DOB G_x) vanishes where K_DOB G_x does: G_x has no finite
                // zeros, so a notch of Q is a zero of K_DOB. Name the K_DOB zero and the plant mode
                // it sits on when they agree to 1 % (else say only what the notch is).
                const LightlyDampedRoot* kz = nullptr;
                for (const LightlyDampedRoot& r : lightly_damped_roots(K, 0.05, true))
                    if (r.is_zero && (!kz || std::abs(r.s - notch->s) < std::abs(kz->s - notch->s))) kz = &r;
                const double fn = std::abs(notch->s) / (2.0 * kPi), fp = p0.wn / (2.0 * kPi);
                std::string text = "notch at " + f(fn, 4) + " Hz ({/Symbol z} = " + f(notch->damping(), 2) + ")";
                if (kz && std::abs(std::abs(kz->s) / std::abs(notch->s) - 1.0) < 0.01)
                    text += ":\na zero pair of K_{DOB}\n(Q = 0 where K_{DOB}G_x = 0)";
                if (std::abs(fn / fp - 1.0) < 0.01)
                    text += ",\nat the plant's mode (" + f(fp, 4) + " Hz, zeta = " + f(p0.zeta, 2) +
                            "): the controller cancels the lightly damped resonance";
                v.set_text("notch_text", text);
            }
            std::string roots;
            for (const auto* sys : {&K, &cs.Gx})
                for (const LightlyDampedRoot& r : lightly_damped_roots(*sys, 0.05, true))
                    roots += std::string(sys == &K ? "K_DOB " : "G_x ") + (r.is_zero ? "zero " : "pole ") +
                             f(std::abs(r.s) / (2.0 * kPi), 5) + " Hz zeta " + f(r.damping(), 3) + "; ";
            for (const LightlyDampedRoot& r : qz)
                roots += std::string("Q ") + (r.is_zero ? "zero " : "pole ") + f(std::abs(r.s) / (2.0 * kPi), 5) + " Hz zeta " +
                         f(r.damping(), 3) + "; ";
            std::printf("lightly damped roots: %s\n", roots.c_str());
            ctx.write_gp_vars("fig5_labels.gp", v);
        }

        std::printf("Q: DC %.4f dB, -3 dB cut-off %.3f Hz, realized order %ld, minimal %ld, reduced %ld, rel. degree %d (pz %d)\n",
                    qa.dc_gain_db, qa.cutoff_hz, static_cast<long>(qa.Q.nx()), static_cast<long>(qa.minimal.order),
                    static_cast<long>(qa.reduced.order), qa.relative_degree, qa.relative_degree_pz);
        std::printf("HSV: %s\n", hsv_text.c_str());
        std::printf("poles (reduced): %s | printed: %s\n", roots_text(qa.poles_reduced).c_str(), roots_text(pp).c_str());
        std::printf("zeros (reduced): %s | printed: %s\n", roots_text(qa.zeros_reduced).c_str(), roots_text(zp).c_str());
        std::printf("coefficients: %s\n", coef_note.c_str());
        std::printf("Eq.9 vs Eq.10 max rel %.3e, Eq.8 max rel %.3e, cond(1-KG) %.3e\n", err9, err8, cond);
        std::printf("Prop. 2: ||two-block|| %.12f  ||four-block|| %.12f  rel %.3e  grid %.3e  dropped %.3e\n",
                    p2.two_block_hinf, p2.four_block_hinf, p2.rel_diff, p2.grid_max_rel_diff, p2.dropped_markov_rel);

        // --- ledger ---
        ctx.claims.add({"q_dc_gain_db", "Sec. 3, Fig. 5", "DC gain of Q = -K_DOB G_x/(1 - K_DOB G_x), 20 log10|Q(0)|", "dB",
                        0.0, qa.dc_gain_db, 0.5, "printed as '0dB': half a unit of the last printed digit",
                        Comparison::Within, "paper", "not reproduced", "|Q(0)| = " + f(std::pow(10.0, qa.dc_gain_db / 20.0), 8) +
                            ". Why: with the printed weights K_DOB has no integral action, so L = K_DOB G_x has a finite, "
                            "negative DC gain and |Q(0)| = |L(0)|/(1 + |L(0)|) < 1; the printed Eq. (15) (Q(0) = 1) needs "
                            "a far larger |L(0)| (forensics_q_dc_printed); one gamma for G_s does not explain it "
                            "(forensics_q_dc_joint_gamma)"});
        ctx.claims.add({"q_cutoff_hz", "Sec. 3, Fig. 5",
                        "cut-off of Q defined as the -3 dB point: lowest f with |Q(j2 pi f)| = |Q(0)|/sqrt(2)", "Hz", 50.0,
                        qa.cutoff_hz, 5.0, "'50Hz' read as stated to the nearest 10 Hz: half a unit = 5 Hz",
                        Comparison::Within, "paper", "not reproduced",
                        "-3 dB point at " + f(qa.cutoff_hz, 4) + " Hz (" + f(100.0 * (qa.cutoff_hz - 50.0) / 50.0, 3) +
                            " % from 50 Hz); the printed Eq. (15) itself has its -3 dB point at " +
                            f(printed_cutoff_hz, 4) +
                            " Hz. Why: our Q is Eq. (10) of the K_DOB designed from the printed weights; that K_DOB does "
                            "not give the printed Eq. (15) (q_coefficients), and no tested hypothesis explains the "
                            "difference (forensics_q_dc_printed)"});
        ctx.claims.add({"q_order", "Sec. 3, Eq. (15)",
                        "order of Q after balanced truncation of states with Hankel sigma_i <= 1e-3 sigma_1", "", 4.0,
                        static_cast<double>(qa.reduced.order), 0.0, "an integer: exact", Comparison::Within, "paper",
                        "not reproduced",
                        "Eq. (10) realized with " + std::to_string(qa.Q.nx()) + " states; exact minimal realization (staircase, then HSV <= 1e-8 sigma_1): " +
                            std::to_string(qa.minimal.order) + " states; HSV = [" + hsv_text + "]; truncation bound 2*tail = " +
                            f(qa.reduced.error_bound, 3) +
                            ". Why: Eq. (10) gives Q the states of K_DOB G_x (K_DOB has the order of the shaped DOB "
                            "channel); the Hankel singular values do not fall below 1e-3 sigma_1 before the listed order, "
                            "so a 4th-order Q implies a reduction the paper does not state"});
        ctx.claims.add({"q_relative_degree", "Sec. 3, Eq. (15)", "relative degree of Q (first nonzero Markov parameter)", "",
                        3.0, static_cast<double>(qa.relative_degree), 0.0, "an integer: exact", Comparison::Within, "paper",
                        "reproduced",
                        "Markov parameters: " + std::to_string(qa.relative_degree) + "; poles minus finite zeros: " +
                            std::to_string(qa.relative_degree_pz) + " (relative degree of K_DOB plus 2 of G_x)"});
        ctx.claims.add({"q_coefficients", "Eq. (15)",
                        "coefficient by coefficient (monic denominators) of the order-4 balanced truncation of our "
                        "minimal Q: max |ours - printed| over the six printed coefficients, in half-units of the "
                        "printed second significant digit",
                        "half-units", 1.0, worst, 0.0,
                        "the normalization already is the printed precision (two significant digits), so the bound is 1",
                        Comparison::AtMost, "paper", "not reproduced",
                        coef_note + ". Poles ours: " + roots_text(qa.poles_reduced) + "; printed: " + roots_text(pp) +
                            ". Zeros ours: " + roots_text(qa.zeros_reduced) + "; printed: " + roots_text(zp) +
                            ". Why: the DC gain differs (q_dc_gain_db; forensics_q_dc_printed), so every coefficient "
                            "of the normalized filter moves"});
        ctx.claims.add({"prop2_identity", "Proposition 2, App. A",
                        "|| [-QG^-1,-Q;1-Q,(1-Q)G] ||_inf vs || [K;1](1-GK)^-1 M^-1 ||_inf: relative difference", "", 0.0,
                        p2.rel_diff, 1e-8,
                        "each H-inf norm to 1e-10 relative; the Q-side realization multiplies by den(A) "
                        "(~||A||^2 eps ~ 1e-10 after balancing): 1e-8 leaves a factor ~50",
                        Comparison::Within, "invariant", "holds",
                        "two-block " + f(p2.two_block_hinf, 10) + ", four-block " + f(p2.four_block_hinf, 10) +
                            "; pointwise sigma_max max rel. diff on " + std::to_string(w.size()) + " points " + f(p2.grid_max_rel_diff, 3) +
                            "; route: " + p2.route});
        // Each side evaluates G_x (or its factors) through a realization: near the resonance the
        // relative error of (jwI - A)^-1 B grows like eps/(2 zeta) (zeta = 0.0035 of Eq. (11)).
        const double zeta = PlantParameters{}.zeta;
        const double tol89 = 1e3 * kEps * cond / (2.0 * zeta);
        const std::string reason89 =
            "1e3 eps x the conditioning of forming 1 - K G on the grid, max (1+|KG|)/|1-KG| = " + f(cond, 3) +
            ", x 1/(2 zeta) for evaluating the resonant plant near 510.5 rad/s";
        ctx.claims.add({"q_eq9_eq10_agree", "Eqs. (9), (10)",
                        "max over the grid of |Q_Eq9 - Q_Eq10|/|Q_Eq10|, Eq. (9) from the normalized LCF of G_x", "", 0.0,
                        err9, tol89, reason89, Comparison::Within, "invariant", "holds", ""});
        ctx.claims.add({"q_eq8_roundtrip", "Eq. (8)", "max over the grid of |K_DOB(Q) - K_DOB|/|K_DOB|", "", 0.0, err8,
                        tol89, reason89, Comparison::Within, "invariant", "holds", ""});
    });
}
