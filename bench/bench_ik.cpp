// IK speed and solve rate, side by side in one run (issue: foundation and kinematics):
//  - our numerical DLS solver (seed §3.2.3.2) on the 7-DoF right arm, position target of the palm;
//  - our analytical 3-2-2 solver (§3.2.3.4) on the same chain, 6-DoF target of the palm;
//  - KDL's ChainIkSolverPos_LMA (Debian liborocos-kdl) on the same chain built from our skeleton,
//    position-only weights (and a 6-DoF variant), from the same start posture.
// Targets: the palm for 1000 random postures within the range of motion (fixed seed).
#include "veritas/sim/analytical_ik.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/numerical_ik.hpp"

#include <benchmark/benchmark.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>

#include <vector>

using namespace veritas::sim;

namespace {

constexpr int kTargets = 1000;
constexpr double kReached_m = 1e-3;

struct Fixture {
  Skeleton skeleton = build_skeleton();
  IkChain chain = compile_ik_chain(skeleton, {"right_arm", "RightShoulder_joint", {}, {{"RightPalm", "RightPalm", "", Vec3::Zero()}}});
  Configuration start = Configuration::standing(skeleton);
  std::vector<Pose3> targets;        // palm frames, world
  std::vector<Configuration> truth;  // the postures they came from
  Pose3 base;                        // UpperTorso frame: the chain's fixed base

  Fixture() {
    Rng rng(42);
    const BodyPose standing = forward_kinematics(skeleton, start);
    base = standing.bone_frames[static_cast<std::size_t>(skeleton.joints[static_cast<std::size_t>(chain.root_joint)].parent_bone)];
    const int palm = skeleton.find_poi("RightPalm");
    for (int i = 0; i < kTargets; ++i) {
      Configuration c = start;
      for (int j : chain.joints) {
        const Joint& joint = skeleton.joints[static_cast<std::size_t>(j)];
        auto a = c.joint_angles(joint);
        for (std::size_t d = 0; d < joint.dofs.size(); ++d) a[d] = rng.uniform(joint.dofs[d].min_rad, joint.dofs[d].max_rad);
      }
      targets.push_back(forward_kinematics(skeleton, c).poi_frame(skeleton, palm));
      truth.push_back(c);
    }
  }

