// mu.hpp: the mixed D–G scaling upper bound and the complex D bound (BFGS on the smoothed
// λ_max of the pencil), and the exact re-evaluation of an upper-bound certificate.
#include "robust/mu.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include "robust/mu_detail.hpp"
#include "robust/mu_upper_detail.hpp"

namespace dobshape {

using namespace mu_detail;

// ---------------------------------------------------------------------------------------
// Upper bound: minimize λ_max of the pencil (MᴴDM + j(GM − MᴴG), D) over D = LLᴴ, G.
// ---------------------------------------------------------------------------------------

MuUpperBound mu_detail::upper_impl(const MatrixXcd& M, const BlockStructure& s, bool use_g, const MuOptions& o,
                        const MuUpperBound* warm, double lower_known) {
    if (s.dim() <= kSmall) return upper_impl_small(M, s, use_g, o, warm, lower_known);
    return upper_impl_dyn(M, s, use_g, o, warm, lower_known);
}

MuUpperBound mu_upper_mixed(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o, const MuUpperBound* warm,
                            double lower_known) {
    check_matrix(M, s, "mu_upper_mixed");
    return upper_impl(M, s, s.has_real(), o, warm, lower_known);
}

MuUpperBound mu_upper_complex(const MatrixXcd& M, const BlockStructure& s, const MuOptions& o, const MuUpperBound* warm) {
    check_matrix(M, s, "mu_upper_complex");
    MuUpperBound r = upper_impl(M, s.complexified(), false, o, warm, 0.0);
    r.G = MatrixXcd::Zero(s.dim(), s.dim());
    return r;
}

double mu_upper_from_certificate(const MatrixXcd& M, const BlockStructure& s, const MatrixXcd& D, const MatrixXcd& G) {
    check_matrix(M, s, "mu_upper_from_certificate");
    const Index n = s.dim();
    if (D.rows() != n || D.cols() != n || G.rows() != n || G.cols() != n)
        throw InvalidArgument("mu_upper_from_certificate: D and G must be n x n");
    const double dn = D.norm(), gn = G.norm();
    // Structure checks at a few ulps of the norms (entries are set exactly by construction).
    const double tol = 64.0 * kEps * std::max(dn, gn);
    if ((D - D.adjoint()).norm() > tol || (G - G.adjoint()).norm() > tol)
        throw InvalidArgument("mu_upper_from_certificate: D and G must be Hermitian");
    const auto off = offsets(s);
    for (std::size_t bi = 0; bi < s.blocks.size(); ++bi) {
        const Block& b = s.blocks[bi];
        const Index o = off[bi], r = b.size;
        MatrixXcd Dm = D, Gm = G;
        Dm.block(o, o, r, r).setZero();
        Gm.block(o, o, r, r).setZero();
        if (Dm.middleRows(o, r).norm() > tol || Gm.middleRows(o, r).norm() > tol)
            throw InvalidArgument("mu_upper_from_certificate: D, G must be block diagonal in the structure");
        if (b.type == BlockType::ComplexFull &&
            (D.block(o, o, r, r) - D(o, o) * MatrixXcd::Identity(r, r)).norm() > tol)
            throw InvalidArgument("mu_upper_from_certificate: D must be d I on a full block");
        if (b.type != BlockType::RealScalar && G.block(o, o, r, r).norm() > tol)
            throw InvalidArgument("mu_upper_from_certificate: G must vanish on complex blocks");
    }
    Eigen::LLT<MatrixXcd> llt(0.5 * (D + D.adjoint()));
    if (llt.info() != Eigen::Success) throw InvalidArgument("mu_upper_from_certificate: D is not positive definite");
    const MatrixXcd A = M.adjoint() * D * M + kJ * (G * M - M.adjoint() * G);
    const MatrixXcd Linv = llt.matrixL().solve(MatrixXcd::Identity(n, n));
    MatrixXcd H = Linv * A * Linv.adjoint();
    H = 0.5 * (H + H.adjoint()).eval();
    const double lam = Eigen::SelfAdjointEigenSolver<MatrixXcd>(H, Eigen::EigenvaluesOnly).eigenvalues()(n - 1);
    const MatrixXcd L = llt.matrixL();
    return std::sqrt(std::max(lam + pencil_rounding(M, L, G), 0.0));
}

}  // namespace dobshape
