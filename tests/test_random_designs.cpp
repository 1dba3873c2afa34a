// Correct or refuse: seeded random designs through the whole `dobshape design` path (spec
// JSON → parse → ncfsyn → Q → verification → result JSON). Every design the tool accepts is
// re-checked here from the *printed* JSON by routes that share no code path with the one that
// produced it; every refusal must carry a reason. The tool may refuse; it may never print a
// wrong result.
//
//   default suite: 60 designs, "[random]"; `make test-slow`: 1000 designs, "[.slow]".
//   Integral action: 20 designs in the default suite, 300 in the slow sweep, with the
//   textbook weight W1 = k (s + a)/s, SISO and 2x2, stable, open-loop unstable and integrating
//   plants (poles at s = 0, double integrators); a few plants get a zero at s = 0 on purpose,
//   which the tool must refuse naming the cancellation.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "analysis/freqresp.hpp"
#include "export/firmware.hpp"
#include "lti/discretize.hpp"
#include "io/result_json.hpp"
#include "io/spec.hpp"
#include "lti/interconnect.hpp"
#include "lti/transfer_function.hpp"
#include "synthesis/loop_shaping.hpp"
#include "verify/checks.hpp"

#include "hinf_random_designs.hpp"

using namespace dobshape;
using json = nlohmann::json;
using cd = std::complex<double>;

namespace {

double log_uniform(std::mt19937_64& rng, double lo, double hi) {
    std::uniform_real_distribution<double> u(std::log10(lo), std::log10(hi));
    return std::pow(10.0, u(rng));
}

json roots_json(const std::vector<cd>& r) {
    json a = json::array();
    for (const cd& x : r) {
        if (x.imag() == 0.0) a.push_back(x.real());
        else a.push_back({x.real(), x.imag()});
    }
    return a;
}

/// A random stable SISO zpk: n poles (real, and lightly to well damped pairs), fewer zeros.
/// `stiff` spreads the poles over 1e-6..1e9 rad/s.
Zpk random_plant(std::mt19937_64& rng, int n, bool stiff) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double lo = stiff ? 1e-6 : 1e-1, hi = stiff ? 1e9 : 1e4;
    std::vector<cd> p, z;
    while (static_cast<int>(p.size()) < n) {
        const double w = log_uniform(rng, lo, hi);
        if (static_cast<int>(p.size()) + 2 <= n && u(rng) < 0.5) {
            const double zeta = log_uniform(rng, 1e-3, 0.7);
            const cd q(-zeta * w, w * std::sqrt(1.0 - zeta * zeta));
            p.push_back(q);
            p.push_back(std::conj(q));
        } else {
            p.emplace_back(-w, 0.0);
        }
    }
    const int nz = std::uniform_int_distribution<int>(0, std::max(0, n - 2))(rng);
    for (int i = 0; i < nz; ++i) {
        const double w = log_uniform(rng, lo, hi);
        z.emplace_back(u(rng) < 0.8 ? -w : w, 0.0);  // some right-half-plane zeros too
    }
    // gain: |G| = 10^±2 at a frequency between the poles
    const Zpk unit(z, p, 1.0);
    const double wm = log_uniform(rng, lo, hi);
    const double k = log_uniform(rng, 1e-2, 1e2) / std::abs(unit(cd(0.0, wm)));
    return Zpk(z, p, u(rng) < 0.5 ? k : -k);
}

/// Random stable minimum-phase weight k (s + a)/(s + b) or k (s + a)^2/((s + b)(s + c)).
Zpk random_weight(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double k = log_uniform(rng, 0.1, 10.0);
    if (u(rng) < 0.6) return Zpk({cd(-log_uniform(rng, 1e-1, 1e3), 0.0)}, {cd(-log_uniform(rng, 1e-2, 1e2), 0.0)}, k);
    const double a = log_uniform(rng, 1e-1, 1e3);
    return Zpk({cd(-a, 0.0), cd(-a, 0.0)}, {cd(-log_uniform(rng, 1e-2, 1e2), 0.0), cd(-log_uniform(rng, 1e2, 1e5), 0.0)},
               k);
}

