#include "io/design_report.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>
#include <vector>

#include "analysis/dob_analysis.hpp"
#include "analysis/freqresp.hpp"
#include "analysis/hinf_norm.hpp"
#include "core/error.hpp"
#include "core/io_error.hpp"
#include "io/figure_style.hpp"
#include "io/result_json.hpp"
#include "linalg/dense.hpp"
#include "lti/abscissa.hpp"
#include "lti/discretize.hpp"
#include "lti/interconnect.hpp"
#include "report/ledger.hpp"
#include "synthesis/classical_dob.hpp"
#include "synthesis/dob.hpp"

namespace dobshape::io {

namespace {

constexpr double kPi = std::numbers::pi;

/// A number for a reader: `digits` significant digits, plain decimals for magnitudes in
/// [1e-4, 1e6), otherwise d.dde±N; "inf"/"n/a" for non-finite values.
std::string sig(double v, int digits = 4) {
    if (std::isnan(v)) return "n/a";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    if (v == 0.0) return "0";
    char b[64];
    // round to `digits` significant digits first, so that 9.9996 counts as 10.00's magnitude
    std::snprintf(b, sizeof b, "%.*e", digits - 1, v);
    const double r = std::strtod(b, nullptr);
    const int e = static_cast<int>(std::floor(std::log10(std::abs(r))));
    if (e >= 6 || e < -4) {
        std::string t = b;  // "1.234e+07" -> "1.234e7"
        const std::size_t p = t.find('e');
        std::string mant = t.substr(0, p), ex = t.substr(p + 1);
        const bool neg = ex[0] == '-';
        ex = ex.substr(1);
        while (ex.size() > 1 && ex[0] == '0') ex.erase(0, 1);
        return mant + "e" + (neg ? "-" : "") + ex;
    }
    std::snprintf(b, sizeof b, "%.*f", std::max(0, digits - 1 - e), r);
    return b;
}

/// Residual-like quantities: two significant digits, always with an exponent (3.1e-14).
std::string sci(double v) {
    if (!std::isfinite(v)) return sig(v);
    char b[40];
    std::snprintf(b, sizeof b, "%.1e", v);
    std::string t = b;
    const std::size_t p = t.find('e');
    if (p == std::string::npos) return t;
    std::string ex = t.substr(p + 1);
    const bool neg = ex[0] == '-';
    ex = ex.substr(1);
    while (ex.size() > 1 && ex[0] == '0') ex.erase(0, 1);
    return t.substr(0, p) + "e" + (neg ? "-" : "") + ex;
}

double db(double v) { return 20.0 * std::log10(v); }
double hz(double w) { return w / (2.0 * kPi); }

/// Largest and smallest singular values of G on w.
void sig(const StateSpace& G, const std::vector<double>& w, std::vector<double>& hi, std::vector<double>& lo) {
    const Eigen::MatrixXd s = sigma(G, w);
    hi.resize(w.size());
    lo.resize(w.size());
    for (std::size_t k = 0; k < w.size(); ++k) {
        hi[k] = s(0, static_cast<Index>(k));
        lo[k] = s(s.rows() - 1, static_cast<Index>(k));
    }
}

/// Zeros, poles and gain of a SISO model: poles of A, transmission zeros, and the gain from
/// the first nonzero Markov parameter (D, or C A^(rd−1) B with rd = #poles − #zeros).
Zpk siso_zpk(const StateSpace& G) {
    const VectorXcd p = G.poles(), z = transmission_zeros(G);
    std::vector<std::complex<double>> pv(p.data(), p.data() + p.size()), zv(z.data(), z.data() + z.size());
    const Index rd = p.size() - z.size();
    double k = G.D(0, 0);
    if (rd > 0) {
        MatrixXd v = G.B;
        for (Index i = 1; i < rd; ++i) v = G.A * v;
        k = (G.C * v)(0, 0);
    }
    return Zpk(zv, pv, k);
}

double hinf_or_nan(const StateSpace& s) {
    const HinfNormResult h = hinf_norm(s);
    return h.ok ? h.norm : std::numeric_limits<double>::quiet_NaN();
}

/// The poles of G as continuous-time frequencies: p itself, or ln(p)/Ts for a discrete model
/// (the point of the s-plane a sampled pole comes from), so that |s| and the damping -Re s/|s|
/// place it on the report's frequency axis.
std::vector<std::complex<double>> s_plane_poles(const StateSpace& G) {
    std::vector<std::complex<double>> out;
    const VectorXcd p = G.poles();
    for (Index i = 0; i < p.size(); ++i) {
        if (G.is_continuous()) out.push_back(p[i]);
        else if (std::abs(p[i]) > 0.0) out.push_back(std::log(p[i]) / G.Ts);
    }
    return out;
}

/// Every ω of the increasing grid w where f(ω) - level changes sign, refined by bisection on
/// log ω (60 halvings: far below the grid spacing).
template <class F>
std::vector<double> crossings(F&& f, const std::vector<double>& w, double level) {
    std::vector<double> out;
    for (std::size_t k = 1; k < w.size(); ++k) {
        const double a0 = f(w[k - 1]) - level, b0 = f(w[k]) - level;
        if (!std::isfinite(a0) || !std::isfinite(b0) || (a0 > 0.0) == (b0 > 0.0)) continue;
        double a = std::log(w[k - 1]), b = std::log(w[k]);
        const bool a_above = a0 > 0.0;
        for (int it = 0; it < 60; ++it) {
            const double m = 0.5 * (a + b);
            if ((f(std::exp(m)) - level > 0.0) == a_above) a = m;
            else b = m;
        }
        out.push_back(std::exp(0.5 * (a + b)));
    }
    return out;
}

/// The report's frequency grid (rad/s) and what sets its range.
struct FrequencyGrid {
    std::vector<double> w;
    double nyquist = 0.0;  ///< π·sample_rate_hz [rad/s], 0 without a sample rate
    bool nyquist_shown = false;
};

/// Range: 2.5 decades either side of where the loop acts (the 0 dB crossovers of σ̄ and σ̲ of
/// the loop G K, the peak of |S|, the cut-off of Q), so the slopes below and above are
/// visible; a discrete design ends at Nyquist (the response repeats beyond), a continuous one
/// with a sample rate extends to twice Nyquist when that is at most 3 decades further. 800
/// log-spaced points plus 31 points across every lightly damped pole (damping < 0.2) of G, K
/// and S in range, so that resonance peaks are resolved, not sampled.
FrequencyGrid frequency_grid(const DesignSpec& spec, const StateSpace& L, const StateSpace& S, const StateSpace& K,
                             double s_peak_w, double q_cut_w) {
    FrequencyGrid g;
    if (spec.sample_rate_hz) g.nyquist = kPi * *spec.sample_rate_hz;
    const bool discrete = spec.is_discrete();
    // a wide scan from the pole magnitudes of the loop to find where it crosses 0 dB
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    for (const StateSpace* m : {&L, &S})
        for (const auto& p : s_plane_poles(*m))
            if (std::abs(p) > 1e-9) lo = std::min(lo, std::abs(p)), hi = std::max(hi, std::abs(p));
    if (!(lo <= hi)) lo = 1e-2, hi = 1e2;
    lo = std::max(lo / 1e3, 1e-9);
    hi = discrete ? g.nyquist : std::min(hi * 1e3, 1e13);
    if (!(lo < hi)) lo = hi / 1e6;
    std::vector<double> wide = logspace(std::log10(lo), std::log10(hi), 1600);
    const FrequencyResponse fl(L);
    std::vector<double> marks;
    for (double x : crossings([&](double x) { return fl.sigma_max(x); }, wide, 1.0)) marks.push_back(x);
    if (L.nu() > 1) {
        const auto smin = [&](double x) {
            const dense::JacobiSVD<MatrixXcd> svd(fl.at(x));
            return svd.singularValues().minCoeff();
        };
        for (double x : crossings(smin, wide, 1.0)) marks.push_back(x);
    }
    for (double x : {s_peak_w, q_cut_w})
        if (std::isfinite(x) && x > 0.0) marks.push_back(x);
    double a = marks.empty() ? lo : *std::min_element(marks.begin(), marks.end()) / 300.0;
    double b = marks.empty() ? hi : *std::max_element(marks.begin(), marks.end()) * 300.0;
    if (discrete) {
        b = g.nyquist;
        a = std::min(a, g.nyquist / 1e3);
        g.nyquist_shown = true;
    } else if (g.nyquist > 0.0) {
        if (g.nyquist <= b) g.nyquist_shown = true;
        else if (g.nyquist <= 1e3 * b) b = 2.0 * g.nyquist, g.nyquist_shown = true;
    }
    g.w = logspace(std::log10(a), std::log10(b), 800);
    for (const StateSpace* m : {&spec.plant, &K, &S})
        for (const auto& p : s_plane_poles(*m)) {
            const double r = std::abs(p), z = r > 0.0 ? -p.real() / r : 1.0;
            if (!(r > a && r < b) || z >= 0.2) continue;
            const double zeta = std::max(z, 1e-6);
            for (int k = -15; k <= 15; ++k) {
                const double x = r * (1.0 + zeta * k / 3.0);
                if (x > a && x < b) g.w.push_back(x);
            }
        }
    std::sort(g.w.begin(), g.w.end());
    g.w.erase(std::unique(g.w.begin(), g.w.end(), [](double x, double y) { return y <= x * (1.0 + 1e-12); }), g.w.end());
    if (discrete) g.w.back() = g.nyquist;  // exactly: the last point is Nyquist
    return g;
}

/// [lo, hi] in dB for curves in dB: the data's range, at most `span` dB below its top, padded
/// to whole multiples of 10 dB (and including `must` values such as 0 dB or a 6 dB line).
std::pair<double, double> db_range(const std::vector<std::vector<double>>& curves, double span,
                                   std::initializer_list<double> must = {}) {
    double top = -std::numeric_limits<double>::infinity(), bot = std::numeric_limits<double>::infinity();
    for (const auto& c : curves)
        for (double v : c)
            if (std::isfinite(v)) top = std::max(top, v), bot = std::min(bot, v);
    for (double m : must) top = std::max(top, m), bot = std::min(bot, m);
    if (!std::isfinite(top)) return {-60.0, 20.0};
    bot = std::max(bot, top - span);
    for (double m : must) bot = std::min(bot, m);
    return {10.0 * std::floor(bot / 10.0 - 0.05), 10.0 * std::ceil(top / 10.0 + 0.05)};
}

/// A step response of a stable system and what is read off it.
struct StepResponse {
    double dt = 0.0;
    std::vector<double> t;
    std::vector<VectorXd> y;  ///< all outputs at t[k]
    double final_value = 0.0;  ///< output 1 at t -> inf: the DC gain (S(0) or S(1) in z)
    double peak = 0.0, peak_t = 0.0;  ///< largest |y_1| and when
    double settle_t = std::numeric_limits<double>::quiet_NaN();  ///< last time |y_1 - final| > 2 % of the largest deviation
    bool settled = false;  ///< within 2 % over the last quarter of the window
};

/// y after a unit step on input 1 at t = 0 of a stable S. Continuous: sampled exactly (ZOH of
/// a step input is exact at the samples) on 2000 points of a window that grows (x4, up to 10
/// times) until the last quarter stays within 2 % of the final value, then trimmed to 1.5 times
/// the settling time; discrete: at its own Ts, at most 200000 samples.
StepResponse step_response(const StateSpace& S, double t0) {
    StepResponse r;
    const bool discrete = !S.is_continuous();
    const FrequencyResponse fr(S);
    r.final_value = fr.at(0.0)(0, 0).real();  // DC: s = 0, or z = 1
    const auto run = [&](double T, int n_max) {
        StepResponse o = r;
        const double dt = discrete ? S.Ts : T / 2000.0;
        const int n = discrete ? std::min(n_max, static_cast<int>(std::ceil(T / S.Ts)) + 1) : 2001;
        const StateSpace Sd = discrete ? S : c2d_zoh(S, dt);
        VectorXd x = VectorXd::Zero(Sd.nx()), u = VectorXd::Zero(Sd.nu());
        u(0) = 1.0;
        o.dt = dt;
        double dev = 0.0;
        for (int k = 0; k < n; ++k) {
            const VectorXd y = Sd.C * x + Sd.D * u;
            o.t.push_back(k * dt);
            o.y.push_back(y);
            if (std::abs(y(0)) > o.peak) o.peak = std::abs(y(0)), o.peak_t = k * dt;
            dev = std::max(dev, std::abs(y(0) - r.final_value));
            x = Sd.A * x + Sd.B * u;
        }
        const double band = 0.02 * dev;
        std::size_t last = 0;
        for (std::size_t k = 0; k < o.t.size(); ++k)
            if (std::abs(o.y[k](0) - r.final_value) > band) last = k;
        o.settled = last + 1 < o.t.size() && o.t[last] <= 0.75 * o.t.back();
        o.settle_t = o.t[std::min(last + 1, o.t.size() - 1)];
        return o;
    };
    const int n_max = 200000;
    double T = t0;
    StepResponse o = run(T, n_max);
    for (int i = 0; i < 10 && !o.settled && !(discrete && static_cast<int>(o.t.size()) >= n_max); ++i) o = run(T *= 4.0, n_max);
    if (o.settled && o.settle_t > 0.0 && 1.5 * o.settle_t < 0.9 * o.t.back()) o = run(1.5 * o.settle_t, n_max);
    return o;
}

/// Time axis unit for a window of T seconds.
std::pair<double, std::string> time_unit(double T) {
    if (T < 2e-3) return {1e6, "µs"};
    if (T < 2.0) return {1e3, "ms"};
    return {1.0, "s"};
}

/// What the baseline section wrote beside report.md.
struct BaselineFiles {
    bool sensitivity = false;  ///< baseline.dat
    bool step = false;         ///< baseline_step.dat
    double t_scale = 1.0;
    std::string t_unit = "s";
};

/// The classical DOB baseline section of report.md (SISO, continuous): binomial Q_{r+1,r} with
/// the −3 dB frequency of the loop-shaping Q, both as the inner DOB loop alone on the nominal
/// plant. Side by side: baseline.dat (|1 − Q| and |Q| of both on w) and baseline_step.dat (both
/// loops' response to a unit output step disturbance over the window of the report's step).
std::string classical_baseline_section(const StateSpace& G, const StateSpace& K, const StateSpace& Q_ls,
                                       const std::vector<double>& w, double T_window, const std::string& dir,
                                       BaselineFiles& files) {
    std::ostringstream md;
    md << "\n## Classical DOB baseline\n\n";
    try {
        const Zpk P = siso_zpk(G);
        const int r = std::max(1, relative_degree(P));
        const int n = r + 1;
        const double wc = minus3db_frequency(Q_ls);
        if (!std::isfinite(wc)) throw InvalidArgument("the loop-shaping Q has no -3 dB frequency");
        const double fc = wc / (2.0 * kPi);
        const double tau = binomial_q_tau_for_cutoff(n, r, fc);
        const Zpk Qc = binomial_q_zpk(n, r, tau);
        const StateSpace Qc_ss = to_ss(Qc), one_minus_qc = to_ss(binomial_one_minus_q(n, r, tau));
        const StateSpace C = classical_dob_controller(P, Qc, StateSpace::gain(MatrixXd::Zero(1, 1)));
        const double ab_c = spectral_abscissa(dob_closed_loop(G, C).A);
        const StateSpace S_ls = output_sensitivity(G, K);  // (1 − G K)^-1 = 1 − Q (Eq. 10)
        const double w10 = wc / 10.0;
        const double s10_ls = std::abs(evalfr(S_ls, {0.0, w10})(0, 0)), s10_c = std::abs(evalfr(one_minus_qc, {0.0, w10})(0, 0));
        const double pk_q_ls = hinf_or_nan(Q_ls), pk_q_c = hinf_or_nan(Qc_ss);
        const double pk_s_ls = hinf_or_nan(S_ls), pk_s_c = hinf_or_nan(one_minus_qc);
        md << "A classical DOB for comparison: the binomial filter Q_c = sum_{k<=n-r} C(n,k)(tau s)^k / (tau s + 1)^n with n = "
           << n << ", r = " << r << " (the plant's relative degree) and tau = " << sig(tau, 3)
           << " s, chosen so that its -3 dB frequency equals that of the loop-shaping Q, in the structure "
           << "u = (1 - Q)^-1 (u_x - Q P^-1 y). Both DOBs alone on the nominal plant: S = 1 - Q, and the loop stays "
           << "stable for multiplicative plant errors |Delta(jw)| < 1/|Q(jw)|.\n\n"
           << "| quantity | loop-shaping Q (Eq. 10) | classical Q_c |\n|---|---|---|\n"
           << "| -3 dB frequency [Hz] | " << sig(fc) << " | " << sig(minus3db_frequency(Qc_ss) / (2.0 * kPi)) << " |\n"
           << "| peak abs(Q) [dB] (its inverse: the multiplicative uncertainty radius) | " << sig(db(pk_q_ls), 3) << " | "
           << sig(db(pk_q_c), 3) << " |\n"
           << "| peak abs(1 - Q) [dB] (sensitivity peak) | " << sig(db(pk_s_ls), 3) << " | " << sig(db(pk_s_c), 3) << " |\n"
           << "| abs(1 - Q) at f_c/10 [dB] (low-frequency rejection) | " << sig(db(s10_ls), 3) << " | " << sig(db(s10_c), 3)
           << " |\n"
           << "| DOB loop alone: largest closed-loop pole real part [rad/s] | " << sig(spectral_abscissa(S_ls.A), 3) << " | "
           << sig(ab_c, 3) << " |\n";
        // side by side: the two sensitivities (and Q) on the report's grid
        const FrequencyResponse fs_ls(S_ls), fs_c(one_minus_qc), fq_ls(Q_ls), fq_c(Qc_ss);
        std::ostringstream bd;
        bd << "# w[rad/s] |1-Q| loop-shaping [dB] |1-Q_c| classical [dB] |Q| loop-shaping [dB] |Q_c| classical [dB]\n";
        auto dbabs = [](std::complex<double> v) { return 20.0 * std::log10(std::abs(v)); };
        for (double wk : w)
            bd << wk << " " << dbabs(fs_ls.at(wk)(0, 0)) << " " << dbabs(fs_c.at(wk)(0, 0)) << " " << dbabs(fq_ls.at(wk)(0, 0))
               << " " << dbabs(fq_c.at(wk)(0, 0)) << "\n";
        report::write_file_atomically(dir + "baseline.dat", bd.str());
        files.sensitivity = true;
        if (ab_c < 0.0) {
            // the same unit output step disturbance as step_disturbance.dat, both DOB loops alone
            const double T = T_window;
            const StateSpace a = c2d_zoh(S_ls, T / 2000.0), b = c2d_zoh(one_minus_qc, T / 2000.0);
            VectorXd xa = VectorXd::Zero(a.nx()), xb = VectorXd::Zero(b.nx());
            const VectorXd u = VectorXd::Ones(1);
            const auto [scale, unit] = time_unit(T);
            files.t_scale = scale;
            files.t_unit = unit;
            std::ostringstream st;
            st << "# t[s] y loop-shaping DOB  y classical DOB   (unit output step disturbance, DOB loop alone; exact samples)\n";
            double pk_ls = 0.0, pk_c = 0.0, ya = 0.0, yb = 0.0;
            for (int k = 0; k <= 2000; ++k) {
                ya = (a.C * xa + a.D * u)(0);
                yb = (b.C * xb + b.D * u)(0);
                st << k * T / 2000.0 << " " << ya << " " << yb << "\n";
                pk_ls = std::max(pk_ls, std::abs(ya));
                pk_c = std::max(pk_c, std::abs(yb));
                xa = a.A * xa + a.B * u;
                xb = b.A * xb + b.B * u;
            }
            report::write_file_atomically(dir + "baseline_step.dat", st.str());
            files.step = true;
            md << "| unit step disturbance: peak abs(y), y after " << sig(T, 3) << " s | " << sig(pk_ls, 3) << ", " << sig(ya, 3)
               << " | " << sig(pk_c, 3) << ", " << sig(yb, 3) << " |\n";
        } else {
            md << "\nNo step comparison: the classical loop is not internally stable (largest closed-loop pole real part "
               << sig(ab_c, 3) << " rad/s); its nominal inverse P^-1 cancels the plant's poles"
               << (spectral_abscissa(G.A) >= 0.0 ? ", among them the unstable ones" : "") << ".\n";
        }
        md << "\nThe classical filter rejects " << (s10_c < s10_ls ? "more" : "less") << " at f_c/10 ("
           << sig(db(s10_c), 3) << " dB against " << sig(db(s10_ls), 3) << " dB) and its |1 - Q| peak is "
           << (pk_s_c > pk_s_ls ? "higher" : "lower") << " (" << sig(db(pk_s_c), 3) << " dB against " << sig(db(pk_s_ls), 3)
           << " dB).\n";
    } catch (const std::exception& e) {
        md << "Not applicable: " << e.what() << "\n";
    }
    return md.str();
}

bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

/// s as one shell word: single quotes, each ' written as '\''.
std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

/// s as a gnuplot single-quoted string ('' stands for ').
std::string gnuplot_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
    return q + "'";
}

/// The report's output directory without trailing slashes ("out/" -> "out").
std::filesystem::path clean_dir(const std::string& out_dir) {
    std::string d = out_dir;
    while (d.size() > 1 && d.back() == '/') d.pop_back();
    return std::filesystem::path(d);
}

/// The report is written into a fresh private directory beside DIR (same parent, so renames
/// stay within one file system); see write_design_report() for how it becomes DIR. The
/// destructor removes it and any parent folders this run created unless commit() succeeded:
/// a failed run leaves nothing behind.
class StagingDir {
public:
    explicit StagingDir(const std::filesystem::path& out) : out_(out) {
        namespace fs = std::filesystem;
        std::error_code ec;
        fs::path parent = out.parent_path();
        if (parent.empty()) parent = ".";
        for (fs::path p = parent; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) created_.push_back(p);
        for (auto it = created_.rbegin(); it != created_.rend(); ++it) {
            if (!fs::create_directory(*it, ec) && ec) {
                cleanup();
                throw IoError(it->string() + ": cannot create the folder: " + ec.message());
            }
        }
        std::string base = ".";  // built by appends: g++ 12 -O2 warns (-Wrestrict, a false positive) on "." + s + "..."
        base += out.filename().string();
        base += ".tmpXXXXXX";
        std::string tmpl = (parent / base).string();
        std::vector<char> name(tmpl.begin(), tmpl.end());
        name.push_back('\0');
        if (!::mkdtemp(name.data())) {
            const int e = errno;
            cleanup();
            throw IoError(out.string() + ": cannot create a temporary folder beside it: " + std::strerror(e));
        }
        tmp_ = name.data();
    }
    StagingDir(const StagingDir&) = delete;
    StagingDir& operator=(const StagingDir&) = delete;
    ~StagingDir() {
        if (!committed_) cleanup();
    }
    const std::filesystem::path& path() const { return tmp_; }

    /// Moves the staged files to DIR: one rename(2) of the whole folder when DIR does not
    /// exist; when it does (a second report into the same folder), one rename per file, each
    /// atomic, then the staging folder is removed.
    void commit() {
        namespace fs = std::filesystem;
        // mkdtemp makes the folder 0700; give it the permissions of an ordinary new folder
        const mode_t mask = ::umask(0);
        ::umask(mask);
        if (::chmod(tmp_.c_str(), 0777 & ~mask) != 0)
            throw IoError(out_.string() + ": cannot set the permissions of the report folder: " + std::strerror(errno));
        std::error_code ec;
        if (!fs::exists(out_, ec) && std::rename(tmp_.c_str(), out_.c_str()) == 0) {
            committed_ = true;
            return;
        }
        if (!fs::is_directory(out_, ec)) throw IoError(out_.string() + ": exists and is not a directory");
        std::vector<fs::path> files;
        for (const auto& e : fs::directory_iterator(tmp_, ec)) files.push_back(e.path());
        if (ec) throw IoError(tmp_.string() + ": cannot list the staged report: " + ec.message());
        // a folder in the way of a file would fail its rename halfway through: check all first
        for (const fs::path& f : files)
            if (fs::is_directory(out_ / f.filename(), ec))
                throw IoError((out_ / f.filename()).string() + ": is a directory, in the way of the report file");
        for (const fs::path& f : files)
            if (std::rename(f.c_str(), (out_ / f.filename()).c_str()) != 0)
                throw IoError((out_ / f.filename()).string() + ": cannot move the report file into place: " +
                              std::strerror(errno));
        committed_ = true;
        fs::remove_all(tmp_, ec);
    }

private:
    void cleanup() {
        std::error_code ec;
        if (!tmp_.empty()) std::filesystem::remove_all(tmp_, ec);
        for (const auto& p : created_) std::filesystem::remove(p, ec);  // deepest first; only if empty
    }
    std::filesystem::path out_, tmp_;
    std::vector<std::filesystem::path> created_;
    bool committed_ = false;
};

}  // namespace

