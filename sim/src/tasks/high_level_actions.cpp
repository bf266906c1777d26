#include "veritas/sim/high_level_actions.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace veritas::sim {

namespace {

using C = TaskConditionType;
using R = TaskResultType;

constexpr std::array<std::string_view, 9> kNames = {"look", "reach", "grasp", "release", "push", "pull", "walk", "pose", "wait"};

TaskCondition condition(C type, double value = 0.0) {
  TaskCondition c;
  c.type = type;
  c.value = value;
  return c;
}
TaskCondition distance(C type, const HighLevelAction& a) {
  TaskCondition c = condition(type, a.tolerance_m);
  c.ik_chain = a.ik_chain;
  c.poi_set = a.poi_set;
  return c;
}
TaskCondition dof(C type, const HighLevelAction& a, double value) {
  TaskCondition c = condition(type, value);
  c.dof_chain = a.dof_chain;
  c.dof_index = a.dof_index;
  return c;
}
TaskCondition pose_distance(C type, const HighLevelAction& a) {
  TaskCondition c = condition(type, a.tolerance_rad);
  c.pose = a.pose;
  return c;
}
TaskResult result(R type) {
  TaskResult r;
  r.type = type;
  return r;
}
TaskResult task_state(TaskState state) {
  TaskResult r = result(R::SetTaskState);
  r.state = state;
  return r;
}
TaskRule rule(std::string name, std::vector<TaskCondition> conditions, std::vector<TaskResult> results) {
  return TaskRule{std::move(name), std::move(conditions), std::move(results)};
}
/// "Has the action rule not fired yet" (Figure 58, rule 1).
TaskCondition once() { return condition(C::TimesRuleHasBeenCalled, 0.0); }
/// Both checks of Figure 58 wait for the target time; ours also for the end of the motion.
std::vector<TaskCondition> after_motion(double target_time_s, TaskCondition check) {
  return {condition(C::TimeSinceTaskStarted_GreaterThan, target_time_s), condition(C::HumanoidIsFree), std::move(check)};
}

}  // namespace

std::string_view action_type_name(ActionType type) { return kNames[static_cast<std::size_t>(type)]; }
std::optional<ActionType> action_type_from_name(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i)
    if (kNames[i] == name) return static_cast<ActionType>(i);
  return std::nullopt;
}

std::vector<ScenarioError> action_errors(const HighLevelAction& a, const std::string& field) {
  std::vector<ScenarioError> errors;
  auto need = [&](const std::string& value, const char* key, const char* what) {
    if (value.empty()) errors.emplace_back(field + "/" + key, std::string("the ") + std::string(action_type_name(a.type)) + " action needs " + what);
  };
  auto positive = [&](double value, const char* key) {
    if (!std::isfinite(value) || value <= 0.0) errors.emplace_back(field + "/" + key, "must be a finite number > 0");
  };
  switch (a.type) {
    case ActionType::Look: need(a.poi, "poi", "the PoI to look at (\"object/poi\")"); break;
    case ActionType::Grasp:
      need(a.bone, "bone", "the bone that grasps");
      need(a.object, "object", "the moveable object grasped");
      [[fallthrough]];
    case ActionType::Reach:
      need(a.ik_chain, "ik_chain", "the ik-chain that reaches");
      need(a.poi_set, "poi_set", "the PoI set to reach");
      positive(a.tolerance_m, "tolerance_m");
      break;
    case ActionType::Release:
      need(a.bone, "bone", "the bone that lets go");
      need(a.object, "object", "the moveable object released");
      break;
    case ActionType::Push:
    case ActionType::Pull:
      need(a.ik_chain, "ik_chain", "the ik-chain that moves the object");
      need(a.poi_set, "poi_set", "the PoI set the hand follows");
      need(a.dof_chain, "dof_chain", "the moveable's DoF-chain");
      need(a.configuration, "configuration", "the DoF-chain's target configuration");
      if (a.dof_index < 0) errors.emplace_back(field + "/dof", "must be >= 0");
      if (a.at_least.has_value() == a.at_most.has_value())
        errors.emplace_back(field + "/at_least", "give exactly one of at_least or at_most: the DoF value (degrees or metres) that counts as done");
      for (const auto& v : {a.at_least, a.at_most})
        if (v && !std::isfinite(*v)) errors.emplace_back(field + (a.at_least ? "/at_least" : "/at_most"), "must be a finite number");
      break;
    case ActionType::Walk:
      if (a.position_m.size() != 2 && a.position_m.size() != 3) errors.emplace_back(field + "/to", "must be [x, y] or [x, y, z] in metres");
      for (double v : a.position_m)
        if (!std::isfinite(v)) errors.emplace_back(field + "/to", "must be finite numbers");
      break;
    case ActionType::Pose:
      need(a.pose, "pose", "the name of one of the scenario's poses");
      positive(a.tolerance_rad, "tolerance_deg");
      break;
    case ActionType::Wait:
      if (!std::isfinite(a.seconds) || a.seconds < 0.0) errors.emplace_back(field + "/seconds", "must be a finite number of seconds >= 0");
      break;
  }
  return errors;
}

