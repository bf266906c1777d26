// The Task Manager (seed §5): the order of Figure 57, failure propagation, the task of Figure 58,
// every condition type of §5.2.1 and every result type of §5.2.2, and the scenario's validation.
// The environment here is a scripted stand-in for the avatar and the scene: the rule engine is
// what is under test; the simulation's own environment is tested with the simulation.
#include "veritas/sim/task_manager.hpp"

#include "scripted_environment.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <map>

using namespace veritas::sim;
using veritas::sim::testing::ScriptedEnvironment;

namespace {

constexpr double kDt = 0.005;

TaskCondition when(TaskConditionType type, double value = 0.0) {
  TaskCondition c;
  c.type = type;
  c.value = value;
  return c;
}
TaskResult set_state(TaskState state) {
  TaskResult r;
  r.type = TaskResultType::SetTaskState;
  r.state = state;
  return r;
}
TaskResult message(const std::string& text) {
  TaskResult r;
  r.type = TaskResultType::DisplayMessage;
  r.message = text;
  return r;
}
TaskRule rule(const std::string& name, std::vector<TaskCondition> conditions, std::vector<TaskResult> results) {
  return TaskRule{name, std::move(conditions), std::move(results)};
}

/// A leaf that succeeds at its n-th update and fails after 100 s.
TaskDescription leaf(const std::string& name, int succeed_at_call = 2) {
  TaskDescription t;
  t.name = name;
  t.rules.push_back(rule("done", {when(TaskConditionType::TimesTaskHasBeenCalled_GreaterThan, succeed_at_call - 1)}, {set_state(TaskState::Succeeded)}));
  t.rules.push_back(rule("too_long", {when(TaskConditionType::TimeSinceTaskStarted_GreaterThan, 100.0)}, {set_state(TaskState::Failed)}));
  return t;
}
TaskDescription composite(const std::string& name, std::vector<TaskDescription> children) {
  TaskDescription t;
  t.name = name;
  t.children = std::move(children);
  return t;
}
ScenarioDescription scenario_of(TaskDescription root) {
  ScenarioDescription s;
  s.root = std::move(root);
  s.poses["arm_up"] = {{"RightShoulder_joint", {1.5, 0.0, 0.0}}};
  return s;
}

/// Runs until the tree is finished or `max_updates`, at t = 0, dt, 2 dt, ...
void run(TaskManager& tm, ScriptedEnvironment& env, int max_updates = 1000) {
  for (int i = 0; i < max_updates && !tm.finished(); ++i) tm.update(i * kDt, env);
}

std::vector<std::string> paths_entering(const TaskManager& tm, TaskState state) {
  std::vector<std::string> out;
  for (const TaskEvent& e : tm.events())
    if (e.state == state && e.message.empty()) out.push_back(e.task);
  return out;
}

/// A leaf task whose success rule has one condition; it fails after 1 s.
ScenarioDescription gated_by(const TaskCondition& condition) {
  TaskDescription t;
  t.name = "gated";
  t.rules.push_back(rule("act", {when(TaskConditionType::TimesRuleHasBeenCalled, 0)}, {message("acting")}));
  t.rules.push_back(rule("check", {condition}, {set_state(TaskState::Succeeded)}));
  t.rules.push_back(rule("give_up", {when(TaskConditionType::TimeSinceTaskStarted_GreaterThan, 1.0)}, {set_state(TaskState::Failed)}));
  return scenario_of(composite("root", {leaf("first", 1), t}));
}

}  // namespace