const std::vector<std::string>& report_file_names() {
    static const std::vector<std::string> names = {
        "result.json", "loop_shapes.dat", "controller.dat", "sensitivity.dat", "q.dat", "step_disturbance.dat",
        "baseline.dat", "baseline_step.dat", "report.md", "loop_shapes.png", "controller.png", "sensitivity.png", "q.png",
        "step_disturbance.png", "baseline_sensitivity.png", "baseline_step.png"};
    return names;
}

namespace {

/// The look of the report's figures: the repository's figures/style.gp (figure_style_gp(),
/// pngcairo 900 x 620, light grid, boxed key, line styles 1-5), with UTF-8 text and `d` the
/// folder of the data files.
std::string figure_style(const std::string& png, const std::string& dir) {
    return "set encoding utf8\n"
           "data_dir = " + gnuplot_quote(dir) + "\n"
           "out_file = " + gnuplot_quote(png) + "\n" + figure_style_gp() + "\nd = data_dir\n";
}

/// A frequency axis in Hz over the grid, with the Nyquist frequency marked when it is shown.
std::string hz_axis(const FrequencyGrid& g, std::pair<double, double> yr) {
    std::ostringstream s;
    s.precision(10);
    s << "set logscale x\nset format x '10^{%L}'\nset xlabel 'frequency [Hz]'\n"
      << "set xrange [" << hz(g.w.front()) << ":" << hz(g.w.back()) << "]\n"
      << "set yrange [" << yr.first << ":" << yr.second << "]\n";
    if (g.nyquist_shown)
        s << "set arrow 9 from " << hz(g.nyquist) << ", graph 0 to " << hz(g.nyquist) << ", graph 1 nohead ls 5\n"
          << "set label 9 " << gnuplot_quote("Nyquist " + sig(hz(g.nyquist), 3) + " Hz") << " at " << hz(g.nyquist)
          << ", graph 0.3 rotate by 90 offset -0.8,0\n";
    return s.str();
}

/// A fraction as a percentage with two significant digits ("31 %").
std::string percent(double fraction) { return sig(100.0 * fraction, 2) + " %"; }

}  // namespace

