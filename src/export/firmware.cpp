#include "export/firmware.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>

#include "analysis/freqresp.hpp"
#include "io/spec.hpp"
#include "linalg/dense.hpp"
#include "linalg/lyapunov.hpp"
#include "linalg/schur.hpp"
#include "lti/interconnect.hpp"

namespace dobshape::firmware {

namespace {

using json = nlohmann::json;
using cd = std::complex<double>;

/// Square-root balanced realization of a stable minimal discrete model, or nullopt.
bool square_root_balance(const StateSpace& G, StateSpace& out, VectorXd& hsv, std::string& why) {
    if (G.nx() == 0) {
        out = G;
        why = "static gain";
        return true;
    }
    if (!G.is_stable()) {
        why = "unstable: Gramians do not exist";
        return false;
    }
    MatrixXd P, Qo;
    try {
        P = dlyap(G.A, G.B * G.B.transpose());
        Qo = dlyap(G.A.transpose(), G.C.transpose() * G.C);
    } catch (const NumericalFailure& e) {
        why = std::string("Gramians not computable: ") + e.what();  // a pole at rounding level of |z| = 1
        return false;
    }
    auto sqrt_factor = [](const MatrixXd& W) {  // W = L Lᵀ via the symmetric eigendecomposition
        dense::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (W + W.transpose()));
        return (es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal()).eval();
    };
    const MatrixXd Lc = sqrt_factor(P), Lo = sqrt_factor(Qo);
    dense::JacobiSVD<MatrixXd> svd(Lo.transpose() * Lc, Eigen::ComputeFullU | Eigen::ComputeFullV);
    hsv = svd.singularValues();
    // a Hankel singular value at rounding level of the largest one means a (numerically)
    // non-minimal model: the balancing transformation would be singular. n·1e3·eps relative.
    if (!(hsv(hsv.size() - 1) > 1e3 * static_cast<double>(G.nx()) * std::numeric_limits<double>::epsilon() * hsv(0))) {
        why = "numerically non-minimal (smallest Hankel singular value at rounding level)";
        return false;
    }
    const VectorXd s_isqrt = hsv.cwiseSqrt().cwiseInverse();
    const MatrixXd T = Lc * svd.matrixV() * s_isqrt.asDiagonal();
    const MatrixXd Ti = s_isqrt.asDiagonal() * svd.matrixU().transpose() * Lo.transpose();
    out = StateSpace(Ti * G.A * T, Ti * G.B, G.C * T, G.D, G.Ts);
    why = "square-root balanced";
    return true;
}

double sos_vs_ss(const Sos& s, const StateSpace& Gd, const std::vector<double>& w) {
    const FrequencyResponse fr(Gd);
    double m = 0.0, peak = 0.0;
    for (double wk : w) {
        const cd h = fr.at(wk)(0, 0);
        peak = std::max(peak, std::abs(h));
        m = std::max(m, std::abs(evaluate(s, wk) - h));
    }
    return peak > 0.0 ? m / peak : m;
}

json sos_json(const Sos& s) {
    json a = json::array();
    for (const Biquad& q : s.sections) a.push_back({q.b0, q.b1, q.b2, 1.0, q.a1, q.a2});
    return a;
}

json quant_json(const QuantizationReport& q) {
    return {{"bound_abs", q.bound_abs},
            {"bound_rel_to_peak", q.peak > 0.0 ? q.bound_abs / q.peak : 0.0},
            {"bound_rel_pointwise", q.bound_rel},
            {"bound_rel_pointwise_at_rad_s", q.at_rad_s},
            {"measured_abs", q.measured_abs},
            {"measured_rel_to_peak", q.peak > 0.0 ? q.measured_abs / q.peak : 0.0},
            {"measured_rel_pointwise", q.measured_rel},
            {"peak_gain", q.peak},
            {"grid_points", q.points}};
}

std::string g17(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
}
std::string g9f(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.9gf", static_cast<double>(static_cast<float>(v)));
    std::string s = b;
    // a float literal needs a '.' or an exponent before the suffix
    if (s.find_first_of(".eEn") == std::string::npos) s.insert(s.size() - 1, ".0");
    return s;
}

void c_matrix(std::ostringstream& o, const std::string& type, const std::string& name, const MatrixXd& M, bool as_float) {
    if (M.rows() == 0 || M.cols() == 0) {
        o << "/* " << name << ": empty (" << M.rows() << "x" << M.cols() << ") */\n";
        return;
    }
    o << "static const " << type << " " << name << "[" << M.rows() << "][" << M.cols() << "] = {\n";
    for (Index i = 0; i < M.rows(); ++i) {
        o << "    {";
        for (Index k = 0; k < M.cols(); ++k) o << (k ? ", " : "") << (as_float ? g9f(M(i, k)) : g17(M(i, k)));
        o << "}" << (i + 1 < M.rows() ? "," : "") << "\n";
    }
    o << "};\n";
}

/// Orthonormal real basis of span(Re U, Im U), of dimension k (U spans a conjugate-closed
/// invariant subspace, so that real span has dimension k).
MatrixXd real_basis(const MatrixXcd& U, Index k) {
    MatrixXd W(U.rows(), 2 * U.cols());
    W << U.real(), U.imag();
    return dense::colpiv_qr_q_leading(W, k);
}

/// G (continuous, minimal) with its m poles of smallest magnitude, known to be integrators, as an
/// exactly nilpotent leading block: an orthogonal similarity W (ordered Schur split of the
/// balanced A, then, within the m x m block, kernel vectors taken one after the other, which
/// triangularizes a nilpotent block whatever its Jordan structure) makes A block upper
/// triangular with those eigenvalues, at rounding level, in a triangular leading block; its
/// diagonal, what lies below it and the block below are set to 0 exactly (their Frobenius norm
/// is returned in `zeroed`). Refused (NumericalFailure) when the m smallest poles are not at
/// rounding level of 0 (|lambda| <= 1e-6 ||A||: a simple pole at 0 is computed as ~eps ||A||, a
/// Jordan pair, as two integrators in series give, as ~sqrt(eps) ||A||) or not separated from the
/// next by a factor 1e3 (the split would then not be well defined).
StateSpace split_integrators(const StateSpace& G0, Index m, const std::string& name, double& zeroed) {
    const StateSpace G = balance(G0);
    const Index n = G.nx();
    if (m > n)
        throw NumericalFailure("export " + name + ": " + std::to_string(m) + " integrators expected but only " +
                               std::to_string(n) + " states");
    const VectorXcd p = G.poles();
    std::vector<double> mag(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) mag[static_cast<std::size_t>(i)] = std::abs(p[i]);
    std::sort(mag.begin(), mag.end());
    const double scale = std::max(G.A.norm(), 1e-300);
    const double lm = mag[static_cast<std::size_t>(m - 1)];
    const double next = m < n ? mag[static_cast<std::size_t>(m)] : std::numeric_limits<double>::infinity();
    if (!(lm <= 1e-6 * scale) || !(next > 1e3 * lm))
        throw NumericalFailure("export " + name + ": its " + std::to_string(m) +
                               " integrator(s) cannot be separated from its other poles (smallest pole magnitudes " +
                               g17(lm) + " and next " + g17(next) + " against ||A|| = " + g17(scale) +
                               "): the poles at z = 1 cannot be kept exact; nothing is exported");
    const double thr = m < n ? (lm > 0.0 ? std::sqrt(lm * next) : 0.5 * next) : std::numeric_limits<double>::infinity();
    const OrderedSchur S = ordered_schur_real(G.A, [thr](std::complex<double> l) { return std::abs(l) <= thr; });
    if (S.selected != m) throw NumericalFailure("export " + name + ": the Schur split of the integrators failed");
    const MatrixXd V1 = real_basis(S.U.leftCols(m), m);
    MatrixXd W = dense::householder_qr_q(V1);  // n x n orthogonal, first m columns span the integrators' subspace
    // Triangularize the (nearly nilpotent) m x m block: the j-th basis vector is the direction
    // the remaining block maps nearest to 0 (its last right singular vector).
    for (Index j = 0; j + 1 < m; ++j) {
        const MatrixXd A1 = W.transpose() * G.A * W;
        const Index r = m - j;
        const dense::JacobiSVD<MatrixXd> svd(A1.block(j, j, r, r), Eigen::ComputeFullV);
        const MatrixXd H = dense::householder_qr_q(svd.matrixV().rightCols(1));  // r x r orthogonal, first column +-v
        W.middleCols(j, r) = (W.middleCols(j, r) * H).eval();
    }
    MatrixXd A = W.transpose() * G.A * W;
    double z2 = 0.0;
    for (Index j = 0; j < m; ++j)
        for (Index i = j; i < n; ++i) {
            z2 += A(i, j) * A(i, j);
            A(i, j) = 0.0;  // diagonal, below it, and the block below: exactly 0
        }
    zeroed = std::sqrt(z2);
    return StateSpace(A, W.transpose() * G.B, G.C * W, G.D);
}

/// The leading m x m block of a Tustin-mapped exactly nilpotent block is unit upper triangular
/// with zeros below it (c2d_tustin's LU needs no pivoting in those columns); set those entries
/// exactly (they are already, up to rounding, and the export's checks verify the result).
void make_unit_block(MatrixXd& A, Index m, const std::string& name) {
    double dev = 0.0;
    for (Index j = 0; j < m; ++j)
        for (Index i = j; i < A.rows(); ++i) {
            const double target = i == j ? 1.0 : 0.0;
            dev = std::max(dev, std::abs(A(i, j) - target));
            A(i, j) = target;
        }
    // rounding of the Tustin map: 1e3 n eps relative to the size of A (it is ~eps or exactly 0)
    if (!(dev <= 1e3 * static_cast<double>(A.rows()) * std::numeric_limits<double>::epsilon() * std::max(1.0, A.norm())))
        throw NumericalFailure("export " + name + ": the Tustin image of the integrator block is not unit triangular "
                               "(deviation " + g17(dev) + ")");
}

/// Integrator poles (the leading m states) not exactly at z = 1 in a discrete realization:
/// a column j < m whose diagonal entry is not 1 or which has a nonzero entry below it.
Index ss_integrators_not_exact(const StateSpace& D, Index m) {
    Index bad = 0;
    for (Index j = 0; j < m && j < D.nx(); ++j) {
        bool ok = D.A(j, j) == 1.0;
        for (Index i = j + 1; i < D.nx(); ++i) ok = ok && D.A(i, j) == 0.0;
        bad += ok ? 0 : 1;
    }
    return bad;
}

}  // namespace

