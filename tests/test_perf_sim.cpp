// The fast (modal-coordinate) recursion of SampledDataLoop::simulate() against the plain
// sequential recursion simulate_reference(), on the paper's 40 kHz loops.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "time_study.hpp"

using namespace dobshape;

namespace {

double max_rel_diff(const MatrixXd& a, const MatrixXd& b) {
    return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("modal fast recursion agrees with the sequential recursion on the paper's loops", "[time][sim]") {
    // 1 s of the Sec. 4 scenario (40 000 steps) with the disturbance, every case and every
    // discretization; decimation 7 exercises the recording schedule.
    LowFrequencyDisturbance gen(paper::disturbance_spec(2.0));
    const std::vector<double> d = gen.generate();
    paper::Scenario s;
    s.disturbance = &d;
    s.steps = 40000;
    for (auto c : {paper::LoopCase::NoDob, paper::LoopCase::InnerLoop, paper::LoopCase::Classical})
        for (auto m : {paper::ControllerDiscretization::ResidualizeTustin, paper::ControllerDiscretization::Tustin,
                       paper::ControllerDiscretization::Zoh}) {
            const SampledDataLoop loop = paper::sampled_loop(c, m);
            CAPTURE(paper::to_string(c), paper::to_string(m));
            // the paper's loops have well-conditioned modal bases (κ ≈ 1e2–1e4)
            CHECK(loop.uses_modal_form());
            const ExogenousInputs w = paper::scenario_inputs(s);
            const SimulationRecord a = loop.simulate(s.steps, w, 7), b = loop.simulate_reference(s.steps, w, 7);
            REQUIRE(a.kept() == b.kept());
            REQUIRE(a.kept() == (s.steps + 6) / 7);
            CHECK(a.t == b.t);
            CHECK(a.r == b.r);
            CHECK(a.d == b.d);
            // κ(T) ≤ 1e6 bounds the added rounding by ~1e6·eps ≈ 2e-10 relative (header of
            // sampled_data.hpp); measured ≈ 1e-13.
            CHECK(max_rel_diff(a.y, b.y) <= 2e-10);
            CHECK(max_rel_diff(a.u, b.u) <= 2e-10);
        }
}

TEST_CASE("fast recursion falls back to the dense closed loop for a defective closed-loop matrix", "[time][sim]") {
    // plant 1/s² (ZOH) with a zero controller: the closed loop is the double integrator, a
    // Jordan block at z = 1 (no modal basis); the record must still match the reference.
    const StateSpace P((MatrixXd(2, 2) << 0.0, 1.0, 0.0, 0.0).finished(), (MatrixXd(2, 1) << 0.0, 1.0).finished(),
                       (MatrixXd(1, 2) << 1.0, 0.0).finished(), MatrixXd::Zero(1, 1));
    const StateSpace K(MatrixXd::Zero(1, 1), MatrixXd::Zero(1, 2), MatrixXd::Zero(1, 1),
                       (MatrixXd(1, 2) << 1.0, 0.0).finished(), 1e-3);  // u = r
    const SampledDataLoop loop(P, K);
    CHECK_FALSE(loop.uses_modal_form());
    const ExogenousInputs w = [](Index k, Eigen::Ref<VectorXd> r, Eigen::Ref<VectorXd> dd) {
        r(0) = 1.0;
        dd(0) = 1e-3 * static_cast<double>(k % 5);
    };
    const SimulationRecord a = loop.simulate(1000, w, 3), b = loop.simulate_reference(1000, w, 3);
    // same dense products in a different association: rounding only, 1e3 steps × eps × growth
    CHECK(max_rel_diff(a.y, b.y) <= 1e-12);
    CHECK(max_rel_diff(a.u, b.u) <= 1e-12);
}