TEST(TaskManager, FollowsTheOrderOfFigure57) {
  TaskManager tm(scenario_of(composite("A", {composite("B", {leaf("B.1"), leaf("B.2")}), leaf("C"), composite("D", {leaf("D.1"), leaf("D.2")})})));
  ScriptedEnvironment env;
  run(tm, env);
  EXPECT_EQ(tm.root_state(), TaskState::Succeeded);
  EXPECT_EQ(paths_entering(tm, TaskState::Running),
            (std::vector<std::string>{"A", "A/B", "A/B/B.1", "A/B/B.2", "A/C", "A/D", "A/D/D.1", "A/D/D.2"}));
  EXPECT_EQ(paths_entering(tm, TaskState::Succeeded),
            (std::vector<std::string>{"A/B/B.1", "A/B/B.2", "A/B", "A/C", "A/D/D.1", "A/D/D.2", "A/D", "A"}));
  // A parent runs while any child runs; each leaf took two updates.
  for (const TaskStatus& s : tm.tasks()) {
    ASSERT_TRUE(s.start_s && s.end_s) << s.path;
    if (s.leaf) {
      EXPECT_NEAR(*s.end_s - *s.start_s, kDt, 1e-12) << s.path;
    }
  }
}

TEST(TaskManager, AFailedTaskFailsItsParentsUpToTheRootAndNothingAfterItStarts) {
  TaskDescription failing = leaf("B.2");
  failing.rules[0].conditions = {when(TaskConditionType::TimesTaskHasBeenCalled_GreaterThan, 1e9)};
  failing.rules[1].conditions = {when(TaskConditionType::TimesTaskHasBeenCalled_GreaterThan, 2)};
  TaskManager tm(scenario_of(composite("A", {composite("B", {leaf("B.1"), failing}), leaf("C")})));
  ScriptedEnvironment env;
  run(tm, env);
  EXPECT_TRUE(tm.finished());
  EXPECT_EQ(tm.root_state(), TaskState::Failed);
  EXPECT_EQ(tm.state("A/B"), TaskState::Failed);
  EXPECT_EQ(tm.state("A/B/B.1"), TaskState::Succeeded);
  EXPECT_EQ(tm.state("A/B/B.2"), TaskState::Failed);
  EXPECT_EQ(tm.state("A/C"), TaskState::NotStarted);
}

TEST(TaskManager, TheReachTaskOfFigure58SucceedsOrReportsTheDistanceLeft) {
  auto reach = [] {
    TaskDescription t;
    t.name = "reach";
    TaskCondition once = when(TaskConditionType::TimesRuleHasBeenCalled, 0);
    TaskResult move;
    move.type = TaskResultType::MoveEndEffectorsToPoiSet;
    move.ik_chain = "right_arm_index";
    move.poi_set = "handle";
    move.duration_s = 0.5;
    t.rules.push_back(rule("rule1", {once}, {move}));
    TaskCondition after = when(TaskConditionType::TimeSinceTaskStarted_GreaterThan, 0.5);
    TaskCondition near = when(TaskConditionType::DistanceAverage_EndEffectorsFromPoiSet_LessThan, 0.01);
    near.ik_chain = "right_arm_index";
    near.poi_set = "handle";
    TaskCondition far = near;
    far.type = TaskConditionType::DistanceAverage_EndEffectorsFromPoiSet_GreaterThan;
    TaskResult report;
    report.type = TaskResultType::ReportFailure_CannotReach;
    report.ik_chain = "right_arm_index";
    report.poi_set = "handle";
    t.rules.push_back(rule("rule2", {after, near}, {set_state(TaskState::Succeeded)}));
    t.rules.push_back(rule("rule3", {after, far}, {report, set_state(TaskState::Failed)}));
    return scenario_of(t);
  };
  {
    TaskManager tm(reach());
    ScriptedEnvironment env;
    env.distance_m = 0.004;
    run(tm, env);
    EXPECT_EQ(tm.root_state(), TaskState::Succeeded);
    ASSERT_EQ(env.performed.size(), 1u) << "the action rule fires once";
    EXPECT_EQ(env.performed[0].type, TaskResultType::MoveEndEffectorsToPoiSet);
    EXPECT_EQ(env.performed[0].poi_set, "handle");
    const TaskStatus s = tm.tasks()[0];
    EXPECT_GT(*s.end_s - *s.start_s, 0.5);
    EXPECT_LT(*s.end_s - *s.start_s, 0.5 + 2 * kDt);
  }
  {
    TaskManager tm(reach());
    ScriptedEnvironment env;
    env.distance_m = 0.12;
    run(tm, env);
    EXPECT_EQ(tm.root_state(), TaskState::Failed);
    ASSERT_EQ(tm.failures().size(), 1u);
    EXPECT_EQ(tm.failures()[0].reason, "cannot_reach");
    EXPECT_DOUBLE_EQ(*tm.failures()[0].distance_m, 0.12);
    EXPECT_EQ(tm.failures()[0].task, "reach");
  }
}