void write_design_report(const DesignSpec& spec, const std::string& spec_path, const std::string& out_dir,
                         std::ostream& progress) {
    namespace fs = std::filesystem;
    progress << "dobshape report: designing\n" << std::flush;
    const DesignRun run = run_design(spec);  // before anything is created: a failed design writes nothing
    const nlohmann::json result = to_json(run);
    std::error_code ec;
    const fs::path out = clean_dir(out_dir);
    if (fs::exists(out, ec) && !fs::is_directory(out, ec)) throw InvalidArgument(out_dir + ": exists and is not a directory");
    StagingDir staging(out);
    const std::string d = staging.path().string() + "/";
    report::write_file_atomically(d + "result.json", result.dump(2) + "\n");

    progress << "dobshape report: frequency responses\n" << std::flush;
    const StateSpace& G = spec.plant;
    const StateSpace& K = run.design.K;
    const bool discrete = spec.is_discrete(), siso = spec.is_siso();
    const StateSpace L = series(K, G);  // G K (K first)
    const StateSpace S = output_sensitivity(G, K);
    const StateSpace T = parallel(StateSpace::gain(MatrixXd::Identity(G.ny(), G.ny()), G.Ts), negate(S));
    const HinfNormResult s_peak = hinf_norm(S), t_peak = hinf_norm(T);
    // the Q-filter's cut-off: the lowest frequency where |Q| falls to |Q(0)|/sqrt(2)
    double q_cut = std::numeric_limits<double>::quiet_NaN(), q0_abs = std::numeric_limits<double>::quiet_NaN();
    std::complex<double> q0 = 0.0;
    if (run.Q_min) {
        const FrequencyResponse fq(*run.Q_min);
        q0 = fq.at(0.0)(0, 0);
        q0_abs = std::abs(q0);
        const double top = discrete ? kPi / spec.Ts : 1e13;
        const std::vector<double> scan = logspace(-9.0, std::log10(top), 4000);
        const std::vector<double> c = crossings([&](double x) { return std::abs(fq.at(x)(0, 0)); }, scan, q0_abs / std::sqrt(2.0));
        if (!c.empty()) q_cut = c.front();
    }
    const FrequencyGrid grid = frequency_grid(spec, L, S, K, s_peak.ok ? s_peak.peak_frequency : 0.0, q_cut);
    const std::vector<double>& w = grid.w;
    std::vector<double> gh, gl, sh, sl, lh, ll, kh, kl, kih, kil, s_h, s_l, th, tl;
    sig(G, w, gh, gl);
    sig(run.design.Gs, w, sh, sl);
    sig(L, w, lh, ll);
    sig(K, w, kh, kl);
    sig(run.design.K_inf, w, kih, kil);
    sig(S, w, s_h, s_l);
    sig(T, w, th, tl);
    std::ostringstream ls, cs, ss;
    ls << "# w[rad/s] sigma_max(G) sigma_min(G) sigma_max(Gs) sigma_min(Gs) sigma_max(GK) sigma_min(GK)\n";
    cs << "# w[rad/s] sigma_max(K) sigma_min(K) sigma_max(Kinf) sigma_min(Kinf)\n";
    ss << "# w[rad/s] sigma_max(S) sigma_max(T)   S = (I - G K)^-1, T = I - S\n";
    for (std::size_t k = 0; k < w.size(); ++k) {
        ls << w[k] << " " << gh[k] << " " << gl[k] << " " << sh[k] << " " << sl[k] << " " << lh[k] << " " << ll[k] << "\n";
        cs << w[k] << " " << kh[k] << " " << kl[k] << " " << kih[k] << " " << kil[k] << "\n";
        ss << w[k] << " " << s_h[k] << " " << th[k] << "\n";
    }
    report::write_file_atomically(d + "loop_shapes.dat", ls.str());
    report::write_file_atomically(d + "controller.dat", cs.str());
    report::write_file_atomically(d + "sensitivity.dat", ss.str());
    std::vector<double> q_db;
    if (run.Q_min) {
        const FrequencyResponse fq(*run.Q_min);
        std::ostringstream q;
        q << "# w[rad/s] |Q| [dB] phase(Q) [deg]   Eq. (10)\n";
        for (double wk : w) {
            const auto v = fq.at(wk)(0, 0);
            q_db.push_back(db(std::abs(v)));
            q << wk << " " << q_db.back() << " " << std::arg(v) * 180.0 / kPi << "\n";
        }
        report::write_file_atomically(d + "q.dat", q.str());
    }
    // crossovers of the loop (sigma_max of G K through 1) on the report's grid
    const FrequencyResponse fl(L), fsens(S);
    const std::vector<double> wc = crossings([&](double x) { return fl.sigma_max(x); }, w, 1.0);
    // the band where |S| > 1 (disturbances amplified): from its first to its last 0 dB crossing
    const std::vector<double> s_cross = crossings([&](double x) { return fsens.sigma_max(x); }, w, 1.0);

    // The step response: for every design (the loop is stable: run_design checked it, whatever the
    // plant), a continuous one sampled exactly on a window fitted to its settling, a discrete one
    // at its own Ts.
    progress << "dobshape report: step disturbance response\n" << std::flush;
    double t0 = 1.0;
    {
        // start from the slowest of the frequencies where the loop acts
        double wmin = std::numeric_limits<double>::infinity();
        for (double x : wc) wmin = std::min(wmin, x);
        if (!s_cross.empty()) wmin = std::min(wmin, s_cross.front());
        if (!std::isfinite(wmin)) wmin = s_peak.ok && s_peak.peak_frequency > 0.0 ? s_peak.peak_frequency : 1.0;
        t0 = 10.0 / wmin;
    }
    const StepResponse step = step_response(S, t0);
    {
        std::ostringstream st;
        st << "# t[s] y (unit output step disturbance on output 1 at t = 0, all outputs)"
           << (discrete ? " at the design's Ts" : "; the continuous loop, sampled exactly") << "\n";
        for (std::size_t k = 0; k < step.t.size(); ++k) {
            st << step.t[k];
            for (Index i = 0; i < step.y[k].size(); ++i) st << " " << step.y[k](i);
            st << "\n";
        }
        report::write_file_atomically(d + "step_disturbance.dat", st.str());
    }
    const auto [t_scale, t_unit] = time_unit(step.t.back());

    BaselineFiles bfiles;
    // The classical baseline (binomial Q in s) is a continuous-time construction.
    const std::string baseline_md =
        !run.Q_min ? std::string()
        : discrete ? std::string("\n## Classical DOB baseline\n\nNot shown: the binomial Q-filter baseline is a "
                                 "continuous-time construction, and this design is discrete (Ts = ") +
                         sig(spec.Ts, 3) + " s).\n"
                   : classical_baseline_section(G, K, *run.Q_min, w, step.t.back(), d, bfiles);

    // ---- figures -------------------------------------------------------------------------
    struct Fig {
        std::string name, script, caption;
    };
    std::vector<Fig> figs;
    const std::string mimo_note = G.nu() > 1 || G.ny() > 1 ? " (solid: largest, thin: smallest singular value)" : "";
    {
        const auto yr = db_range({std::vector<double>(), [&] {
                                      std::vector<double> v;
                                      for (std::size_t k = 0; k < w.size(); ++k)
                                          v.insert(v.end(), {db(gh[k]), db(sh[k]), db(lh[k])});
                                      return v;
                                  }()},
                                 140.0, {0.0});
        std::ostringstream f;
        f << hz_axis(grid, yr) << "set ylabel 'singular value [dB]'\nset key top right\n"
          << "set title 'Loop shapes: plant G, shaped plant G_s = W_2 G W_1 and loop G K'\n"
          << "plot 0 w l lc rgb '#404040' lw 0.8 notitle, "
          << "d.'loop_shapes.dat' u ($1/(2*pi)):(20*log10($2)) w l ls 2 t 'G', "
          << "'' u ($1/(2*pi)):(20*log10($4)) w l ls 3 t 'G_s = W_2 G W_1', "
          << "'' u ($1/(2*pi)):(20*log10($6)) w l ls 1 t 'G K'";
        if (G.nu() > 1 || G.ny() > 1)
            f << ", '' u ($1/(2*pi)):(20*log10($7)) w l ls 1 lw 1 notitle, '' u ($1/(2*pi)):(20*log10($5)) w l ls 3 lw 1 notitle";
        std::string cap = "Singular values of the plant, the shaped plant and the loop" + mimo_note + "; the loop G K crosses 0 dB";
        if (wc.empty()) cap += " nowhere in the plotted range.";
        else {
            cap += " at ";
            for (std::size_t i = 0; i < wc.size(); ++i) cap += (i ? ", " : "") + sig(hz(wc[i]), 3) + " Hz";
            cap += ".";
        }
        figs.push_back({"loop_shapes", f.str(), cap});
    }
    {
        std::vector<double> v;
        for (std::size_t k = 0; k < w.size(); ++k) v.insert(v.end(), {db(kh[k]), db(kih[k])});
        std::ostringstream f;
        f << hz_axis(grid, db_range({v}, 140.0)) << "set ylabel 'singular value [dB]'\nset key top right\n"
          << "set title 'Controller: K = W_1 K_{∞} W_2 and K_{∞} (Eq. 14)'\n"
          << "plot d.'controller.dat' u ($1/(2*pi)):(20*log10($2)) w l ls 1 t 'K = W_1 K_{∞} W_2 (u = K y)', "
          << "'' u ($1/(2*pi)):(20*log10($4)) w l ls 2 t 'K_{∞}, controller of G_s'";
        figs.push_back({"controller", f.str(),
                        "Singular values of the implemented controller K and of K_∞ designed for the shaped plant; K is "
                        "connected with positive feedback, u = K y."});
    }
    {
        std::vector<double> v;
        for (std::size_t k = 0; k < w.size(); ++k) v.insert(v.end(), {db(s_h[k]), db(th[k])});
        std::ostringstream f;
        f << hz_axis(grid, db_range({v}, 100.0, {0.0, 6.0})) << "set ylabel 'largest singular value [dB]'\nset key bottom right\n"
          << "set title 'Sensitivity S = (I - G K)^{-1} and complementary sensitivity T = I - S'\n";
        if (s_peak.ok && std::isfinite(s_peak.peak_frequency) && s_peak.peak_frequency > 0.0)
            f << "set label 1 " << gnuplot_quote("peak " + sig(db(s_peak.norm), 3) + " dB at " + sig(hz(s_peak.peak_frequency), 3) + " Hz")
              << " at " << hz(s_peak.peak_frequency) << "," << db(s_peak.norm) << " point pt 7 ps 1 offset 1,0.6\n";
        f << "plot 0 w l lc rgb '#404040' lw 0.8 notitle, 6 w l ls 5 t '6 dB', "
          << "d.'sensitivity.dat' u ($1/(2*pi)):(20*log10($2)) w l ls 1 t 'S: output disturbance to output', "
          << "'' u ($1/(2*pi)):(20*log10($3)) w l ls 2 t 'T: sensor noise to output'";
        figs.push_back({"sensitivity", f.str(),
                        "How much of an output disturbance (S) and of sensor noise (T) reaches the output, per frequency; "
                        "below 0 dB it is attenuated, the peak of S (marked) measures robustness."});
    }
    if (run.Q_min) {
        std::ostringstream f;
        f << hz_axis(grid, db_range({q_db}, 100.0, {0.0})) << "set ylabel '|Q| [dB]'\nset key top right\n"
          << "set title 'Q-filter of the DOB, Q = -K G (1 - K G)^{-1} (Eq. 10)'\n";
        if (std::isfinite(q_cut))
            f << "set label 1 " << gnuplot_quote("-3 dB at " + sig(hz(q_cut), 3) + " Hz") << " at " << hz(q_cut) << ","
              << db(q0_abs / std::sqrt(2.0)) << " point pt 7 ps 1 right offset -1,-1.2\n";
        f << "set label 2 " << gnuplot_quote("|Q(0)| = " + sig(db(q0_abs), 3) + " dB") << " at graph 0.03, first "
          << db(q0_abs) + 3.0 << "\n"
          << "plot 0 w l lc rgb '#404040' lw 0.8 notitle, d.'q.dat' u ($1/(2*pi)):2 w l ls 1 t '|Q| (Eq. 10)'";
        figs.push_back({"q", f.str(),
                        "Gain of the Q-filter: the DOB cancels a disturbance where |Q| is near 0 dB and leaves it alone "
                        "where |Q| is small; the -3 dB cut-off is marked."});
    }
    // S(0) = 0 exactly with integral action: the computed value is rounding
    const std::string final_text = run.loop_integrators > 0 ? std::string("0") : sig(step.final_value, 3);
    {
        double ymin = 0.0, ymax = 1.0;
        for (const auto& y : step.y)
            for (Index i = 0; i < y.size(); ++i)
                if (std::isfinite(y(i))) ymin = std::min(ymin, y(i)), ymax = std::max(ymax, y(i));
        const double pad = 0.06 * (ymax - ymin);
        std::ostringstream f;
        f.precision(10);
        f << "set xlabel 'time [" << t_unit << "]'\nset ylabel 'output y'\nset key top right\n"
          << "set xrange [0:" << step.t.back() * t_scale << "]\nset yrange [" << ymin - pad << ":" << ymax + pad << "]\n"
          << "set title 'Unit step output disturbance on output 1 at t = 0: the output y(t)"
          << (discrete ? " (discrete loop at Ts)" : "") << "'\n"
          << "plot 0 w l lc rgb '#404040' lw 0.8 notitle, " << step.final_value << " w l ls 5 t "
          << gnuplot_quote("final value S(0) = " + final_text) << ", d.'step_disturbance.dat' u ($1*" << t_scale
          << "):2 w l ls 1 t 'y_1'";
        for (Index i = 1; i < G.ny(); ++i)
            f << ", '' u ($1*" << t_scale << "):" << i + 2 << " w l ls " << (i % 3) + 2 << " t 'y_{" << i + 1 << "}'";
        figs.push_back({"step_disturbance", f.str(),
                        "The output after a unit step disturbance added at the output at t = 0, with the zero line and "
                        "the final value S(0) (0 with integral action)."});
    }
    if (bfiles.sensitivity) {
        std::ostringstream f;
        f << hz_axis(grid, db_range({[&] {
                                        std::vector<double> v;
                                        for (std::size_t k = 0; k < w.size(); ++k) v.push_back(db(s_h[k]));
                                        return v;
                                    }()},
                                    120.0, {0.0, 6.0}))
          << "set ylabel '|1 - Q| [dB]'\nset key bottom right\n"
          << "set title 'Classical DOB baseline: sensitivity 1 - Q of both DOB loops alone'\n"
          << "plot 0 w l lc rgb '#404040' lw 0.8 notitle, d.'baseline.dat' u ($1/(2*pi)):2 w l ls 1 t '1 - Q, loop-shaping (Eq. 10)', "
          << "'' u ($1/(2*pi)):3 w l ls 2 t '1 - Q_c, classical binomial'";
        figs.push_back({"baseline_sensitivity", f.str(),
                        "The loop-shaping DOB against a classical binomial DOB with the same cut-off: lower is better "
                        "rejection, the peak above 0 dB is the price in robustness."});
    }
    if (bfiles.step) {
        std::ostringstream f;
        f.precision(10);
        f << "set xlabel 'time [" << bfiles.t_unit << "]'\nset ylabel 'output y'\nset key top right\n"
          << "set xrange [0:" << step.t.back() * bfiles.t_scale << "]\nset autoscale y\nset offsets 0,0,graph 0.06,graph 0.06\n"
          << "set title 'Classical DOB baseline: unit step output disturbance, both DOB loops alone'\n"
          << "plot 0 w l lc rgb '#404040' lw 0.8 notitle, d.'baseline_step.dat' u ($1*" << bfiles.t_scale
          << "):2 w l ls 1 t 'loop-shaping DOB', '' u ($1*" << bfiles.t_scale << "):3 w l ls 2 t 'classical DOB'";
        figs.push_back({"baseline_step", f.str(), "The same step disturbance rejected by each DOB loop alone."});
    }

    std::vector<std::string> figures;
    if (have_gnuplot()) {
        progress << "dobshape report: figures (gnuplot)\n" << std::flush;
        for (const Fig& f : figs) {
            const std::string png = d + f.name + ".png", tmp = d + "." + f.name + ".png.tmp", gp = d + "." + f.name + ".gp";
            report::write_file_atomically(gp, figure_style(tmp, d) + f.script + "\n");
            const std::string cmd = "gnuplot " + shell_quote(gp) + " >/dev/null 2>&1";
            const bool ok = std::system(cmd.c_str()) == 0;
            fs::remove(gp, ec);
            if (ok) {
                fs::rename(tmp, png, ec);
                if (!ec) figures.push_back(f.name);
            } else {
                fs::remove(tmp, ec);
                progress << "dobshape report: gnuplot failed on " << f.name << " (figure skipped)\n";
            }
        }
    } else {
        progress << "dobshape report: gnuplot not found, no figures\n";
    }
    const auto figure_md = [&](const std::string& name) {
        for (const Fig& f : figs)
            if (f.name == name)
                return std::find(figures.begin(), figures.end(), name) != figures.end()
                           ? "![" + name + "](" + name + ".png)\n\n*" + f.caption + "*\n\n"
                           : "*Figure " + name + ".png not drawn (gnuplot missing or failed). " + f.caption + "*\n\n";
        return std::string();
    };

    // ---- report.md ---------------------------------------------------------------------------
    const double eps = run.design.margin.eps_max, gmin = run.design.margin.gamma_min;
    const MatrixXcd S0 = fsens.at(0.0);  // s = 0, or z = 1
    const dense::JacobiSVD<MatrixXcd> s0svd(S0);
    const double s0_max = s0svd.singularValues().maxCoeff(), s0_min = s0svd.singularValues().minCoeff();
    const bool integral = run.loop_integrators > 0;
    const std::string name = fs::path(spec_path).filename().string();

    std::ostringstream md;
    md << "# dobshape design report: " << name << "\n\n"
       << "A loop-shaping design (McFarlane-Glover, Eq. (14)) for the " << G.ny() << " x " << G.nu() << " plant of `" << name
       << "` (" << G.nx() << " states" << (discrete ? ", discrete, Ts = " + sig(spec.Ts, 4) + " s" : ", continuous")
       << "). Every number below was checked by an independent route before it was printed "
       << "(result.json, `verification`: " << (run.verification.all_passed() ? "all checks passed" : "a check failed")
       << "). Positive feedback throughout: u = K y.\n\n";

    md << "## Summary\n\n| quantity | value |\n|---|---|\n"
       << "| plant (outputs x inputs, states) | " << G.ny() << " x " << G.nu() << ", " << G.nx() << " |\n"
       << "| gamma_min (Eq. 5) | " << sig(gmin) << " |\n"
       << "| eps_max = 1/gamma_min | " << sig(eps) << " |\n"
       << "| gamma = " << sig(spec.gamma_factor) << " gamma_min | " << sig(run.design.gamma) << " |\n"
       << "| achieved Eq. (4) norm (at most gamma) | " << sig(run.achieved.norm) << " |\n"
       << "| controller order (integrators: poles at s = 0 from the weights) | " << K.nx() << " ("
       << run.controller_integrators << ") |\n";
    if (discrete)
        md << "| discrete design, sample time Ts [s] | " << sig(spec.Ts) << " (formulas of SLICOT " << run.design.discrete->formula
           << "; frequencies up to Nyquist, pi/Ts = " << sig(kPi / spec.Ts) << " rad/s = " << sig(hz(kPi / spec.Ts))
           << " Hz) |\n"
           << "| closed-loop spectral radius (largest pole magnitude, z-plane) | " << sig(run.closed_loop_abscissa) << " |\n";
    else
        md << "| closed-loop largest pole real part [rad/s] | " << sig(run.closed_loop_abscissa) << " |\n";
    md << "| steady-state output after a unit output step disturbance, sigma_max(S(0)) | " << sig(s0_max)
       << (integral ? " (0 exactly: integral action, K G has a pole at s = 0)" : "") << " |\n";
    if (s_peak.ok)
        md << "| peak of the sensitivity, sigma_max(S) [dB] | " << sig(db(s_peak.norm)) << " at "
           << sig(hz(s_peak.peak_frequency)) << " Hz |\n";
    if (t_peak.ok) md << "| peak of T = I - S [dB] | " << sig(db(t_peak.norm)) << " |\n";
    if (!wc.empty()) {
        md << "| loop G K crosses 0 dB (sigma_max) [Hz] | ";
        for (std::size_t i = 0; i < wc.size(); ++i) md << (i ? ", " : "") << sig(hz(wc[i]));
        md << " |\n";
    }
    if (run.Q_min) {
        const nlohmann::json& rd = result["q_relative_degree"];
        md << "| Q order (minimal) / relative degree | " << result["q_order"].get<long>() << " / "
           << (rd.is_number() ? std::to_string(rd.get<long>()) : std::string("not determined (zeros not reliable)"))
           << " |\n"
           << "| Q DC gain [dB] | " << sig(result["q_dc_gain_db"].is_number() ? result["q_dc_gain_db"].get<double>() : db(q0_abs))
           << (integral ? " (Q(0) = 1 exactly: integral action; checked to rounding, q_dc_gain_one)" : "") << " |\n";
        if (std::isfinite(q_cut)) md << "| Q cut-off (-3 dB from abs(Q(0))) [Hz] | " << sig(hz(q_cut)) << " |\n";
    }
    md << "| step disturbance: peak abs(y), time of the peak [s] | " << sig(step.peak) << ", " << sig(step.peak_t) << " |\n";
    if (step.settled) md << "| step disturbance: settles within 2 % after [s] | " << sig(step.settle_t) << " |\n";
    if (spec.sample_rate_hz) md << "| sample rate [Hz] / Nyquist [Hz] | " << sig(*spec.sample_rate_hz) << " / " << sig(*spec.sample_rate_hz / 2.0) << " |\n";

    // ---- what it means (each sentence chosen by a rule on the computed numbers) ------------
    md << "\n## What the design means\n\n";
    if (eps > 0.25)
        md << "- **Robustness of the loop shape.** eps_max = " << sig(eps, 3)
           << " > 0.25 (gamma_min = " << sig(gmin, 3) << " < 4): the weights ask for a loop shape that can be made robust "
           << "without changing it much, the usual condition for a good loop-shaping design.\n";
    else
        md << "- **Robustness of the loop shape.** eps_max = " << sig(eps, 3) << " <= 0.25 (gamma_min = " << sig(gmin, 3)
           << " >= 4): the weights ask for more than can be made robust; K_inf will change the loop shape noticeably. "
           << "Less gain or a lower crossover in W1/W2 raises eps_max.\n";
    md << "- **Stability margin.** The loop stays stable for every perturbation of the shaped plant's normalized coprime "
       << "factors smaller than 1/" << sig(run.achieved.norm, 3) << " = " << sig(1.0 / run.achieved.norm, 3)
       << " (Eq. (4) norm achieved; Proposition 1).\n";
    if (siso) {
        const double s0r = S0(0, 0).real();  // S(0) of a real SISO loop is real
        const double removed = 1.0 - s0_max;
        if (integral)
            md << "- **Constant disturbances.** Q(0) = 1 and S(0) = 0: the loop has integral action (a pole of K G at s = 0), "
                  "so a constant output disturbance is removed completely.\n";
        else if (run.Q_min && q0.real() > 0.0 && std::abs(q0.imag()) <= 1e-9 * q0_abs && q0.real() < 1.0)
            // near 1, two digits would round to "1.0" and "100 %": then the part that remains is stated
            md << "- **Constant disturbances.** |Q(0)| = " << sig(q0_abs, q0.real() > 0.99 ? 4 : 2) << ": the DOB removes "
               << (q0.real() > 0.99 ? "all but " + percent(1.0 - q0.real()) : percent(q0.real()))
               << " of a constant disturbance (S(0) = 1 - Q(0) = " << sig(s0_max, 2) << " remains); integral action in W1 "
               << "(W1 = k (s + a)/s) gives Q(0) = 1.\n";
        else if (removed > 0.0 && s0r < 0.0)
            md << "- **Constant disturbances.** S(0) = 1 - Q(0) = " << sig(s0r, 2) << ": a constant output disturbance is "
               << "over-compensated (Q(0) > 1); " << percent(s0_max) << " of it remains, with the opposite sign; integral "
               << "action in W1 (W1 = k (s + a)/s) gives Q(0) = 1 and removes all of it.\n";
        else if (removed > 0.0)
            md << "- **Constant disturbances.** S(0) = " << sig(s0r, 2) << ": " << percent(removed)
               << " of a constant output disturbance is removed; integral action in W1 (W1 = k (s + a)/s) removes all of it.\n";
        else
            md << "- **Constant disturbances.** abs(S(0)) = " << sig(s0_max, 2)
               << " >= 1: a constant output disturbance is not reduced; integral action in W1 (W1 = k (s + a)/s) would remove it.\n";
    } else {
        if (integral)
            md << "- **Constant disturbances.** S(0) = 0 (its singular values are at most " << sci(s0_max)
               << ", rounding): the loop has integral action, and a constant output disturbance is removed completely in "
                  "every direction.\n";
        else
            md << "- **Constant disturbances.** sigma(S(0)) between " << sig(s0_min, 2) << " and " << sig(s0_max, 2)
               << ": a constant output disturbance is reduced to between " << percent(s0_min) << " and " << percent(s0_max)
               << " of its size, depending on its direction.\n";
    }
    if (s_peak.ok) {
        const double ms = s_peak.norm;
        md << "- **Sensitivity peak.** max sigma(S) = " << sig(db(ms), 3) << " dB at " << sig(hz(s_peak.peak_frequency), 3) << " Hz, "
           << (db(ms) <= 6.0 ? "within" : "above") << " the common 6 dB limit";
        if (siso && ms > 1.0)
            md << "; it guarantees a gain margin of at least " << sig(ms / (ms - 1.0), 3) << " (" << sig(db(ms / (ms - 1.0)), 3)
               << " dB) and a phase margin of at least " << sig(2.0 * std::asin(1.0 / (2.0 * ms)) * 180.0 / kPi, 3) << " degrees";
        md << ".";
        if (s_cross.size() >= 1)
            md << " Output disturbances " << (s_cross.size() >= 2 ? "between " + sig(hz(s_cross.front()), 3) + " and " +
                                                                       sig(hz(s_cross.back()), 3) + " Hz"
                                                                 : "above " + sig(hz(s_cross.front()), 3) + " Hz")
               << " are amplified (|S| > 0 dB); below " << sig(hz(s_cross.front()), 3) << " Hz they are attenuated.";
        md << "\n";
    }
    if (run.Q_min && std::isfinite(q_cut)) {
        const nlohmann::json& rd = result["q_relative_degree"];
        md << "- **Where the DOB acts.** Below about " << sig(hz(q_cut), 3) << " Hz (the -3 dB point of Q); above it Q rolls off";
        if (rd.is_number() && !discrete)
            md << " at " << 20 * rd.get<long>() << " dB/decade asymptotically (relative degree " << rd.get<long>() << ")";
        else if (rd.is_number())
            md << " (relative degree " << rd.get<long>() << " in z: its response starts " << rd.get<long>() << " sample(s) late)";
        md << ", and since T = 1 - S = Q, sensor noise above the cut-off is attenuated by the same amount.\n";
    }
    if (spec.sample_rate_hz && !discrete) {
        const double fn = *spec.sample_rate_hz / 2.0;
        double fast = 0.0;
        for (double x : wc) fast = std::max(fast, hz(x));
        if (std::isfinite(q_cut)) fast = std::max(fast, hz(q_cut));
        if (fast > 0.0)
            md << "- **Sampling.** The loop acts up to " << sig(fast, 3) << " Hz, " << percent(fast / fn) << " of the Nyquist "
               << "frequency " << sig(fn, 3) << " Hz: "
               << (fast <= 0.1 * fn ? "below a tenth of it, so a Tustin implementation at this rate stays close to the "
                                      "continuous design (`export` checks it within 5 % up to 0.1 Nyquist)."
                                    : "above a tenth of it, so a Tustin implementation at this rate will differ visibly "
                                      "from the continuous design; a higher rate or a discrete design (\"Ts\" in the spec) "
                                      "avoids that.")
               << "\n";
    }

    md << "\n## Loop shapes\n\n" << figure_md("loop_shapes") << "## Controller\n\n" << figure_md("controller")
       << "## Sensitivity\n\n" << figure_md("sensitivity");
    if (run.Q_min) md << "## Q-filter\n\n" << figure_md("q");

    md << "## Step disturbance\n\n"
       << "A unit step disturbance is added to output 1 at t = 0" << (discrete ? "; the discrete loop at its own Ts." : "; the continuous loop, sampled exactly at " + std::to_string(step.t.size()) + " points.")
       << " Output 1 peaks at " << sig(step.peak, 3) << " (t = " << sig(step.peak_t, 3) << " s) and tends to "
       << final_text << " = S(0)" << (run.loop_integrators > 0 ? " (integral action)" : "");
    if (step.settled) md << ", within 2 % of it after " << sig(step.settle_t, 3) << " s";
    else md << "; it has not settled within 2 % in the " << sig(step.t.back(), 3) << " s shown";
    md << ".";
    if (spectral_abscissa(G.A) >= 0.0 && !discrete)
        md << " The plant is open-loop unstable (largest pole real part " << sig(spectral_abscissa(G.A), 3)
           << " rad/s); the loop with K is stable, so the response is bounded.";
    md << "\n\n" << figure_md("step_disturbance");

    md << "## Wiring the exported Q and K\n\n"
       << "`dobshape export` writes K (and, for a SISO plant, Q) as discrete filters. K is a positive-feedback controller: "
       << "**u = K y**, y the measured output (" << G.ny() << "), u the plant input (" << G.nu() << "); a tool that assumes "
       << "u = -K y needs -K. Alone, K is the whole loop and S = (I - G K)^-1 = I - Q (Eq. 10). "
       << "With an outer feedback controller K_x of your own (u_x = K_x (y - r)), Fig. 3 of the paper admits two readings:\n\n"
       << "- **(a) inner loop:** u = u_x + K y. K is simply added beside K_x; Q is then only an analysis quantity.\n"
       << "- **(b) classical DOB (Fig. 1(b)):** u = (1 - Q)^-1 (u_x - Q G^-1 y), the structure in which Q is the DOB's "
       << "filter. With Eq. (10) it is u = u_x + K (y - G_n u_x): run a nominal plant model G_n on u_x and feed K the "
       << "difference between the measured and the modelled output; no inverse of G is formed.\n\n"
       << "Both give the loop above when K_x = 0; with K_x they differ (S_a = (I - G K_x - G K)^-1, S_b = (I - G K)^-1 "
       << "(I - G K_x)^-1). The paper's Fig. 7 and Fig. 9 numbers in this project use reading (b).\n";

    if (run.Q_min) {
        md << baseline_md << "\n";
        if (bfiles.sensitivity) md << figure_md("baseline_sensitivity");
        if (bfiles.step) md << figure_md("baseline_step");
    }
    md << "## Numerical checks\n\n";
    if (run.design.discrete)
        md << "DARE residuals (discrete Eq. 6 and the third, indefinite DARE): P " << sci(run.design.discrete->ncf.dare_x.rel_residual)
           << ", Q " << sci(run.design.discrete->ncf.dare_z.rel_residual) << ", X " << sci(run.design.discrete->x_rel_residual)
           << ". ";
    else
        md << "CARE residuals (Eq. 6): X " << sci(run.design.margin.care_x.rel_residual) << ", Z "
           << sci(run.design.margin.care_z.rel_residual) << ". ";
    md << run.verification.checks.size() << " independent checks, "
       << (run.verification.all_passed() ? "all passed" : "not all passed") << " (result.json, `verification`).\n\n";
    md << "Data: result.json, loop_shapes.dat, controller.dat, sensitivity.dat" << (run.Q_min ? ", q.dat" : "")
       << ", step_disturbance.dat" << (bfiles.sensitivity ? ", baseline.dat" : "") << (bfiles.step ? ", baseline_step.dat" : "")
       << " (frequencies in rad/s, magnitudes as plain ratios unless marked dB).\n";
    report::write_file_atomically(d + "report.md", md.str());
    staging.commit();
    progress << "dobshape report: wrote " << (out / "report.md").string() << "\n";
}

}  // namespace dobshape::io
