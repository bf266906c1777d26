#pragma once
// High-level actions (CONTRACT §5 "Scenario"): `look`, `reach`, `grasp`, `release`, `push`, `pull`,
// `walk`, `pose`, `wait` are sugar for a leaf task of the seed's rules — an action rule, a success
// rule and a failure rule, as in Figure 58 (§5.2.3) — so that one rule engine runs everything.
//
// The checks wait for the motion to end (HumanoidIsFree) as well as for the target time: the
// Motion Manager may take longer than the target when strength does not suffice (§5.2.5), and the
// question is whether the task is feasible, not whether it kept to the designer's time.
#include "veritas/sim/scenario_description.hpp"
#include "veritas/sim/task_manager.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace veritas::sim {

enum class ActionType { Look, Reach, Grasp, Release, Push, Pull, Walk, Pose, Wait };
std::string_view action_type_name(ActionType type);  ///< "look", "reach", ...
std::optional<ActionType> action_type_from_name(std::string_view name);

/// The fields each action reads (others are ignored):
///  - look: poi ("object/poi");
///  - reach: ik_chain, poi_set, tolerance_m (default 0.01 m, Figure 58);
///  - grasp: bone, object, and ik_chain + poi_set + tolerance_m (the hand must be there);
///  - release: bone, object;
///  - push, pull: ik_chain, poi_set (riding on the moveable), dof_chain, configuration (the target
///    object configuration), dof_index, and at_least or at_most (the DoF value that counts as done);
///  - walk: position_m ([x, y] or [x, y, z]);
///  - pose: pose, tolerance_rad (default 2 degrees);
///  - wait: seconds.
struct HighLevelAction {
  ActionType type = ActionType::Wait;
  std::string poi;
  std::string ik_chain;
  std::string poi_set;
  std::string bone;
  std::string object;
  std::string dof_chain;
  std::string configuration;
  int dof_index = 0;
  std::optional<double> at_least;
  std::optional<double> at_most;
  /// pose: the posture; grasp: the grip posture the fingers close into (none: a hand closes into
  /// the grip the Grasp Module plans at the PoI set's first PoI, another bone holds at once).
  std::string pose;
  std::vector<double> position_m;
  double tolerance_m = 0.01;
  double tolerance_rad = 0.0349065850398865915;  // 2 degrees
  double seconds = 0.0;
};

/// Default target time (s) of an action that takes time when the scenario gives none.
inline constexpr double kDefaultActionTime_s = 2.0;

/// Every missing or bad field of the action, with pointers under `field` (".../action").
std::vector<ScenarioError> action_errors(const HighLevelAction& action, const std::string& field);

/// The leaf task for the action: its name, its target time (kDefaultActionTime_s if none), and
/// the rules the action stands for. Throws the first of action_errors().
TaskDescription expand_action(const std::string& task_name, const HighLevelAction& action, std::optional<double> target_time_s,
                              const std::string& field = "/scenario/root/action");

}  // namespace veritas::sim