// Every condition type of §5.2.1: a situation where it holds (the task succeeds) and one where it
// does not (the task gives up after 1 s).
namespace {  // test_unit links every test file: its helper types stay private to the file (ODR)
struct ConditionCase {
  TaskConditionType type;
  std::function<void(TaskCondition&)> configure;
  std::function<void(ScriptedEnvironment&)> make_true;
  std::function<void(ScriptedEnvironment&)> make_false;
};
}  // namespace

TEST(TaskManager, EveryConditionTypeDecides) {
  using C = TaskConditionType;
  auto nothing = [](ScriptedEnvironment&) {};
  const std::vector<ConditionCase> cases = {
      {C::TaskJustStarted, [](TaskCondition&) {}, nothing, nullptr},
      {C::TaskNotStarted, [](TaskCondition& c) { c.task = "later"; }, nothing, nullptr},
      {C::TimeSinceRuleStarted_GreaterThan, [](TaskCondition& c) { c.rule = "act"; c.value = 0.2; }, nothing, nullptr},
      {C::TimeSinceTaskStarted_GreaterThan, [](TaskCondition& c) { c.value = 0.2; }, nothing, nullptr},
      {C::TimesRuleHasBeenCalled, [](TaskCondition& c) { c.rule = "act"; c.value = 1; }, nothing, nullptr},
      {C::TimesRuleHasBeenCalled_GreaterThan, [](TaskCondition& c) { c.rule = "act"; c.value = 0; }, nothing, nullptr},
      {C::TimesTaskHasBeenCalled_GreaterThan, [](TaskCondition& c) { c.value = 3; }, nothing, nullptr},
      {C::DistanceAverage_EndEffectorsFromPoiSet_GreaterThan, [](TaskCondition& c) { c.ik_chain = "arm"; c.poi_set = "set"; c.value = 0.5; },
       [](ScriptedEnvironment& e) { e.distance_m = 0.6; }, [](ScriptedEnvironment& e) { e.distance_m = 0.4; }},
      {C::DistanceAverage_EndEffectorsFromPoiSet_LessThan, [](TaskCondition& c) { c.ik_chain = "arm"; c.poi_set = "set"; c.value = 0.5; },
       [](ScriptedEnvironment& e) { e.distance_m = 0.4; }, [](ScriptedEnvironment& e) { e.distance_m = 0.6; }},
      {C::RuleStateIs, [](TaskCondition& c) { c.rule = "act"; c.state = TaskState::Running; }, nothing, nullptr},
      {C::DistanceAll_CurrentAnglesToSpecificPose_LessThan, [](TaskCondition& c) { c.pose = "arm_up"; c.value = 0.1; },
       [](ScriptedEnvironment& e) { e.pose_difference_rad = 0.05; }, [](ScriptedEnvironment& e) { e.pose_difference_rad = 0.2; }},
      {C::DistanceAll_CurrentAnglesToSpecificPose_GreaterThan, [](TaskCondition& c) { c.pose = "arm_up"; c.value = 0.1; },
       [](ScriptedEnvironment& e) { e.pose_difference_rad = 0.2; }, [](ScriptedEnvironment& e) { e.pose_difference_rad = 0.05; }},
      {C::DofValue_GreaterThan, [](TaskCondition& c) { c.dof_chain = "slide"; c.value = 0.15; },
       [](ScriptedEnvironment& e) { e.dofs[{"slide", 0}] = 0.2; }, [](ScriptedEnvironment& e) { e.dofs[{"slide", 0}] = 0.1; }},
      {C::DofValue_LessThan, [](TaskCondition& c) { c.dof_chain = "slide"; c.dof_index = 1; c.value = 0.15; },
       [](ScriptedEnvironment& e) { e.dofs[{"slide", 1}] = 0.1; }, [](ScriptedEnvironment& e) { e.dofs[{"slide", 1}] = 0.2; }},
      {C::HumanoidIsFree, [](TaskCondition&) {}, [](ScriptedEnvironment& e) { e.free = true; }, [](ScriptedEnvironment& e) { e.free = false; }},
      {C::L0_PassAsTrue, [](TaskCondition&) {}, nothing, nullptr},
      {C::L0_ComparePoseValid, [](TaskCondition& c) { c.pose = "arm_up"; }, [](ScriptedEnvironment& e) { e.feasible = true; },
       [](ScriptedEnvironment& e) { e.feasible = false; }},
      {C::L0_ComparePoseInvalid, [](TaskCondition& c) { c.pose = "arm_up"; }, [](ScriptedEnvironment& e) { e.feasible = false; },
       [](ScriptedEnvironment& e) { e.feasible = true; }},
      {C::TargetVisible_GreaterThan, [](TaskCondition& c) { c.object = "handle"; c.value = 0.5; },
       [](ScriptedEnvironment& e) { e.visible_share["handle"] = 0.6; }, [](ScriptedEnvironment& e) { e.visible_share["handle"] = 0.4; }},
      {C::SoundAudible, [](TaskCondition& c) { c.sound = "chime"; }, [](ScriptedEnvironment& e) { e.sensation_level_db["chime"] = 12.0; },
       [](ScriptedEnvironment& e) { e.sensation_level_db["chime"] = -3.0; }},
  };
  std::set<C> covered;
  for (const ConditionCase& k : cases) {
    SCOPED_TRACE(std::string(task_condition_type_name(k.type)));
    covered.insert(k.type);
    TaskCondition c = when(k.type);
    k.configure(c);
    ScenarioDescription s = gated_by(c);
    s.root.children.push_back(leaf("later"));
    {
      TaskManager tm(s);
      ScriptedEnvironment env;
      k.make_true(env);
      run(tm, env);
      EXPECT_EQ(tm.state("root/gated"), TaskState::Succeeded);
    }
    if (k.make_false) {
      TaskManager tm(s);
      ScriptedEnvironment env;
      k.make_false(env);
      run(tm, env);
      EXPECT_EQ(tm.state("root/gated"), TaskState::Failed);
    }
  }
  // OnLoadScenario holds at the scenario's first update only: in the first task, not in the second.
  {
    TaskDescription first = leaf("first", 1000);
    first.rules.push_back(rule("on_load", {when(C::OnLoadScenario)}, {set_state(TaskState::Succeeded)}));
    ScenarioDescription s = gated_by(when(C::OnLoadScenario));
    s.root.children[0] = first;
    TaskManager tm(s);
    ScriptedEnvironment env;
    run(tm, env);
    EXPECT_EQ(tm.state("root/first"), TaskState::Succeeded);
    EXPECT_EQ(tm.state("root/gated"), TaskState::Failed);
    covered.insert(C::OnLoadScenario);
  }
  EXPECT_EQ(covered.size(), static_cast<std::size_t>(kTaskConditionTypeCount));
}

