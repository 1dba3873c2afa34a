// μ benchmarks: both bounds (mixed D-G upper, certified lower) and the complex D bound on
// 1000 frequencies of the paper's closed loop with the DOB (Fig. 3 reading (b)); and the mixed
// upper bound side by side with SLICOT AB13MD (the same quantity: the D-G bound of
// Fan-Tits-Doyle) on AB13MD's example and on seeded random n x n problems, n = 4..10, with
// alternating real and complex scalars of size 1.
//
// AB13MD is compared only when the build found libslicot (optional, Debian's libslicot-dev:
// CMake defines DOBSHAPE_HAVE_SLICOT); otherwise the reference recorded below is printed with
// how it was measured. The matrices are the same for both (column-major copies for Fortran).
#include <complex>
#include <cstdio>
#include <random>

#include "bench.hpp"
#include "analysis/freqresp.hpp"
#include "design.hpp"
#include "robust/mu.hpp"
#include "robust/uncertainty.hpp"
#include "synthesis/dob.hpp"

using namespace dobshape;
using cd = std::complex<double>;

#ifdef DOBSHAPE_HAVE_SLICOT
extern "C" void ab13md_(const char* fact, const int* n, std::complex<double>* z, const int* ldz, const int* m,
                        const int* nblock, const int* itype, double* x, double* bound, double* d, double* g, int* iwork,
                        double* dwork, const int* ldwork, std::complex<double>* zwork, const int* lzwork, int* info,
                        std::size_t fact_len);
#endif

namespace {

struct MuProblem {
    MatrixXcd M;
    BlockStructure s;
    std::vector<int> nblock, itype;  // AB13MD's description of s
};

MuProblem ab13md_example() {
    // tests/data/slicot/AB13MD.dat, row by row
    static const double re[36] = {-1, 2, 3, 3, -5, -6, 4, -2, -6, -4, 8, 12, 5, -4, 1, -6, 2, 4,
                                  -1, 2, 3, 3, -5, -6, 4, -2, -6, -4, 8, 12, 5, -4, 1, -6, 2, 4};
    static const double im[36] = {6, -3, 8, 8, -9, 2, 2, 5, -7, 11, -7, -1, -4, -8, -3, 14, -5, 16,
                                  6, -3, 8, 8, -9, 2, 2, 5, -7, 11, -7, -1, -4, -8, -3, 14, -5, 16};
    MuProblem p;
    p.M.resize(6, 6);
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) p.M(i, j) = cd(re[6 * i + j], im[6 * i + j]);
    p.nblock = {1, 1, 2, 1, 1};
    p.itype = {1, 1, 2, 2, 2};
    p.s.blocks = {{BlockType::RealScalar, 1}, {BlockType::RealScalar, 1}, {BlockType::ComplexFull, 2},
                  {BlockType::ComplexFull, 1}, {BlockType::ComplexFull, 1}};
    return p;
}

MuProblem random_mixed(int n) {
    std::mt19937 rng(static_cast<unsigned>(100 + n));
    std::normal_distribution<double> N(0.0, 1.0);
    MuProblem p;
    p.M.resize(n, n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) p.M(i, j) = cd(N(rng), N(rng));
    for (int i = 0; i < n; ++i) {
        const bool real = i % 2 == 0;
        p.s.blocks.push_back({real ? BlockType::RealScalar : BlockType::ComplexScalar, 1});
        p.nblock.push_back(1);
        p.itype.push_back(real ? 1 : 2);
    }
    return p;
}

void ours(const MuProblem& p) {
    const MuUpperBound u = mu_upper_mixed(p.M, p.s);
    bench::keep(u);
}

