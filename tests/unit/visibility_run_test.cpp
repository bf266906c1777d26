// Target visibility in runs (issue 12 item 6): TargetVisible_GreaterThan measures, in the eye views
// rendered where the run has the head, the eyes and the objects, how much of the target the user
// still sees through the user model's vision; a task that needs the target in sight fails with
// cannot_see. The case: a glaucoma user fixating one point while the target sits 40 degrees
// off that line of sight fails where a fully capable user succeeds.
#include "veritas/sim/eye_view.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/high_level_actions.hpp"
#include "veritas/sim/look_at.hpp"
#include "veritas/sim/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace veritas::sim;

namespace {

const Skeleton& skeleton() {
  static const Skeleton s = build_skeleton();
  return s;
}

/// Where the standing, fixed-root avatar's eyes are at the start (the midpoint of the two).
Vec3 eyes_at_start() {
  RunSetup probe;
  probe.skeleton = &skeleton();
  probe.avatar.fixed_root = true;
  const Configuration c = initial_configuration(skeleton(), probe.avatar);
  const EyeGeometry eyes = EyeGeometry::of(skeleton());
  return 0.5 * (line_of_sight(skeleton(), eyes, c, Eye::Left, {}).origin_m + line_of_sight(skeleton(), eyes, c, Eye::Right, {}).origin_m);
}

ObjectDescription box(const std::string& name, const Vec3& at_m, const Vec3& size_m, std::array<double, 4> color) {
  ObjectDescription o;
  o.name = name;
  o.kind = ObjectKind::Static;
  o.shape = BoxShape{size_m};
  o.pose.position_m = at_m;
  o.color = color;
  return o;
}

/// A small grey fixation mark 2 m straight ahead at eye height, and a 0.25 m orange box 2 m away
/// `off_deg` to the left of that line (a wall of light grey behind both).
SceneDescription fixation_and_target(double off_deg) {
  const Vec3 eye = eyes_at_start();
  const double a = off_deg * kPi / 180.0;
  SceneDescription s;
  ObjectDescription floor = box("floor", Vec3(0, 0, -0.05), Vec3(8, 8, 0.1), {0.6, 0.6, 0.6, 1});
  floor.kind = ObjectKind::Floor;
  s.objects.push_back(floor);
  s.objects.push_back(box("wall", Vec3(3.5, 0, 1.5), Vec3(0.1, 8, 3), {0.85, 0.85, 0.85, 1}));
  s.objects.push_back(box("mark", eye + Vec3(2.0, 0, 0), Vec3(0.02, 0.02, 0.02), {0.3, 0.3, 0.3, 1}));
  s.objects.back().pois.push_back(PoiDescription{"centre", Vec3::Zero(), std::nullopt, std::nullopt});
  s.objects.push_back(box("target", eye + 2.0 * Vec3(std::cos(a), std::sin(a), 0), Vec3(0.25, 0.25, 0.25), {0.95, 0.55, 0.1, 1}));
  return s;
}

TaskDescription sequence(const std::string& name, std::vector<TaskDescription> children) {
  TaskDescription t;
  t.name = name;
  t.children = std::move(children);
  return t;
}

/// Look at the mark, then see more than half of the target within 0.5 s while still fixating it.
ScenarioDescription fixate_then_spot() {
  HighLevelAction look;
  look.type = ActionType::Look;
  look.poi = "mark/centre";
  TaskDescription spot;
  spot.name = "spot";
  TaskCondition visible;
  visible.type = TaskConditionType::TargetVisible_GreaterThan;
  visible.object = "target";
  visible.value = 0.5;
  TaskResult succeed;
  succeed.type = TaskResultType::SetTaskState;
  succeed.state = TaskState::Succeeded;
  spot.rules.push_back({"seen", {visible}, {succeed}});
  TaskCondition late;
  late.type = TaskConditionType::TimeSinceTaskStarted_GreaterThan;
  late.value = 0.5;
  TaskResult fail = succeed;
  fail.state = TaskState::Failed;
  spot.rules.push_back({"not_seen", {late}, {fail}});
  ScenarioDescription s;
  s.root = sequence("look-for-it", {expand_action("fixate", look, 0.5), spot});
  return s;
}

VisionCapabilities glaucoma(double remaining_field_deg) {
  VisionCapabilities v;
  v.impairments.push_back({"glaucoma", 1.0, {{"remaining_field_deg", remaining_field_deg}}});
  return v;
}

RunSetup setup(const VisionCapabilities& vision, double off_deg, EyeViewSource& renderer) {
  RunSetup r;
  r.skeleton = &skeleton();
  r.scene = fixation_and_target(off_deg);
  r.scenario = fixate_then_spot();
  r.avatar.fixed_root = true;
  r.vision = vision;
  r.params.level = 1;
  r.params.max_sim_time_s = 5.0;
  r.eye_views = &renderer;
  return r;
}

const TargetSeen* seen(const RunResult& r, const std::string& object) {
  for (const TargetSeen& s : r.visibility)
    if (s.object == object) return &s;
  return nullptr;
}

}  // namespace

TEST(VisibilityRun, AGlaucomaUserFixatingAwayFromTheTargetCannotSeeItWhereAFullyCapableUserCan) {
  EyeRenderer renderer;
  const RunResult full = run_simulation(setup({}, 40.0, renderer));
  for (const TaskFailure& f : full.failures) ADD_FAILURE() << f.task << ": " << f.reason << " " << f.message;
  EXPECT_TRUE(full.succeeded) << full.end_reason;
  const TargetSeen* s = seen(full, "target");
  ASSERT_NE(s, nullptr);
  EXPECT_GT(s->target_pixels, 20);
  EXPECT_GT(s->visible_share, 0.5);

  const RunResult tunnel = run_simulation(setup(glaucoma(15.0), 40.0, renderer));
  EXPECT_FALSE(tunnel.succeeded);
  ASSERT_EQ(tunnel.failures.size(), 1u);
  EXPECT_EQ(tunnel.failures[0].task, "look-for-it/spot");
  EXPECT_EQ(tunnel.failures[0].reason, "cannot_see");
  EXPECT_NE(tunnel.failures[0].message.find("\"target\""), std::string::npos) << tunnel.failures[0].message;
  const TargetSeen* t = seen(tunnel, "target");
  ASSERT_NE(t, nullptr);
  EXPECT_GT(t->target_pixels, 20) << "the target is in the view; the field that would show it is lost";
  EXPECT_LT(t->visible_share, 0.05);
}

TEST(VisibilityRun, TheSameGlaucomaUserSeesATargetNearTheLineOfSight) {
  EyeRenderer renderer;
  const RunResult r = run_simulation(setup(glaucoma(15.0), 5.0, renderer));
  for (const TaskFailure& f : r.failures) ADD_FAILURE() << f.task << ": " << f.reason << " " << f.message;
  EXPECT_TRUE(r.succeeded);
}

TEST(VisibilityRun, ARunThatMeasuresVisibilityWithoutARendererIsRefused) {
  EyeRenderer renderer;
  RunSetup s = setup({}, 40.0, renderer);
  s.eye_views = nullptr;
  EXPECT_THROW(Simulation{std::move(s)}, SimulationError);
}

TEST(VisibilityRun, AnUnknownTargetIsRefusedNamingTheField) {
  EyeRenderer renderer;
  RunSetup s = setup({}, 40.0, renderer);
  s.scenario.root.children[1].rules[0].conditions[0].object = "nothing";
  const std::vector<SimulationError> errors = simulation_errors(s);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().field(), "/scenario/root/children/1/rules/0/conditions/0/object") << errors.front().what();
}