TEST(TaskManager, TimeAndCountConditionsHoldFromTheRightUpdate) {
  // "gated" starts at t = 0.005 s, the update after "first" succeeded, with its first evaluation.
  // TimesTaskHasBeenCalled_GreaterThan 3: its 4th update, 3 dt later; TimeSinceTaskStarted > 0.2025 s: 0.205 s.
  for (auto [condition, expected_s] : {std::pair{when(TaskConditionType::TimesTaskHasBeenCalled_GreaterThan, 3), 3 * kDt},
                                       std::pair{when(TaskConditionType::TimeSinceTaskStarted_GreaterThan, 0.2025), 0.205}}) {
    TaskManager tm(gated_by(condition));
    ScriptedEnvironment env;
    run(tm, env);
    const TaskStatus s = tm.tasks()[2];
    ASSERT_EQ(s.path, "root/gated");
    EXPECT_NEAR(*s.end_s - *s.start_s, expected_s, 1e-9);
  }
}

TEST(TaskManager, EveryResultTypeIsCarriedOut) {
  using R = TaskResultType;
  TaskDescription t;
  t.name = "all";
  std::vector<TaskResult> actions;
  for (R type : {R::MoveEndEffectorsToPoiSet, R::ApplyPoseInstantly, R::ApplyPose, R::FollowPoiSetPath, R::AttachBoneToMoveable,
                 R::DeAttachBoneFromMoveable, R::DeAttachAllMoveables, R::LookAt, R::WalkTo}) {
    TaskResult r;
    r.type = type;
    r.ik_chain = "arm";
    r.poi_set = "set";
    r.pose = "arm_up";
    r.dof_chain = "slide";
    r.configuration = "open";
    r.bone = "RightHand";
    r.object = "drawer";
    r.poi = "drawer/handle";
    r.position_m = {1.0, 2.0};
    actions.push_back(r);
  }
  actions.push_back(message("hello"));
  TaskResult mark;
  mark.type = R::SetRuleState;
  mark.rule = "act";
  mark.state = TaskState::Succeeded;
  actions.push_back(mark);
  t.rules.push_back(rule("act", {when(TaskConditionType::TimesRuleHasBeenCalled, 0)}, actions));
  TaskCondition marked = when(TaskConditionType::RuleStateIs);
  marked.rule = "act";
  marked.state = TaskState::Succeeded;
  TaskResult pull;
  pull.type = R::ReportFailure_CannotPull;
  pull.dof_chain = "slide";
  pull.configuration = "open";
  TaskResult push = pull;
  push.type = R::ReportFailure_CannotPush;
  TaskResult reach;
  reach.type = R::ReportFailure_CannotReach;
  reach.ik_chain = "arm";
  reach.poi_set = "set";
  t.rules.push_back(rule("report", {marked}, {pull, push, reach, set_state(TaskState::Failed)}));
  t.rules.push_back(rule("never", {when(TaskConditionType::TimeSinceTaskStarted_GreaterThan, 50)}, {set_state(TaskState::Succeeded)}));
  TaskManager tm(scenario_of(t));
  ScriptedEnvironment env;
  env.configuration_distance = 0.07;
  env.distance_m = 0.3;
  run(tm, env);
  ASSERT_EQ(env.performed.size(), 9u);
  EXPECT_EQ(env.performed[0].type, R::MoveEndEffectorsToPoiSet);
  EXPECT_EQ(env.performed[8].type, R::WalkTo);
  EXPECT_EQ(env.messages, std::vector<std::string>{"all: hello"});
  EXPECT_EQ(tm.root_state(), TaskState::Failed);
  ASSERT_EQ(tm.failures().size(), 3u);
  EXPECT_EQ(tm.failures()[0].reason, "cannot_pull");
  EXPECT_DOUBLE_EQ(*tm.failures()[0].distance_m, 0.07);
  EXPECT_EQ(tm.failures()[1].reason, "cannot_push");
  EXPECT_EQ(tm.failures()[2].reason, "cannot_reach");
  EXPECT_DOUBLE_EQ(*tm.failures()[2].distance_m, 0.3);
}