#ifdef DOBSHAPE_HAVE_SLICOT
void slicot(const MuProblem& p) {
    const int n = static_cast<int>(p.M.rows()), m = static_cast<int>(p.nblock.size());
    // workspace sizes of AB13MD's documentation
    const int ldwork = 2 * n * n * m - n * n + 9 * m * m + n * m + 11 * n + 33 * m - 11;
    const int lzwork = 6 * n * n * m + 12 * n * n + 6 * m + 6 * n - 3;
    thread_local std::vector<std::complex<double>> z, zwork;
    thread_local std::vector<double> x, d, g, dwork;
    thread_local std::vector<int> iwork;
    z.assign(p.M.data(), p.M.data() + p.M.size());  // Eigen is column-major, as Fortran
    zwork.resize(static_cast<std::size_t>(lzwork));
    dwork.resize(static_cast<std::size_t>(ldwork));
    x.resize(static_cast<std::size_t>(2 * m));
    d.resize(static_cast<std::size_t>(n));
    g.resize(static_cast<std::size_t>(n));
    iwork.resize(static_cast<std::size_t>(std::max(4 * m - 2, n)));
    double bound = 0.0;
    int info = 0;
    ab13md_("N", &n, z.data(), &n, &m, p.nblock.data(), p.itype.data(), x.data(), &bound, d.data(), g.data(),
            iwork.data(), dwork.data(), &ldwork, zwork.data(), &lzwork, &info, 1);
    if (info != 0) std::fprintf(stderr, "AB13MD: INFO = %d\n", info);
    bench::keep(bound);
}
#else
// Recorded reference (no libslicot in this build): Debian bookworm libslicot-dev
// 5.0+20101122-4 (reference BLAS/LAPACK), linked into this bench (DOBSHAPE_HAVE_SLICOT) and
// timed by the same runner on the same matrices, one after the other, on the development
// machine (2 cores, the other core compiling): median per call; the two bounds agree to ~1e-9.
struct PrintReference {
    PrintReference() {
        std::fprintf(stderr,
                     "bench_mu: libslicot not found, AB13MD not timed here. Recorded side by side (libslicot-dev "
                     "5.0, same runner, same matrices, 2-core machine), AB13MD vs mu_upper_*: example "
                     "2.21 vs 0.70 ms; random mixed n = 4: 1.09 vs 0.49 ms, 6: 2.35 vs 1.37 ms, 8: 5.48 vs 1.91 ms, "
                     "10: 9.50 vs 4.19 ms per call.\n");
    }
} print_reference;
#endif

}  // namespace

DOBSHAPE_BENCH(mu_fig9) {
    static const StateSpace M = [] {
        const auto& cs = paper::case_study();
        const auto& pd = paper::paper_design();
        const paper::PlantParameters p0;
        const UncertainPlant up =
            second_order_parametric_lft({p0.k, p0.wn, p0.zeta, paper::kWnVariation, paper::kZetaVariation});
        return uncertain_closed_loop(up, dob_controller(cs.Gx, pd.x.K, &pd.dob.K, Fig3Reading::Classical));
    }();
    static const std::vector<double> w = logspace(0.0, 5.0, 1000);
    const BlockStructure s{{{BlockType::RealScalar, 2}, {BlockType::RealScalar, 1}}};
    const MuSweep sw = mu_sweep(M, s, w);
    bench::keep(sw);
}

// all-complex structure: one D solve, stopped at the lower bound (a 3x3 full block)
DOBSHAPE_BENCH(mu_bounds_full3) {
    static const MuProblem p = [] {
        MuProblem q = random_mixed(3);
        q.s.blocks = {{BlockType::ComplexFull, 3}};
        return q;
    }();
    const MuBounds b = mu_bounds(p.M, p.s);
    bench::keep(b);
}

DOBSHAPE_BENCH(mu_upper_ab13md_example) { static const MuProblem p = ab13md_example(); ours(p); }
DOBSHAPE_BENCH(mu_upper_mixed_n04) { static const MuProblem p = random_mixed(4); ours(p); }
DOBSHAPE_BENCH(mu_upper_mixed_n06) { static const MuProblem p = random_mixed(6); ours(p); }
DOBSHAPE_BENCH(mu_upper_mixed_n08) { static const MuProblem p = random_mixed(8); ours(p); }
DOBSHAPE_BENCH(mu_upper_mixed_n10) { static const MuProblem p = random_mixed(10); ours(p); }
#ifdef DOBSHAPE_HAVE_SLICOT
DOBSHAPE_BENCH(slicot_ab13md_example) { static const MuProblem p = ab13md_example(); slicot(p); }
DOBSHAPE_BENCH(slicot_ab13md_mixed_n04) { static const MuProblem p = random_mixed(4); slicot(p); }
DOBSHAPE_BENCH(slicot_ab13md_mixed_n06) { static const MuProblem p = random_mixed(6); slicot(p); }
DOBSHAPE_BENCH(slicot_ab13md_mixed_n08) { static const MuProblem p = random_mixed(8); slicot(p); }
DOBSHAPE_BENCH(slicot_ab13md_mixed_n10) { static const MuProblem p = random_mixed(10); slicot(p); }
#endif
