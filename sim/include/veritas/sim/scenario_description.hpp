#pragma once
// A scenario (seed §5; CONTRACT §5 "Scenario"): the task tree, each task's rules of condition and
// result elements (§5.2.1, §5.2.2), the scenario's ik-chains and named poses. Plain data, built by
// the JSON layer or by code; high_level_actions.hpp expands `look`, `reach`, ... into rules.
// Units: SI and radians (documents use degrees; the JSON layer converts).
#include "veritas/sim/ik_chain.hpp"

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace veritas::sim {

/// The four task (and rule) states of §5.1.
enum class TaskState { NotStarted, Running, Succeeded, Failed };
std::string_view task_state_name(TaskState state);
std::optional<TaskState> task_state_from_name(std::string_view name);

/// §5.2.1, with the level-0 types. Names as in CONTRACT §5.
enum class TaskConditionType {
  TaskJustStarted,
  TaskNotStarted,
  TimeSinceRuleStarted_GreaterThan,
  TimeSinceTaskStarted_GreaterThan,
  TimesRuleHasBeenCalled,
  TimesRuleHasBeenCalled_GreaterThan,
  TimesTaskHasBeenCalled_GreaterThan,
  DistanceAverage_EndEffectorsFromPoiSet_GreaterThan,
  DistanceAverage_EndEffectorsFromPoiSet_LessThan,
  RuleStateIs,
  DistanceAll_CurrentAnglesToSpecificPose_LessThan,
  DistanceAll_CurrentAnglesToSpecificPose_GreaterThan,
  OnLoadScenario,
  DofValue_GreaterThan,
  DofValue_LessThan,
  HumanoidIsFree,
  L0_PassAsTrue,
  L0_ComparePoseValid,
  L0_ComparePoseInvalid,
  /// The senses (beyond the seed): the share of the target object's pixels the user still sees in
  /// the better eye's filtered view exceeds `value` (target_visibility.hpp).
  TargetVisible_GreaterThan,
  /// The scene sound `sound` is audible to at least one of the user's ears where the head is now
  /// (scene_sound.hpp).
  SoundAudible,
};
inline constexpr int kTaskConditionTypeCount = 21;

/// §5.2.2, plus LookAt and WalkTo for the LookAt and Gait modules.
enum class TaskResultType {
  DisplayMessage,
  SetTaskState,
  SetRuleState,
  MoveEndEffectorsToPoiSet,
  ApplyPoseInstantly,
  ApplyPose,
  FollowPoiSetPath,
  AttachBoneToMoveable,
  DeAttachBoneFromMoveable,
  DeAttachAllMoveables,
  ReportFailure_CannotReach,
  ReportFailure_CannotPull,
  ReportFailure_CannotPush,
  LookAt,
  WalkTo,
};
inline constexpr int kTaskResultTypeCount = 15;

std::string_view task_condition_type_name(TaskConditionType type);
std::string_view task_result_type_name(TaskResultType type);
std::optional<TaskConditionType> task_condition_type_from_name(std::string_view name);
std::optional<TaskResultType> task_result_type_from_name(std::string_view name);

/// One condition element. Which fields a type reads:
///  - rule: TimeSinceRuleStarted_GreaterThan, TimesRuleHasBeenCalled*, RuleStateIs (a rule of the
///    same task, by name; empty = the condition's own rule);
///  - task: TaskJustStarted, TaskNotStarted, TimeSinceTaskStarted_GreaterThan,
///    TimesTaskHasBeenCalled_GreaterThan (a task path; empty = the rule's task);
///  - value: seconds, counts, metres, radians (angle DoFs and poses) or metres (sliding DoFs);
///  - ik_chain + poi_set: the DistanceAverage types; pose: the DistanceAll and L0_ComparePose types;
///  - dof_chain + dof_index: the DofValue types; state: RuleStateIs.
struct TaskCondition {
  TaskConditionType type = TaskConditionType::L0_PassAsTrue;
  std::string rule;
  std::string task;
  double value = 0.0;
  std::string ik_chain;
  std::string poi_set;
  std::string pose;
  std::string dof_chain;
  int dof_index = 0;
  TaskState state = TaskState::NotStarted;
  std::string object;  ///< TargetVisible_GreaterThan: the target object
  std::string sound;   ///< SoundAudible: the scene sound
};

/// One result element. Which fields a type reads:
///  - message: DisplayMessage (and the text of a ReportFailure_*);
///  - state: SetTaskState (the rule's task), SetRuleState (with rule);
///  - ik_chain + poi_set + duration_s: MoveEndEffectorsToPoiSet; with dof_chain + configuration:
///    FollowPoiSetPath (the PoI set rides on the moveable from its current configuration to that one);
///  - pose (+ duration_s): ApplyPose(Instantly);
///  - bone + object: Attach/DeAttachBoneFromMoveable;
///  - ik_chain + poi_set: ReportFailure_CannotReach (distance reported);
///  - dof_chain + configuration: ReportFailure_CannotPull/Push (distance to it reported);
///  - poi (an "object/poi") + duration_s: LookAt; position_m + duration_s: WalkTo.
struct TaskResult {
  TaskResultType type = TaskResultType::DisplayMessage;
  std::string message;
  TaskState state = TaskState::Succeeded;
  std::string rule;
  std::string ik_chain;
  std::string poi_set;
  double duration_s = 0.0;
  std::string pose;
  std::string dof_chain;
  std::string configuration;
  std::string bone;
  std::string object;
  std::string poi;
  std::vector<double> position_m;
};

/// A rule fires (its results are applied) at every update of a running task while all its
/// conditions hold (§5.2), as scene rules do; TimesRuleHasBeenCalled = 0 makes a rule fire once.
struct TaskRule {
  std::string name;
  std::vector<TaskCondition> conditions;
  std::vector<TaskResult> results;
};

/// A node of the task tree (§5.1): a composite (children) or a leaf with rules. target_time_s is
/// the designer's target duration (§5.2.5), reported beside the measured one.
struct TaskDescription {
  std::string name;
  std::vector<TaskDescription> children;
  std::vector<TaskRule> rules;
  std::optional<double> target_time_s;
  bool from_action = false;  ///< expanded from a high-level action: errors point at its "action"
};

/// A named pose: angles (rad) per DoF for some joints; the others are left as they are.
using PoseDescription = std::map<std::string, std::vector<double>>;

struct ScenarioDescription {
  Side reference_arm = Side::Right;           ///< whose shoulder, elbow and wrist are reported (§6.2)
  std::vector<IkChainSpec> ik_chains;         ///< added to (or replacing) the default chains
  std::map<std::string, PoseDescription> poses;
  TaskDescription root;
};

/// A rule with a SetTaskState result to Succeeded / Failed (the seed's footnote 5).
bool is_success_rule(const TaskRule& rule);
bool is_failure_rule(const TaskRule& rule);

}  // namespace veritas::sim
