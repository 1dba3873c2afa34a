#include "lti/hidden_modes.hpp"

#include <algorithm>
#include <limits>

#include "linalg/dense.hpp"
#include "lti/interconnect.hpp"

namespace dobshape {

namespace {

double dc_point(const StateSpace& G) { return G.is_continuous() ? 0.0 : 1.0; }

double default_tol(Index n, double rel_tol) {
    const double eps = std::numeric_limits<double>::epsilon();
    return rel_tol > 0.0 ? rel_tol : static_cast<double>(std::max<Index>(n, 1)) * eps * 1e3;
}

/// [A − λ₀I; C] (stack_below) or [A − λ₀I, B].
MatrixXd pbh_matrix(const StateSpace& G, bool observability) {
    const Index n = G.nx();
    const MatrixXd Al = G.A - dc_point(G) * MatrixXd::Identity(n, n);
    if (observability) {
        MatrixXd M(n + G.ny(), n);
        M << Al, G.C;
        return M;
    }
    MatrixXd M(n, n + G.nu());
    M << Al, G.B;
    return M;
}

/// One level of removal on the observability side (observability = true: right singular
/// vectors of [A − λ₀I; C]) or the controllability side (left singular vectors of
/// [A − λ₀I, B]). Returns the number of states removed (0: none, G unchanged) and updates
/// the backward error.
Index remove_one_level(StateSpace& G, bool observability, double rel_tol, double& backward) {
    const Index n = G.nx();
    if (n == 0) return 0;
    const MatrixXd M = pbh_matrix(G, observability);
    const double scale = M.norm();
    if (!(scale > 0.0)) {
        // A = λ₀I and C = 0 (resp. B = 0): every state is hidden
        G = StateSpace(MatrixXd(0, 0), MatrixXd(0, G.nu()), MatrixXd(G.ny(), 0), G.D, G.Ts);
        return n;
    }
    const dense::JacobiSVD<MatrixXd> svd(M, observability ? Eigen::ComputeFullV : Eigen::ComputeFullU);
    const VectorXd& s = svd.singularValues();  // n values, decreasing
    Index k = 0;
    while (k < n && s(n - 1 - k) <= rel_tol * scale) ++k;
    if (k == 0) return 0;
    backward = std::max(backward, s(n - k) / scale);
    // the kept directions: the first n − k singular vectors (orthonormal)
    const MatrixXd Vr = observability ? MatrixXd(svd.matrixV().leftCols(n - k)) : MatrixXd(svd.matrixU().leftCols(n - k));
    G = StateSpace(Vr.transpose() * G.A * Vr, Vr.transpose() * G.B, G.C * Vr, G.D, G.Ts);
    return k;
}

double relative_sigma_min(const MatrixXd& M) {
    const double scale = M.norm();
    if (!(scale > 0.0)) return 0.0;
    const VectorXd s = dense::JacobiSVD<MatrixXd>(M).singularValues();
    return s(s.size() - 1) / scale;
}

}  // namespace

DcPbh dc_pbh(const StateSpace& G) {
    DcPbh r;
    if (G.nx() == 0) return r;
    const StateSpace Gb = balance(G);
    r.observability = relative_sigma_min(pbh_matrix(Gb, true));
    r.controllability = relative_sigma_min(pbh_matrix(Gb, false));
    return r;
}

//! [remove_dc_hidden_modes]
DcReduction remove_dc_hidden_modes(const StateSpace& G, double rel_tol) {
    DcReduction res;
    res.tolerance = default_tol(G.nx(), rel_tol);
    StateSpace Gr = balance(G);  // exact similarity (powers of two): rank decisions on comparable rows
    for (bool obs : {true, false}) {
        Index& removed = obs ? res.removed_unobservable : res.removed_uncontrollable;
        // one Jordan level per pass; at most n passes
        for (Index pass = 0, k = 1; k > 0 && pass <= G.nx(); ++pass) {
            k = remove_one_level(Gr, obs, res.tolerance, res.backward_error);
            removed += k;
        }
    }
    // nothing hidden: the caller's realization, untouched (bit for bit)
    res.sys = (res.removed_unobservable + res.removed_uncontrollable == 0) ? G : Gr;
    return res;
}
//! [remove_dc_hidden_modes]

}  // namespace dobshape