ExportedFilter export_filter(const std::string& name, const std::string& description, const StateSpace& F, double Ts,
                             double prewarp_rad_s, Index integrators) {
    if (!F.is_continuous()) throw InvalidArgument("export " + name + ": the filter must be continuous-time");
    if (!(Ts > 0.0) || !std::isfinite(Ts)) throw InvalidArgument("export: sample time must be finite and > 0");
    ExportedFilter e;
    e.name = name;
    e.description = description;
    e.continuous = F.nx() ? minreal(F).sys : F;
    const double w_nyq = std::numbers::pi / Ts;
    StateSpace slow = e.continuous;
    bool fast = false;
    const VectorXcd p = e.continuous.poles();
    for (Index i = 0; i < p.size(); ++i) fast = fast || std::abs(p[i]) > w_nyq;
    if (fast) {
        const ResidualizationResult rr = residualize_fast_modes(e.continuous, w_nyq);
        slow = rr.sys;
        e.residualized_poles = rr.removed_poles;
    }
    e.integrators = integrators;
    if (integrators > 0) {
        // the integrators as an exactly nilpotent block, checked against the computed model away
        // from s = 0 (where one is infinite and the other huge)
        double zeroed = 0.0;
        const StateSpace split = split_integrators(slow, integrators, name, zeroed);
        // Compared at the probe frequencies of the filter's other poles (the trailing block):
        // below them the computed model's rounding-level "integrator" poles and the exact ones
        // differ by construction. The difference split - slow is evaluated as one model in long
        // double (verify::sigma_max_long_double, dense LU): a double evaluation of a stiff K near
        // one of its zeros is itself off by more than the split changes (seen: 1e-5 relative where
        // long double gives 1e-10). Allowance: 1e-8 relative and 1e-10 of the peak (as
        // reduce_checked()), plus twice the first-order effect of the entries set to 0: a change
        // E of A changes H by at most ||E|| ||C (jwI - A)^-1|| ||(jwI - A)^-1 B||, which is
        // evaluation_rounding_bound() scaled from its 10 n eps ||A|| to ||E|| (toward DC this
        // grows like 1/w relative to H: moving a pole by d changes H by ~ d/w there).
        const Index m = integrators, nr = split.nx() - m;
        const StateSpace rest(split.A.bottomRightCorner(nr, nr), split.B.bottomRows(nr), split.C.rightCols(nr), split.D);
        std::vector<double> w = verify::probe_frequencies({&rest});
        w.erase(std::remove(w.begin(), w.end(), 0.0), w.end());
        const std::vector<double> eb = verify::evaluation_rounding_bound(slow, w);
        const double unit = 10.0 * static_cast<double>(slow.nx()) * std::numeric_limits<double>::epsilon() *
                            std::max(balance(slow).A.norm(), 1e-300);
        const StateSpace diff = parallel(split, negate(slow));
        verify::Mismatch& mm = e.integrator_split;
        std::vector<double> ref(w.size());
        for (std::size_t k = 0; k < w.size(); ++k) {
            ref[k] = static_cast<double>(verify::sigma_max_long_double(slow, w[k]));
            mm.peak = std::max(mm.peak, ref[k]);
        }
        for (std::size_t k = 0; k < w.size(); ++k) {
            const double err = static_cast<double>(verify::sigma_max_long_double(diff, w[k]));
            const double allow = 1e-8 * ref[k] + 1e-10 * mm.peak + 2.0 * eb[k] * zeroed / unit;
            const double r = allow > 0.0 ? err / allow : (err > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
            if (!(r <= mm.ratio)) mm.ratio = r, mm.at_rad_s = w[k], mm.max_abs_error = err;
        }
        slow = split;
    }
    e.discrete = c2d_tustin(slow, Ts, prewarp_rad_s);
    if (integrators > 0) make_unit_block(e.discrete.A, integrators, name);
    e.tustin_input = slow;
    e.tustin_c = prewarp_rad_s > 0.0 ? prewarp_rad_s / std::tan(0.5 * prewarp_rad_s * Ts) : 2.0 / Ts;
    const std::vector<double> grid = nyquist_grid(Ts);
    if (e.continuous.nu() == 1 && e.continuous.ny() == 1) {
        e.has_sos = true;
        Zpk zc = siso_zpk(slow);
        if (integrators > 0) {
            // the m smallest poles are the integrators of the exactly nilpotent block, computed at
            // rounding level: exactly 0, so that Tustin maps them to z = 1 exactly
            std::vector<std::size_t> idx(zc.p.size());
            for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
            std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return std::abs(zc.p[a]) < std::abs(zc.p[b]); });
            for (Index i = 0; i < integrators && static_cast<std::size_t>(i) < idx.size(); ++i)
                zc.p[idx[static_cast<std::size_t>(i)]] = 0.0;
        }
        e.zpk = tustin_zpk(zc, Ts, prewarp_rad_s);
        e.sos = zpk_to_sos(e.zpk);
        e.sos_vs_ss_rel_error = sos_vs_ss(e.sos, e.discrete, grid);
        e.quant_sos = quantization(e.sos, grid);
    }
    if (integrators > 0) {
        // poles at z = 1: no Gramians; the diagonal scaling keeps the unit block exact
        e.balancing = "diagonal power-of-two balancing (poles at z = 1, the integrators: Gramians do not exist)";
        e.balanced = balance(e.discrete);
        e.hankel_singular_values.resize(0);
    } else if (!square_root_balance(e.discrete.nx() ? minreal(e.discrete).sys : e.discrete, e.balanced,
                                    e.hankel_singular_values, e.balancing)) {
        e.balancing = "diagonal power-of-two balancing (" + e.balancing + ")";
        e.balanced = balance(e.discrete);
        e.hankel_singular_values.resize(0);
    }
    if (integrators > 0) {
        e.integrators_not_exact = ss_integrators_not_exact(e.balanced, integrators) +
                                  ss_integrators_not_exact(round_to_float(e.balanced), integrators);
        if (e.has_sos) {
            Index at_one = 0, bad = 0;
            const Sos sf = round_to_float(e.sos);
            for (std::size_t k = 0; k < e.sos.sections.size(); ++k) {
                at_one += e.sos.sections[k].poles_at_one;
                if (!integrator_exact(e.sos.sections[k])) bad += e.sos.sections[k].poles_at_one;
                if (!integrator_exact(sf.sections[k])) bad += sf.sections[k].poles_at_one;
            }
            e.integrators_not_exact += bad + 2 * std::max<Index>(0, integrators - at_one);
        }
    }
    if (e.has_sos) e.quant_ss = quantization(e.balanced, grid);
    e.continuous_match = low_frequency_match(e.continuous, e.discrete, 0.1 * w_nyq);
    return e;
}

