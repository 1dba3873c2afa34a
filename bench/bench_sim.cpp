// Time-domain benchmarks: the 10 s, 40 kHz run of Sec. 4 (400 000 steps) of the full loop with
// the DOB (reading (b)), the disturbance streamed from its generator (no per-step storage),
// output recorded every 100th sample (4 000 columns kept).
#include "bench.hpp"
#include "time_study.hpp"

using namespace dobshape;

DOBSHAPE_BENCH(sim_400k) {
    static const SampledDataLoop loop = paper::sampled_loop(paper::LoopCase::Classical);
    static LowFrequencyDisturbance dist(paper::disturbance_spec(2.0));
    dist.reset();
    const ExogenousInputs w = [](Index, Eigen::Ref<VectorXd> r, Eigen::Ref<VectorXd> d) {
        r(0) = paper::kTrackPitch;
        d(0) = dist.next();
    };
    const SimulationRecord rec = loop.simulate(dist.samples(), w, 100);
    bench::keep(rec);
}

// The same run without the disturbance generator: the recursion alone.
DOBSHAPE_BENCH(sim_400k_recursion_only) {
    static const SampledDataLoop loop = paper::sampled_loop(paper::LoopCase::Classical);
    const ExogenousInputs w = [](Index, Eigen::Ref<VectorXd> r, Eigen::Ref<VectorXd> d) {
        r(0) = paper::kTrackPitch;
        d(0) = 0.0;
    };
    const SimulationRecord rec = loop.simulate(400000, w, 100);
    bench::keep(rec);
}
