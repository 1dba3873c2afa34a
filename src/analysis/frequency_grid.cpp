#include "analysis/frequency_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "analysis/freqresp.hpp"
#include "linalg/dense.hpp"
#include "lti/interconnect.hpp"

namespace dobshape {

namespace {

/// Shape of the sinh spacing (see the file comment of frequency_grid.hpp).
constexpr double kSinhShape = 5.0;

/// s-plane image of a root of a continuous (Ts = 0) or discrete model.
std::complex<double> to_s_plane(std::complex<double> r, double Ts) {
    if (Ts == 0.0) return r;
    if (std::abs(r) == 0.0) return {-std::numeric_limits<double>::infinity(), 0.0};
    return std::log(r) / Ts;
}

void add_root(std::vector<LightlyDampedRoot>& out, std::complex<double> r, double Ts, double threshold, bool is_zero) {
    const std::complex<double> s = to_s_plane(r, Ts);
    const double mag = std::abs(s);
    if (!std::isfinite(mag) || !(s.imag() > 0.0)) return;
    if (!(-s.real() / mag < threshold)) return;
    out.push_back({s, is_zero});
}

void check_options(const FrequencyGridOptions& o, const char* who) {
    if (!(o.damping_threshold > 0.0 && o.damping_threshold <= 1.0))
        throw InvalidArgument(std::string(who) + ": damping_threshold must be in (0, 1]");
    if (!(o.half_widths > 0.0 && std::isfinite(o.half_widths)))
        throw InvalidArgument(std::string(who) + ": half_widths must be positive and finite");
}

void refine(std::vector<double>& w, const StateSpace& sys, double wlo, double whi, const FrequencyGridOptions& o) {
    if (o.points_per_mode == 0) return;
    const double amp = o.half_widths / std::sinh(kSinhShape);
    const double w_nyq = sys.Ts > 0.0 ? std::numbers::pi / sys.Ts : std::numeric_limits<double>::infinity();
    for (const LightlyDampedRoot& r : lightly_damped_roots(sys, o.damping_threshold, o.include_zeros)) {
        const double c = r.s.imag();
        // a root exactly on the axis has no width: use a relative width of 1e-9 instead
        const double h = std::max(std::abs(r.s.real()), 1e-9 * c);
        const std::size_t n = o.points_per_mode;
        for (std::size_t k = 0; k < n; ++k) {
            const double u = n > 1 ? -1.0 + 2.0 * static_cast<double>(k) / static_cast<double>(n - 1) : 0.0;
            const double wk = c + h * amp * std::sinh(kSinhShape * u);
            if (wk >= wlo && wk <= whi && wk < w_nyq) w.push_back(wk);
        }
    }
}

void sort_unique(std::vector<double>& w) {
    std::sort(w.begin(), w.end());
    w.erase(std::unique(w.begin(), w.end()), w.end());
}

}  // namespace

std::vector<LightlyDampedRoot> lightly_damped_roots(const StateSpace& sys, double damping_threshold, bool include_zeros) {
    if (!(damping_threshold > 0.0 && damping_threshold <= 1.0))
        throw InvalidArgument("lightly_damped_roots: damping_threshold must be in (0, 1]");
    std::vector<LightlyDampedRoot> out;
    if (sys.nx() == 0) return out;
    const StateSpace b = balance(sys);
    const VectorXcd p = b.poles();
    for (Index i = 0; i < p.size(); ++i) add_root(out, p(i), sys.Ts, damping_threshold, false);
    if (include_zeros && b.nu() == b.ny() && b.nu() > 0) {
        // Rosenbrock pencil [A B; C D] - s [I 0; 0 0]: its finite generalized eigenvalues are the
        // transmission zeros (of a minimal realization; uncontrollable or unobservable modes of a
        // non-minimal one appear as well, which only adds grid points).
        const Index n = b.nx(), m = b.nu();
        MatrixXd P(n + m, n + m), E = MatrixXd::Zero(n + m, n + m);
        P << b.A, b.B, b.C, b.D;
        E.topLeftCorner(n, n).setIdentity();
        dense::GeneralizedEigenSolver<MatrixXd> ges(P, E, false);
        if (ges.info() == Eigen::Success) {
            const auto& al = ges.alphas();
            const auto& be = ges.betas();
            const double scale = std::max(1.0, P.cwiseAbs().maxCoeff());
            for (Index i = 0; i < al.size(); ++i) {
                // beta ~ 0 relative to alpha: an infinite eigenvalue (no finite zero)
                if (!(std::abs(be(i)) > 1e-13 * std::max(std::abs(al(i)), scale * 1e-300))) continue;
                add_root(out, al(i) / be(i), sys.Ts, damping_threshold, true);
            }
        }
    }
    return out;
}

std::vector<double> frequency_grid(const StateSpace& sys, double lo_exp, double hi_exp, std::size_t n_base,
                                   const FrequencyGridOptions& o) {
    return frequency_grid(std::vector<const StateSpace*>{&sys}, lo_exp, hi_exp, n_base, o);
}

std::vector<double> frequency_grid(const std::vector<const StateSpace*>& systems, double lo_exp, double hi_exp,
                                   std::size_t n_base, const FrequencyGridOptions& o) {
    if (systems.empty()) throw InvalidArgument("frequency_grid: no system given");
    if (!(lo_exp < hi_exp)) throw InvalidArgument("frequency_grid: need lo_exp < hi_exp");
    check_options(o, "frequency_grid");
    std::vector<double> w = logspace(lo_exp, hi_exp, n_base);
    const double wlo = w.front(), whi = w.back();
    for (const StateSpace* s : systems) {
        if (!s) throw InvalidArgument("frequency_grid: null system");
        refine(w, *s, wlo, whi, o);
    }
    sort_unique(w);
    return w;
}

std::vector<double> to_hz(const std::vector<double>& w_rad_s) {
    std::vector<double> f(w_rad_s.size());
    for (std::size_t i = 0; i < f.size(); ++i) f[i] = w_rad_s[i] / (2.0 * std::numbers::pi);
    return f;
}

}  // namespace dobshape