ExportedFilter export_discrete_filter(const std::string& name, const std::string& description, const StateSpace& F) {
    if (F.is_continuous()) throw InvalidArgument("export " + name + ": the filter of a discrete design must be discrete-time");
    ExportedFilter e;
    e.name = name;
    e.description = description;
    // minreal() checked against F on (0, pi/Ts] (verify::reduce_checked); no residualization
    // and no Tustin: the filter is already the discrete one
    e.discrete = F.nx() ? verify::reduce_checked(F).sys : F;
    const std::vector<double> grid = nyquist_grid(F.Ts);
    if (F.nu() == 1 && F.ny() == 1) {
        e.has_sos = true;
        e.zpk = siso_zpk(e.discrete);
        e.sos = zpk_to_sos(e.zpk);
        e.sos_vs_ss_rel_error = sos_vs_ss(e.sos, e.discrete, grid);
        e.quant_sos = quantization(e.sos, grid);
    }
    if (!square_root_balance(e.discrete, e.balanced, e.hankel_singular_values, e.balancing)) {
        e.balancing = "diagonal power-of-two balancing (" + e.balancing + ")";
        e.balanced = balance(e.discrete);
        e.hankel_singular_values.resize(0);
    }
    if (e.has_sos) e.quant_ss = quantization(e.balanced, grid);
    return e;
}