/// The system as spec JSON in one of the three forms; `exact` receives the realization the
/// test uses as "the spec's plant": the same numbers as printed, realized here.
json system_json(const Zpk& zpk, int form, std::mt19937_64& rng, StateSpace& exact) {
    if (form == 0) {
        exact = to_ss(zpk);
        return {{"zpk", {{"z", roots_json(zpk.z)}, {"p", roots_json(zpk.p)}, {"k", zpk.k}}}};
    }
    if (form == 1) {
        // the plant is what the printed coefficients say (rounded from the zpk): realized here
        // from the same doubles; to_ss(zpk) would be a slightly different plant
        const TransferFunction tf = to_tf(zpk);
        exact = to_ss(tf);
        return {{"tf", {{"num", tf.num}, {"den", tf.den}}}};
    }
    // ss: the sectioned realization under a random well-conditioned similarity
    const StateSpace G = to_ss(zpk);
    const Index n = G.nx();
    std::normal_distribution<double> g(0.0, 1.0);
    MatrixXd T = MatrixXd::Identity(n, n);
    for (Index i = 0; i < n; ++i)
        for (Index k = 0; k < n; ++k) T(i, k) += 0.3 * g(rng);
    const StateSpace Gt = similarity(G, T);
    exact = Gt;  // the matrices printed in the spec, exactly
    return {{"ss", io::ss_to_json(Gt)}};
}

StateSpace ss_of(const json& j) {
    auto mat = [](const json& a, Index rows_if_empty, Index cols_if_empty) {
        if (a.empty()) return MatrixXd(rows_if_empty, cols_if_empty);
        MatrixXd M(static_cast<Index>(a.size()), static_cast<Index>(a[0].size()));
        for (Index i = 0; i < M.rows(); ++i)
            for (Index k = 0; k < M.cols(); ++k) M(i, k) = a[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)];
        return M;
    };
    const MatrixXd D = mat(j["D"], 0, 0);
    const MatrixXd A = mat(j["A"], 0, 0);
    const MatrixXd B = mat(j["B"], A.rows(), D.cols());
    const MatrixXd C = mat(j["C"], D.rows(), A.rows());
    return StateSpace(A, B, C, D);
}

/// Frequencies for the independent checks: dense log grid over the poles ± 3 decades, plus
/// Im p + k |Re p|, k = -3..3, around each pole (a lightly damped peak is ~|Re p| wide).
std::vector<double> dense_grid(const std::vector<const StateSpace*>& ms, int n) {
    std::vector<double> w{0.0};
    double lo = 1e300, hi = 0.0;
    for (const StateSpace* m : ms) {
        const VectorXcd p = m->poles();
        for (Index i = 0; i < p.size(); ++i) {
            const double a = std::abs(p[i]);
            if (a > 0.0) lo = std::min(lo, a), hi = std::max(hi, a);
            for (int k = -3; k <= 3; ++k) {
                const double x = std::abs(p[i].imag()) + 0.5 * k * std::abs(p[i].real());
                if (x > 0.0) w.push_back(x);
            }
        }
    }
    if (!(hi > 0.0)) lo = hi = 1.0;
    const std::vector<double> g = logspace(std::log10(lo) - 3.0, std::log10(hi) + 3.0, static_cast<std::size_t>(n));
    w.insert(w.end(), g.begin(), g.end());
    std::sort(w.begin(), w.end());
    return w;
}

/// Max of sigma_max over the grid, then a ternary refinement around the best few points;
/// the refined points are re-evaluated in long double by a dense LU (hinf_random_designs.hpp),
/// so the value is attained (a lower bound of the norm up to long-double rounding) whatever
/// the accuracy of the double evaluation.
double grid_norm(const StateSpace& sys, const std::vector<double>& w) {
    const FrequencyResponse fr(sys);
    std::vector<std::pair<double, std::size_t>> v;
    for (std::size_t k = 0; k < w.size(); ++k) v.emplace_back(fr.sigma_max(w[k]), k);
    std::sort(v.rbegin(), v.rend());
    double best_ld = 0.0;
    for (std::size_t t = 0; t < std::min<std::size_t>(4, v.size()); ++t) {
        const std::size_t k = v[t].second;
        double a = k > 0 ? w[k - 1] : w[k], b = k + 1 < w.size() ? w[k + 1] : w[k];
        for (int it = 0; it < 60 && b > a; ++it) {
            const double m1 = a + (b - a) / 3.0, m2 = b - (b - a) / 3.0;
            const double f1 = fr.sigma_max(m1), f2 = fr.sigma_max(m2);
            if (f1 < f2) a = m1;
            else b = m2;
        }
        best_ld = std::max({best_ld, static_cast<double>(dobshape::test::sigma_max_ld(sys, 0.5 * (a + b))),
                            static_cast<double>(dobshape::test::sigma_max_ld(sys, w[k]))});
    }
    return best_ld;
}

