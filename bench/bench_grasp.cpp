// Grasp planning (seed §3.3.3, issue 11 item 4): the whole search for the unit tests' handle (a 3 cm
// horizontal bar in front of the right shoulder, tests/unit/grasp_planner_test.cpp), with the default
// options (64 rays, 8 rolls, power, pinch and hook, 12 closed candidates each) and with the power
// configuration only; and its two kernels: the sphere's ray cast and one capsule-to-mesh distance.
// Linked into bench_planning (its main is there).
#include "veritas/sim/collision_mesh.hpp"
#include "veritas/sim/grasp_planner.hpp"
#include "veritas/sim/shape_tessellation.hpp"

#include <benchmark/benchmark.h>

#include <stdexcept>
#include <string>
#include <vector>

using namespace veritas::sim;

namespace {

struct Handle {
  Skeleton skeleton = build_skeleton();
  IkManager ik{skeleton};
  Vec3 centre_m{0.40, -0.22, 1.05};
  CollisionMesh mesh{tessellate_object_shape(CylinderShape{0.015, 0.40}), pose()};
  Pose3 pose() const {
    Pose3 p = Pose3::Identity();
    p.linear() = Eigen::AngleAxisd(-kPi / 2, Vec3::UnitX()).toRotationMatrix();  // along world y
    p.translation() = centre_m;
    return p;
  }
};

const Handle& handle() {
  static const Handle h;
  return h;
}

void BM_GraspSearch(benchmark::State& state, bool power_only) {
  const Handle& h = handle();
  const GraspPlanner planner(h.skeleton, h.ik);
  GraspPlannerOptions options;
  if (power_only) options.configurations.resize(1);  // power is the first
  const Configuration start = Configuration::standing(h.skeleton);
  GraspPlan plan;
  for (auto _ : state) {
    Rng rng(1);
    plan = planner.plan(start, {"bar", "handle", &h.mesh, h.centre_m}, rng, options);
    if (!plan.grasp) throw std::runtime_error(plan.failure);
  }
  state.counters["candidates"] = plan.stats.candidates;
  state.counters["unreachable"] = plan.stats.unreachable;
  state.counters["closed"] = plan.stats.closed;
  state.counters["contacts"] = plan.grasp->score.finger_contacts;
  state.counters["score"] = plan.grasp->score.total;
  state.SetLabel(plan.grasp->configuration_name);
}
BENCHMARK_CAPTURE(BM_GraspSearch, all_configurations, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GraspSearch, power_only, true)->Unit(benchmark::kMillisecond);

void BM_GraspSphereOfInfluence(benchmark::State& state) {
  const Handle& h = handle();
  const int rays = static_cast<int>(state.range(0));
  std::size_t points = 0;
  for (auto _ : state) {
    const std::vector<SurfacePoint> p = sphere_of_influence_points(h.mesh, h.centre_m, 0.086, rays);
    points = p.size();
    benchmark::DoNotOptimize(p.data());
  }
  state.counters["points"] = static_cast<double>(points);
  state.counters["triangles"] = h.mesh.triangle_count();
}
BENCHMARK(BM_GraspSphereOfInfluence)->Arg(64)->Arg(256)->Unit(benchmark::kMicrosecond);

/// One phalanx's clearance query: a 2 cm segment 1 cm off the bar (the closing loop's inner step).
void BM_GraspCapsuleDistance(benchmark::State& state) {
  const Handle& h = handle();
  const Vec3 p0 = h.centre_m + Vec3(0.025, 0.0, -0.01), p1 = p0 + Vec3(0.0, 0.0, 0.02);
  for (auto _ : state) benchmark::DoNotOptimize(h.mesh.segment_distance(p0, p1, 0.02));
}
BENCHMARK(BM_GraspCapsuleDistance)->Unit(benchmark::kNanosecond);

}  // namespace
