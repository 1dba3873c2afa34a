#include "lti/interconnect.hpp"

#include "linalg/dense.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace dobshape {

namespace {

void same_ts(const StateSpace& a, const StateSpace& b, const char* op) {
    if (a.Ts != b.Ts)
        throw InvalidArgument(std::string(op) + ": sample times differ (" + std::to_string(a.Ts) + " vs " +
                              std::to_string(b.Ts) + ")");
}

std::string dims(const StateSpace& g) { return std::to_string(g.ny()) + "x" + std::to_string(g.nu()); }

MatrixXd blkdiag(const MatrixXd& a, const MatrixXd& b) {
    MatrixXd m = MatrixXd::Zero(a.rows() + b.rows(), a.cols() + b.cols());
    m.topLeftCorner(a.rows(), a.cols()) = a;
    m.bottomRightCorner(b.rows(), b.cols()) = b;
    return m;
}

}  // namespace

StateSpace series(const StateSpace& G1, const StateSpace& G2) {
    same_ts(G1, G2, "series");
    if (G2.nu() != G1.ny())
        throw InvalidArgument("series: G1 is " + dims(G1) + " but G2 is " + dims(G2) + " (inputs of G2 != outputs of G1)");
    const Index n1 = G1.nx(), n2 = G2.nx();
    MatrixXd A = MatrixXd::Zero(n1 + n2, n1 + n2);
    A.topLeftCorner(n1, n1) = G1.A;
    A.bottomLeftCorner(n2, n1) = G2.B * G1.C;
    A.bottomRightCorner(n2, n2) = G2.A;
    MatrixXd B(n1 + n2, G1.nu());
    B << G1.B, G2.B * G1.D;
    MatrixXd C(G2.ny(), n1 + n2);
    C << G2.D * G1.C, G2.C;
    return StateSpace(A, B, C, G2.D * G1.D, G1.Ts);
}

StateSpace parallel(const StateSpace& G1, const StateSpace& G2) {
    same_ts(G1, G2, "parallel");
    if (G1.nu() != G2.nu() || G1.ny() != G2.ny())
        throw InvalidArgument("parallel: dimensions differ (" + dims(G1) + " vs " + dims(G2) + ")");
    MatrixXd B(G1.nx() + G2.nx(), G1.nu());
    B << G1.B, G2.B;
    MatrixXd C(G1.ny(), G1.nx() + G2.nx());
    C << G1.C, G2.C;
    return StateSpace(blkdiag(G1.A, G2.A), B, C, G1.D + G2.D, G1.Ts);
}

StateSpace append(const StateSpace& G1, const StateSpace& G2) {
    same_ts(G1, G2, "append");
    return StateSpace(blkdiag(G1.A, G2.A), blkdiag(G1.B, G2.B), blkdiag(G1.C, G2.C), blkdiag(G1.D, G2.D), G1.Ts);
}

StateSpace vstack(const StateSpace& G1, const StateSpace& G2) {
    same_ts(G1, G2, "vstack");
    if (G1.nu() != G2.nu())
        throw InvalidArgument("vstack: inputs differ (" + dims(G1) + " vs " + dims(G2) + ")");
    MatrixXd B(G1.nx() + G2.nx(), G1.nu());
    B << G1.B, G2.B;
    MatrixXd D(G1.ny() + G2.ny(), G1.nu());
    D << G1.D, G2.D;
    return StateSpace(blkdiag(G1.A, G2.A), B, blkdiag(G1.C, G2.C), D, G1.Ts);
}

StateSpace hstack(const StateSpace& G1, const StateSpace& G2) {
    same_ts(G1, G2, "hstack");
    if (G1.ny() != G2.ny())
        throw InvalidArgument("hstack: outputs differ (" + dims(G1) + " vs " + dims(G2) + ")");
    MatrixXd C(G1.ny(), G1.nx() + G2.nx());
    C << G1.C, G2.C;
    MatrixXd D(G1.ny(), G1.nu() + G2.nu());
    D << G1.D, G2.D;
    return StateSpace(blkdiag(G1.A, G2.A), blkdiag(G1.B, G2.B), C, D, G1.Ts);
}

StateSpace negate(const StateSpace& G) { return StateSpace(G.A, G.B, -G.C, -G.D, G.Ts); }

StateSpace scale(const StateSpace& G, double k) {
    if (!std::isfinite(k)) throw InvalidArgument("scale: factor is not finite");
    return StateSpace(G.A, G.B, k * G.C, k * G.D, G.Ts);
}

