#include "robust/uncertainty.hpp"

#include <cmath>
#include <string>

#include "linalg/dense.hpp"
#include "lti/interconnect.hpp"

namespace dobshape {

Index UncertainPlant::ndelta() const {
    Index n = 0;
    for (Index r : repetitions) n += r;
    return n;
}

MatrixXd UncertainPlant::structure_matrix(const VectorXd& delta) const {
    if (delta.size() != static_cast<Index>(repetitions.size()))
        throw InvalidArgument("structure_matrix: expected " + std::to_string(repetitions.size()) + " parameters");
    MatrixXd D = MatrixXd::Zero(ndelta(), ndelta());
    Index o = 0;
    for (std::size_t i = 0; i < repetitions.size(); ++i) {
        const Index r = repetitions[i];
        D.block(o, o, r, r) = delta(static_cast<Index>(i)) * MatrixXd::Identity(r, r);
        o += r;
    }
    return D;
}

namespace {
void check_params(const SecondOrderUncertainty& u) {
    const bool finite = std::isfinite(u.k) && std::isfinite(u.wn) && std::isfinite(u.zeta) &&
                        std::isfinite(u.wn_rel) && std::isfinite(u.zeta_rel);
    if (!finite || u.k == 0.0 || u.wn <= 0.0 || u.zeta <= 0.0 || u.wn_rel < 0.0 || u.zeta_rel < 0.0)
        throw InvalidArgument("second-order uncertainty: need finite k != 0, wn > 0, zeta > 0, relative sizes >= 0");
}
}  // namespace

//! [parametric_lft]
UncertainPlant second_order_parametric_lft(const SecondOrderUncertainty& u) {
    check_params(u);
    const double w0 = u.wn, z0 = u.zeta, a = u.wn_rel, b = u.zeta_rel;
    MatrixXd A0(2, 2);
    A0 << 0.0, 1.0, -1.0, -2.0 * z0;
    // inputs [w1a w1b w2 u], outputs [z1a z1b z2 y]
    MatrixXd A = w0 * A0;
    MatrixXd B = MatrixXd::Zero(2, 4);
    B(0, 0) = a;
    B(1, 1) = a;
    B(1, 2) = -2.0 * z0 * b * w0;
    B(1, 3) = w0;
    MatrixXd C(4, 2);
    C << 0.0, w0, -w0, -2.0 * z0 * w0, 0.0, 1.0, u.k, 0.0;  // rows: w0 A0 (z1), e2' (z2), k e1' (y)
    MatrixXd D = MatrixXd::Zero(4, 4);
    D(1, 2) = -2.0 * z0 * b * w0;
    D(1, 3) = w0;
    return UncertainPlant{StateSpace(A, B, C, D), {2, 1}};
}
//! [parametric_lft]

StateSpace second_order_perturbed(const SecondOrderUncertainty& u, double delta1, double delta2) {
    check_params(u);
    const double wn = u.wn * (1.0 + u.wn_rel * delta1), ze = u.zeta * (1.0 + u.zeta_rel * delta2);
    if (!std::isfinite(delta1) || !std::isfinite(delta2)) throw InvalidArgument("second_order_perturbed: delta must be finite");
    MatrixXd A(2, 2), B(2, 1), C(1, 2), D = MatrixXd::Zero(1, 1);
    A << 0.0, 1.0, -wn * wn, -2.0 * ze * wn;
    B << 0.0, wn * wn;
    C << u.k, 0.0;
    return StateSpace(A, B, C, D);
}

StateSpace upper_lft(const StateSpace& P, const MatrixXd& Delta, Index nw) {
    if (nw < 0 || nw > P.nu() || nw > P.ny() || Delta.rows() != nw || Delta.cols() != nw)
        throw InvalidArgument("upper_lft: Delta must be nw x nw with nw <= inputs and outputs of P");
    const Index nu = P.nu() - nw, ny = P.ny() - nw;
    const MatrixXd B1 = P.B.leftCols(nw), B2 = P.B.rightCols(nu);
    const MatrixXd C1 = P.C.topRows(nw), C2 = P.C.bottomRows(ny);
    const MatrixXd D11 = P.D.topLeftCorner(nw, nw), D12 = P.D.topRightCorner(nw, nu);
    const MatrixXd D21 = P.D.bottomLeftCorner(ny, nw), D22 = P.D.bottomRightCorner(ny, nu);
    // w = Δ z, z = C1 x + D11 w + D12 u  ⇒  w = (I − ΔD11)⁻¹ Δ (C1 x + D12 u)
    const MatrixXd I = MatrixXd::Identity(nw, nw);
    dense::FullPivLU<MatrixXd> lu(I - Delta * D11);
    if (!lu.isInvertible()) throw NumericalFailure("upper_lft: I - Delta D11 is singular (ill-posed)");
    const MatrixXd W = lu.solve(Delta);  // (I − ΔD11)⁻¹Δ
    return StateSpace(P.A + B1 * W * C1, B2 + B1 * W * D12, C2 + D21 * W * C1, D22 + D21 * W * D12, P.Ts);
}

StateSpace uncertain_closed_loop(const UncertainPlant& up, const StateSpace& controller_ry) {
    const Index ny = up.P.ny() - up.ndelta();
    if (controller_ry.nu() != 2 * ny || controller_ry.ny() != up.P.nu() - up.ndelta())
        throw InvalidArgument("uncertain_closed_loop: the controller must map [r; y] to u");
    const StateSpace Ky(controller_ry.A, controller_ry.B.rightCols(ny), controller_ry.C, controller_ry.D.rightCols(ny),
                        controller_ry.Ts);
    return lft(up.P, Ky);
}

MatrixXd closed_loop_a(const StateSpace& M, const MatrixXd& Delta) {
    if (Delta.rows() != M.nu() || Delta.cols() != M.ny())
        throw InvalidArgument("closed_loop_a: Delta must be (inputs of M) x (outputs of M)");
    dense::FullPivLU<MatrixXd> lu(MatrixXd::Identity(M.ny(), M.ny()) - M.D * Delta);
    if (!lu.isInvertible()) throw NumericalFailure("closed_loop_a: I - D Delta is singular (ill-posed)");
    return M.A + M.B * Delta * lu.solve(M.C);
}

}  // namespace dobshape
