#include "synthesis/ncf.hpp"

#include <cmath>

#include "linalg/dense.hpp"
#include "lti/gramians.hpp"

namespace dobshape {

namespace {

MatrixXd sym_inv_sqrt(const MatrixXd& R) {
    dense::SelfAdjointEigenSolver<MatrixXd> es(R);
    return es.eigenvectors() * es.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
}

}  // namespace

//! [ncf_margin]
NcfMargin ncf_margin(const StateSpace& sys) {
    if (!sys.is_continuous()) throw InvalidArgument("ncf_margin: the plant must be continuous-time");
    if (sys.nx() == 0) throw InvalidArgument("ncf_margin: the plant has no states (a static gain)");
    const Index nu = sys.nu(), ny = sys.ny();
    NcfMargin m;
    m.R = MatrixXd::Identity(ny, ny) + sys.D * sys.D.transpose();
    m.S = MatrixXd::Identity(nu, nu) + sys.D.transpose() * sys.D;
    const dense::LLT<MatrixXd> Sl(m.S), Rl(m.R);  // both are >= I: Cholesky cannot fail
    const MatrixXd At = sys.A - sys.B * Sl.solve(sys.D.transpose() * sys.C);
    const MatrixXd BSB = sys.B * Sl.solve(sys.B.transpose());
    const MatrixXd CRC = sys.C.transpose() * Rl.solve(sys.C);
    // Eq. (6), first equation, in CARE form  (Ãᵀ)ᵀ Z + Z Ãᵀ − Z (CᵀR⁻¹C) Z + B S⁻¹ Bᵀ = 0
    m.care_z = care(At.transpose(), CRC, BSB);
    if (!m.care_z.ok) throw NumericalFailure("ncf_margin: Riccati equation for Z (Eq. 6) failed: " + m.care_z.failure);
    // Eq. (6), second equation:  Ãᵀ X + X Ã − X (B S⁻¹ Bᵀ) X + Cᵀ R⁻¹ C = 0
    m.care_x = care(At, BSB, CRC);
    if (!m.care_x.ok) throw NumericalFailure("ncf_margin: Riccati equation for X (Eq. 6) failed: " + m.care_x.failure);
    m.X = m.care_x.X;
    m.Z = m.care_z.X;
    // ρ(XZ): X, Z >= 0, so XZ is similar to Z^{1/2} X Z^{1/2} >= 0 and its eigenvalues are
    // real and non-negative; take the largest real part of the eigenvalues of XZ.
    dense::EigenSolver<MatrixXd> es(m.X * m.Z, false);
    double rho = 0.0;
    for (Index i = 0; i < es.eigenvalues().size(); ++i) rho = std::max(rho, std::abs(es.eigenvalues()[i]));
    m.gamma_min = std::sqrt(1.0 + rho);  // Eq. (5)
    m.eps_max = 1.0 / m.gamma_min;
    return m;
}
//! [ncf_margin]

LeftCoprimeFactors normalized_lcf(const StateSpace& sys, const NcfMargin& m) {
    const Index ny = sys.ny();
    const dense::LLT<MatrixXd> Rl(m.R);
    const MatrixXd H = -Rl.solve(sys.D * sys.B.transpose() + sys.C * m.Z).transpose();  // -(B Dᵀ + Z Cᵀ) R⁻¹
    const MatrixXd Ri = sym_inv_sqrt(m.R);
    LeftCoprimeFactors f;
    const MatrixXd A = sys.A + H * sys.C;
    f.N = StateSpace(A, sys.B + H * sys.D, Ri * sys.C, Ri * sys.D);
    f.M = StateSpace(A, H, Ri * sys.C, Ri);
    MatrixXd B(sys.nx(), sys.nu() + ny);
    B << sys.B + H * sys.D, H;
    MatrixXd D(ny, sys.nu() + ny);
    D << Ri * sys.D, Ri;
    f.NM = StateSpace(A, B, Ri * sys.C, D);
    f.H = H;
    dense::SelfAdjointEigenSolver<MatrixXd> es(m.R);
    f.R_sqrt = es.eigenvectors() * es.eigenvalues().cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
    return f;
}

LeftCoprimeFactors normalized_lcf(const StateSpace& sys) { return normalized_lcf(sys, ncf_margin(sys)); }

double eps_max_hankel(const LeftCoprimeFactors& f) {
    const VectorXd hsv = hankel_singular_values(f.NM);
    const double h = hsv.size() ? hsv(0) : 0.0;
    if (!(h < 1.0)) throw NumericalFailure("eps_max_hankel: Hankel norm of [N M] is not below 1 (factors not normalized?)");
    return std::sqrt(1.0 - h * h);
}

}  // namespace dobshape
