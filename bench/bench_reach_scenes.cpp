// Motion planning on the bundled examples' reaches (issue 11): the automotive handle design's reach
// and the same reach with the steering wheel (automotive-handle-wheel), for the fully capable user,
// planned as a run plans them: on the run's planning world (PlanningWorld: the example's scene and
// the seated avatar, ODE queries), with the run's settings (SimulationParameters::
// default_run_planning: shortcuts, no smoothing), from the initial posture to the IK goal at the
// handle's grip, the hand allowed on the handle. Each iteration: a fresh planner and another seed.
#include "example_reaches.hpp"
#include "veritas/api/examples.hpp"
#include "veritas/api/job_document.hpp"
#include "veritas/sim/ik_manager.hpp"
#include "veritas/sim/ompl_harness.hpp"
#include "veritas/sim/planning_world.hpp"
#include "veritas/sim/roadmap_store.hpp"
#include "veritas/sim/rng.hpp"
#include "veritas/sim/scene.hpp"
#include "veritas/sim/simulation.hpp"
#include "veritas/sim/study.hpp"

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

using namespace veritas::sim;
namespace api = veritas::api;

namespace {

struct ReachProblem {
  StudySpec spec;
  std::unique_ptr<PlanningWorld> world;
  std::optional<IkChain> chain;
  std::optional<PlanningSpace> space;
  Configuration start;
  std::vector<double> from, to;
  std::vector<std::pair<int, int>> allowed;
  std::string error;
};

std::unique_ptr<ReachProblem> reach_problem(const std::string& example) {
  auto p = std::make_unique<ReachProblem>();
  nlohmann::json job = nlohmann::json::parse(api::example_json(example));
  job["user_models"] = nlohmann::json::array({"preset:fully-capable"});
  p->spec = api::validate_job(job, [](const std::string&) -> std::optional<std::string> { return std::nullopt; });
  const Skeleton& s = p->spec.users.at(0).skeleton;
  p->start = initial_configuration(s, user_placement(p->spec, 0));
  p->world = std::make_unique<PlanningWorld>(s, p->spec.scene, p->spec.params.collision, p->start);
  IkManager ik(s);
  p->chain = ik.chain("right_arm_index");
  p->space = PlanningSpace::for_chain(s, *p->chain);
  PhysicsWorld physics(p->spec.scene.gravity_m_s2, 0.005);
  const Scene scene(p->spec.scene, physics);
  Configuration goal = p->start;
  Rng rng(1);
  if (!ik.solve("right_arm_index", goal, IkGoal{scene.poi_set_positions("handle_grip"), std::nullopt}, rng).reached) p->error = "IK does not reach the grip";
  for (int d : p->space->skeleton_dofs) {
    p->from.push_back(p->start.dof_angles_rad[static_cast<std::size_t>(d)]);
    p->to.push_back(goal.dof_angles_rad[static_cast<std::size_t>(d)]);
  }
  // The hand (its bone group) may touch the handle, as in a run; and leave what it touches at the start.
  const BoneGroup hand = s.bones[static_cast<std::size_t>(p->chain->effectors.at(0).bone)].group;
  for (int b : bones_moved_by(s, *p->chain))
    if (s.bones[static_cast<std::size_t>(b)].group == hand)
      p->allowed.emplace_back(std::min(p->world->bone_owner(b), p->world->object_owner("handle")), std::max(p->world->bone_owner(b), p->world->object_owner("handle")));
  for (const CollisionPair& c : p->world->chain_collisions(*p->chain, p->start)) p->allowed.emplace_back(c.owner_a, c.owner_b);
  return p;
}

/// With `stored_roadmap` (PRM): the roadmap is built once before the clock runs, from its key's seed,
/// and every query loads it, as the runs of a job do (roadmap_store.hpp); without, each query builds
/// its own.
void BM_ExampleReach(benchmark::State& state, const std::string& example, PlannerKind kind, bool stored_roadmap = false) {
  const std::unique_ptr<ReachProblem> p = reach_problem(example);
  if (!p->error.empty()) {
    state.SkipWithError(p->error.c_str());
    return;
  }
  std::shared_ptr<const PrmRoadmap> roadmap;
  if (stored_roadmap) {
    RoadmapStore store;
    RoadmapKey key;
    key.add_text(example);
    MotionPlannerSettings settings = SimulationParameters::default_run_planning();
    settings.kind = PlannerKind::Prm;
    roadmap = shared_prm_roadmap(store, key, *p->space, p->world->validity(*p->space, *p->chain, p->start, p->allowed), settings);
  }
  std::uint64_t seed = 0;
  std::vector<double> ms;
  double waypoints = 0;
  for (auto _ : state) {
    state.PauseTiming();
    MotionPlannerSettings settings = SimulationParameters::default_run_planning();
    settings.kind = kind;
    settings.seed = seed++;
    MotionPlanner planner(*p->space, p->world->validity(*p->space, *p->chain, p->start, p->allowed), settings);
    state.ResumeTiming();
    const auto load_start = std::chrono::steady_clock::now();
    if (roadmap) planner.load_roadmap(*roadmap);  // part of the query's cost: copying it in
    const double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - load_start).count();
    const PlanResult r = planner.plan(p->from, p->to, "handle_grip");
    if (!r.solved()) {
      state.SkipWithError(r.reason.c_str());
      return;
    }
    ms.push_back(1e3 * (load_s + r.planning_time_s + r.simplify_time_s));
    waypoints += static_cast<double>(r.waypoints.size());
  }
  std::sort(ms.begin(), ms.end());
  state.counters["median_ms"] = ms[ms.size() / 2];
  state.counters["max_ms"] = ms.back();
  state.counters["waypoints"] = benchmark::Counter(waypoints, benchmark::Counter::kAvgIterations);
}
BENCHMARK_CAPTURE(BM_ExampleReach, automotive_rrt_connect, std::string("automotive-handle"), PlannerKind::RrtConnect)
    ->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK_CAPTURE(BM_ExampleReach, wheel_rrt_connect, std::string("automotive-handle-wheel"), PlannerKind::RrtConnect)
    ->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK_CAPTURE(BM_ExampleReach, automotive_prm, std::string("automotive-handle"), PlannerKind::Prm)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK_CAPTURE(BM_ExampleReach, wheel_prm, std::string("automotive-handle-wheel"), PlannerKind::Prm)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK_CAPTURE(BM_ExampleReach, automotive_prm_stored_roadmap, std::string("automotive-handle"), PlannerKind::Prm, true)
    ->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK_CAPTURE(BM_ExampleReach, wheel_prm_stored_roadmap, std::string("automotive-handle-wheel"), PlannerKind::Prm, true)
    ->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK_CAPTURE(BM_ExampleReach, automotive_rrt, std::string("automotive-handle"), PlannerKind::Rrt)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK_CAPTURE(BM_ExampleReach, wheel_rrt, std::string("automotive-handle-wheel"), PlannerKind::Rrt)->Unit(benchmark::kMillisecond)->Iterations(5);

