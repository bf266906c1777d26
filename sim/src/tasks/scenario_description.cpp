#include "veritas/sim/scenario_description.hpp"

#include <array>

namespace veritas::sim {

namespace {
constexpr std::array<std::string_view, 4> kStates = {"NotStarted", "Running", "Succeeded", "Failed"};
constexpr std::array<std::string_view, kTaskConditionTypeCount> kConditions = {
    "TaskJustStarted",
    "TaskNotStarted",
    "TimeSinceRuleStarted_GreaterThan",
    "TimeSinceTaskStarted_GreaterThan",
    "TimesRuleHasBeenCalled",
    "TimesRuleHasBeenCalled_GreaterThan",
    "TimesTaskHasBeenCalled_GreaterThan",
    "DistanceAverage_EndEffectorsFromPoiSet_GreaterThan",
    "DistanceAverage_EndEffectorsFromPoiSet_LessThan",
    "RuleStateIs",
    "DistanceAll_CurrentAnglesToSpecificPose_LessThan",
    "DistanceAll_CurrentAnglesToSpecificPose_GreaterThan",
    "OnLoadScenario",
    "DofValue_GreaterThan",
    "DofValue_LessThan",
    "HumanoidIsFree",
    "L0_PassAsTrue",
    "L0_ComparePoseValid",
    "L0_ComparePoseInvalid",
    "TargetVisible_GreaterThan",
    "SoundAudible",
};
constexpr std::array<std::string_view, kTaskResultTypeCount> kResults = {
    "DisplayMessage",
    "SetTaskState",
    "SetRuleState",
    "MoveEndEffectorsToPoiSet",
    "ApplyPoseInstantly",
    "ApplyPose",
    "FollowPoiSetPath",
    "AttachBoneToMoveable",
    "DeAttachBoneFromMoveable",
    "DeAttachAllMoveables",
    "ReportFailure_CannotReach",
    "ReportFailure_CannotPull",
    "ReportFailure_CannotPush",
    "LookAt",
    "WalkTo",
};

template <typename E, std::size_t N>
std::optional<E> from_name(const std::array<std::string_view, N>& names, std::string_view name) {
  for (std::size_t i = 0; i < N; ++i)
    if (names[i] == name) return static_cast<E>(i);
  return std::nullopt;
}

bool sets_task_state(const TaskRule& rule, TaskState state) {
  for (const TaskResult& r : rule.results)
    if (r.type == TaskResultType::SetTaskState && r.state == state) return true;
  return false;
}
}  // namespace

std::string_view task_state_name(TaskState state) { return kStates[static_cast<std::size_t>(state)]; }
std::optional<TaskState> task_state_from_name(std::string_view name) { return from_name<TaskState>(kStates, name); }
std::string_view task_condition_type_name(TaskConditionType type) { return kConditions[static_cast<std::size_t>(type)]; }
std::string_view task_result_type_name(TaskResultType type) { return kResults[static_cast<std::size_t>(type)]; }
std::optional<TaskConditionType> task_condition_type_from_name(std::string_view name) {
  return from_name<TaskConditionType>(kConditions, name);
}
std::optional<TaskResultType> task_result_type_from_name(std::string_view name) { return from_name<TaskResultType>(kResults, name); }

bool is_success_rule(const TaskRule& rule) { return sets_task_state(rule, TaskState::Succeeded); }
bool is_failure_rule(const TaskRule& rule) { return sets_task_state(rule, TaskState::Failed); }

}  // namespace veritas::sim
