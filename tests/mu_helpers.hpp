#pragma once
/// \file mu_helpers.hpp
/// \brief Shared by the μ tests (test_mu, test_mu_external, test_mu_lower): seeded random
///        matrices, block structures written as codes, and the rank-one closed form written
///        independently of the library.
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "robust/mu.hpp"

namespace dobshape::test {

/// An n x n matrix of independent standard complex normal entries.
inline MatrixXcd random_complex(Index n, std::mt19937& rng) {
    std::normal_distribution<double> N(0.0, 1.0);
    MatrixXcd M(n, n);
    for (Index i = 0; i < n; ++i)
        for (Index j = 0; j < n; ++j) M(i, j) = std::complex<double>(N(rng), N(rng));
    return M;
}

/// "rrc": real, real, complex scalars of size 1.
inline BlockStructure scalars(const std::string& code) {
    BlockStructure s;
    for (char c : code) s.blocks.push_back({c == 'r' ? BlockType::RealScalar : BlockType::ComplexScalar, 1});
    return s;
}

/// μ of the rank-one M = a bᴴ for structure s (scalar and full blocks): the closed form of
/// Young 1994 and Chen, Fan, Nett 1994, written here independently of the library.
inline double rank_one_mu(const VectorXcd& a, const VectorXcd& b, const BlockStructure& s) {
    // the closed form (Young 1994; Chen, Fan, Nett 1994), written here independently of the
    // library: μ = min_x Σ_real |Re c + x Im c| + sqrt(1 + x²) Σ_complex |c|, c_i = b_iᴴ a_i
    std::vector<std::complex<double>> c;
    Index o = 0;
    for (const Block& bl : s.blocks) {
        c.push_back(bl.type == BlockType::ComplexFull ? std::complex<double>(b.segment(o, bl.size).norm() * a.segment(o, bl.size).norm(), 0.0)
                                                      : b.segment(o, bl.size).dot(a.segment(o, bl.size)));
        o += bl.size;
    }
    auto phi = [&](double x) {
        double v = 0.0;
        for (std::size_t i = 0; i < c.size(); ++i)
            v += s.blocks[i].type == BlockType::RealScalar ? std::abs(c[i].real() + x * c[i].imag())
                                                           : std::sqrt(1.0 + x * x) * std::abs(c[i]);
        return v;
    };
    // convex: fine scan of x = tan u, then the breakpoints and ternary refinement
    double best = phi(0.0), xb = 0.0;
    for (int i = 1; i < 200000; ++i) {
        const double x = std::tan(-std::numbers::pi / 2 + std::numbers::pi * i / 200000);
        if (phi(x) < best) { best = phi(x); xb = x; }
    }
    for (std::size_t i = 0; i < c.size(); ++i)
        if (s.blocks[i].type == BlockType::RealScalar && c[i].imag() != 0.0) best = std::min(best, phi(-c[i].real() / c[i].imag()));
    double lo = xb - 1e-3 * (1 + std::abs(xb)), hi = xb + 1e-3 * (1 + std::abs(xb));
    for (int it = 0; it < 200; ++it) {
        const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
        (phi(m1) < phi(m2) ? hi : lo) = (phi(m1) < phi(m2) ? m2 : m1);
    }
    return std::min(best, phi(0.5 * (lo + hi)));
}

/// The `cap` smallest values offered, with their points, in increasing order: the start points
/// of pattern_search_min() after a grid or a random sampling of a brute force.
class BestPoints {
public:
    using Entry = std::pair<double, std::vector<double>>;
    explicit BestPoints(std::size_t cap = 8) : cap_(cap) {}
    void offer(double k, const std::vector<double>& x) {
        if (points_.size() < cap_ || k < points_.back().first) {
            points_.push_back({k, x});
            std::sort(points_.begin(), points_.end(), [](const Entry& a, const Entry& b) { return a.first < b.first; });
            if (points_.size() > cap_) points_.pop_back();
        }
    }
    std::vector<Entry>& points() { return points_; }

private:
    std::size_t cap_;
    std::vector<Entry> points_;
};

/// The smallest value of k_of reached from each start point by a pattern search over every move
/// of −h, 0 or +h per coordinate (3^d − 1 moves: a minimum of a max of moduli sits on a ridge,
/// which axis moves alone do not follow), h halved from 0.05 scale(k) while h > 1e-14 scale(k),
/// k the point's current value. 1e300 when there is no start point.
template <class F, class S>
double pattern_search_min(const F& k_of, BestPoints& start, const S& scale) {
    double kbest = 1e300;
    std::vector<double> x;
    for (auto& [kb, best] : start.points()) {
        for (double h = 0.05 * scale(kb); h > 1e-14 * scale(kb); h *= 0.5)
            for (bool moved = true; moved;) {
                moved = false;
                const std::size_t d = best.size();
                int total = 1;
                for (std::size_t i = 0; i < d; ++i) total *= 3;
                for (int m = 0; m < total; ++m) {
                    if (m == (total - 1) / 2) continue;  // the zero move (every digit 1)
                    x = best;
                    int r = m;
                    for (std::size_t i = 0; i < d; ++i) {
                        x[i] += h * (r % 3 - 1);
                        r /= 3;
                    }
                    const double k = k_of(x);
                    if (k < kb) {
                        kb = k;
                        best = x;
                        moved = true;
                    }
                }
            }
        kbest = std::min(kbest, kb);
    }
    return kbest;
}

}  // namespace dobshape::test