/// PRM: what roadmap a run needs (issue 11: prm_initial_samples "raised to what the roadmap
/// needs"). A roadmap of N milestones is built once (timed) from its key's seed, as a run builds it
/// (shared_prm_roadmap, the run's settings); then, with no growth allowed (max_iterations 0), the
/// share of queries it answers: the example's reach itself, and 40 pairs of random free
/// configurations of the chain (the other reaches a scene can ask for).
void BM_PrmRoadmapCoverage(benchmark::State& state, const std::string& example) {
  const std::unique_ptr<ReachProblem> p = reach_problem(example);
  if (!p->error.empty()) {
    state.SkipWithError(p->error.c_str());
    return;
  }
  const StateValidityFn validity = p->world->validity(*p->space, *p->chain, p->start, p->allowed);
  MotionPlannerSettings settings = SimulationParameters::default_run_planning();
  settings.kind = PlannerKind::Prm;
  settings.prm_initial_samples = static_cast<int>(state.range(0));
  Rng rng(3);
  std::vector<std::pair<std::vector<double>, std::vector<double>>> pairs;
  auto random_free = [&] {
    std::vector<double> q(p->from.size());
    do {
      for (std::size_t d = 0; d < q.size(); ++d) q[d] = rng.uniform(p->space->lower_rad[d], p->space->upper_rad[d]);
    } while (!validity(q));
    return q;
  };
  while (pairs.size() < 40) {
    auto a = random_free();
    pairs.emplace_back(std::move(a), random_free());
  }
  double build_s = 0, reach_ok = 0, pairs_ok = 0, edges = 0, query_ms = 0;
  for (auto _ : state) {
    RoadmapStore store;
    RoadmapKey key;
    key.add_text(example);
    const auto t0 = std::chrono::steady_clock::now();
    const auto roadmap = shared_prm_roadmap(store, key, *p->space, validity, settings);
    build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    edges = static_cast<double>(roadmap->edge_count());
    MotionPlannerSettings query = settings;
    query.max_iterations = 0;  // the stored roadmap alone
    auto answers = [&](const std::vector<double>& a, const std::vector<double>& b, std::uint64_t seed) {
      query.seed = seed;
      MotionPlanner planner(*p->space, validity, query);
      planner.load_roadmap(*roadmap);
      const PlanResult r = planner.plan(a, b, "pair");
      query_ms += 1e3 * (r.planning_time_s + r.simplify_time_s);
      return r.solved() ? 1.0 : 0.0;
    };
    reach_ok = answers(p->from, p->to, 0);
    pairs_ok = 0;
    for (std::size_t i = 0; i < pairs.size(); ++i) pairs_ok += answers(pairs[i].first, pairs[i].second, i + 1);
    query_ms /= static_cast<double>(pairs.size() + 1);
  }
  state.counters["build_s"] = build_s;
  state.counters["edges"] = edges;
  state.counters["reach_solved"] = reach_ok;
  state.counters["pairs_solved_share"] = pairs_ok / static_cast<double>(pairs.size());
  state.counters["query_mean_ms"] = query_ms;
}
BENCHMARK_CAPTURE(BM_PrmRoadmapCoverage, automotive, std::string("automotive-handle"))
    ->Arg(50)->Arg(100)->Arg(200)->Arg(400)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_PrmRoadmapCoverage, wheel, std::string("automotive-handle-wheel"))
    ->Arg(50)->Arg(100)->Arg(200)->Arg(400)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