struct Tally {
    int accepted = 0, refused = 0, invalid = 0, zpk_omitted = 0, exported = 0, export_refused = 0;
    int named_cancellations = 0;  ///< integral mode: plants given a zero at 0, refused naming it
};

/// Integral mode: W1 = k (s + a)/s, optionally times a lead-lag (s + c)/(s + d).
Zpk integral_weight(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double k = log_uniform(rng, 0.1, 10.0), a = log_uniform(rng, 1e-1, 1e3);
    std::vector<cd> z{cd(-a, 0.0)}, p{cd(0.0, 0.0)};
    if (u(rng) < 0.3) {
        z.emplace_back(-log_uniform(rng, 1e-1, 1e3), 0.0);
        p.emplace_back(-log_uniform(rng, 1e1, 1e4), 0.0);
    }
    return Zpk(z, p, k);
}

/// Integral mode: the plant's poles made integrating (`integrators` of them moved to s = 0)
/// or open-loop unstable (one real pole or one pair reflected into the right half-plane).
Zpk modified_plant(const Zpk& g, int integrators, bool unstable) {
    std::vector<cd> p = g.p;
    for (int i = 0; i < integrators; ++i) p.emplace_back(0.0, 0.0);
    if (unstable)
        for (cd& x : p)
            if (x.real() < 0.0) {
                // the first stable pole (and its conjugate) to the right half-plane
                const cd mirrored(-x.real(), x.imag());
                for (cd& y : p)
                    if (y == std::conj(x) && x.imag() != 0.0) y = std::conj(mirrored);
                x = mirrored;
                break;
            }
    // the gain was chosen for |G| = 10^±2 between the poles; an added integrator changes the
    // level there by 1/|s|, which is as random as the rest
    return Zpk(g.z, p, g.k);
}

