// The LookAt module (seed §3.4.1): head, neck and eyes onto a target within their ranges of motion
// and velocities; the lines of sight and the fields of view; a look run by the Simulation at levels
// 0, 1 and 2, and a target behind the avatar failing with cannot_see at once.
#include "task_duration.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/high_level_actions.hpp"
#include "veritas/sim/look_at.hpp"
#include "veritas/sim/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace veritas::sim;
using veritas::sim::test::task_duration_s;

namespace {

const Skeleton& skeleton() {
  static const Skeleton s = build_skeleton();
  return s;
}

AvatarPlacement standing() {
  AvatarPlacement a;
  a.fixed_root = true;
  return a;
}

/// Between the eyes of the standing avatar (at the origin, facing +x).
Vec3 between_eyes() {
  const Configuration c = initial_configuration(skeleton(), standing());
  const EyeGeometry eyes = EyeGeometry::of(skeleton());
  return 0.5 * (line_of_sight(skeleton(), eyes, c, Eye::Left, {}).origin_m + line_of_sight(skeleton(), eyes, c, Eye::Right, {}).origin_m);
}

/// A point `distance_m` from between the eyes, `left_deg` to the left and `up_deg` up.
Vec3 seen_at(double left_deg, double up_deg, double distance_m = 2.0) {
  const double yaw = deg_to_rad(left_deg), pitch = deg_to_rad(up_deg);
  return between_eyes() + distance_m * Vec3(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
}

LookAtResult look(const Vec3& target_m, const LookCapabilities& capabilities = {}, double target_time_s = 0.5) {
  LookAtParameters p;
  p.capabilities = capabilities;
  return look_at(skeleton(), initial_configuration(skeleton(), standing()), {}, target_m, target_time_s, p);
}

void expect_within_ranges(const Configuration& c) {
  for (const Joint& j : skeleton().joints)
    for (std::size_t d = 0; d < j.dofs.size(); ++d) {
      const double a = c.joint_angles(j)[d];
      EXPECT_GE(a, j.dofs[d].min_rad - 1e-9) << j.name << " " << j.dofs[d].name;
      EXPECT_LE(a, j.dofs[d].max_rad + 1e-9) << j.name << " " << j.dofs[d].name;
    }
}

/// A run whose only task looks at a small box's PoI at `target_m`.
RunSetup look_run(int level, const Vec3& target_m, double target_time_s) {
  RunSetup r;
  r.skeleton = &skeleton();
  ObjectDescription floor;
  floor.name = "floor";
  floor.kind = ObjectKind::Floor;
  floor.shape = BoxShape{Vec3(6, 6, 0.1)};
  floor.pose.position_m = Vec3(0, 0, -0.05);
  ObjectDescription sign;
  sign.name = "sign";
  sign.kind = ObjectKind::Static;
  sign.shape = BoxShape{Vec3(0.05, 0.05, 0.05)};
  sign.pose.position_m = target_m;
  sign.pois.push_back(PoiDescription{"centre", Vec3::Zero(), std::nullopt, std::nullopt});
  r.scene.objects = {floor, sign};
  HighLevelAction a;
  a.type = ActionType::Look;
  a.poi = "sign/centre";
  r.scenario.root = expand_action("look", a, target_time_s);
  r.avatar = standing();
  r.params.level = level;
  r.params.max_sim_time_s = 30.0;
  return r;
}

double dof(const Configuration& c, const char* joint, int d) {
  return c.joint_angles(skeleton().joints[static_cast<std::size_t>(skeleton().find_joint(joint))])[static_cast<std::size_t>(d)];
}

}  // namespace

TEST(LookAt, ATargetStraightAheadNeedsNoTurn) {
  const LookAtResult r = look(seen_at(0.0, 0.0));
  EXPECT_TRUE(r.target_in_sight);
  for (const char* j : {"Neck_joint", "Head_joint"})
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(dof(r.final_configuration, j, d), 0.0, 1e-9) << j << " " << d;
  // Only the eyes converge on a point 2 m ahead (32 mm to either side: under 1 degree each).
  for (const EyeAngles& e : r.final_eyes) {
    EXPECT_LT(std::abs(e.yaw_rad), deg_to_rad(1.0));
    EXPECT_NEAR(e.pitch_rad, 0.0, 1e-9);
  }
  EXPECT_LT(r.final_eyes[0].yaw_rad, 0.0);  // both turn inwards: the left eye to the right
  EXPECT_GT(r.final_eyes[1].yaw_rad, 0.0);
  EXPECT_DOUBLE_EQ(r.duration_s, 0.5);      // the target time: the velocities need far less
  EXPECT_LT(r.min_duration_s, 0.05);
}

TEST(LookAt, ATargetThirtyDegreesToTheSideIsOnBothLinesOfSight) {
  const Vec3 target = seen_at(30.0, 0.0);
  const LookAtResult r = look(target);
  ASSERT_TRUE(r.target_in_sight);
  for (int e = 0; e < 2; ++e) {
    EXPECT_LT(r.angle_off_rad[static_cast<std::size_t>(e)], deg_to_rad(0.1));
    EXPECT_LT(angle_off_line_of_sight_rad(r.final_sight[static_cast<std::size_t>(e)], target), deg_to_rad(0.1));
    EXPECT_TRUE(r.in_field[static_cast<std::size_t>(e)]);
  }
  // Beyond the eye-only range the head turns left too, the neck and head sharing it.
  const double head_turn = dof(r.final_configuration, "Neck_joint", 2) + dof(r.final_configuration, "Head_joint", 2);
  EXPECT_GT(head_turn, deg_to_rad(5.0));
  EXPECT_GT(dof(r.final_configuration, "Neck_joint", 2), 0.0);
  EXPECT_LT(head_turn, deg_to_rad(30.0));
  EXPECT_EQ(r.residual_angle_rad, 0.0);
}

TEST(LookAt, ATargetBehindTheAvatarIsOutOfReachOfTheGazeWithinTheRanges) {
  const LookAtResult r = look(seen_at(180.0, 0.0));
  EXPECT_FALSE(r.target_in_sight);
  expect_within_ranges(r.final_configuration);
  for (const EyeAngles& e : r.final_eyes) {
    EXPECT_LE(std::abs(e.yaw_rad), kEyeRangeRad + 1e-12);
    EXPECT_LE(std::abs(e.pitch_rad), kEyeRangeRad + 1e-12);
  }
  // Neck 15 + head 45 + eyes 45 degrees of the 180: about 75 degrees left over.
  EXPECT_NEAR(rad_to_deg(r.residual_angle_rad), 75.0, 3.0);
  std::printf("target behind: %.2f deg left over\n", rad_to_deg(r.residual_angle_rad));
  EXPECT_FALSE(r.in_field[0] && r.in_field[1]);
}

TEST(LookAt, ALookBehindTheAvatarFailsWithCannotSeeAtOnceAtEveryLevel) {
  for (int level : {0, 1, 2}) {
    SCOPED_TRACE(level);
    Simulation sim(look_run(level, seen_at(180.0, 0.0), 1.0));
    const RunResult r = sim.run();
    EXPECT_FALSE(r.succeeded);
    EXPECT_EQ(r.end_reason, "task_failed");
    ASSERT_EQ(r.failures.size(), 1u);
    EXPECT_EQ(r.failures[0].reason, "cannot_see");
    EXPECT_EQ(r.failures[0].task, "look");
    EXPECT_NE(r.failures[0].message.find("off the line of sight"), std::string::npos) << r.failures[0].message;
    EXPECT_LT(r.duration_s, 0.05);  // not the run's time limit
    ASSERT_TRUE(sim.last_look().has_value());
    EXPECT_GT(sim.last_look()->residual_angle_rad, 1.0);
  }
}

TEST(LookAt, Level1LookNeverExceedsItsVelocitiesOrRangesOfMotion) {
  LookCapabilities slow;
  slow.max_head_velocity_rad_s = deg_to_rad(60.0);
  slow.max_eye_velocity_rad_s = deg_to_rad(100.0);
  RunSetup setup = look_run(1, seen_at(55.0, -25.0), 0.1);  // left and down: rotation and flexion
  setup.look = slow;
  Simulation sim(setup);
  const int neck = skeleton().find_joint("Neck_joint"), head = skeleton().find_joint("Head_joint");
  Configuration last = sim.configuration();
  std::array<LineOfSight, 2> last_sight = sim.lines_of_sight();
  double fastest_head = 0.0, fastest_eye = 0.0;
  const double dt = setup.params.time_step_s;
  while (!sim.finished()) {
    sim.step();
    const Configuration& c = sim.configuration();
    expect_within_ranges(c);
    for (int j : {neck, head}) {
      const Joint& joint = skeleton().joints[static_cast<std::size_t>(j)];
      for (std::size_t d = 0; d < joint.dofs.size(); ++d)
        fastest_head = std::max(fastest_head, std::abs(c.joint_angles(joint)[d] - last.joint_angles(joint)[d]) / dt);
    }
    // The eye in the head: its orientation relative to the head's, step to step.
    const std::array<LineOfSight, 2> sight = sim.lines_of_sight();
    const Quat head_now(bone_frame(skeleton(), c, skeleton().find_bone("Head")).linear());
    const Quat head_before(bone_frame(skeleton(), last, skeleton().find_bone("Head")).linear());
    for (std::size_t e = 0; e < 2; ++e) {
      const Quat now = head_now.conjugate() * sight[e].orientation, before = head_before.conjugate() * last_sight[e].orientation;
      fastest_eye = std::max(fastest_eye, now.angularDistance(before) / dt);
    }
    last = c;
    last_sight = sight;
  }
  const RunResult r = sim.result();
  ASSERT_TRUE(r.succeeded) << r.end_reason;
  ASSERT_TRUE(sim.last_look().has_value());
  std::printf("look 55 deg left, 25 down at 60/100 deg/s: minimum %.3f s, task %.3f s over %ld steps; fastest head DoF %.2f deg/s, eye %.2f deg/s\n",
              sim.last_look()->min_duration_s, task_duration_s(r, "look"), r.steps, rad_to_deg(fastest_head), rad_to_deg(fastest_eye));
  EXPECT_GT(sim.last_look()->min_duration_s, 0.5);  // the velocities, not the 0.1 s target, set the time
  EXPECT_LE(fastest_head, slow.max_head_velocity_rad_s * 1.001);
  EXPECT_GT(fastest_head, slow.max_head_velocity_rad_s * 0.8);  // and the look uses what it may
  EXPECT_LE(fastest_eye, slow.max_eye_velocity_rad_s * 1.001);
  // At the end both lines of sight are on the target.
  for (const LineOfSight& s : sim.lines_of_sight()) EXPECT_LT(angle_off_line_of_sight_rad(s, sim.last_look()->target_m), deg_to_rad(0.1));
}

TEST(LookAt, ASlowerMaximumHeadVelocityMakesTheLookTakeLonger) {
  LookCapabilities slow;
  slow.max_head_velocity_rad_s = deg_to_rad(50.0);
  const Vec3 target = seen_at(40.0, 0.0);
  const LookAtResult quick = look(target, {}, 0.0), slower = look(target, slow, 0.0);
  EXPECT_GT(slower.min_duration_s, 2.0 * quick.min_duration_s);
  // Head-limited: the time scales with the velocity (250 / 50).
  EXPECT_NEAR(slower.min_duration_s / quick.min_duration_s, 5.0, 0.05);
  // And so does the task in a run.
  RunSetup fast_run = look_run(1, target, 0.05), slow_run = look_run(1, target, 0.05);
  slow_run.look = slow;
  const RunResult a = run_simulation(fast_run), b = run_simulation(slow_run);
  ASSERT_TRUE(a.succeeded);
  ASSERT_TRUE(b.succeeded);
  EXPECT_GT(task_duration_s(b, "look"), task_duration_s(a, "look") + 0.2);
  EXPECT_GE(task_duration_s(b, "look"), slower.min_duration_s);
  std::printf("look 40 deg left: minimum %.3f s at 250 deg/s, %.3f s at 50 deg/s; tasks %.3f s and %.3f s\n", quick.min_duration_s,
              slower.min_duration_s, task_duration_s(a, "look"), task_duration_s(b, "look"));
}

TEST(LookAt, GlaucomaLeavesATargetFortyDegreesOffTheLineOfSightOutsideTheField) {
  // The gaze held straight ahead; the target 40 degrees to the left of it.
  const LookAtResult ahead = look(seen_at(0.0, 0.0));
  const Vec3 target = seen_at(40.0, 0.0);
  VisionCapabilities glaucoma;
  glaucoma.impairments.push_back(VisionImpairment{"glaucoma", 1.0, {{"remaining_field_deg", 20.0}}});
  const VisualField narrow = visual_field_of(glaucoma), normal = visual_field_of({});
  ASSERT_TRUE(narrow.remaining_field_deg.has_value());
  EXPECT_FALSE(normal.remaining_field_deg.has_value());
  for (Eye e : {Eye::Left, Eye::Right}) {
    const LineOfSight& s = ahead.final_sight[static_cast<std::size_t>(e)];
    EXPECT_NEAR(rad_to_deg(angle_off_line_of_sight_rad(s, target)), 40.0, 1.5);
    EXPECT_FALSE(in_visual_field(s, e, target, narrow));
    EXPECT_TRUE(in_visual_field(s, e, target, normal));  // 40 < 60 nasal (right eye), < 100 temporal (left)
  }
  // The normal field is wider temporally than nasally: 80 degrees left is seen by the left eye only.
  const Vec3 far_left = seen_at(80.0, 0.0);
  EXPECT_TRUE(in_visual_field(ahead.final_sight[0], Eye::Left, far_left, normal));
  EXPECT_FALSE(in_visual_field(ahead.final_sight[1], Eye::Right, far_left, normal));
}

TEST(LookAt, LooksRunAtLevels0And2) {
  const Vec3 target = seen_at(30.0, 10.0);
  const RunResult l0 = run_simulation(look_run(0, target, 0.3));
  EXPECT_TRUE(l0.succeeded) << l0.end_reason;
  Simulation l2(look_run(2, target, 0.3));
  const RunResult r2 = l2.run();
  for (const TaskFailure& f : r2.failures) ADD_FAILURE() << f.reason << ": " << f.message;
  ASSERT_TRUE(r2.succeeded) << r2.end_reason;
  // The motors follow the head's motion: the lines of sight end close to the target.
  for (const LineOfSight& s : l2.lines_of_sight()) {
    EXPECT_LT(rad_to_deg(angle_off_line_of_sight_rad(s, target)), 3.0);
    std::printf("level 2: line of sight %.3f deg off the target after %.3f s\n", rad_to_deg(angle_off_line_of_sight_rad(s, target)), r2.duration_s);
  }
}

TEST(LookAt, TheMotionProfilesPeakRateBoundsItsProgressRate) {
  // The look's minimum time rests on max ds/dt of the Motion Manager's profile: check it numerically.
  for (TimeWarp::Kind kind : {TimeWarp::Kind::Linear, TimeWarp::Kind::Bell, TimeWarp::Kind::FadeIn, TimeWarp::Kind::FadeOut}) {
    const TimeWarp w{kind};
    double fastest = 0.0;
    constexpr int kSteps = 20000;
    for (int i = 0; i < kSteps; ++i) fastest = std::max(fastest, (warp_time((i + 1.0) / kSteps, w) - warp_time(static_cast<double>(i) / kSteps, w)) * kSteps);
    EXPECT_NEAR(fastest, warp_peak_rate(w), 1e-4) << static_cast<int>(kind);
  }
  EXPECT_NEAR(warp_peak_rate(TimeWarp{TimeWarp::Kind::Bell}), 2.400, 0.001);
}

TEST(LookAt, AStiffNeckLeavesAWideTargetOutOfSightWithinTheUsersRanges) {
  UserModel stiff;
  stiff.joints["Neck_joint"].rom_rad = {std::nullopt, std::nullopt, JointOverride::Range{deg_to_rad(-5.0), deg_to_rad(5.0)}};
  stiff.joints["Head_joint"].rom_rad = {std::nullopt, std::nullopt, JointOverride::Range{deg_to_rad(-10.0), deg_to_rad(10.0)}};
  const Skeleton user = build_user_skeleton(stiff);
  const Vec3 target = seen_at(70.0, 0.0);
  EXPECT_TRUE(look(target).target_in_sight);  // neck 15 + head 45 + eyes: 70 degrees are within reach
  const LookAtResult r = look_at(user, initial_configuration(user, standing()), {}, target, 0.5, {});
  EXPECT_FALSE(r.target_in_sight);
  EXPECT_TRUE(within_range_of_motion(user, r.final_configuration));
  const Joint& head = user.joints[static_cast<std::size_t>(user.find_joint("Head_joint"))];
  EXPECT_NEAR(r.final_configuration.joint_angles(head)[2], deg_to_rad(10.0), 1e-9);  // at its stop
  // 70 - (5 + 10 + 45): about 10 degrees left over.
  EXPECT_NEAR(rad_to_deg(r.residual_angle_rad), 10.0, 2.0);
}

TEST(LookAt, ASecondLookStartsWhereTheFirstLeftTheHeadAndEyes) {
  RunSetup setup = look_run(1, seen_at(35.0, 0.0), 0.3);
  ObjectDescription other = setup.scene.objects[1];
  other.name = "other";
  other.pose.position_m = seen_at(-35.0, 10.0);
  setup.scene.objects.push_back(other);
  HighLevelAction first, second;
  first.type = second.type = ActionType::Look;
  first.poi = "sign/centre";
  second.poi = "other/centre";
  setup.scenario.root = TaskDescription{};
  setup.scenario.root.name = "root";
  setup.scenario.root.children = {expand_action("left", first, 0.3), expand_action("right", second, 0.3)};
  Simulation sim(setup);
  std::optional<LookAtResult> first_look;
  while (!sim.finished()) {
    sim.step();
    if (!first_look && sim.last_look()) first_look = sim.last_look();
  }
  ASSERT_TRUE(sim.result().succeeded) << sim.result().end_reason;
  ASSERT_TRUE(first_look.has_value());
  const LookAtResult& last = *sim.last_look();
  EXPECT_EQ(last.target_m, other.pose.position_m);
  for (std::size_t e = 0; e < 2; ++e) {
    EXPECT_DOUBLE_EQ(last.start_eyes[e].yaw_rad, first_look->final_eyes[e].yaw_rad);
    EXPECT_LT(last.final_eyes[e].yaw_rad, 0.0);  // now to the right
  }
  for (const LineOfSight& s : sim.lines_of_sight()) EXPECT_LT(angle_off_line_of_sight_rad(s, other.pose.position_m), deg_to_rad(0.1));
}
