#include "sim/sampled_data.hpp"

#include <cmath>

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
            rec.t[static_cast<std::size_t>(j)] = static_cast<double>(k) * Ts;
            rec.y.col(j) = v.tail(ny);
            rec.u.col(j) = u;
            rec.r.col(j) = r;
            rec.d.col(j) = d;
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
            rec.t[static_cast<std::size_t>(j)] = static_cast<double>(k) * Ts;
            rec.y.col(j) = out.head(ny);
            rec.u.col(j) = out.tail(nu);
            rec.r.col(j) = r;
            rec.d.col(j) = d;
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