namespace {

/// The second-order sections are printed only when they reproduce the filter: `esos` is their
/// mismatch ratio against 1e-4 |H| + 1e-6 peak. They come from the zeros and poles, which are
/// ill-conditioned for clustered roots (near-repeated poles, two lightly damped pairs close
/// together); then they are not exported (`sos_omitted`), the verified state space is.
void keep_sos_or_omit(verify::Report& v, ExportedFilter& e, double esos, const std::string& check,
                      const std::string& what) {
    if (esos <= 1.0) {
        v.add(check, what + ": max |error| / (1e-4 |H| + 1e-6 peak)", esos, "<=", 1.0);
        return;
    }
    e.has_sos = false;
    e.sos_omitted = "the second-order sections do not reproduce the filter (mismatch ratio " + g17(esos) +
                    " against 1e-4 |H| + 1e-6 peak; its zeros and poles are ill-conditioned): use the balanced state space";
}

/// max over \p w of |H_printed(e^{jωTs}) − H(e^{jωTs})| / (rel |H| + abs_frac peak), H the
/// design's own discrete filter (a discrete design: nothing was discretized).
template <class Printed>
double against_design(const StateSpace& H, const std::vector<double>& w, Printed&& printed, double rel, double abs_frac,
                      double& at) {
    const FrequencyResponse fh(H);
    std::vector<MatrixXcd> h;
    double peak = 0.0;
    for (double wk : w) {
        h.push_back(fh.at(wk));
        peak = std::max(peak, h.back().cwiseAbs().maxCoeff());
    }
    double m = 0.0;
    for (std::size_t k = 0; k < w.size(); ++k) {
        const double err = (printed(w[k]) - h[k]).cwiseAbs().maxCoeff();
        const double allow = rel * h[k].cwiseAbs().maxCoeff() + abs_frac * peak;
        const double r = allow > 0.0 ? err / allow : (err == 0.0 ? 0.0 : std::numeric_limits<double>::infinity());
        if (!(r <= m)) m = r, at = w[k];
    }
    return m;
}

/// export_design() for a discrete design: the filters as designed, checked against them.
Export export_discrete_design(const io::DesignRun& run) {
    Export x;
    x.Ts = run.spec.Ts;  // the design's own sample time (sample_rate_hz is 1/Ts, see spec.hpp)
    x.designed_discrete = true;
    if (run.Q_min) x.filters.push_back(export_discrete_filter("Q", "Q-filter of Eq. (10), Q = -K G (1 - K G)^-1", *run.Q_min));
    x.filters.push_back(export_discrete_filter("K", "controller K = W1 K_inf W2, positive feedback u = K y", run.design.K));
    verify::Report& v = x.verification;
    const std::vector<double> grid = nyquist_grid(x.Ts, 300);
    for (ExportedFilter& e : x.filters) {
        const StateSpace& H = e.name == "Q" ? *run.Q_min : run.design.K;
        double at = 0.0;
        const FrequencyResponse fb(e.balanced);
        // The balanced realization is an exact similarity of the (checked) minimal one: their
        // responses agree to rounding amplified by the condition of the balancing transformation
        // (~sqrt(ratio of the Hankel singular values)); 1e-6 relative (or 1e-9 of the peak), as
        // the Q checks of the design, catches any lost or wrong mode.
        const double ess = against_design(H, grid, [&](double w) { return fb.at(w); }, 1e-6, 1e-9, at);
        v.add(e.name + "_ss_matches_design",
              "printed balanced state space against the discrete design's own " + e.name +
                  " on a grid up to Nyquist: max |error| / (1e-6 |H| + 1e-9 peak)",
              ess, "<=", 1.0);
        if (e.has_sos) {
            // sections from the zeros and poles (as for a continuous design): 1e-4 |H| + 1e-6 peak
            const double esos = against_design(H, grid, [&](double w) {
                MatrixXcd h(1, 1);
                h(0, 0) = evaluate(e.sos, w);
                return h;
            }, 1e-4, 1e-6, at);
            keep_sos_or_omit(v, e, esos, e.name + "_sos_matches_design",
                             "printed second-order sections against the discrete design's own filter");
        }
        if (e.name == "Q") {
            double m = 0.0;
            const VectorXcd p = e.balanced.poles();
            for (Index i = 0; i < p.size(); ++i) m = std::max(m, std::abs(p[i]));
            v.add("Q_discrete_stable", "largest |z| of the poles of the exported discrete Q", m, "<", 1.0);
        } else {
            v.add("K_loop_stable",
                  "largest |z| of the closed-loop poles of the (discrete) plant with the exported K, u = K y, assembled "
                  "directly",
                  verify::closed_loop_abscissa_direct(run.spec.plant, e.balanced), "<", 1.0);
        }
    }
    verify::require(v, "export of the discrete design (Ts = " + g17(x.Ts) + " s)");
    return x;
}

/// max over \p w of |H_printed(e^{jωTs}) − H_c(j c tan(ωTs/2))| / (rel |H_c| + abs_frac peak)
template <class Printed>
double against_warped(const ExportedFilter& e, double Ts, const std::vector<double>& w, Printed&& printed, double& at,
                      double abs_frac) {
    const FrequencyResponse fc(e.tustin_input);
    std::vector<MatrixXcd> hc;
    double peak = 0.0;
    for (double wk : w) {
        hc.push_back(fc.at(e.tustin_c * std::tan(0.5 * wk * Ts)));
        peak = std::max(peak, hc.back().cwiseAbs().maxCoeff());
    }
    double m = 0.0;
    for (std::size_t k = 0; k < w.size(); ++k) {
        const MatrixXcd hd = printed(w[k]);
        // Tustin is exact under the warped frequency, so the two agree up to rounding, which
        // is amplified near z = 1 for slow poles (1 - z ~ |p| Ts; measured up to 2e-6 relative on
        // the paper's K at 40 kHz): 1e-4 relative (or abs_frac of the peak where the response is
        // small) allows that and still catches any structural error (a wrong zero, a lost mode).
        const double err = (hd - hc[k]).cwiseAbs().maxCoeff();
        const double allow = 1e-4 * hc[k].cwiseAbs().maxCoeff() + abs_frac * peak;
        const double r = allow > 0.0 ? err / allow : (err == 0.0 ? 0.0 : std::numeric_limits<double>::infinity());
        if (!(r <= m)) m = r, at = w[k];
    }
    return m;
}

}  // namespace

