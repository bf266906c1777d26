// Gait path-finding (seed §3.3.2.1, issue 11 item 3) on a furnished 10 m x 10 m room at 10 cm voxels
// (tests/unit/gait_scenes.hpp: four walls, a partition with a door, a table on four legs, four
// chairs, a cabinet, a sofa, a round column): the floor graph's construction, A* alone across the
// room, the whole path (A*, node dropping, Catmull-Rom) and the whole walk plan. Goals of the
// issue: floor graph <= 0.2 s, A* <= 1 ms. Linked into bench_planning (its BENCHMARK_MAIN).
#include "gait_scenes.hpp"
#include "veritas/sim/avatar_capsule.hpp"
#include "veritas/sim/floor_graph.hpp"
#include "veritas/sim/gait_planner.hpp"
#include "veritas/sim/skeleton.hpp"

#include <benchmark/benchmark.h>

#include <stdexcept>

using namespace veritas::sim;
using namespace veritas::sim::test_scene;

namespace {

// From the south-west corner, round the table and through the partition's door, to the north-east.
const Vec3 kStart{0.6, 0.6, 0.0};
const Vec3 kGoal{9.3, 9.3, 0.0};

const FloorGraph& room_graph() {
  static const FloorGraph graph(furnished_room_scene(), avatar_capsule(build_skeleton()));
  return graph;
}

void BM_FloorGraphFurnishedRoom(benchmark::State& state) {
  const SceneDescription scene = furnished_room_scene();
  const AvatarCapsule capsule = avatar_capsule(build_skeleton());
  std::size_t open = 0, links = 0;
  for (auto _ : state) {
    const FloorGraph graph(scene, capsule);
    open = graph.open_node_count();
    links = graph.link_count();
    benchmark::DoNotOptimize(open);
  }
  state.counters["open_nodes"] = static_cast<double>(open);
  state.counters["links"] = static_cast<double>(links);
}
BENCHMARK(BM_FloorGraphFurnishedRoom)->Unit(benchmark::kMillisecond);

void BM_GaitAStarAcrossRoom(benchmark::State& state) {
  const FloorGraph& graph = room_graph();
  const int start = graph.nearest_open_node(kStart, 0.5), goal = graph.nearest_open_node(kGoal, 0.5);
  std::size_t nodes = 0;
  for (auto _ : state) {
    const std::vector<int> path = a_star_floor_path(graph, start, goal);
    if (path.empty()) throw std::runtime_error("no path across the room");
    nodes = path.size();
  }
  state.counters["path_nodes"] = static_cast<double>(nodes);
}
BENCHMARK(BM_GaitAStarAcrossRoom)->Unit(benchmark::kMicrosecond);

void BM_GaitPathAcrossRoom(benchmark::State& state) {
  const FloorGraph& graph = room_graph();
  double length = 0, kept = 0;
  for (auto _ : state) {
    const GaitPathResult r = find_gait_path(graph, kStart, kGoal, "north-east corner");
    if (!r.path) throw std::runtime_error(r.no_path);
    length = r.path->length_m;
    kept = static_cast<double>(r.path->kept_points_m.size());
  }
  state.counters["length_m"] = length;
  state.counters["kept_points"] = kept;
}
BENCHMARK(BM_GaitPathAcrossRoom)->Unit(benchmark::kMicrosecond);

void BM_GaitWalkPlanAcrossRoom(benchmark::State& state) {
  const FloorGraph& graph = room_graph();
  const GaitCycle cycle{GaitCapabilities{}};
  WalkRequest request;
  request.start_m = kStart;
  request.goal_m = kGoal;
  double steps = 0;
  for (auto _ : state) {
    const WalkResult r = plan_walk(graph, request, cycle);
    if (!r.plan) throw std::runtime_error(r.no_path);
    steps = r.plan->step_count();
  }
  state.counters["steps"] = steps;
}
BENCHMARK(BM_GaitWalkPlanAcrossRoom)->Unit(benchmark::kMicrosecond);

}  // namespace