TEST(TaskManager, SetRuleStateFailedDoesNotFailTheTask) {
  TaskDescription t = leaf("t", 3);
  TaskResult fail_rule;
  fail_rule.type = TaskResultType::SetRuleState;
  fail_rule.rule = "done";
  fail_rule.state = TaskState::Failed;
  t.rules.push_back(rule("mark", {when(TaskConditionType::TaskJustStarted)}, {fail_rule}));
  TaskManager tm(scenario_of(t));
  ScriptedEnvironment env;
  run(tm, env);
  EXPECT_EQ(tm.root_state(), TaskState::Succeeded);  // §5.2.2: "does not result in its parent task failure"
}

TEST(TaskManager, SetTaskStateNotStartedRetriesTheTask) {
  TaskDescription t = leaf("t", 1000);
  t.rules.push_back(rule("retry", {when(TaskConditionType::TimesTaskHasBeenCalled_GreaterThan, 9), when(TaskConditionType::TimesRuleHasBeenCalled, 0)},
                         {set_state(TaskState::NotStarted)}));
  // After the retry its counters start again, so "retry" fires once more after 10 more updates.
  TaskManager tm(scenario_of(t));
  ScriptedEnvironment env;
  run(tm, env, 25);
  int starts = 0;
  for (const TaskEvent& e : tm.events()) starts += e.state == TaskState::Running;
  EXPECT_EQ(starts, 3);  // started, retried at update 10 and at update 20
}