/// One random design; returns whether the tool accepted it. Every accepted design is checked.
void run_one(std::uint64_t seed, Tally& t, bool integral = false) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const bool stiff = u(rng) < (integral ? 0.1 : 0.15);
    const bool mimo = u(rng) < (integral ? 0.3 : 0.15);
    const int n = std::uniform_int_distribution<int>(mimo ? 1 : 2, mimo ? 3 : 8)(rng);
    // integral mode: plant integrators (1 or 2: a double-integrator servo), an unstable plant,
    // or (SISO, 6 %) a plant zero at s = 0 that the integrator of W1 cancels: a named refusal
    int plant_integrators = 0;
    bool unstable = false, zero_at_origin = false;
    if (integral) {
        const double r = u(rng);
        plant_integrators = r < 0.15 ? 1 : (r < 0.25 ? 2 : 0);
        unstable = u(rng) < 0.3;
        zero_at_origin = !mimo && plant_integrators == 0 && u(rng) < 0.06;
    }
    json spec;
    StateSpace G;  // the plant as the test realizes it
    if (!mimo) {
        Zpk p = random_plant(rng, n, stiff);
        if (integral) p = modified_plant(p, plant_integrators, unstable);
        if (zero_at_origin) p = Zpk([&] { auto z = p.z; z.emplace_back(0.0, 0.0); return z; }(), p.p, p.k);
        const int form = std::uniform_int_distribution<int>(0, 2)(rng);
        spec["plant"] = system_json(p, form, rng, G);
    } else {
        json rows = json::array();
        StateSpace Gm;
        for (int i = 0; i < 2; ++i) {
            json row = json::array();
            StateSpace r;
            for (int k = 0; k < 2; ++k) {
                Zpk e = random_plant(rng, n, false);
                // one entry integrates, one entry is unstable (a mode in a single entry: the
                // test's entrywise realization has no hidden copy of it)
                if (i == 0 && k == 0) e = modified_plant(e, plant_integrators, false);
                if (i == 1 && k == 1) e = modified_plant(e, 0, unstable);
                row.push_back({{"zpk", {{"z", roots_json(e.z)}, {"p", roots_json(e.p)}, {"k", e.k}}}});
                const StateSpace es = to_ss(e);
                r = k == 0 ? es : hstack(r, es);
            }
            rows.push_back(row);
            Gm = i == 0 ? r : vstack(Gm, r);
        }
        spec["plant"] = {{"tf_matrix", rows}};
        G = Gm;
    }
    const Zpk w1 = integral ? integral_weight(rng) : random_weight(rng);
    spec["W1"] = {{"zpk", {{"z", roots_json(w1.z)}, {"p", roots_json(w1.p)}, {"k", w1.k}}}};
    long expected_integrators = integral ? (mimo ? 2 : 1) : 0;  // W1 repeated on the diagonal
    if (u(rng) < 0.5) {
        // integral mode: sometimes W2 integrates too (then K has integrators on both sides)
        const bool w2_integral = integral && !zero_at_origin && u(rng) < 0.2;
        const Zpk w2 = w2_integral ? integral_weight(rng) : random_weight(rng);
        spec["W2"] = {{"zpk", {{"z", roots_json(w2.z)}, {"p", roots_json(w2.p)}, {"k", w2.k}}}};
        if (w2_integral) expected_integrators += mimo ? 2 : 1;
    }
    const double r = u(rng);
    const double factor = r < 0.1 ? 1.0 + log_uniform(rng, 1e-9, 1e-3) : 1.0 + log_uniform(rng, 0.05, 2.0);
    spec["gamma_factor"] = factor;
    const bool with_export = u(rng) < 0.4;
    if (with_export) spec["sample_rate_hz"] = log_uniform(rng, 1e3, 1e5);

    INFO("seed " << seed << " spec " << spec.dump());
    // DOBSHAPE_DUMP_SPECS=DIR writes every spec to DIR/<seed>.json, to replay one with the CLI
    if (const char* dir = std::getenv("DOBSHAPE_DUMP_SPECS"))
        std::ofstream(std::string(dir) + "/" + std::to_string(seed) + ".json") << spec.dump(2) << "\n";
    json out, ex;
    bool exported = false;
    try {
        const io::DesignRun run = io::run_design(io::parse_spec(spec));
        out = io::to_json(run);
        if (with_export) {
            try {
                ex = firmware::to_json(firmware::export_design(run));
                exported = true;
            } catch (const NumericalFailure& e) {
                CHECK(std::string(e.what()).size() > 10);  // an export refusal says why
                ++t.export_refused;
                if (std::getenv("DOBSHAPE_LOG_REFUSALS")) std::fprintf(stderr, "export refused %llu: %s\n", static_cast<unsigned long long>(seed), e.what());
            }
        }
    } catch (const InvalidArgument& e) {
        CHECK(std::string(e.what()).size() > 10);  // a refusal says why
        CHECK_FALSE(zero_at_origin);                // that one is a NumericalFailure naming the cause
        ++t.refused;
        if (std::getenv("DOBSHAPE_LOG_REFUSALS")) std::fprintf(stderr, "refused %llu: %s\n", static_cast<unsigned long long>(seed), e.what());
        return;
    } catch (const NumericalFailure& e) {
        CHECK(std::string(e.what()).size() > 10);
        ++t.refused;
        if (std::getenv("DOBSHAPE_LOG_REFUSALS")) std::fprintf(stderr, "refused %llu: %s\n", static_cast<unsigned long long>(seed), e.what());
        if (zero_at_origin) {
            // the integrator of W1 against the plant's zero at s = 0: refused before any Riccati
            // solve, naming both
            CHECK(std::string(e.what()).find("W2 G W1 is not detectable: the pole of W1 at s = 0 (an integrator) cancels "
                                             "the plant's zero at s = ") != std::string::npos);
            ++t.named_cancellations;
        }
        return;
    }
    CHECK_FALSE(zero_at_origin);  // must have been refused
    ++t.accepted;
    bool ok = true;
    const StateSpace K = ss_of(out["controller"]);
    const double gamma = out["gamma"].get<double>();

    // 1. closed loop, built here through interconnect.hpp (the tool assembles it directly)
    // (balanced: an exact similarity; the eigenvalues of the unbalanced stiff loop are not
    // accurate enough to decide stability)
    const StateSpace S = balance(output_sensitivity(G, K));
    for (Index i = 0; i < S.nx(); ++i) ok = ok && S.poles()[i].real() < 0.0;
    CHECK(ok);

    // 2. achieved norm: the printed certified upper bound is <= gamma (1 + 1e-8) and is not
    //    below a dense-grid lower bound of the four-block map, recomputed from the printed
    //    shaped controller and the shaped plant W2 G W1 formed here (1e-9: rounding of two
    //    evaluations of the same norm on different realizations)
    const StateSpace Kinf = ss_of(out["shaped_controller"]);
    const io::DesignSpec ps = io::parse_spec(spec);
    const StateSpace Gs = series(series(ps.W1, G), ps.W2);
    const StateSpace fb = four_block(Gs, Kinf);
    const double lb = grid_norm(fb, dense_grid({&fb}, 3000));
    const double upper = out["achieved_norm_upper"].get<double>();
    INFO("grid lower bound " << lb << ", printed upper " << upper << ", gamma " << gamma << ", lb/upper - 1 = "
                             << lb / upper - 1.0 << ", upper/gamma - 1 = " << upper / gamma - 1.0);
    const bool norm_ok = upper <= gamma * (1.0 + 1e-8) && lb <= upper * (1.0 + 1e-9);
    CHECK(norm_ok);
    ok = ok && norm_ok;

    // 3. Q (SISO): printed state space, zpk and tf against Eq. (9), K (K - G^-1)^-1, pointwise
    //    from the test's own plant and the printed K. 1e-5 relative or 1e-8 of the peak (the
    //    tool's own check uses 1e-6 / 1e-9 on Eq. (10); a looser bound here keeps the two
    //    independent without flagging rounding).
    if (!mimo) {
        const StateSpace Q = ss_of(out["Q"]["ss"]);
        bool stable = true;
        for (Index i = 0; i < Q.nx(); ++i) stable = stable && Q.poles()[i].real() < 0.0;
        // zpk and tf may be omitted (null, with the reason) when they do not reproduce the ss
        const bool has_zpk = !out["Q"]["zpk"].is_null();
        if (!has_zpk) {
            CHECK(out["Q"].contains("zpk_omitted"));
            ++t.zpk_omitted;
        }
        std::vector<cd> zz, pp;
        if (has_zpk) {
            for (const auto& p : out["Q"]["zpk"]["p"]) stable = stable && p[0].get<double>() < 0.0;
            for (const auto& x : out["Q"]["zpk"]["z"]) zz.emplace_back(x[0].get<double>(), x[1].get<double>());
            for (const auto& x : out["Q"]["zpk"]["p"]) pp.emplace_back(x[0].get<double>(), x[1].get<double>());
        }
        CHECK(stable);
        const Zpk qz(zz, pp, has_zpk ? out["Q"]["zpk"]["k"].get<double>() : 0.0);
        const FrequencyResponse fq(Q), fg(G), fk(K);
        const std::vector<double> w = dense_grid({&G, &K, &Q}, 300);
        std::vector<cd> ref(w.size());
        double peak = 0.0;
        for (std::size_t k = 0; k < w.size(); ++k) {
            const cd g = fg.at(w[k])(0, 0), kk = fk.at(w[k])(0, 0);
            ref[k] = kk / (kk - 1.0 / g);  // Eq. (9) with N^-1 M = G^-1
            if (std::isfinite(std::abs(ref[k]))) peak = std::max(peak, std::abs(ref[k]));
        }
        // rounding of evaluating the printed Q and the reference (G, K) from their realizations:
        // first-order bounds (verify::evaluation_rounding_bound), propagated through Eq. (9)
        const std::vector<double> bq = verify::evaluation_rounding_bound(Q, w), bg = verify::evaluation_rounding_bound(G, w),
                                  bk = verify::evaluation_rounding_bound(K, w);
        double worst_ss = 0.0, worst_zpk = 0.0, at = 0.0;
        for (std::size_t k = 0; k < w.size(); ++k) {
            if (!std::isfinite(std::abs(ref[k]))) continue;
            const cd g = fg.at(w[k])(0, 0), kk = fk.at(w[k])(0, 0);
            const double rb = (std::abs(kk) * bg[k] + std::abs(g) * bk[k]) / std::norm(1.0 - kk * g);
            const double allow = 1e-5 * std::abs(ref[k]) + 1e-8 * peak + rb;
            const double allow_ss = allow + bq[k];
            const double es = std::abs(evalfr(Q, cd(0.0, w[k]))(0, 0) - ref[k]) / allow_ss;  // dense LU route
            const double ez = has_zpk ? std::abs(qz(cd(0.0, w[k])) - ref[k]) / allow : 0.0;
            if (es > worst_ss) worst_ss = es, at = w[k];
            worst_zpk = std::max(worst_zpk, ez);
        }
        INFO("Q vs Eq. (9): worst ss " << worst_ss << " at " << at << " rad/s, worst zpk " << worst_zpk);
        CHECK(worst_ss <= 1.0);
        CHECK(worst_zpk <= 1.0);
        ok = ok && stable && worst_ss <= 1.0 && worst_zpk <= 1.0;
        // the printed DC gain is that of the printed Q
        if (out["q_dc_gain_db"].is_number()) {
            const double dc = 20.0 * std::log10(std::abs(fq.at(0.0)(0, 0)));
            CHECK(out["q_dc_gain_db"].get<double>() == Approx(dc).margin(1e-9));
        }
    }
    CHECK(out["verification"]["all_passed"].get<bool>());

    // 3b. integral action: the printed number of controller integrators, and a step output
    //     disturbance rejected completely: S(0) = (I - G K)^-1 at 0 vanishes (and Q(0) = 1,
    //     SISO) to the rounding bound of evaluating the realization at 0, from the printed K and Q
    if (integral) {
        CHECK(out["controller_integrators"].get<long>() == expected_integrators);
        const StateSpace S0 = output_sensitivity(G, K);
        const double s0 = FrequencyResponse(S0).sigma_max(0.0), b0 = verify::evaluation_rounding_bound(S0, {0.0})[0];
        INFO("sigma_max(S(0)) " << s0 << ", rounding bound " << b0);
        CHECK(s0 <= b0);
        ok = ok && s0 <= b0;
        if (!mimo) {
            const StateSpace Q = ss_of(out["Q"]["ss"]);
            const double q0 = std::abs(FrequencyResponse(Q).at(0.0)(0, 0) - 1.0), bq0 = verify::evaluation_rounding_bound(Q, {0.0})[0];
            INFO("|Q(0) - 1| " << q0 << ", rounding bound " << bq0);
            CHECK(q0 <= bq0);
            ok = ok && q0 <= bq0;
        }
    }

    // 4. export (when it succeeded): the printed discrete Q is stable, the printed discrete K
    //    stabilizes the ZOH-sampled plant (closed loop through interconnect.hpp here), and the
    //    printed sections agree with the printed balanced state space (two representations of
    //    the same filter; 1e-4 relative or 1e-6 of the peak: the export's stated accuracy)
    if (exported) {
        ++t.exported;
        const double Ts = 1.0 / spec["sample_rate_hz"].get<double>();
        auto dss = [&](const json& j) {
            StateSpace d = ss_of(j);
            d.Ts = Ts;
            return d;
        };
        bool eok = true;
        const StateSpace Kd = dss(ex["filters"]["K"]["ss_double"]);
        const StateSpace Sd = output_sensitivity(c2d_zoh(G, Ts), Kd);
        for (Index i = 0; i < Sd.nx(); ++i) eok = eok && std::abs(Sd.poles()[i]) < 1.0;
        if (ex["filters"].contains("Q") && !ex["filters"]["Q"]["sos_double"].is_null()) {
            const json& q = ex["filters"]["Q"];
            const StateSpace Qd = dss(q["ss_double"]);
            for (Index i = 0; i < Qd.nx(); ++i) eok = eok && std::abs(Qd.poles()[i]) < 1.0;
            firmware::Sos sos;
            sos.Ts = Ts;
            sos.gain = q["gain_double"].get<double>();
            for (const auto& row : q["sos_double"]) {
                firmware::Biquad b;
                b.b0 = row[0], b.b1 = row[1], b.b2 = row[2], b.a1 = row[4], b.a2 = row[5];
                sos.sections.push_back(b);
            }
            const FrequencyResponse fq(Qd);
            const std::vector<double> wg = firmware::nyquist_grid(Ts, 200);
            double peak = 0.0, worst = 0.0;
            for (double x : wg) peak = std::max(peak, std::abs(fq.at(x)(0, 0)));
            for (double x : wg) {
                const cd h = fq.at(x)(0, 0);
                worst = std::max(worst, std::abs(firmware::evaluate(sos, x) - h) / (2e-4 * std::abs(h) + 2e-6 * peak));
            }
            INFO("export: sections vs balanced ss " << worst);
            eok = eok && worst <= 1.0;
        }
        if (ex["filters"].contains("Q") && ex["filters"]["Q"]["sos_double"].is_null()) {
            CHECK(ex["filters"]["Q"].contains("sos_omitted"));
            const StateSpace Qd = dss(ex["filters"]["Q"]["ss_double"]);
            for (Index i = 0; i < Qd.nx(); ++i) eok = eok && std::abs(Qd.poles()[i]) < 1.0;
        }
        if (integral) {
            // the integrators at z = 1 exactly in the printed float forms: sections whose
            // denominator vanishes at z = 1 (long double sums of the floats are exact), and the
            // leading unit upper-triangular block of the float state space
            const json& fk = ex["filters"]["K"];
            CHECK(fk["integrators"]["count"].get<long>() == expected_integrators);
            // (only the sections the export names: float rounding of a slow pole pair near z = 1
            // can also land on 1 + a1 + a2 = 0, which the float bound reports, not this check)
            long at_one = 0;
            const bool sections = !mimo && fk.contains("sos_float");  // omitted when they do not reproduce K
            if (sections)
                for (const auto& k : fk["integrators"]["sections"]) {
                    const json& row = fk["sos_float"][k.get<std::size_t>()];
                    const long double a1 = row[4].get<double>(), a2 = row[5].get<double>();
                    eok = eok && 1.0L + a1 + a2 == 0.0L;
                    at_one += (a1 == -2.0L && a2 == 1.0L) ? 2 : 1;
                }
            if (sections) eok = eok && at_one == expected_integrators;
            const StateSpace Kf = dss(fk["ss_float"]);
            for (Index j = 0; j < expected_integrators; ++j) {
                eok = eok && Kf.A(j, j) == 1.0;
                for (Index i = j + 1; i < Kf.nx(); ++i) eok = eok && Kf.A(i, j) == 0.0;
            }
        }
        CHECK(eok);
        CHECK(ex["verification"]["all_passed"].get<bool>());
        ok = ok && eok;
    }
    if (!ok) ++t.invalid;
}