StateSpace feedback(const StateSpace& G1, const StateSpace& G2, FeedbackSign sign) {
    same_ts(G1, G2, "feedback");
    if (G2.nu() != G1.ny() || G2.ny() != G1.nu())
        throw InvalidArgument("feedback: G1 is " + dims(G1) + ", G2 must be " + std::to_string(G1.nu()) + "x" +
                              std::to_string(G1.ny()) + " but is " + dims(G2));
    const double s = static_cast<double>(static_cast<int>(sign));
    // y = C1 x1 + D1 e, e = r + s (C2 x2 + D2 y)  =>  (I - s D1 D2) y = C1 x1 + D1 r + s D1 C2 x2
    const Index ny = G1.ny();
    const MatrixXd E = MatrixXd::Identity(ny, ny) - s * G1.D * G2.D;
    dense::FullPivLU<MatrixXd> lu(E);
    if (!lu.isInvertible() || lu.rcond() < 1e3 * std::numeric_limits<double>::epsilon())
        throw NumericalFailure("feedback: I - sign*D1*D2 is singular (algebraic loop is ill-posed)");
    const MatrixXd Ei = lu.inverse();
    const Index n1 = G1.nx(), n2 = G2.nx();
    // y = Cy [x1; x2] + Dy r
    MatrixXd Cy(ny, n1 + n2);
    Cy << Ei * G1.C, s * Ei * G1.D * G2.C;
    const MatrixXd Dy = Ei * G1.D;
    // e = r + s (C2 x2 + D2 y)
    MatrixXd Ce = s * G2.D * Cy;
    Ce.rightCols(n2) += s * G2.C;
    const MatrixXd De = MatrixXd::Identity(G1.nu(), G1.nu()) + s * G2.D * Dy;
    MatrixXd A = MatrixXd::Zero(n1 + n2, n1 + n2);
    A.topLeftCorner(n1, n1) = G1.A;
    A.topRows(n1) += G1.B * Ce;
    A.bottomRightCorner(n2, n2) = G2.A;
    A.bottomRows(n2) += G2.B * Cy;
    MatrixXd B(n1 + n2, G1.nu());
    B << G1.B * De, G2.B * Dy;
    return StateSpace(A, B, Cy, Dy, G1.Ts);
}

StateSpace inverse(const StateSpace& G) {
    if (G.nu() != G.ny()) throw InvalidArgument("inverse: system must be square, is " + dims(G));
    dense::FullPivLU<MatrixXd> lu(G.D);
    if (G.D.size() == 0 || !lu.isInvertible() || lu.rcond() < 1e3 * std::numeric_limits<double>::epsilon())
        throw NumericalFailure("inverse: D is singular, the system is not biproper and has no proper inverse");
    const MatrixXd Di = lu.inverse();
    return StateSpace(G.A - G.B * Di * G.C, G.B * Di, -Di * G.C, Di, G.Ts);
}

StateSpace similarity(const StateSpace& G, const MatrixXd& T) {
    if (T.rows() != G.nx() || T.cols() != G.nx())
        throw InvalidArgument("similarity: T must be " + std::to_string(G.nx()) + "x" + std::to_string(G.nx()));
    dense::PartialPivLU<MatrixXd> lu(T);
    return StateSpace(lu.solve(G.A * T), lu.solve(G.B), G.C * T, G.D, G.Ts);
}

StateSpace balance(const StateSpace& G) {
    const Index n = G.nx();
    if (n == 0) return G;
    MatrixXd A = G.A, B = G.B, C = G.C;
    VectorXd d = VectorXd::Ones(n);
    const double radix = 2.0;
    bool converged = false;
    for (int sweep = 0; sweep < 100 && !converged; ++sweep) {
        converged = true;
        for (Index i = 0; i < n; ++i) {
            double c = 0.0, r = 0.0;
            for (Index k = 0; k < n; ++k)
                if (k != i) {
                    c += std::abs(A(k, i));
                    r += std::abs(A(i, k));
                }
            c += C.col(i).cwiseAbs().sum();
            r += B.row(i).cwiseAbs().sum();
            if (c == 0.0 || r == 0.0) continue;
            double g = r / radix, f = 1.0;
            const double s = c + r;
            while (c < g) {
                f *= radix;
                c *= radix * radix;
            }
            g = r * radix;
            while (c >= g) {
                f /= radix;
                c /= radix * radix;
            }
            if ((c + r) / f < 0.95 * s) {
                converged = false;
                d(i) *= f;
                // x = T xn with T = diag(d): A -> T^-1 A T
                A.col(i) *= f;
                A.row(i) /= f;
                C.col(i) *= f;
                B.row(i) /= f;
            }
        }
    }
    return StateSpace(A, B, C, G.D, G.Ts);
}

