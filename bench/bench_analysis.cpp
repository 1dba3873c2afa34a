// Benchmarks of src/analysis: frequency response on many points and the H∞ norm, on models
// with the paper's stiff (0.1 and 1.2e7 rad/s) and lightly damped (zeta = 0.0035) modes.
#include <cmath>
#include <vector>

#include "analysis/freqresp.hpp"
#include "analysis/hinf_norm.hpp"
#include "bench.hpp"
#include "linalg/dense.hpp"

namespace {

using dobshape::MatrixXd;
using dobshape::StateSpace;

/// Block-diagonal A with the modes below; B and C fixed "generic" numbers; mixed by a fixed
/// orthogonal similarity so that A is dense. nx = 2 (first-order) + 2 * (#second-order).
StateSpace stiff_generic(int n_inputs, int n_outputs, int extra_modes) {
    struct Mode {
        double wn, zeta;
    };
    constexpr Mode all_modes[] = {{510.5, 0.0035}, {2.0e3, 0.02}, {40.0, 0.1}, {9.0e4, 0.005},
                                  {150.0, 0.01},   {300.0, 0.02}, {450.0, 0.03}};
    const int n_modes = 4 + extra_modes;  // extra_modes <= 3
    const int n = 2 + 2 * n_modes;
    MatrixXd A = MatrixXd::Zero(n, n);
    A(0, 0) = -0.1;
    A(1, 1) = -1.2e7;
    for (int i = 0; i < n_modes; ++i) {
        const int k = 2 + 2 * i;
        const double wn = all_modes[i].wn, z = all_modes[i].zeta;
        A(k, k + 1) = wn;
        A(k + 1, k) = -wn;
        A(k + 1, k + 1) = -2.0 * z * wn;
    }
    MatrixXd B(n, n_inputs), C(n_outputs, n), D = MatrixXd::Zero(n_outputs, n_inputs);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n_inputs; ++j) B(i, j) = std::sin(1.0 + 3.0 * i + 7.0 * j);
    B(1, 0) = 1.2e7;  // the fast pole as a unit-DC-gain low pass
    for (int i = 0; i < n_outputs; ++i)
        for (int j = 0; j < n; ++j) C(i, j) = 100.0 * std::cos(2.0 + 5.0 * i + 3.0 * j);
    MatrixXd R(n, n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) R(i, j) = std::sin(0.3 + 1.7 * i * n + 2.9 * j);
    const MatrixXd Q = dobshape::dense::householder_qr_q(R);
    return StateSpace(Q.transpose() * A * Q, Q.transpose() * B, C * Q, D);
}

const StateSpace& sys10() {
    static const StateSpace s = stiff_generic(1, 1, 0);  // 10 states, SISO
    return s;
}
const StateSpace& sys14() {
    static const StateSpace s = stiff_generic(2, 2, 2);  // 14 states, 2x2
    return s;
}
const std::vector<double>& grid10k() {
    static const std::vector<double> w = dobshape::logspace(-2.0, 8.0, 10000);
    return w;
}

}  // namespace

DOBSHAPE_BENCH(freqresp_10k_generic) {
    const auto G = dobshape::freqresp(sys10(), grid10k());
    dobshape::bench::keep(G);
}

DOBSHAPE_BENCH(hinfnorm_generic) {
    const auto r = dobshape::hinf_norm(sys14());
    dobshape::bench::keep(r);
}