void run_suite(std::uint64_t first_seed, int count, bool integral = false) {
    Tally t;
    for (int i = 0; i < count; ++i) run_one(first_seed + static_cast<std::uint64_t>(i), t, integral);
    WARN((integral ? "random integral-action designs: " : "random designs: ")
         << t.accepted << " accepted, " << t.refused << " refused"
         << (integral ? " (" + std::to_string(t.named_cancellations) + " of them a plant zero at 0 put there on purpose, "
                                                                        "refused naming the cancellation)"
                      : std::string())
         << ", " << t.invalid << " accepted but invalid; Q zpk omitted (not reproducing the ss) in " << t.zpk_omitted
         << "; exported " << t.exported << ", export refused " << t.export_refused);
    CHECK(t.invalid == 0);
    // Refusing is allowed, refusing everything is not a design tool: these are ordinary
    // well-posed plants and weights, and most must be designed. (Stiff plants and factors
    // within 1e-6 of 1 may be refused; they are ~20 % of the draws.)
    CHECK(t.accepted >= count * 6 / 10);
}

}  // namespace

TEST_CASE("random designs: every printed result verified independently, or refused", "[random][cli]") {
    run_suite(20261215, 60);
}

TEST_CASE("random designs, 1000 seeds", "[.slow][random]") { run_suite(1000000, 1000); }

TEST_CASE("random integral-action designs (W1 = k (s + a)/s): every printed result verified, or refused with the reason",
          "[random][cli][integral]") {
    run_suite(20261216, 20, true);
}

TEST_CASE("random integral-action designs, 300 seeds", "[.slow][random][integral]") { run_suite(2000000, 300, true); }
