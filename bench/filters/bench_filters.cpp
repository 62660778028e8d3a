// SPDX-License-Identifier: MIT
// Time per update of RobustTwoStageEkf (default and paper()), TwoStageEkf (geometric and literal),
// SingleEkf and Madgwick, in one run so that the paper's cost claim (two-stage: 652 multiplications
// against 857 for the single 6×4 EKF) and the price of the robust additions can be checked as ratios on
// the same machine. Inputs come from a precomputed simulated trace, so only the update is timed.
#include <benchmark/benchmark.h>

#include <vector>

#include "mocap/clients/simulated_motion.hpp"
#include "mocap/filters/madgwick.hpp"
#include "mocap/filters/robust_two_stage_ekf.hpp"
#include "mocap/filters/single_ekf.hpp"
#include "mocap/filters/two_stage_ekf.hpp"

namespace mocap::filters {
namespace {

/// 40 s of motion at 100 Hz with noise: 9D samples, or 6D with the magnetometer removed.
const std::vector<ImuSample>& samples(bool with_mag) {
  static const auto make = [](bool mag) {
    test::MotionSpec spec;
    spec.trajectory = test::wobble(Quat(1.0, 0.0, 0.0, 0.0), Eigen::Vector3d(0.8, 0.5, 1.5),
                                   Eigen::Vector3d(0.3, 0.21, 0.13));
    spec.duration_s = 40.0;
    spec.with_mag = mag;
    spec.gyro_noise = 0.01;
    spec.accel_noise = 0.1;
    spec.mag_noise = 0.5;
    return test::simulate(spec).samples;
  };
  static const std::vector<ImuSample> nine_d = make(true);
  static const std::vector<ImuSample> six_d = make(false);
  return with_mag ? nine_d : six_d;
}

/// Feeds the trace over and over. The filter is initialised on sample 0 and its state saved; at each
/// wrap the state is restored, so every pass sees increasing stamps and repeats the same work.
template <class Filter, class Params>
void run_updates(benchmark::State& bench, const Params& params, bool with_mag) {
  const std::vector<ImuSample>& trace = samples(with_mag);
  Filter filter(params);
  filter.update(trace.front());
  const auto start = filter.state();
  std::size_t i = 1;
  for (auto _ : bench) {
    filter.update(trace[i]);
    benchmark::DoNotOptimize(filter.state().q_StoE.data());
    if (++i == trace.size()) {
      filter.set_state(start);
      i = 1;
    }
  }
  bench.SetItemsProcessed(bench.iterations());
}

TwoStageEkfParams two_stage(Decoupling decoupling) {
  TwoStageEkfParams p = TwoStageEkfParams::paper();
  p.decoupling = decoupling;
  return p;
}

RobustTwoStageEkfParams robust(bool use_mag) {
  RobustTwoStageEkfParams p;
  p.use_mag = use_mag;
  return p;
}

void robust_two_stage_9d(benchmark::State& s) { run_updates<RobustTwoStageEkf>(s, robust(true), true); }
void robust_two_stage_paper_9d(benchmark::State& s) {
  run_updates<RobustTwoStageEkf>(s, RobustTwoStageEkfParams::paper(), true);
}
void two_stage_geometric_9d(benchmark::State& s) {
  run_updates<TwoStageEkf>(s, two_stage(Decoupling::kGeometric), true);
}
void two_stage_literal_9d(benchmark::State& s) {
  run_updates<TwoStageEkf>(s, two_stage(Decoupling::kLiteral), true);
}
void single_ekf_9d(benchmark::State& s) { run_updates<SingleEkf>(s, SingleEkfParams{}, true); }
void madgwick_9d(benchmark::State& s) { run_updates<Madgwick>(s, MadgwickParams{}, true); }
void robust_two_stage_6d(benchmark::State& s) { run_updates<RobustTwoStageEkf>(s, robust(false), false); }
void two_stage_geometric_6d(benchmark::State& s) {
  run_updates<TwoStageEkf>(s, two_stage(Decoupling::kGeometric), false);
}
void two_stage_literal_6d(benchmark::State& s) {
  run_updates<TwoStageEkf>(s, two_stage(Decoupling::kLiteral), false);
}
void single_ekf_6d(benchmark::State& s) { run_updates<SingleEkf>(s, SingleEkfParams{}, false); }
void madgwick_6d(benchmark::State& s) { run_updates<Madgwick>(s, MadgwickParams{}, false); }

BENCHMARK(robust_two_stage_9d);
BENCHMARK(robust_two_stage_paper_9d);
BENCHMARK(two_stage_geometric_9d);
BENCHMARK(two_stage_literal_9d);
BENCHMARK(single_ekf_9d);
BENCHMARK(madgwick_9d);
BENCHMARK(robust_two_stage_6d);
BENCHMARK(two_stage_geometric_6d);
BENCHMARK(two_stage_literal_6d);
BENCHMARK(single_ekf_6d);
BENCHMARK(madgwick_6d);

}  // namespace
}  // namespace mocap::filters