Export export_design(const io::DesignRun& run, double prewarp_rad_s) {
    if (run.design.discrete) {
        if (prewarp_rad_s != 0.0)
            throw InvalidArgument("--prewarp-hz: the design is discrete (Ts = " + g17(run.spec.Ts) +
                                  " s) and is exported as designed, without Tustin; prewarping does not apply");
        return export_discrete_design(run);
    }
    if (!run.spec.sample_rate_hz) throw InvalidArgument("sample_rate_hz: required by export");
    Export x;
    x.Ts = 1.0 / *run.spec.sample_rate_hz;
    x.prewarp_rad_s = prewarp_rad_s;
    if (run.Q_min)
        x.filters.push_back(export_filter("Q", "Q-filter of Eq. (10), Q = -K G (1 - K G)^-1", *run.Q_min, x.Ts, prewarp_rad_s));
    x.filters.push_back(export_filter("K", "controller K = W1 K_inf W2, positive feedback u = K y", run.design.K, x.Ts,
                                      prewarp_rad_s, run.controller_integrators));

    verify::Report& v = x.verification;
    const std::vector<double> grid = nyquist_grid(x.Ts, 300);
    const double w_nyq = std::numbers::pi / x.Ts;
    for (ExportedFilter& e : x.filters) {
        const std::string n = e.name;
        double at = 0.0;
        const FrequencyResponse fb(e.balanced);
        const double ess = against_warped(e, x.Ts, grid, [&](double w) { return fb.at(w); }, at, 1e-7);
        v.add(n + "_ss_tustin_exact",
              "printed balanced state space against the continuous model at the warped frequency c tan(w Ts/2), up to "
              "Nyquist: max |error| / (1e-4 |H| + 1e-7 peak)",
              ess, "<=", 1.0);
        if (e.has_sos) {
            const double esos = against_warped(e, x.Ts, grid, [&](double w) {
                MatrixXcd h(1, 1);
                h(0, 0) = evaluate(e.sos, w);
                return h;
            }, at, 1e-6);  // the sections' zeros are transmission zeros, ~1e-9 relative: near a
                           // lightly damped notch 1e-3 below the peak that is ~1e-6 of the peak
            keep_sos_or_omit(v, e, esos, n + "_sos_tustin_exact",
                             "printed second-order sections against the continuous model at the warped frequency");
        }
        if (e.integrators > 0) {
            v.add(n + "_integrator_split",
                  "the realization with an exactly nilpotent block for the " + std::to_string(e.integrators) +
                      " integrator(s) against the computed continuous filter, at the probe frequencies of its other poles: "
                      "sigma_max of the difference (long double) / (1e-8 |H| + 1e-10 peak + twice the first-order effect of the "
                      "entries set to 0)",
                  e.integrator_split.ratio, "<=", 1.0);
            v.add(n + "_integrators_exact",
                  "integrator poles (s = 0) not exactly at z = 1 in the printed forms, counted over the sections in "
                  "double and float (1 + a1 + a2 = 0 for the stored coefficients) and the balanced state space in double "
                  "and float (unit upper-triangular leading block of A, zeros below it)",
                  static_cast<double>(e.integrators_not_exact), "<=", 0.0);
        }
        // Below 0.1 Nyquist Tustin's warping is < 0.9 % in frequency and a residualized mode
        // above Nyquist contributes a phase of less than 0.1 rad: a filter that moves by more
        // than 5 % there (or 1 % of its peak where it is small) is too fast for the sample rate.
        const double wmax = 0.1 * w_nyq;
        const std::vector<double> low = logspace(std::log10(wmax) - 3.0, std::log10(wmax), 120);
        const verify::Mismatch lm = verify::response_mismatch(e.discrete, e.continuous, low, 0.05, 0.01);
        v.add(n + "_matches_continuous",
              "discrete filter against the continuous one up to 0.1 Nyquist: max |error| / (0.05 |H| + 0.01 peak)",
              lm.ratio, "<=", 1.0);
    }
    for (const ExportedFilter& e : x.filters) {
        if (e.name == "Q") {
            double m = 0.0;
            const VectorXcd p = e.balanced.poles();
            for (Index i = 0; i < p.size(); ++i) m = std::max(m, std::abs(p[i]));
            v.add("Q_discrete_stable", "largest |z| of the poles of the exported discrete Q", m, "<", 1.0);
        } else if (e.name == "K") {
            v.add("K_sampled_loop_stable",
                  "largest |z| of the closed-loop poles of the ZOH-sampled plant with the exported discrete K, u = K y, "
                  "assembled directly",
                  verify::closed_loop_abscissa_direct(c2d_zoh(run.spec.plant, x.Ts), e.balanced), "<", 1.0);
        }
    }
    if (const verify::Check* c = v.first_failure()) {
        const bool rate = c->name == "K_sampled_loop_stable" || c->name.find("_matches_continuous") != std::string::npos;
        if (rate)
            throw NumericalFailure("export at " + g17(*run.spec.sample_rate_hz) + " Hz: " + c->name + " failed (" +
                                   c->what + "): measured " + g17(c->measured) + ", required " + c->relation + " " +
                                   g17(c->bound) + "; the design is too fast for this sample rate: raise "
                                   "sample_rate_hz (or lower the loop bandwidth); nothing is exported");
    }
    verify::require(v, "export at " + g17(*run.spec.sample_rate_hz) + " Hz");
    return x;
}

