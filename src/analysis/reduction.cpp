#include "analysis/reduction.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "linalg/dense.hpp"
#include "lti/gramians.hpp"
#include "lti/interconnect.hpp"

namespace dobshape {

namespace {

/// L with L Lᵀ = X for a symmetric positive semidefinite X (negative rounding-level
/// eigenvalues clipped to zero, as in hankel_singular_values()).
MatrixXd psd_factor(const MatrixXd& X) {
    dense::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (X + X.transpose()));
    if (es.info() != Eigen::Success) throw NumericalFailure("balanced_reduction: symmetric eigen-decomposition failed");
    return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

struct Balanced {
    StateSpace sys;   // balanced realization of the k states with σ_i above rounding level
    VectorXd hsv;     // all nx Hankel singular values
};

Balanced balanced_realization(const StateSpace& in) {
    if (!in.is_continuous()) throw InvalidArgument("balanced_reduction: continuous-time models only");
    const StateSpace sys = balance(in);
    const Index n = sys.nx();
    Balanced out;
    if (n == 0) {
        out.sys = sys;
        return out;
    }
    if (!sys.is_stable()) throw NumericalFailure("balanced_reduction: the model is not stable (Gramians do not exist)");
    const Gramians g = gramians(sys);
    const MatrixXd Lc = psd_factor(g.P), Lo = psd_factor(g.Q);
    dense::JacobiSVD<MatrixXd> svd(Lo.transpose() * Lc, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const VectorXd s = svd.singularValues();
    out.hsv = s;
    // States with σ_i below n·eps·σ_1 are at rounding level of the square-root product and
    // cannot be balanced (Σ^{-1/2} would amplify noise): they are not kept.
    const double floor = static_cast<double>(n) * std::numeric_limits<double>::epsilon() * (s.size() ? s(0) : 0.0);
    Index k = 0;
    while (k < s.size() && s(k) > floor) ++k;
    const VectorXd isq = s.head(k).cwiseSqrt().cwiseInverse();
    const MatrixXd T = Lc * svd.matrixV().leftCols(k) * isq.asDiagonal();
    const MatrixXd Tl = isq.asDiagonal() * svd.matrixU().leftCols(k).transpose() * Lo.transpose();
    out.sys = StateSpace(Tl * sys.A * T, Tl * sys.B, sys.C * T, sys.D, 0.0);
    return out;
}

StateSpace reduce_balanced(const StateSpace& b, Index r, ReductionMethod method) {
    const Index k = b.nx();
    if (r >= k) return b;
    if (method == ReductionMethod::Truncation)
        return StateSpace(b.A.topLeftCorner(r, r), b.B.topRows(r), b.C.leftCols(r), b.D, 0.0);
    const Index m = k - r;
    const MatrixXd A11 = b.A.topLeftCorner(r, r), A12 = b.A.topRightCorner(r, m), A21 = b.A.bottomLeftCorner(m, r),
                   A22 = b.A.bottomRightCorner(m, m);
    const dense::PartialPivLU<MatrixXd> lu(A22);
    // A22 of a balanced stable model is itself stable (Liu–Anderson), hence nonsingular; a
    // reciprocal condition at rounding level means it is not, to working precision.
    const double rc = 1.0 / (A22.norm() * lu.inverse().norm());
    if (!(rc > 1e3 * std::numeric_limits<double>::epsilon()))
        throw NumericalFailure("balanced_reduction: A22 is singular to working precision (residualization impossible)");
    const MatrixXd X = lu.solve(A21), Y = lu.solve(b.B.bottomRows(m));
    return StateSpace(A11 - A12 * X, b.B.topRows(r) - A12 * Y, b.C.leftCols(r) - b.C.rightCols(m) * X,
                      b.D - b.C.rightCols(m) * Y, 0.0);
}

}  // namespace

Index hsv_order(const VectorXd& hsv, double rel_tol) {
    if (hsv.size() == 0) return 0;
    Index k = 0;
    while (k < hsv.size() && hsv(k) > rel_tol * hsv(0)) ++k;
    return k;
}

ReductionResult balanced_reduction(const StateSpace& sys, Index r, ReductionMethod method) {
    if (r < 0 || r > sys.nx())
        throw InvalidArgument("balanced_reduction: order " + std::to_string(r) + " outside [0, " +
                              std::to_string(sys.nx()) + "]");
    const Balanced b = balanced_realization(sys);
    ReductionResult res;
    res.hsv = b.hsv;
    res.method = method;
    res.sys = reduce_balanced(b.sys, std::min(r, b.sys.nx()), method);
    res.order = res.sys.nx();
    for (Index i = res.order; i < b.hsv.size(); ++i) res.tail_sum += b.hsv(i);
    res.error_bound = 2.0 * res.tail_sum;
    return res;
}

ReductionResult minimal_realization(const StateSpace& sys, double hsv_rel_tol, double staircase_tol) {
    if (!(hsv_rel_tol > 0.0 && hsv_rel_tol < 1.0))
        throw InvalidArgument("minimal_realization: hsv_rel_tol must lie in (0, 1)");
    const MinrealResult mr = minreal(sys, staircase_tol);
    ReductionResult res;
    res.staircase_removed = mr.removed_uncontrollable + mr.removed_unobservable;
    res.staircase_tolerance = mr.tolerance;
    res.tolerance = hsv_rel_tol;
    if (!mr.sys.is_continuous() || !mr.sys.is_stable()) {
        res.sys = mr.sys;
        res.order = mr.sys.nx();
        return res;
    }
    const Balanced b = balanced_realization(mr.sys);
    res.hsv = b.hsv;
    const Index r = std::min(hsv_order(b.hsv, hsv_rel_tol), b.sys.nx());
    res.sys = reduce_balanced(b.sys, r, ReductionMethod::Truncation);
    res.order = res.sys.nx();
    for (Index i = res.order; i < b.hsv.size(); ++i) res.tail_sum += b.hsv(i);
    res.error_bound = 2.0 * res.tail_sum;
    return res;
}

}  // namespace dobshape
