#include "sim/sampled_data.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "linalg/dense.hpp"
#include "lti/discretize.hpp"

namespace dobshape {

namespace {

Index kept_samples(Index steps, Index decimation) { return (steps + decimation - 1) / decimation; }

void check_run(Index steps, Index decimation, const char* who) {
    if (steps < 1) throw InvalidArgument(std::string(who) + ": steps must be >= 1");
    if (decimation < 1) throw InvalidArgument(std::string(who) + ": decimation must be >= 1");
}

SimulationRecord make_record(Index ny, Index nu, Index kept) {
    SimulationRecord rec;
    rec.t.resize(static_cast<std::size_t>(kept));
    rec.y.resize(ny, kept);
    rec.u.resize(nu, kept);
    rec.r.resize(ny, kept);
    rec.d.resize(ny, kept);
    return rec;
}

/// Writes kept sample j of a record: the time and the four signals (y, u as Eigen expressions,
/// e.g. a segment of the output vector).
template <class Y, class U>
void store_sample(SimulationRecord& rec, Index j, double t, const Y& y, const U& u, const VectorXd& r, const VectorXd& d) {
    rec.t[static_cast<std::size_t>(j)] = t;
    rec.y.col(j) = y;
    rec.u.col(j) = u;
    rec.r.col(j) = r;
    rec.d.col(j) = d;
}

}  // namespace

SampledDataLoop::SampledDataLoop(const StateSpace& plant, const StateSpace& controller) {
    if (!plant.is_continuous()) throw InvalidArgument("SampledDataLoop: the plant must be continuous");
    if (controller.is_continuous()) throw InvalidArgument("SampledDataLoop: the controller must be discrete");
    if (plant.D.cwiseAbs().maxCoeff() != 0.0)
        throw InvalidArgument("SampledDataLoop: the plant must be strictly proper (D = 0)");
    if (controller.nu() != 2 * plant.ny() || controller.ny() != plant.nu())
        throw InvalidArgument("SampledDataLoop: the controller must map [r; y] to u");
    Pd_ = c2d_zoh(plant, controller.Ts);
    Kd_ = controller;
    build_fast_recursion();
}

void SampledDataLoop::build_fast_recursion() {
    const StateSpace cl = closed_loop();
    const Index n = cl.nx();
    Bt_ = cl.B;
    Ct_ = cl.C;
    Dcl_ = cl.D;
    Adense_ = cl.A;
    modal_ = false;
    if (n == 0 || !cl.A.allFinite()) return;
    dense::EigenSolver<MatrixXd> es(cl.A, true);
    if (es.info() != Eigen::Success) return;
    const VectorXcd lam = es.eigenvalues();
    const MatrixXcd V = es.eigenvectors();
    // Real modal basis: real eigenvectors first, then [Re v | Im v] of each pair with Im λ > 0.
    std::vector<Index> real_idx, pair_idx;
    for (Index i = 0; i < n; ++i) {
        if (lam(i).imag() == 0.0) real_idx.push_back(i);
        else if (lam(i).imag() > 0.0) pair_idx.push_back(i);
    }
    const auto nr = static_cast<Index>(real_idx.size()), np = static_cast<Index>(pair_idx.size());
    if (nr + 2 * np != n) return;  // unpaired complex eigenvalue: keep the dense form
    MatrixXd T(n, n), At = MatrixXd::Zero(n, n);
    VectorXd lr(nr), a(np), b(np);
    for (Index i = 0; i < nr; ++i) {
        const Index e = real_idx[static_cast<std::size_t>(i)];
        T.col(i) = V.col(e).real();
        lr(i) = lam(e).real();
        At(i, i) = lr(i);
    }
    for (Index i = 0; i < np; ++i) {
        const Index e = pair_idx[static_cast<std::size_t>(i)];
        // The eigenvector's phase is free: rotate v = x + jy by e^{jφ} so that its real and
        // imaginary parts are orthogonal (tan 2φ = −2 x·y / (|x|² − |y|²)); else they may be
        // nearly parallel and the real basis needlessly ill-conditioned.
        const VectorXd x = V.col(e).real(), y = V.col(e).imag();
        const double phi = 0.5 * std::atan2(-2.0 * x.dot(y), x.squaredNorm() - y.squaredNorm());
        const double c = std::cos(phi), sn = std::sin(phi);
        T.col(nr + i) = c * x - sn * y;
        T.col(nr + np + i) = sn * x + c * y;
        a(i) = lam(e).real();
        b(i) = lam(e).imag();
        // A [vr vi] = [vr vi] [a b; -b a]
        At(nr + i, nr + i) = a(i);
        At(nr + i, nr + np + i) = b(i);
        At(nr + np + i, nr + i) = -b(i);
        At(nr + np + i, nr + np + i) = a(i);
    }
    // Normalize the columns (the basis conditioning is then judged fairly); the two columns of
    // a pair share one factor, which keeps their block [a b; -b a].
    for (Index j = 0; j < nr; ++j) {
        const double cn = T.col(j).norm();
        if (!(cn > 0.0)) return;
        T.col(j) /= cn;
    }
    for (Index i = 0; i < np; ++i) {
        const double cn = std::hypot(T.col(nr + i).norm(), T.col(nr + np + i).norm());
        if (!(cn > 0.0)) return;
        T.col(nr + i) /= cn;
        T.col(nr + np + i) /= cn;
    }
    // κ(T) ≤ 1e6 keeps the added rounding below ~1e6·eps ≈ 2e-10 relative (see the header).
    const dense::JacobiSVD<MatrixXd> svd(T);
    const VectorXd sv = svd.singularValues();
    if (!(sv(n - 1) > 0.0) || sv(0) / sv(n - 1) > 1e6) return;
    // Residual of A T = T Ã must be at rounding level: 100·n·eps·‖A‖·‖T‖ (backward error of the
    // eigen-decomposition, with a margin of 100 for the accumulation over n terms).
    const double eps = std::numeric_limits<double>::epsilon();
    const double res = (cl.A * T - T * At).norm();
    if (!(res <= 100.0 * static_cast<double>(n) * eps * cl.A.norm() * sv(0))) return;
    const dense::PartialPivLU<MatrixXd> lu(T);
    Bt_ = lu.solve(cl.B);
    Ct_ = cl.C * T;
    lam_ = lr;
    pa_ = a;
    pb_ = b;
    nr_ = nr;
    npair_ = np;
    modal_ = true;
}

StateSpace SampledDataLoop::closed_loop() const {
    const Index np = Pd_.nx(), nc = Kd_.nx(), ny = Pd_.ny(), nu = Pd_.nu();
    const MatrixXd Dr = Kd_.D.leftCols(ny), Dy = Kd_.D.rightCols(ny);
    const MatrixXd Br = Kd_.B.leftCols(ny), By = Kd_.B.rightCols(ny);
    // y = Cp xp + d;  u = Cc xc + Dr r + Dy (Cp xp + d)
    MatrixXd A(np + nc, np + nc), B(np + nc, 2 * ny), C(ny + nu, np + nc), D(ny + nu, 2 * ny);
    A << Pd_.A + Pd_.B * Dy * Pd_.C, Pd_.B * Kd_.C, By * Pd_.C, Kd_.A;
    B << Pd_.B * Dr, Pd_.B * Dy, Br, By;
    C << Pd_.C, MatrixXd::Zero(ny, nc), Dy * Pd_.C, Kd_.C;
    D << MatrixXd::Zero(ny, ny), MatrixXd::Identity(ny, ny), Dr, Dy;
    return StateSpace(A, B, C, D, Kd_.Ts);
}

SimulationRecord SampledDataLoop::simulate(Index steps, const ExogenousInputs& w, Index decimation) const {
    check_run(steps, decimation, "SampledDataLoop::simulate");
    const Index n = Bt_.rows(), ny = Pd_.ny(), nu = Pd_.nu(), m = 2 * ny;
    SimulationRecord rec = make_record(ny, nu, kept_samples(steps, decimation));
    // all work vectors allocated once
    VectorXd z = VectorXd::Zero(n), z_next(n), in(m), out(ny + nu), bw(n), r(ny), d(ny);
    const double Ts = Kd_.Ts;
    const Index nr = nr_, np = npair_;
    const double* lr = lam_.data();
    const double* pa = pa_.data();
    const double* pb = pb_.data();
    Index j = 0, next_rec = 0;
    for (Index k = 0; k < steps; ++k) {
        w(k, r, d);
        in.head(ny) = r;
        in.tail(ny) = d;
        if (k == next_rec) {
            out.noalias() = Ct_ * z;
            out.noalias() += Dcl_ * in;
            store_sample(rec, j, static_cast<double>(k) * Ts, out.head(ny), out.tail(nu), r, d);
            ++j;
            next_rec += decimation;
        }
        if (modal_ && m == 2) {
            // SISO loop (inputs r, d): the input term fused into the block updates; same
            // operations in the same order as the general branch below.
            double* zz = z.data();
            const double* b0 = Bt_.data();
            const double* b1 = b0 + n;
            const double i0 = in(0), i1 = in(1);
            for (Index i = 0; i < nr; ++i) zz[i] = lr[i] * zz[i] + (b0[i] * i0 + b1[i] * i1);
            double* P = zz + nr;
            double* Q = zz + nr + np;
            const double *b0P = b0 + nr, *b1P = b1 + nr, *b0Q = b0 + nr + np, *b1Q = b1 + nr + np;
            for (Index i = 0; i < np; ++i) {
                const double p = P[i], q = Q[i];
                P[i] = pa[i] * p + pb[i] * q + (b0P[i] * i0 + b1P[i] * i1);
                Q[i] = pa[i] * q - pb[i] * p + (b0Q[i] * i0 + b1Q[i] * i1);
            }
        } else if (modal_) {
            double* zz = z.data();
            double* bb = bw.data();
            const double* bt = Bt_.data();  // column-major: column c is contiguous
            for (Index i = 0; i < n; ++i) bb[i] = bt[i] * in(0);
            for (Index c = 1; c < m; ++c) {
                const double* col = bt + c * n;
                const double ic = in(c);
                for (Index i = 0; i < n; ++i) bb[i] += col[i] * ic;
            }
            for (Index i = 0; i < nr; ++i) zz[i] = lr[i] * zz[i] + bb[i];
            double* P = zz + nr;
            double* Q = zz + nr + np;
            const double* bP = bb + nr;
            const double* bQ = bb + nr + np;
            for (Index i = 0; i < np; ++i) {
                const double p = P[i], q = Q[i];
                P[i] = pa[i] * p + pb[i] * q + bP[i];
                Q[i] = pa[i] * q - pb[i] * p + bQ[i];
            }
        } else {
            z_next.noalias() = Adense_ * z;
            z_next.noalias() += Bt_ * in;
            z.swap(z_next);
        }
    }
    return rec;
}

SimulationRecord SampledDataLoop::simulate_reference(Index steps, const ExogenousInputs& w, Index decimation) const {
    check_run(steps, decimation, "SampledDataLoop::simulate_reference");
    const Index np = Pd_.nx(), nc = Kd_.nx(), ny = Pd_.ny(), nu = Pd_.nu();
    SimulationRecord rec = make_record(ny, nu, kept_samples(steps, decimation));
    // all work vectors allocated once
    VectorXd xp = VectorXd::Zero(np), xp_next(np), xc = VectorXd::Zero(nc), xc_next(nc);
    VectorXd v(2 * ny), u(nu), r(ny), d(ny);
    const double Ts = Kd_.Ts;
    Index j = 0;
    for (Index k = 0; k < steps; ++k) {
        w(k, r, d);
        v.head(ny) = r;
        v.tail(ny).noalias() = Pd_.C * xp;
        v.tail(ny) += d;
        u.noalias() = Kd_.C * xc;
        u.noalias() += Kd_.D * v;
        if (k % decimation == 0) {
            store_sample(rec, j, static_cast<double>(k) * Ts, v.tail(ny), u, r, d);
            ++j;
        }
        xc_next.noalias() = Kd_.A * xc;
        xc_next.noalias() += Kd_.B * v;
        xp_next.noalias() = Pd_.A * xp;
        xp_next.noalias() += Pd_.B * u;
        xc.swap(xc_next);
        xp.swap(xp_next);
    }
    return rec;
}

SimulationRecord simulate_continuous_loop(const StateSpace& cl, Index ny, double Ts, Index steps, const ExogenousInputs& w,
                                          Index decimation, Index substeps) {
    check_run(steps, decimation, "simulate_continuous_loop");
    if (!cl.is_continuous()) throw InvalidArgument("simulate_continuous_loop: the closed loop must be continuous");
    if (ny < 1 || cl.nu() != 2 * ny || cl.ny() <= ny)
        throw InvalidArgument("simulate_continuous_loop: the loop must have inputs [r; d] and outputs [y; u]");
    if (!std::isfinite(Ts) || Ts <= 0.0) throw InvalidArgument("simulate_continuous_loop: Ts must be finite and positive");
    if (substeps < 1) throw InvalidArgument("simulate_continuous_loop: substeps must be >= 1");
    const StateSpace Ld = c2d_zoh(cl, Ts / static_cast<double>(substeps));
    const Index n = Ld.nx(), nu = cl.ny() - ny;
    SimulationRecord rec = make_record(ny, nu, kept_samples(steps, decimation));
    VectorXd x = VectorXd::Zero(n), x_next(n), in(2 * ny), out(cl.ny()), r(ny), d(ny);
    Index j = 0;
    for (Index k = 0; k < steps; ++k) {
        w(k, r, d);
        in << r, d;
        if (k % decimation == 0) {
            out.noalias() = Ld.C * x;
            out.noalias() += Ld.D * in;
            store_sample(rec, j, static_cast<double>(k) * Ts, out.head(ny), out.tail(nu), r, d);
            ++j;
        }
        for (Index s = 0; s < substeps; ++s) {
            x_next.noalias() = Ld.A * x;
            x_next.noalias() += Ld.B * in;
            x.swap(x_next);
        }
    }
    return rec;
}

}  // namespace dobshape