json to_json(const Export& x) {
    json j;
    j["sample_time_s"] = x.Ts;
    j["discretization"] = x.designed_discrete ? "none: designed in discrete time at this sample time"
                                              : (x.prewarp_rad_s > 0 ? "tustin, prewarped" : "tustin");
    j["prewarp_rad_s"] = x.prewarp_rad_s;
    j["feedback_convention"] = "positive: u = K y";
    j["sos_layout"] = "[b0, b1, b2, a0 = 1, a1, a2] per section; H(z) = gain * prod (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)";
    for (const ExportedFilter& e : x.filters) {
        json f;
        f["description"] = e.description;
        f["continuous_order"] = e.continuous.nx();
        json rp = json::array();
        for (Index i = 0; i < e.residualized_poles.size(); ++i)
            rp.push_back({e.residualized_poles[i].real(), e.residualized_poles[i].imag()});
        f["residualized_poles"] = rp;
        f["discrete_order"] = e.discrete.nx();
        if (e.integrators > 0) {
            json secs = json::array();  // indices of the sections holding the poles at z = 1
            for (std::size_t k = 0; e.has_sos && k < e.sos.sections.size(); ++k)
                if (e.sos.sections[k].poles_at_one > 0) secs.push_back(k);
            f["integrators"] = {
                {"count", e.integrators},
                {"exact_at_z_1", e.integrators_not_exact == 0},
                {"sections", secs},
                {"ss_states", "the first " + std::to_string(e.integrators) + " states of ss_double / ss_float"},
                {"note", "poles at s = 0 map to z = 1 under Tustin and are kept there exactly: each section holding one "
                         "stores a2 = -1 - a1 (a1 = -2, a2 = 1 for two), so its denominator vanishes at z = 1 for the "
                         "stored double and float coefficients; the state space holds them in a unit upper-triangular "
                         "leading block of A with zeros below (exact in float). |H| grows like 1/|1 - z^-1| toward DC "
                         "and so do the absolute float bounds (bound_abs, measured_abs: set by the lowest grid point, "
                         "1e-4 Nyquist); the figure to read is bound_rel_pointwise, finite at DC because rounding does "
                         "not move these poles"}};
        }
        f["continuous_match_rel_error"] = e.continuous_match.max_rel_error;
        f["continuous_match_at_rad_s"] = e.continuous_match.at_rad_s;
        if (!e.sos_omitted.empty()) {
            f["sos_double"] = nullptr;
            f["sos_omitted"] = e.sos_omitted;
        }
        if (e.has_sos) {
            f["zpk"] = io::zpk_to_json(e.zpk);
            f["sos_double"] = sos_json(e.sos);
            f["gain_double"] = e.sos.gain;
            const Sos sf = round_to_float(e.sos);
            f["sos_float"] = sos_json(sf);
            f["gain_float"] = sf.gain;
            f["sos_vs_ss_rel_error"] = e.sos_vs_ss_rel_error;
            f["float_quantization_sos"] = quant_json(e.quant_sos);
            f["float_quantization_ss"] = quant_json(e.quant_ss);
        }
        f["balancing"] = e.balancing;
        f["hankel_singular_values"] = std::vector<double>(e.hankel_singular_values.data(),
                                                          e.hankel_singular_values.data() + e.hankel_singular_values.size());
        f["ss_double"] = io::ss_to_json(e.balanced);
        f["ss_float"] = io::ss_to_json(round_to_float(e.balanced));
        j["filters"][e.name] = f;
    }
    j["verification"] = x.verification.to_json();
    return j;
}

