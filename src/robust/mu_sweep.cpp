// mu.hpp: all bounds at one frequency, and the sweep over a frequency grid (warm starts,
// gap-based stopping, golden-section refinement of the peaks).
#include "robust/mu.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "analysis/freqresp.hpp"
#include "robust/mu_detail.hpp"

namespace dobshape {

using namespace mu_detail;

// ---------------------------------------------------------------------------------------
// Bounds at one frequency and the frequency sweep
// ---------------------------------------------------------------------------------------
namespace {

/// lower ≤ upper or refuse: both bounds are certified (a destabilizing Δ, a verified (D, G)),
/// so a lower bound above an upper bound is a bug, never rounding. Allowed: 1e-8 relative
/// (eigenvalue computations of the size of M, ~1e3 eps each) plus 10 σ_min(I − MΔ) of the
/// lower certificate (its residual: Δ is destabilizing to that relative accuracy, ≤ ~4e-9 on
/// the Fig. 9 polynomial path).
void check_bracket(const MuBounds& b, double w) {
    const double tol = 1e-8 + 10.0 * b.lower.sigma_min;
    auto bad = [&](const MuUpperBound& u, const char* name) {
        if (b.lower.bound > u.bound * (1.0 + tol))
            throw NumericalFailure(std::string("mu bounds: lower bound ") + std::to_string(b.lower.bound) + " above the " +
                                   name + " upper bound " + std::to_string(u.bound) +
                                   (w >= 0.0 ? " at w = " + std::to_string(w) : std::string()) + "; refused");
    };
    bad(b.upper, "mixed");
    bad(b.upper_complex, "complex");
}

}  // namespace

MuBounds mu_bounds(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o) {
    MuBounds b;
    b.lower = mu_lower(M, s, o);
    check_matrix(M, s, "mu_bounds");
    if (!s.has_real()) {
        // all complex: the mixed bound is the complex D bound; solve it once, stopped at the
        // gap to the lower bound
        b.upper = upper_impl(M, s, false, o, nullptr, b.lower.bound);
        b.upper_complex = b.upper;
        check_bracket(b, -1.0);
        return b;
    }
    // the complex D bound stops at the gap as well (μ_C ≥ μ ≥ lower, so reaching the lower
    // bound means the mixed one has nothing left to gain), then warm-starts the mixed bound
    b.upper_complex = upper_impl(M, s.complexified(), false, o, nullptr, b.lower.bound);
    b.upper_complex.G = MatrixXcd::Zero(s.dim(), s.dim());
    b.upper = mu_upper_mixed(M, s, o, &b.upper_complex, b.lower.bound);
    check_bracket(b, -1.0);
    return b;
}

MuSweep mu_sweep(const StateSpace& M, const BlockStructure& s, const std::vector<double>& w, const MuOptions& o) {
    if (w.empty()) throw InvalidArgument("mu_sweep: empty frequency grid");
    if (M.nu() != s.dim() || M.ny() != s.dim()) throw InvalidArgument("mu_sweep: M must be square of the structure's size");
    s.validate();
    const FrequencyResponse fr(M);
    MuSweep r;
    r.w = w;
    r.bounds.resize(w.size());
    std::vector<MatrixXcd> Mw(w.size());
    // pass 1: lower bounds, each power iteration warm-started from the previous frequency
    double floor = 0.0;
    for (std::size_t k = 0; k < w.size(); ++k) {
        Mw[k] = fr.at(w[k]);
        r.bounds[k].lower = mu_lower(Mw[k], s, o, k > 0 ? &r.bounds[k - 1].lower : nullptr);
        floor = std::max(floor, r.bounds[k].lower.bound);
    }
    const double peak_lower = floor;
    floor *= o.upper_floor_rel;
    // pass 2: upper bounds, warm-started from the previous frequency's certificates
    // the complex D bound stops at the gap to a lower bound of the complexified problem
    // (power iteration, certified by rotating Δ), warm-started along the sweep as well
    const BlockStructure sc = s.complexified();
    MuLowerBound lc_prev;
    auto upper_at = [&](const MatrixXcd& Mk, double wk, MuBounds& b, const MuBounds* prev) {
        // stop once upper − lower ≤ gap_tol · (the sweep's peak lower bound): relative gap
        // gap_tol at the peak, the same absolute accuracy elsewhere
        const double target = std::max((b.lower.bound + o.gap_tol * peak_lower) / (1.0 + o.gap_tol), floor);
        const MuLowerBound lc = mu_lower(Mk, sc, o, lc_prev.power_b.size() ? &lc_prev : nullptr);
        lc_prev = lc;
        b.upper_complex = upper_impl(Mk, sc, false, o, prev ? &prev->upper_complex : nullptr, std::max(lc.bound, floor));
        b.upper_complex.G = MatrixXcd::Zero(s.dim(), s.dim());
        const MuUpperBound* warm = &b.upper_complex;
        if (prev) {
            // the better of the previous frequency's mixed certificate and this complex one
            try {
                const double a = mu_upper_from_certificate(Mk, s, prev->upper.D, prev->upper.G);
                if (a < b.upper_complex.bound) warm = &prev->upper;
            } catch (const InvalidArgument&) {
                // D numerically singular in double precision: start from the complex bound instead
            }
        }
        b.upper = mu_upper_mixed(Mk, s, o, warm, target);
        if (warm != &b.upper_complex && b.upper.bound > (1.0 + 1e-2) * target) {
            // a warm start can sit in a nearly singular D (the minimizer drifts between
            // frequencies); retry from this frequency's complex D and keep the better certificate
            MuUpperBound alt = mu_upper_mixed(Mk, s, o, &b.upper_complex, target);
            if (alt.bound < b.upper.bound) b.upper = std::move(alt);
        }
        check_bracket(b, wk);
    };
    for (std::size_t k = 0; k < w.size(); ++k) upper_at(Mw[k], w[k], r.bounds[k], k > 0 ? &r.bounds[k - 1] : nullptr);
    // Golden-section refinement between the neighbours of a grid point. The upper bound is
    // refined at the grid's local maxima (below), not only at the largest: with real
    // parameters μ(M(jω)) can have several spikes narrower than the grid spacing (a perturbed
    // lightly damped mode crossing the axis), and a grid value tells nothing of the height
    // of the spike next to it. On the reconstructed Fig. 9 design the grid point beside the
    // highest spike (0.9404, half-width ~0.1 rad/s) reads 0.061 and the largest grid value
    // (0.065) sits beside a lower spike (0.630): refining only the largest grid value
    // returned 0.630, below 1/k_max = 0.9403 of the brute-force margin. The lower bound is
    // refined at its largest grid value (it is certified wherever it is evaluated, and every
    // refined point carries a lower bound as well).
    const std::size_t n_grid = r.w.size();
    auto refine_at = [&](std::size_t ib, bool upper) {
        const double a0 = std::log(r.w[ib > 0 ? ib - 1 : ib]), b0 = std::log(r.w[std::min(ib + 1, n_grid - 1)]);
        if (!(b0 > a0) || r.w[ib] == 0.0) return;
        const MuBounds neighbour = r.bounds[ib];
        auto val = [&](double lw, MuBounds& out) {
            const MatrixXcd Mk = fr.at(std::exp(lw));
            out.lower = mu_lower(Mk, s, o, &neighbour.lower);
            upper_at(Mk, std::exp(lw), out, &neighbour);
            return upper ? out.upper.bound : out.lower.bound;
        };
        const double g = (std::sqrt(5.0) - 1.0) / 2.0;
        double a = a0, b = b0;
        MuBounds bc, bd, bestb = r.bounds[ib];
        double bestv = upper ? bestb.upper.bound : bestb.lower.bound, bestw = r.w[ib];
        double c = b - g * (b - a), d = a + g * (b - a);
        double fc = val(c, bc), fd = val(d, bd);
        for (int it = 0; it < 30; ++it) {
            if (fc > bestv) { bestv = fc; bestb = bc; bestw = std::exp(c); }
            if (fd > bestv) { bestv = fd; bestb = bd; bestw = std::exp(d); }
            if (fc > fd) {
                b = d; d = c; fd = fc; bd = bc;
                c = b - g * (b - a); fc = val(c, bc);
            } else {
                a = c; c = d; fc = fd; bc = bd;
                d = a + g * (b - a); fd = val(d, bd);
            }
        }
        if (bestw != r.w[ib]) {
            r.w.push_back(bestw);
            r.bounds.push_back(bestb);
        }
    };
    // grid local maxima of the upper bound (≥ both neighbours; the ends count against their
    // one neighbour), and the largest grid value always. Not refined: points below the floor
    // (upper_floor_rel: not minimized, their local maxima are the stopping rule's) and maxima
    // that rise above the lower neighbour by no more than the stopping gap gap_tol·(peak lower)
    // (the accuracy the bounds were computed to: noise of the stopping rule on a flat stretch;
    // a spike beside a grid point lifts it far more, 0.061 against 0.049 and 0.058 above)
    const double noise = o.gap_tol * peak_lower;
    std::size_t i_max = 0;
    for (std::size_t i = 1; i < n_grid; ++i)
        if (r.bounds[i].upper.bound > r.bounds[i_max].upper.bound) i_max = i;
    for (std::size_t i = 0; i < n_grid; ++i) {
        const double v = r.bounds[i].upper.bound;
        const double vl = i > 0 ? r.bounds[i - 1].upper.bound : -1.0;
        const double vr = i + 1 < n_grid ? r.bounds[i + 1].upper.bound : -1.0;
        const bool local = v >= vl && v >= vr && v - std::min(vl, vr) > noise;
        if (n_grid > 1 && (i == i_max || (v > floor && local))) refine_at(i, true);
    }
    {
        std::size_t ib = 0;
        for (std::size_t i = 1; i < n_grid; ++i)
            if (r.bounds[i].lower.bound > r.bounds[ib].lower.bound) ib = i;
        refine_at(ib, false);
    }
    std::vector<std::size_t> idx(r.w.size());
    std::iota(idx.begin(), idx.end(), std::size_t{0});
    std::sort(idx.begin(), idx.end(), [&](std::size_t x, std::size_t y) { return r.w[x] < r.w[y]; });
    std::vector<double> ws;
    std::vector<MuBounds> bs;
    for (std::size_t i : idx) {
        ws.push_back(r.w[i]);
        bs.push_back(r.bounds[i]);
    }
    r.w = std::move(ws);
    r.bounds = std::move(bs);
    for (std::size_t i = 0; i < r.w.size(); ++i) {
        if (r.bounds[i].upper.bound > r.peak_upper) { r.peak_upper = r.bounds[i].upper.bound; r.w_peak_upper = r.w[i]; }
        if (r.bounds[i].lower.bound > r.peak_lower) { r.peak_lower = r.bounds[i].lower.bound; r.w_peak_lower = r.w[i]; }
        r.peak_upper_complex = std::max(r.peak_upper_complex, r.bounds[i].upper_complex.bound);
    }
    return r;
}

}  // namespace dobshape
