// Motion planning (seed §3.3.1, issue 11): query times of RRT-Connect, RRT and PRM on the unit tests'
// problem (tests/unit/arm_box_scene.hpp: the right arm's 7 DoF reaching from the side to straight
// forward past a box that blocks the straight swing), and the PRM roadmap's construction. Each
// iteration plans with another seed, so the figures are over the planners' random choices; every
// search ends by finding its path (the bounds are far above what any seed needs).
//
// `--ompl-harness=PREFIX` (with `--ompl-harness-runs=N`, default 20, and `--ompl-harness-time=S`,
// default 5 s a run) first runs OMPL's own benchmark harness on the examples' reaches
// (bench_reach_scenes.cpp), writing PREFIX-<example>.log for ompl_benchmark_statistics.py, then the
// Google benchmarks as usual: both in one run of bench_planning.
#include "arm_box_scene.hpp"
#include "example_reaches.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

using namespace veritas::sim;
using namespace veritas::sim::test_scene;

namespace {

/// One query per iteration from a fresh planner (for PRM: its roadmap built before the clock runs).
void BM_Query(benchmark::State& state, PlannerKind kind, bool smooth = true) {
  const ArmModel m = reach_scene();
  std::uint64_t seed = 0;
  double waypoints = 0, raw = 0;
  std::vector<double> ms, search_ms;
  for (auto _ : state) {
    state.PauseTiming();
    MotionPlannerSettings settings = settings_for(kind, seed++);
    settings.smooth = smooth;
    MotionPlanner planner(m.space, m.validity(), settings);
    planner.grow_roadmap(0);  // PRM: the 300-milestone roadmap, untimed
    state.ResumeTiming();
    const PlanResult r = planner.plan(zeros(), forward_reach(), "forward");
    if (!r.solved()) throw std::runtime_error(r.reason);
    waypoints += static_cast<double>(r.waypoints.size());
    raw += static_cast<double>(r.raw_waypoints);
    ms.push_back(1e3 * (r.planning_time_s + r.simplify_time_s));
    search_ms.push_back(1e3 * r.planning_time_s);
  }
  std::sort(search_ms.begin(), search_ms.end());
  state.counters["search_median_ms"] = search_ms[search_ms.size() / 2];
  std::sort(ms.begin(), ms.end());
  state.counters["median_ms"] = ms[ms.size() / 2];
  state.counters["max_ms"] = ms.back();
  state.counters["waypoints"] = benchmark::Counter(waypoints, benchmark::Counter::kAvgIterations);
  state.counters["raw_waypoints"] = benchmark::Counter(raw, benchmark::Counter::kAvgIterations);
}
// At least 20 seeds each (Google Benchmark's min_time may ask for more); median and max over them.
BENCHMARK_CAPTURE(BM_Query, rrt_connect, PlannerKind::RrtConnect)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK_CAPTURE(BM_Query, rrt_connect_shortcuts_only, PlannerKind::RrtConnect, false)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK_CAPTURE(BM_Query, rrt, PlannerKind::Rrt)->Unit(benchmark::kMillisecond)->Iterations(20);
BENCHMARK_CAPTURE(BM_Query, prm, PlannerKind::Prm)->Unit(benchmark::kMillisecond)->Iterations(20);

/// PRM: a second query on the same roadmap (what a later run or repetition would pay).
void BM_PrmReusedRoadmapQuery(benchmark::State& state) {
  const ArmModel m = reach_scene();
  MotionPlanner planner(m.space, m.validity(), settings_for(PlannerKind::Prm, 1));
  if (!planner.plan(zeros(), forward_reach()).solved()) throw std::runtime_error("first PRM query failed");
  std::vector<double> start = zeros(), goal = forward_reach();
  int k = 0;
  for (auto _ : state) {
    start[5] = 0.01 * (k % 20);  // another wrist posture each time: new start and goal milestones
    goal[3] = 0.3 + 0.01 * (k++ % 20);
    const PlanResult r = planner.plan(start, goal, "forward");
    if (!r.solved()) throw std::runtime_error(r.reason);
  }
  state.counters["roadmap_vertices"] = static_cast<double>(planner.roadmap_vertices());
}
BENCHMARK(BM_PrmReusedRoadmapQuery)->Unit(benchmark::kMillisecond);

/// PRM: building the roadmap (milestones: the argument).
void BM_PrmRoadmap(benchmark::State& state) {
  const ArmModel m = reach_scene();
  std::uint64_t seed = 0;
  double edges = 0;
  for (auto _ : state) {
    MotionPlannerSettings settings = settings_for(PlannerKind::Prm, seed++);
    settings.prm_initial_samples = static_cast<int>(state.range(0));
    MotionPlanner planner(m.space, m.validity(), settings);
    planner.grow_roadmap(0);
    edges += static_cast<double>(planner.roadmap_edges());
  }
  state.counters["edges"] = benchmark::Counter(edges, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_PrmRoadmap)->Arg(300)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  // Our flags out of argv before Google Benchmark sees it (it rejects flags it does not know).
  std::string harness_prefix;
  int harness_runs = 20;
  double harness_time_s = 5.0;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&a](std::string_view flag) { return std::string(a.substr(flag.size())); };
    try {
      if (a.starts_with("--ompl-harness=")) harness_prefix = value("--ompl-harness=");
      else if (a.starts_with("--ompl-harness-runs=")) harness_runs = std::stoi(value("--ompl-harness-runs="));
      else if (a.starts_with("--ompl-harness-time=")) harness_time_s = std::stod(value("--ompl-harness-time="));
      else rest.push_back(argv[i]);
    } catch (const std::exception&) {
      std::fprintf(stderr, "bench_planning: bad value in %s\n", argv[i]);
      return 2;
    }
  }
  if (!harness_prefix.empty() && veritas::bench::run_example_ompl_harness(harness_prefix, harness_runs, harness_time_s) != 0) return 1;
  int rest_argc = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_argc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_argc, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