std::string to_c_header(const Export& x) {
    std::ostringstream o;
    o << "/* Generated by `dobshape export`. Do not edit.\n"
      << " * Discretization: "
      << (x.designed_discrete ? std::string("none (designed in discrete time)")
                              : "Tustin" + (x.prewarp_rad_s > 0 ? " prewarped at " + g17(x.prewarp_rad_s) + " rad/s" : std::string()))
      << ", sample time " << g17(x.Ts) << " s. Positive feedback: u = K y.\n"
      << " * Sections: H(z) = gain * prod_k (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2),\n"
      << " * each row {b0, b1, b2, 1, a1, a2}. State space: x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k].\n"
      << " * The float bounds are first-order bounds on |H_float - H| from rounding the coefficients\n"
      << " * (not the arithmetic) to single precision, maximized over a grid up to Nyquist. */\n"
      << "#ifndef DOBSHAPE_EXPORT_H\n#define DOBSHAPE_EXPORT_H\n\n"
      << "#define DOBSHAPE_SAMPLE_TIME_S " << g17(x.Ts) << "\n\n";
    o << "/* Verified before export (measured / bound):\n";
    for (const verify::Check& c : x.verification.checks)
        o << " *   " << c.name << ": " << g17(c.measured) << " " << c.relation << " " << g17(c.bound) << "\n";
    o << " */\n\n";
    for (const ExportedFilter& e : x.filters) {
        const std::string p = "dobshape_" + e.name;
        o << "/* ---- " << e.name << ": " << e.description << " ---- */\n";
        if (!e.sos_omitted.empty()) o << "/* no second-order sections: " << e.sos_omitted << " */\n";
        if (e.integrators > 0)
            o << "/* " << e.integrators << " integrator(s): poles exactly at z = 1 in the sections (a2 = -1 - a1) and in\n"
              << " * the leading unit upper-triangular block of A, in double and in float. |H| and the absolute float\n"
              << " * bounds grow like 1/|1 - z^-1| toward DC; the relative bound stays finite. */\n";
        if (e.has_sos) {
            const Sos sf = round_to_float(e.sos);
            o << "/* float quantization, sections: |dH| <= " << g17(e.quant_sos.bound_abs) << " (peak gain "
              << g17(e.quant_sos.peak) << "), measured " << g17(e.quant_sos.measured_abs) << " */\n";
            o << "/* float quantization, balanced state space: |dH| <= " << g17(e.quant_ss.bound_abs) << " (peak gain "
              << g17(e.quant_ss.peak) << "), measured " << g17(e.quant_ss.measured_abs) << " */\n";
            o << "#define " << "DOBSHAPE_" << e.name << "_N_SECTIONS " << e.sos.sections.size() << "\n";
            MatrixXd S(static_cast<Index>(e.sos.sections.size()), 6), Sf(S.rows(), 6);
            for (Index i = 0; i < S.rows(); ++i) {
                const Biquad& q = e.sos.sections[static_cast<std::size_t>(i)];
                const Biquad& qf = sf.sections[static_cast<std::size_t>(i)];
                S.row(i) << q.b0, q.b1, q.b2, 1.0, q.a1, q.a2;
                Sf.row(i) << qf.b0, qf.b1, qf.b2, 1.0, qf.a1, qf.a2;
            }
            o << "static const double " << p << "_gain = " << g17(e.sos.gain) << ";\n";
            o << "static const float " << p << "_gain_f = " << g9f(e.sos.gain) << ";\n";
            c_matrix(o, "double", p + "_sos", S, false);
            c_matrix(o, "float", p + "_sos_f", Sf, true);
        }
        o << "/* balanced state space (" << e.balancing << "), " << e.balanced.nx() << " states, " << e.balanced.nu()
          << " inputs, " << e.balanced.ny() << " outputs */\n";
        o << "#define DOBSHAPE_" << e.name << "_NX " << e.balanced.nx() << "\n";
        o << "#define DOBSHAPE_" << e.name << "_NU " << e.balanced.nu() << "\n";
        o << "#define DOBSHAPE_" << e.name << "_NY " << e.balanced.ny() << "\n";
        const std::pair<const char*, const MatrixXd*> mats[] = {
            {"A", &e.balanced.A}, {"B", &e.balanced.B}, {"C", &e.balanced.C}, {"D", &e.balanced.D}};
        for (const auto& [n, M] : mats) c_matrix(o, "double", p + "_" + n, *M, false);
        for (const auto& [n, M] : mats) c_matrix(o, "float", p + "_" + n + "_f", *M, true);
        o << "\n";
    }
    o << "#endif /* DOBSHAPE_EXPORT_H */\n";
    return o.str();
}

}  // namespace dobshape::firmware
