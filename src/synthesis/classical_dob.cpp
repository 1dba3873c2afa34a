#include "synthesis/classical_dob.hpp"

#include <cmath>
#include <numbers>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "lti/interconnect.hpp"

namespace dobshape {

namespace {

void check_nr(int n, int r, const char* who) {
    if (!(n >= 1 && n <= 20 && r >= 1 && r <= n))
        throw InvalidArgument(std::string(who) + ": need 1 <= r <= n <= 20 (got n = " + std::to_string(n) +
                              ", r = " + std::to_string(r) + ")");
}

double binom(int n, int k) {
    double c = 1.0;
    for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;  // exact in double for n <= 20
    return c;
}

/// |Q_{n,r}(j x)| for τ = 1.
double q_mag(int n, int r, double x) {
    std::complex<double> num = 0.0, s(0.0, x), p = 1.0;
    for (int k = 0; k <= n - r; ++k) {
        num += binom(n, k) * p;
        p *= s;
    }
    return std::abs(num) / std::pow(std::abs(1.0 + s), n);
}

}  // namespace

TransferFunction binomial_q(int n, int r, double tau) {
    check_nr(n, r, "binomial_q");
    if (!(std::isfinite(tau) && tau > 0.0)) throw InvalidArgument("binomial_q: tau must be finite and > 0");
    // numerator Σ_{k=0}^{n−r} C(n,k) τ^k s^k, highest power first
    Poly num(static_cast<std::size_t>(n - r + 1));
    for (int k = 0; k <= n - r; ++k) num[static_cast<std::size_t>(n - r - k)] = binom(n, k) * std::pow(tau, k);
    // denominator (τs + 1)^n = Σ_{k=0}^{n} C(n,k) τ^k s^k
    Poly den(static_cast<std::size_t>(n + 1));
    for (int k = 0; k <= n; ++k) den[static_cast<std::size_t>(n - k)] = binom(n, k) * std::pow(tau, k);
    return TransferFunction(num, den);
}

double binomial_q_normalized_cutoff(int n, int r) {
    check_nr(n, r, "binomial_q_normalized_cutoff");
    const double level = 1.0 / std::sqrt(2.0);
    const int m = 6000;
    double prev = 1e-3;
    for (int i = 1; i <= m; ++i) {
        const double x = std::pow(10.0, -3.0 + 6.0 * i / m);
        if (q_mag(n, r, x) <= level) {
            double lo = prev, hi = x;
            while (hi - lo > 1e-14 * hi) {
                const double mid = 0.5 * (lo + hi);
                (q_mag(n, r, mid) > level ? lo : hi) = mid;
            }
            return 0.5 * (lo + hi);
        }
        prev = x;
    }
    throw NumericalFailure("binomial_q_normalized_cutoff: |Q| does not drop to 1/sqrt(2) for omega*tau <= 1e3");
}

double binomial_q_tau_for_cutoff(int n, int r, double f_c_hz) {
    if (!(std::isfinite(f_c_hz) && f_c_hz > 0.0))
        throw InvalidArgument("binomial_q_tau_for_cutoff: cut-off frequency must be finite and > 0");
    return binomial_q_normalized_cutoff(n, r) / (2.0 * std::numbers::pi * f_c_hz);
}

int relative_degree(const TransferFunction& tf) {
    return static_cast<int>(tf.den.size()) - static_cast<int>(tf.num.size());
}

Zpk binomial_q_zpk(int n, int r, double tau) {
    const TransferFunction q = binomial_q(n, r, tau);
    std::vector<std::complex<double>> z = q.num.size() > 1 ? roots(q.num) : std::vector<std::complex<double>>{};
    std::vector<std::complex<double>> p(static_cast<std::size_t>(n), std::complex<double>(-1.0 / tau, 0.0));
    // k = leading num coefficient / leading den coefficient = C(n, n−r) τ^(n−r) / τ^n
    return Zpk(z, p, q.num.front() / q.den.front());
}

TransferFunction binomial_one_minus_q(int n, int r, double tau) {
    const TransferFunction q = binomial_q(n, r, tau);
    Poly num(static_cast<std::size_t>(r), 0.0);  // powers n .. n−r+1
    for (int k = n - r + 1; k <= n; ++k) num[static_cast<std::size_t>(n - k)] = binom(n, k) * std::pow(tau, k);
    Poly full(num);
    full.resize(static_cast<std::size_t>(n + 1), 0.0);  // times s^(n−r+1)
    return TransferFunction(full, q.den);
}

int relative_degree(const Zpk& z) { return static_cast<int>(z.p.size()) - static_cast<int>(z.z.size()); }

StateSpace classical_dob_controller(const Zpk& P_n, const Zpk& Q, const StateSpace& K_x) {
    using cd = std::complex<double>;
    if (K_x.nu() != 1 || K_x.ny() != 1) throw InvalidArgument("classical_dob_controller: K_x must be SISO");
    if (P_n.Ts != 0.0 || Q.Ts != 0.0 || K_x.Ts != 0.0)
        throw InvalidArgument("classical_dob_controller: continuous-time models only");
    const double q0 = Q(cd(0.0, 0.0)).real();
    // Q(0) = 1 is what makes the DOB reject constant disturbances; 1e-12 relative allows for
    // the rounding of the product of a few roots (binomial_q_zpk gives 1 to a few eps).
    if (!(std::abs(q0 - 1.0) <= 1e-12))
        throw InvalidArgument("classical_dob_controller: Q(0) must be 1 (got " + std::to_string(q0) + ")");
    if (relative_degree(Q) < 1) throw InvalidArgument("classical_dob_controller: Q must be strictly proper");
    if (relative_degree(Q) < relative_degree(P_n))
        throw InvalidArgument("classical_dob_controller: relative degree of Q (" + std::to_string(relative_degree(Q)) +
                              ") is below that of P_n (" + std::to_string(relative_degree(P_n)) +
                              "): Q P_n^-1 would be improper");
    for (const auto& z : P_n.z)
        if (!(z.real() < 0.0))
            throw InvalidArgument("classical_dob_controller: P_n has a zero with Re >= 0 (not minimum phase); "
                                  "its inverse would be unstable");
    if (P_n.k == 0.0) throw InvalidArgument("classical_dob_controller: P_n is identically zero");
    // Q P_n^-1
    std::vector<cd> qz = Q.z, qp = Q.p;
    qz.insert(qz.end(), P_n.p.begin(), P_n.p.end());
    qp.insert(qp.end(), P_n.z.begin(), P_n.z.end());
    const Zpk qpinv(qz, qp, Q.k / P_n.k);
    // (1 − Q)^-1 = den_Q / (den_Q − num_Q)
    const TransferFunction qtf = to_tf(Q);
    Poly d = qtf.den;
    const std::size_t off = d.size() - qtf.num.size();
    Poly nump(d.size(), 0.0);
    for (std::size_t i = 0; i < qtf.num.size(); ++i) nump[off + i] = qtf.num[i];
    for (std::size_t i = 0; i < d.size(); ++i) d[i] -= nump[i];
    const double eps = std::numeric_limits<double>::epsilon();
    d.back() = 0.0;  // Q(0) = 1
    std::size_t n_int = 0;
    while (d.size() > 1 && std::abs(d.back()) <= 64.0 * eps * (std::abs(qtf.den[d.size() - 1]) + std::abs(nump[d.size() - 1]))) {
        d.pop_back();
        ++n_int;
    }
    std::vector<cd> poles(n_int, cd(0.0, 0.0));
    if (d.size() > 1)
        for (const auto& p : roots(d)) poles.push_back(p);
    const Zpk inv1mq(Q.p, poles, qtf.den.front() / d.front());
    const StateSpace Sinv = to_ss(inv1mq);

    MatrixXd e(1, 2), sel_y(1, 2);
    e << -1.0, 1.0;     // y − r
    sel_y << 0.0, 1.0;  // y
    const StateSpace ux = series(StateSpace::gain(e), K_x);
    const StateSpace qy = series(StateSpace::gain(sel_y), to_ss(qpinv));
    return series(parallel(ux, negate(qy)), Sinv);
}

}  // namespace dobshape