namespace {

/// Orthogonal controllability staircase: returns (Q, nc) with Q^T A Q block upper triangular
/// and the first nc states controllable.
std::pair<MatrixXd, Index> controllable_part(const MatrixXd& A, const MatrixXd& B, double tol) {
    const Index n = A.rows();
    MatrixXd Q = MatrixXd::Identity(n, n);
    MatrixXd At = A, Bt = B;
    Index nc = 0;
    MatrixXd Bk = Bt;  // input block for the current step (rows nc..n)
    while (nc < n) {
        const Index rem = n - nc;
        MatrixXd blk = (nc == 0) ? MatrixXd(Bt.bottomRows(rem)) : MatrixXd(Bk);
        if (blk.cols() == 0) break;
        dense::JacobiSVD<MatrixXd> svd(blk, Eigen::ComputeFullU);
        Index r = 0;
        for (Index i = 0; i < svd.singularValues().size(); ++i)
            if (svd.singularValues()(i) > tol) ++r;
        if (r == 0) break;
        // rotate rows nc..n with U^T
        const MatrixXd U = svd.matrixU();
        MatrixXd P = MatrixXd::Identity(n, n);
        P.bottomRightCorner(rem, rem) = U;
        At = P.transpose() * At * P;
        Bt = P.transpose() * Bt;
        Q = Q * P;
        // next input block: A(nc+r.., nc..nc+r)
        const Index nnext = nc + r;
        if (nnext >= n) {
            nc = nnext;
            break;
        }
        Bk = At.block(nnext, nc, n - nnext, r);
        nc = nnext;
    }
    return {Q, nc};
}

}  // namespace

MinrealResult minreal(const StateSpace& G, double rel_tol) {
    MinrealResult res;
    const Index n = G.nx();
    const double eps = std::numeric_limits<double>::epsilon();
    const double rt = rel_tol > 0.0 ? rel_tol : static_cast<double>(std::max<Index>(n, 1)) * eps * 1e3;
    res.tolerance = rt;
    if (n == 0) {
        res.sys = G;
        return res;
    }
    // The rank decisions below compare against the norm of [A B] (resp. [A; C]): on an
    // unscaled stiff realization (poles 1e-6 and 1e9 rad/s, B = [1; 1e9]) the coupling that
    // makes a slow mode controllable falls below tol·‖[A B]‖ and the mode is wrongly removed.
    // The staircase therefore runs on the power-of-two balanced realization (an exact
    // similarity), where such couplings are of the size of the matrix. When nothing is
    // removed, G itself is returned unchanged.
    const StateSpace Gb = balance(G);
    MatrixXd AB(n, n + G.nu());
    AB << Gb.A, Gb.B;
    const double tolc = rt * std::max(AB.norm(), 1e-300);
    auto [Qc, nc] = controllable_part(Gb.A, Gb.B, tolc);
    // When nothing is removed the realization is kept as it is: the staircase basis would only
    // add rounding (it turns structural zeros such as C B = 0 of a relative-degree-3 Q-filter
    // into ~1e-13, which transmission_zeros() then reports as spurious zeros near 1e10).
    const bool keep_c = nc == n;
    MatrixXd A1 = keep_c ? Gb.A : MatrixXd((Qc.transpose() * Gb.A * Qc).topLeftCorner(nc, nc));
    MatrixXd B1 = keep_c ? Gb.B : MatrixXd((Qc.transpose() * Gb.B).topRows(nc));
    MatrixXd C1 = keep_c ? Gb.C : MatrixXd((Gb.C * Qc).leftCols(nc));
    res.removed_uncontrollable = n - nc;
    // observability by duality
    MatrixXd AC(nc + G.ny(), nc);
    AC << A1, C1;
    const double tolo = rt * std::max(AC.norm(), 1e-300);
    auto [Qo, no] = controllable_part(A1.transpose(), C1.transpose(), tolo);
    const bool keep_o = no == nc;
    MatrixXd A2 = keep_o ? A1 : MatrixXd((Qo.transpose() * A1 * Qo).topLeftCorner(no, no));
    MatrixXd B2 = keep_o ? B1 : MatrixXd((Qo.transpose() * B1).topRows(no));
    MatrixXd C2 = keep_o ? C1 : MatrixXd((C1 * Qo).leftCols(no));
    res.removed_unobservable = nc - no;
    if (keep_c && keep_o) {
        res.sys = G;  // minimal already: the caller's realization, untouched
        return res;
    }
    res.sys = StateSpace(A2, B2, C2, G.D, G.Ts);
    return res;
}

namespace {

/// Eigenvalues of the block of A that B does not reach, with minreal()'s tolerance (A, B from
/// the balanced realization, as in minreal()).
VectorXcd unreached_modes(const MatrixXd& A, const MatrixXd& B, double rel_tol) {
    const Index n = A.rows();
    if (n == 0) return VectorXcd(0);
    const double eps = std::numeric_limits<double>::epsilon();
    const double rt = rel_tol > 0.0 ? rel_tol : static_cast<double>(n) * eps * 1e3;
    MatrixXd AB(n, n + B.cols());
    AB << A, B;
    const auto [Q, nc] = controllable_part(A, B, rt * std::max(AB.norm(), 1e-300));
    if (nc == n) return VectorXcd(0);
    const MatrixXd Au = (Q.transpose() * A * Q).bottomRightCorner(n - nc, n - nc);
    return dense::EigenSolver<MatrixXd>(Au, false).eigenvalues();
}

}  // namespace

