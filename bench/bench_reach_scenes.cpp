// Motion planning on the bundled examples' reaches (issue 11): the automotive handle design's reach
// and the same reach with the steering wheel (automotive-handle-wheel), for the fully capable user,
// planned as a run plans them: on the run's planning world (PlanningWorld: the example's scene and
// the seated avatar, ODE queries), with the run's settings (SimulationParameters::
// default_run_planning: shortcuts, no smoothing), from the initial posture to the IK goal at the
// handle's grip, the hand allowed on the handle. Each iteration: a fresh planner and another seed.
#include "veritas/api/examples.hpp"
#include "veritas/api/job_document.hpp"
#include "veritas/sim/ik_manager.hpp"
#include "veritas/sim/planning_world.hpp"
#include "veritas/sim/rng.hpp"
#include "veritas/sim/scene.hpp"
#include "veritas/sim/simulation.hpp"
#include "veritas/sim/study.hpp"

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include <algorithm>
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

void BM_ExampleReach(benchmark::State& state, const std::string& example, PlannerKind kind) {
  const std::unique_ptr<ReachProblem> p = reach_problem(example);
  if (!p->error.empty()) {
    state.SkipWithError(p->error.c_str());
    return;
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
    const PlanResult r = planner.plan(p->from, p->to, "handle_grip");
    if (!r.solved()) {
      state.SkipWithError(r.reason.c_str());
      return;
    }
    ms.push_back(1e3 * (r.planning_time_s + r.simplify_time_s));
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
BENCHMARK_CAPTURE(BM_ExampleReach, automotive_rrt, std::string("automotive-handle"), PlannerKind::Rrt)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK_CAPTURE(BM_ExampleReach, wheel_rrt, std::string("automotive-handle-wheel"), PlannerKind::Rrt)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace
