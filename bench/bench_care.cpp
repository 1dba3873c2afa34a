// CARE benchmarks: random stable systems with 2 inputs / 2 outputs from a fixed seed,
// A stable, G = B Bᵀ, Q = Cᵀ C; one care() call (default options) per run.
#include <Eigen/Dense>
#include <random>

#include "bench.hpp"
#include "linalg/care.hpp"
#include "linalg/dense.hpp"

namespace {

struct CareProblem {
    Eigen::MatrixXd A, G, Q;
};

CareProblem make_problem(Eigen::Index n) {
    std::mt19937 rng(static_cast<unsigned>(1000 + n));
    std::normal_distribution<double> nd(0.0, 1.0);
    auto randn = [&](Eigen::Index r, Eigen::Index c) {
        Eigen::MatrixXd M(r, c);
        for (Eigen::Index j = 0; j < c; ++j)
            for (Eigen::Index i = 0; i < r; ++i) M(i, j) = nd(rng);
        return M;
    };
    CareProblem p;
    p.A = randn(n, n);
    const double a = dobshape::dense::EigenSolver<Eigen::MatrixXd>(p.A, false).eigenvalues().real().maxCoeff();
    p.A -= (a + 0.5) * Eigen::MatrixXd::Identity(n, n);  // spectral abscissa -0.5
    const Eigen::MatrixXd B = randn(n, 2), C = randn(2, n);
    p.G = B * B.transpose();
    p.Q = C.transpose() * C;
    return p;
}

void run(const CareProblem& p) {
    const dobshape::CareResult r = dobshape::care(p.A, p.G, p.Q);
    dobshape::bench::keep(r);
}

}  // namespace

DOBSHAPE_BENCH(care_n10) {
    static const CareProblem p = make_problem(10);
    run(p);
}
DOBSHAPE_BENCH(care_n50) {
    static const CareProblem p = make_problem(50);
    run(p);
}
DOBSHAPE_BENCH(care_n100) {
    static const CareProblem p = make_problem(100);
    run(p);
}
DOBSHAPE_BENCH(care_n200) {
    static const CareProblem p = make_problem(200);
    run(p);
}
