// A consumer of the installed dobshape package (tests/install/install_check.cmake builds it
// twice: with find_package(dobshape) and with pkg-config). It designs the loop-shaping
// controller of G = 1/(s + 1) with W1 = W2 = 1 and prints it.
#include <cmath>
#include <cstdio>

#include "synthesis/loop_shaping.hpp"

int main() {
    using namespace dobshape;
    const StateSpace G(MatrixXd::Constant(1, 1, -1.0), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1),
                       MatrixXd::Zero(1, 1));
    const StateSpace W = StateSpace::gain(MatrixXd::Identity(1, 1));
    const LoopShapingDesign d = ncfsyn(G, W, W);
    // Closed form: for A = -1, B = C = 1, D = 0 both Riccati equations of Eq. (6) read
    // -2x - x^2 + 1 = 0, so X = Z = sqrt(2) - 1 and gamma_min = (1 + XZ)^(1/2) of Eq. (5)
    // = (4 - 2 sqrt(2))^(1/2).
    const double expected = std::sqrt(4.0 - 2.0 * std::sqrt(2.0));
    std::printf("gamma_min %.15g closed_form %.15g\n", d.margin.gamma_min, expected);
    std::printf("gamma %.15g K order %ld\n", d.gamma, static_cast<long>(d.K.nx()));
    const Eigen::VectorXcd p = d.K.poles();
    for (Eigen::Index i = 0; i < p.size(); ++i) std::printf("K pole %.15g %+.15gj\n", p(i).real(), p(i).imag());
    std::printf("K D %.15g\n", d.K.D(0, 0));
    // Two scalar Riccati solves and a square root: a few ulps; 1e-12 relative leaves room for
    // the solver's refinement steps without accepting a wrong formula.
    const bool ok = std::abs(d.margin.gamma_min - expected) <= 1e-12 * expected;
    std::printf("%s\n", ok ? "consumer: ok" : "consumer: gamma_min differs from the closed form");
    return ok ? 0 : 1;
}