int veritas::bench::run_example_ompl_harness(const std::string& log_prefix, int runs, double time_limit_s) {
  std::printf("OMPL's benchmark harness (ompl::tools::Benchmark): %d runs per planner, %.1f s limit a run, the run's state space,\n"
              "f_free (PlanningWorld, ODE) and motion validator; path length in Eq. 40 units (rad), simplified by OMPL.\n\n",
              runs, time_limit_s);
  std::printf("| reach | planner | solved | time median | time max | simplification median | path length median |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  int status = 0;
  for (const std::string example : {"automotive-handle", "automotive-handle-wheel"}) {
    const std::unique_ptr<ReachProblem> p = reach_problem(example);
    if (!p->error.empty()) {
      std::fprintf(stderr, "%s: %s\n", example.c_str(), p->error.c_str());
      status = 1;
      continue;
    }
    OmplHarnessOptions o;
    o.experiment = example + " right_arm_index reach";
    o.runs = runs;
    o.time_limit_s = time_limit_s;
    o.check_fraction = SimulationParameters::default_run_planning().check_fraction;
    o.log_path = log_prefix + "-" + example + ".log";
    const OmplHarnessResult r =
        run_ompl_harness(*p->space, p->world->validity(*p->space, *p->chain, p->start, p->allowed), p->from, p->to, o);
    for (const OmplHarnessFigures& f : r.planners)
      std::printf("| %s | %s | %d/%d | %.1f ms | %.1f ms | %.1f ms | %.3f |\n", example.c_str(), f.planner.c_str(), f.solved, f.runs,
                  1e3 * f.median_time_s, 1e3 * f.max_time_s, 1e3 * f.median_simplify_time_s, f.median_length);
    if (!r.log_written) {
      std::fprintf(stderr, "could not write %s\n", o.log_path.c_str());
      status = 1;
    }
  }
  std::printf("\n");
  std::fflush(stdout);
  return status;
}