TaskDescription expand_action(const std::string& task_name, const HighLevelAction& a, std::optional<double> target_time_s,
                              const std::string& field) {
  const std::vector<ScenarioError> errors = action_errors(a, field);
  if (!errors.empty()) throw errors.front();
  TaskDescription t;
  t.name = task_name;
  const double time_s = target_time_s.value_or(a.type == ActionType::Wait ? a.seconds : kDefaultActionTime_s);
  t.target_time_s = time_s;
  t.from_action = true;
  switch (a.type) {
    case ActionType::Look: {
      TaskResult look = result(R::LookAt);
      look.poi = a.poi;
      look.duration_s = time_s;
      t.rules.push_back(rule("look", {once()}, {look}));
      t.rules.push_back(rule("looked", {condition(C::TimeSinceTaskStarted_GreaterThan, time_s), condition(C::HumanoidIsFree)}, {task_state(TaskState::Succeeded)}));
      // The LookAt module turns the head and eyes within their ranges; a PoI it cannot bring into
      // sight (behind the avatar) fails the look at once with cannot_see (TaskManager). This rule
      // is the seed's failure rule of every task, for a motion that never ends.
      t.rules.push_back(rule("not_looked", {condition(C::TimeSinceTaskStarted_GreaterThan, 10.0 * time_s + 10.0)}, {task_state(TaskState::Failed)}));
      break;
    }
    case ActionType::Reach: {
      TaskResult move = result(R::MoveEndEffectorsToPoiSet);
      move.ik_chain = a.ik_chain;
      move.poi_set = a.poi_set;
      move.duration_s = time_s;
      TaskResult report = result(R::ReportFailure_CannotReach);
      report.ik_chain = a.ik_chain;
      report.poi_set = a.poi_set;
      t.rules.push_back(rule("move", {once()}, {move}));
      t.rules.push_back(rule("reached", after_motion(time_s, distance(C::DistanceAverage_EndEffectorsFromPoiSet_LessThan, a)), {task_state(TaskState::Succeeded)}));
      t.rules.push_back(rule("not_reached", after_motion(time_s, distance(C::DistanceAverage_EndEffectorsFromPoiSet_GreaterThan, a)),
                             {report, task_state(TaskState::Failed)}));
      break;
    }
    case ActionType::Grasp: {
      // The hand must already be at the handle: grasping is closing on it, not reaching for it.
      TaskResult attach = result(R::AttachBoneToMoveable);
      attach.bone = a.bone;
      attach.object = a.object;
      attach.poi_set = a.poi_set;  // the hand holds where its fingers close: at the PoI
      TaskResult report = result(R::ReportFailure_CannotReach);
      report.ik_chain = a.ik_chain;
      report.poi_set = a.poi_set;
      const bool hand = a.bone == "LeftHand" || a.bone == "RightHand";
      if (a.pose.empty() && !hand) {  // not a hand: it holds at once
        t.rules.push_back(rule("grasp", {once(), distance(C::DistanceAverage_EndEffectorsFromPoiSet_LessThan, a)}, {attach, task_state(TaskState::Succeeded)}));
        t.rules.push_back(rule("out_of_reach", {distance(C::DistanceAverage_EndEffectorsFromPoiSet_GreaterThan, a)}, {report, task_state(TaskState::Failed)}));
        break;
      }
      // The fingers close into the grip posture over the target time, then the hand holds. With no
      // posture of its own a hand closes into the grip the Grasp Module plans at the PoI (seed
      // §3.3.3). Once they close the effector (a fingertip) leaves the PoI: its distance is judged
      // before only.
      TaskResult close = result(R::ApplyPose);
      close.pose = a.pose;
      if (a.pose.empty()) {
        close.bone = a.bone;
        close.object = a.object;
        close.poi_set = a.poi_set;
      }
      close.duration_s = time_s;
      TaskCondition closing = condition(C::TimesRuleHasBeenCalled_GreaterThan, 0.0);
      closing.rule = "close";
      TaskCondition not_closing = condition(C::TimesRuleHasBeenCalled, 0.0);
      not_closing.rule = "close";
      t.rules.push_back(rule("close", {once(), distance(C::DistanceAverage_EndEffectorsFromPoiSet_LessThan, a)}, {close}));
      t.rules.push_back(rule("grasp", {closing, condition(C::TimeSinceTaskStarted_GreaterThan, time_s), condition(C::HumanoidIsFree)},
                             {attach, task_state(TaskState::Succeeded)}));
      t.rules.push_back(rule("out_of_reach", {not_closing, distance(C::DistanceAverage_EndEffectorsFromPoiSet_GreaterThan, a)},
                             {report, task_state(TaskState::Failed)}));
      break;
    }
    case ActionType::Release: {
      TaskResult detach = result(R::DeAttachBoneFromMoveable);
      detach.bone = a.bone;
      detach.object = a.object;
      t.rules.push_back(rule("release", {once()}, {detach, task_state(TaskState::Succeeded)}));
      // Letting go cannot fail; the failure rule the seed asks of every task never holds in time.
      t.rules.push_back(rule("not_released", {condition(C::TimesRuleHasBeenCalled, 0.0), condition(C::TimesTaskHasBeenCalled_GreaterThan, 1.0)},
                             {task_state(TaskState::Failed)}));
      t.rules.back().conditions[0].rule = "release";
      break;
    }
    case ActionType::Push:
    case ActionType::Pull: {
      TaskResult follow = result(R::FollowPoiSetPath);
      follow.ik_chain = a.ik_chain;
      follow.poi_set = a.poi_set;
      follow.dof_chain = a.dof_chain;
      follow.configuration = a.configuration;
      follow.duration_s = time_s;
      TaskResult report = result(a.type == ActionType::Pull ? R::ReportFailure_CannotPull : R::ReportFailure_CannotPush);
      report.dof_chain = a.dof_chain;
      report.configuration = a.configuration;
      const bool up = a.at_least.has_value();
      const double done = up ? *a.at_least : *a.at_most;
      t.rules.push_back(rule("follow", {once()}, {follow}));
      t.rules.push_back(rule("moved", after_motion(time_s, dof(up ? C::DofValue_GreaterThan : C::DofValue_LessThan, a, done)), {task_state(TaskState::Succeeded)}));
      // Not moved far enough: the exact complement of "moved" (value <= threshold for at_least).
      const double complement = up ? std::nextafter(done, HUGE_VAL) : std::nextafter(done, -HUGE_VAL);
      t.rules.push_back(rule("not_moved", after_motion(time_s, dof(up ? C::DofValue_LessThan : C::DofValue_GreaterThan, a, complement)),
                             {report, task_state(TaskState::Failed)}));
      break;
    }
    case ActionType::Walk: {
      TaskResult walk = result(R::WalkTo);
      walk.position_m = a.position_m;
      walk.duration_s = time_s;
      t.rules.push_back(rule("walk", {once()}, {walk}));
      t.rules.push_back(rule("arrived", {condition(C::TimeSinceTaskStarted_GreaterThan, time_s), condition(C::HumanoidIsFree)}, {task_state(TaskState::Succeeded)}));
      t.rules.push_back(rule("not_arrived", {condition(C::TimeSinceTaskStarted_GreaterThan, 10.0 * time_s + 10.0)}, {task_state(TaskState::Failed)}));
      break;
    }
    case ActionType::Pose: {
      TaskResult apply = result(R::ApplyPose);
      apply.pose = a.pose;
      apply.duration_s = time_s;
      t.rules.push_back(rule("apply", {once()}, {apply}));
      t.rules.push_back(rule("posed", after_motion(time_s, pose_distance(C::DistanceAll_CurrentAnglesToSpecificPose_LessThan, a)), {task_state(TaskState::Succeeded)}));
      t.rules.push_back(rule("not_posed", after_motion(time_s, pose_distance(C::DistanceAll_CurrentAnglesToSpecificPose_GreaterThan, a)),
                             {task_state(TaskState::Failed)}));
      break;
    }
    case ActionType::Wait: {
      t.rules.push_back(rule("waited", {condition(C::TimeSinceTaskStarted_GreaterThan, std::max(0.0, a.seconds - 1e-9))}, {task_state(TaskState::Succeeded)}));
      // Waiting cannot fail; the seed's failure rule is there and never holds before the success.
      t.rules.push_back(rule("not_waited", {condition(C::TimeSinceTaskStarted_GreaterThan, a.seconds + 1.0)}, {task_state(TaskState::Failed)}));
      break;
    }
  }
  return t;
}

}  // namespace veritas::sim