VectorXcd uncontrollable_modes(const StateSpace& G, double rel_tol) {
    const StateSpace Gb = balance(G);
    return unreached_modes(Gb.A, Gb.B, rel_tol);
}

VectorXcd unobservable_modes(const StateSpace& G, double rel_tol) {
    const StateSpace Gb = balance(G);
    return unreached_modes(Gb.A.transpose(), Gb.C.transpose(), rel_tol);
}

}  // namespace dobshape

namespace dobshape {

StateSpace lft(const StateSpace& P, const StateSpace& K) {
    same_ts(P, K, "lft");
    const Index nu = K.ny(), ny = K.nu();
    if (nu > P.nu() || ny > P.ny())
        throw InvalidArgument("lft: controller is " + dims(K) + " but plant is only " + dims(P));
    const Index nw = P.nu() - nu, nz = P.ny() - ny, n = P.nx(), nk = K.nx();
    const MatrixXd B1 = P.B.leftCols(nw), B2 = P.B.rightCols(nu);
    const MatrixXd C1 = P.C.topRows(nz), C2 = P.C.bottomRows(ny);
    const MatrixXd D11 = P.D.topLeftCorner(nz, nw), D12 = P.D.topRightCorner(nz, nu);
    const MatrixXd D21 = P.D.bottomLeftCorner(ny, nw), D22 = P.D.bottomRightCorner(ny, nu);
    dense::FullPivLU<MatrixXd> lu(MatrixXd::Identity(ny, ny) - D22 * K.D);
    if (!lu.isInvertible() || lu.rcond() < 1e3 * std::numeric_limits<double>::epsilon())
        throw NumericalFailure("lft: I - D22*Dk is singular (the interconnection is ill-posed)");
    const MatrixXd E = lu.inverse();
    // y = E (C2 x + D22 Ck xk + D21 w);  u = Ck xk + Dk y
    MatrixXd Cy(ny, n + nk);
    Cy << E * C2, E * D22 * K.C;
    const MatrixXd Dy = E * D21;
    MatrixXd Cu = K.D * Cy;
    Cu.rightCols(nk) += K.C;
    const MatrixXd Du = K.D * Dy;
    MatrixXd A(n + nk, n + nk);
    A.topLeftCorner(n, n) = P.A;
    A.topRightCorner(n, nk).setZero();
    A.bottomLeftCorner(nk, n).setZero();
    A.bottomRightCorner(nk, nk) = K.A;
    A.topRows(n) += B2 * Cu;
    A.bottomRows(nk) += K.B * Cy;
    MatrixXd B(n + nk, nw);
    B << B1 + B2 * Du, K.B * Dy;
    MatrixXd C = D12 * Cu;
    C.leftCols(n) += C1;
    const MatrixXd D = D11 + D12 * Du;
    return StateSpace(A, B, C, D, P.Ts);
}

}  // namespace dobshape

namespace dobshape {

VectorXcd transmission_zeros(const StateSpace& G) {
    if (G.nu() != G.ny()) throw InvalidArgument("transmission_zeros: system must be square");
    const Index n = G.nx(), m = G.nu();
    if (n == 0) return VectorXcd(0);
    const double eps = std::numeric_limits<double>::epsilon();
    dense::FullPivLU<MatrixXd> lu(G.D);
    if (m > 0 && lu.isInvertible() && lu.rcond() > 1e3 * eps) {
        dense::EigenSolver<MatrixXd> es(G.A - G.B * lu.solve(G.C), false);
        return es.eigenvalues();
    }
    MatrixXd P(n + m, n + m), E = MatrixXd::Zero(n + m, n + m);
    P << G.A, G.B, G.C, G.D;
    E.topLeftCorner(n, n).setIdentity();
    // balance the pencil's state part with the system's own power-of-two scaling
    dense::GeneralizedEigenSolver<MatrixXd> ges(P, E, false);
    std::vector<std::complex<double>> z;
    for (Index i = 0; i < n + m; ++i) {
        const std::complex<double> a = ges.alphas()[i];
        const double b = ges.betas()[i];
        if (std::abs(b) > 1e3 * eps * std::abs(a) && std::abs(b) > 0.0) z.push_back(a / b);
    }
    VectorXcd out(static_cast<Index>(z.size()));
    for (std::size_t i = 0; i < z.size(); ++i) out[static_cast<Index>(i)] = z[i];
    return out;
}

}  // namespace dobshape