TEST(TaskManager, AbortFailsTheRunningTasksWithTheRunsReason) {
  TaskManager tm(scenario_of(composite("A", {leaf("B", 100), leaf("C")})));
  ScriptedEnvironment env;
  run(tm, env, 10);
  tm.abort(0.05, "physics_instability", "NaN in RightHand");
  EXPECT_TRUE(tm.finished());
  EXPECT_EQ(tm.state("A/B"), TaskState::Failed);
  EXPECT_EQ(tm.state("A/C"), TaskState::NotStarted);
  ASSERT_EQ(tm.failures().size(), 1u);
  EXPECT_EQ(tm.failures()[0].reason, "physics_instability");
  EXPECT_EQ(tm.failures()[0].task, "A/B");
}

TEST(TaskManager, ScenarioErrorsAreAllReportedWithTheirPointers) {
  TaskDescription no_failure = leaf("no_failure");
  no_failure.rules.pop_back();
  TaskDescription bad_refs = leaf("bad_refs");
  TaskCondition unknown_rule = when(TaskConditionType::RuleStateIs);
  unknown_rule.rule = "nope";
  TaskCondition unknown_pose = when(TaskConditionType::L0_ComparePoseValid);
  unknown_pose.pose = "split";
  TaskCondition negative = when(TaskConditionType::TimeSinceTaskStarted_GreaterThan, -1.0);
  bad_refs.rules[0].conditions = {unknown_rule, unknown_pose, negative};
  TaskDescription with_rules = composite("parent", {leaf("x")});
  with_rules.rules.push_back(leaf("y").rules[0]);
  ScenarioDescription s = scenario_of(composite("root", {no_failure, bad_refs, with_rules, leaf("x"), leaf("x")}));
  const std::vector<ScenarioError> errors = scenario_errors(s);
  std::vector<std::string> fields;
  for (const ScenarioError& e : errors) fields.push_back(e.field());
  EXPECT_EQ(fields, (std::vector<std::string>{
                        "/scenario/root/children/0/rules",
                        "/scenario/root/children/1/rules/0/conditions/0/rule",
                        "/scenario/root/children/1/rules/0/conditions/1/pose",
                        "/scenario/root/children/1/rules/0/conditions/2/value",
                        "/scenario/root/children/2/rules",
                        "/scenario/root/children/4/name",
                    }));
  EXPECT_NE(std::string(errors[0].what()).find("no failure rule"), std::string::npos);
  EXPECT_NE(std::string(errors[1].what()).find("rules of this task: done, too_long"), std::string::npos);
  EXPECT_NE(std::string(errors[2].what()).find("poses: arm_up"), std::string::npos);
  EXPECT_THROW(TaskManager{s}, ScenarioError);
}

TEST(TaskManager, TypeNamesRoundTrip) {
  for (int i = 0; i < kTaskConditionTypeCount; ++i) {
    const auto type = static_cast<TaskConditionType>(i);
    EXPECT_EQ(task_condition_type_from_name(task_condition_type_name(type)), type);
  }
  for (int i = 0; i < kTaskResultTypeCount; ++i) {
    const auto type = static_cast<TaskResultType>(i);
    EXPECT_EQ(task_result_type_from_name(task_result_type_name(type)), type);
  }
  EXPECT_FALSE(task_condition_type_from_name("TaskAlmostDone"));
  EXPECT_EQ(task_state_from_name("Succeeded"), TaskState::Succeeded);
}
