#include "synthesis/ncf_discrete.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>

#include "linalg/dense.hpp"
#include "linalg/lyapunov.hpp"
#include "lti/interconnect.hpp"
#include "synthesis/ncf.hpp"

namespace dobshape {

namespace {

MatrixXd sym_pow(const MatrixXd& R, double p) {
    dense::SelfAdjointEigenSolver<MatrixXd> es(R);
    return es.eigenvectors() * es.eigenvalues().array().pow(p).matrix().asDiagonal() * es.eigenvectors().transpose();
}

/// Symmetric factor F with P ≈ F Fᵀ; rounding-level negative eigenvalues clipped to 0.
MatrixXd psd_factor(const MatrixXd& P) {
    dense::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (P + P.transpose()));
    return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

}  // namespace

DiscreteNcfMargin discrete_ncf_margin(const StateSpace& sys) {
    if (sys.is_continuous()) throw InvalidArgument("discrete_ncf_margin: the plant must be discrete-time (Ts > 0)");
    if (sys.nx() == 0) throw InvalidArgument("discrete_ncf_margin: the plant has no states (a static gain)");
    const Index nu = sys.nu(), ny = sys.ny();
    const MatrixXd& A = sys.A;
    const MatrixXd& B = sys.B;
    const MatrixXd& C = sys.C;
    const MatrixXd& D = sys.D;
    const MatrixXd R = MatrixXd::Identity(ny, ny) + D * D.transpose();
    const MatrixXd S = MatrixXd::Identity(nu, nu) + D.transpose() * D;
    DiscreteNcfMargin m;
    m.dare_z = dare(A.transpose(), C.transpose(), B * B.transpose(), R, B * D.transpose());
    if (!m.dare_z.ok) throw NumericalFailure("discrete_ncf_margin: filter DARE for Z failed: " + m.dare_z.failure);
    m.dare_x = dare(A, B, C.transpose() * C, S, C.transpose() * D);
    if (!m.dare_x.ok) throw NumericalFailure("discrete_ncf_margin: control DARE for X failed: " + m.dare_x.failure);
    m.Z = m.dare_z.X;
    m.X = m.dare_x.X;
    m.L = m.dare_z.K.transpose();  // (A Z Cᵀ + B Dᵀ)(R + C Z Cᵀ)⁻¹
    const MatrixXd W = R + C * m.Z * C.transpose();
    const MatrixXd Wi = sym_pow(W, -0.5);
    const MatrixXd Af = A - m.L * C;
    MatrixXd Bf(sys.nx(), nu + ny), Df(ny, nu + ny);
    Bf << B - m.L * D, -m.L;
    Df << Wi * D, Wi;
    m.NM = StateSpace(Af, Bf, Wi * C, Df, sys.Ts);
    // Hankel singular values from the discrete Gramians (square-root form, as hankel_singular_values()).
    // Gramians of the power-of-two balanced realization (exact similarity: same Hankel values,
    // better scaled Stein equations for stiff sampled plants).
    const StateSpace NMb = balance(m.NM);
    const MatrixXd P = dlyap(NMb.A, NMb.B * NMb.B.transpose());
    const MatrixXd Qo = dlyap(NMb.A.transpose(), NMb.C.transpose() * NMb.C);
    const dense::JacobiSVD<MatrixXd> svd(psd_factor(Qo).transpose() * psd_factor(P));
    m.hankel_norm = svd.singularValues().size() ? svd.singularValues()(0) : 0.0;
    if (!(m.hankel_norm < 1.0))
        throw NumericalFailure("discrete_ncf_margin: Hankel norm of [N M] is not below 1 (" + std::to_string(m.hankel_norm) + ")");
    m.eps_max = std::sqrt(1.0 - m.hankel_norm * m.hankel_norm);
    m.gamma_min = 1.0 / m.eps_max;
    dense::EigenSolver<MatrixXd> es(m.X * m.Z, false);
    for (Index i = 0; i < es.eigenvalues().size(); ++i) m.rho_xz = std::max(m.rho_xz, std::abs(es.eigenvalues()[i]));
    // Normalization on the unit circle (64 points, θ in (0, π)).
    using cd = std::complex<double>;
    const MatrixXcd Ac = Af.cast<cd>(), Bc = Bf.cast<cd>(), Cc = m.NM.C.cast<cd>(), Dc = Df.cast<cd>();
    for (int k = 0; k < 64; ++k) {
        const double th = std::numbers::pi * (k + 0.5) / 64.0;
        const cd z = std::polar(1.0, th);
        const MatrixXcd Fz = Dc + Cc * dense::PartialPivLU<MatrixXcd>(z * MatrixXcd::Identity(Af.rows(), Af.rows()) - Ac).solve(Bc);
        const MatrixXcd E = Fz * Fz.adjoint() - MatrixXcd::Identity(ny, ny);
        m.normalization_error = std::max(m.normalization_error, dense::JacobiSVD<MatrixXcd>(E).singularValues()(0));
    }
    return m;
}

LeftCoprimeFactors discrete_normalized_lcf(const StateSpace& sys, const DiscreteNcfMargin& m) {
    if (sys.is_continuous()) throw InvalidArgument("discrete_normalized_lcf: the plant must be discrete-time");
    const Index nu = sys.nu(), ny = sys.ny(), n = sys.nx();
    if (m.L.rows() != n || m.L.cols() != ny || m.NM.nu() != nu + ny)
        throw InvalidArgument("discrete_normalized_lcf: the margin does not belong to this plant");
    LeftCoprimeFactors f;
    const MatrixXd W = MatrixXd::Identity(ny, ny) + sys.D * sys.D.transpose() + sys.C * m.Z * sys.C.transpose();
    f.R_sqrt = sym_pow(W, 0.5);
    f.H = -m.L;
    f.NM = m.NM;  // inputs u then y
    f.N = StateSpace(m.NM.A, m.NM.B.leftCols(nu), m.NM.C, m.NM.D.leftCols(nu), sys.Ts);
    f.M = StateSpace(m.NM.A, m.NM.B.rightCols(ny), m.NM.C, m.NM.D.rightCols(ny), sys.Ts);
    return f;
}

StateSpace bilinear_to_continuous(const StateSpace& sys) {
    if (sys.is_continuous()) throw InvalidArgument("bilinear_to_continuous: the model must be discrete-time");
    const Index n = sys.nx();
    const MatrixXd I = MatrixXd::Identity(n, n);
    const dense::PartialPivLU<MatrixXd> lu(I + sys.A);
    // rcond <= 16 n eps: no reliable digit in the solves (a pole at z = -1).
    if (n > 0 && !(lu.rcond() > 16.0 * static_cast<double>(n) * std::numeric_limits<double>::epsilon()))
        throw NumericalFailure("bilinear_to_continuous: I + A is singular (a pole at z = -1)");
    const double r2 = std::sqrt(2.0);
    const MatrixXd Ac = lu.solve(sys.A - I);
    const MatrixXd Bc = r2 * lu.solve(sys.B);
    const MatrixXd Cc = r2 * dense::PartialPivLU<MatrixXd>((I + sys.A).transpose()).solve(MatrixXd(sys.C.transpose())).transpose();  // C (I + A)⁻¹
    const MatrixXd Dc = sys.D - sys.C * lu.solve(sys.B);
    return StateSpace(Ac, Bc, Cc, Dc, 0.0);
}

double eps_max_bilinear(const StateSpace& sysd) { return ncf_margin(bilinear_to_continuous(sysd)).eps_max; }

}  // namespace dobshape
