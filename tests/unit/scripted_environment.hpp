#pragma once
// A scripted stand-in for the avatar and the scene, for tests of the rule engine: the values the
// conditions read are set by the test, and the actions are recorded. The simulation's own
// environment is tested with the simulation.
#include "veritas/sim/task_environment.hpp"

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace veritas::sim::testing {

struct ScriptedEnvironment : TaskEnvironment {
  double distance_m = 1.0;
  double pose_difference_rad = 1.0;
  std::map<std::pair<std::string, int>, double> dofs;
  double configuration_distance = 0.0;
  bool free = true;
  bool feasible = true;
  std::map<std::string, double> visible_share;  ///< by object; absent: no eye views
  std::map<std::string, double> sensation_level_db;  ///< by sound: the better ear's; absent: not heard
  std::vector<TaskResult> performed;
  std::vector<std::string> messages;
  std::vector<std::string> asked;  // what the conditions asked about, "kind:name"

  double effectors_distance_to_poi_set_m(const std::string& chain, const std::string& set) override {
    asked.push_back("distance:" + chain + "/" + set);
    return distance_m;
  }
  double max_angle_difference_to_pose_rad(const std::string& pose) override {
    asked.push_back("pose:" + pose);
    return pose_difference_rad;
  }
  double dof_value(const std::string& chain, int dof) override { return dofs[{chain, dof}]; }
  double distance_to_configuration(const std::string&, const std::string&) override { return configuration_distance; }
  bool humanoid_is_free() override { return free; }
  std::pair<bool, double> sound_audible(const std::string& sound) override {
    const auto it = sensation_level_db.find(sound);
    return it == sensation_level_db.end() ? std::pair<bool, double>{false, -100.0} : std::pair<bool, double>{it->second > 0.0, it->second};
  }
  std::optional<double> target_visible_share(const std::string& object) override {
    const auto it = visible_share.find(object);
    return it == visible_share.end() ? std::nullopt : std::optional<double>(it->second);
  }
  bool pose_feasible(const std::string& pose) override {
    asked.push_back("feasible:" + pose);
    return feasible;
  }
  void perform(const TaskResult& action) override { performed.push_back(action); }
  void display_message(const std::string& task, const std::string& message) override { messages.push_back(task + ": " + message); }
};

}  // namespace veritas::sim::testing