  // The same chain for KDL: a fixed segment to the shoulder, one revolute segment per DoF with the
  // next joint's offset (or the palm's) as the tip of the joint's last DoF.
  KDL::Chain kdl_chain() const {
    KDL::Chain k;
    auto vec = [](const Vec3& v) { return KDL::Vector(v.x(), v.y(), v.z()); };
    const Vec3 palm = chain.effectors[0].offset_m;
    for (std::size_t i = 0; i < chain.joints.size(); ++i) {
      const Joint& joint = skeleton.joints[static_cast<std::size_t>(chain.joints[i])];
      if (i == 0) k.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), KDL::Frame(vec(joint.offset_m))));
      const Vec3 next = i + 1 < chain.joints.size() ? skeleton.joints[static_cast<std::size_t>(chain.joints[i + 1])].offset_m : palm;
      for (std::size_t d = 0; d < joint.dofs.size(); ++d) {
        const bool last = d + 1 == joint.dofs.size();
        k.addSegment(KDL::Segment(KDL::Joint(KDL::Vector::Zero(), vec(joint.dofs[d].axis), KDL::Joint::RotAxis),
                                  last ? KDL::Frame(vec(next)) : KDL::Frame::Identity()));
      }
    }
    return k;
  }
  KDL::Frame to_kdl_base(const Pose3& world) const {
    const Pose3 local = base.inverse() * world;
    const Mat3 r = local.linear();
    return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                      KDL::Vector(local.translation().x(), local.translation().y(), local.translation().z()));
  }
  bool within_rom(const KDL::JntArray& q) const {
    int n = 0;
    for (int j : chain.joints)
      for (const Dof& d : skeleton.joints[static_cast<std::size_t>(j)].dofs) {
        const double a = q(static_cast<unsigned>(n++));
        if (a < d.min_rad - 1e-9 || a > d.max_rad + 1e-9) return false;
      }
    return true;
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_NumericalIk_OneIteration7Dof(benchmark::State& state) {
  const Fixture& f = fixture();
  NumericalIk ik(f.skeleton, f.chain);
  ik.set_base(f.start);
  std::vector<double> angles(static_cast<std::size_t>(f.chain.dof_count)), previous(angles.size());
  ik.gather(f.start, angles);
  NumericalIkOptions options;
  std::size_t i = 0;
  for (auto _ : state) {
    const Vec3 target = f.targets[i++ % kTargets].translation();
    ik.gather(f.start, angles);  // restart from standing so every iteration does real work
    previous = angles;
    benchmark::DoNotOptimize(ik.iterate(angles, previous, {&target, 1}, options));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_NumericalIk_OneIteration7Dof);

void BM_NumericalIk_Solve7DofPosition(benchmark::State& state) {
  const Fixture& f = fixture();
  NumericalIk ik(f.skeleton, f.chain);
  Rng rng(1);
  std::size_t i = 0, solved = 0, iterations = 0;
  for (auto _ : state) {
    Configuration c = f.start;
    const Vec3 target = f.targets[i++ % kTargets].translation();
    const IkResult r = ik.solve(c, {&target, 1}, rng);
    solved += r.distance_m <= kReached_m;
    iterations += static_cast<std::size_t>(r.iterations);
  }
  state.counters["solve_rate"] = static_cast<double>(solved) / static_cast<double>(i);
  state.counters["iterations_per_solve"] = static_cast<double>(iterations) / static_cast<double>(i);
}
BENCHMARK(BM_NumericalIk_Solve7DofPosition);

void BM_AnalyticalIk_Solve7Dof6DofTarget(benchmark::State& state) {
  const Fixture& f = fixture();
  AnalyticalIk ik(f.skeleton, f.chain);
  std::size_t i = 0, solved = 0;
  for (auto _ : state) {
    Configuration c = f.start;
    const IkResult r = ik.solve(c, f.targets[i++ % kTargets]);
    solved += r.distance_m <= kReached_m && r.orientation_rad <= 1e-3;
  }
  state.counters["solve_rate"] = static_cast<double>(solved) / static_cast<double>(i);
}
BENCHMARK(BM_AnalyticalIk_Solve7Dof6DofTarget);

// The simulation's use: each step the target moves a little (1 cm, 10 mrad) from the posture
// the limb already has.
void BM_AnalyticalIk_Track7Dof6DofTarget(benchmark::State& state) {
  const Fixture& f = fixture();
  AnalyticalIk ik(f.skeleton, f.chain);
  Rng rng(3);
  std::vector<Pose3> moved(kTargets);
  for (int i = 0; i < kTargets; ++i) {
    Pose3 t = f.targets[static_cast<std::size_t>(i)];
    t.translation() += Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized() * 0.01;
    t.linear() = t.linear() * axis_rotation(Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized(), 0.01);
    moved[static_cast<std::size_t>(i)] = t;
  }
  std::size_t i = 0, solved = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % kTargets;
    Configuration c = f.truth[k];
    const IkResult r = ik.solve(c, moved[k]);
    solved += r.reached;
  }
  state.counters["solve_rate"] = static_cast<double>(solved) / static_cast<double>(i);
}
BENCHMARK(BM_AnalyticalIk_Track7Dof6DofTarget);

void kdl_solve(benchmark::State& state, bool position_only) {
  const Fixture& f = fixture();
  const KDL::Chain chain = f.kdl_chain();
  Eigen::Matrix<double, 6, 1> weights;
  if (position_only) weights << 1, 1, 1, 0, 0, 0;
  else weights << 1, 1, 1, 1, 1, 1;
  KDL::ChainIkSolverPos_LMA solver(chain, weights);
  KDL::ChainFkSolverPos_recursive fk(chain);
  const unsigned n = chain.getNrOfJoints();
  KDL::JntArray q0(n), q(n);
  std::size_t i = 0, solved = 0, in_rom = 0;
  for (auto _ : state) {
    const Pose3& target = f.targets[i++ % kTargets];
    const KDL::Frame goal = f.to_kdl_base(target);
    solver.CartToJnt(q0, goal, q);
    state.PauseTiming();
    KDL::Frame reached;
    fk.JntToCart(q, reached);
    const double dp = (reached.p - goal.p).Norm();
    const double dr = (reached.M.Inverse() * goal.M).GetRot().Norm();
    const bool ok = dp <= kReached_m && (position_only || dr <= 1e-3);
    solved += ok;
    in_rom += ok && f.within_rom(q);
    state.ResumeTiming();
  }
  state.counters["solve_rate"] = static_cast<double>(solved) / static_cast<double>(i);
  state.counters["solve_rate_within_rom"] = static_cast<double>(in_rom) / static_cast<double>(i);
}
void BM_Kdl_Lma_Solve7DofPosition(benchmark::State& state) { kdl_solve(state, true); }
void BM_Kdl_Lma_Solve7Dof6DofTarget(benchmark::State& state) { kdl_solve(state, false); }
BENCHMARK(BM_Kdl_Lma_Solve7DofPosition);
BENCHMARK(BM_Kdl_Lma_Solve7Dof6DofTarget);

// Our chain FK and KDL's agree: the comparison is on the same arm.
void BM_ChainsAgree(benchmark::State& state) {
  const Fixture& f = fixture();
  const KDL::Chain chain = f.kdl_chain();
  KDL::ChainFkSolverPos_recursive fk(chain);
  double worst = 0;
  for (auto _ : state) {
    worst = 0;
    for (int i = 0; i < 100; ++i) {
      KDL::JntArray q(chain.getNrOfJoints());
      unsigned n = 0;
      for (int j : f.chain.joints)
        for (double a : f.truth[static_cast<std::size_t>(i)].joint_angles(f.skeleton.joints[static_cast<std::size_t>(j)])) q(n++) = a;
      KDL::Frame out;
      fk.JntToCart(q, out);
      const KDL::Frame goal = f.to_kdl_base(f.targets[static_cast<std::size_t>(i)]);
      worst = std::max(worst, (out.p - goal.p).Norm());
    }
  }
  state.counters["max_fk_difference_m"] = worst;
  if (worst > 1e-9) state.SkipWithError("KDL chain differs from ours");
}
BENCHMARK(BM_ChainsAgree)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
