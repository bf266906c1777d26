// The scenario and avatar documents (CONTRACT §5): task trees of rules or of high-level actions map
// onto sim's types in radians, the rule engine accepts what the parser returns, every mistake of a
// document is reported at once with its pointer and the valid choices, round trips are exact, and
// the JSON Schemas agree with the parsers.
#include "veritas/api/avatar_document.hpp"
#include "veritas/api/scenario_document.hpp"
#include "veritas/api/scene_document.hpp"
#include "veritas/sim/skeleton.hpp"
#include "veritas/sim/task_manager.hpp"

#include <gtest/gtest.h>

#include "schema_walk.hpp"
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "scripted_environment.hpp"

using namespace veritas;
using nlohmann::json;
using veritas::testing::read_schema;
using veritas::testing::unlisted_keys;
using sim::deg_to_rad;

namespace {

// Figure 56, as in documents_test.cpp: the handle lever (0..40 deg) unlocks the door past 30 deg.
const char* const kStorageCompartment = R"({
  "objects": [
    {"name": "dashboard", "kind": "static", "shape": {"box": {"size": [0.6, 0.1, 0.4]}}, "pose": {"position": [0.15, -0.07, 1.0]}},
    {"name": "door", "kind": "moveable", "shape": {"box": {"size": [0.3, 0.02, 0.2]}}, "mass_kg": 1.0,
     "pose": {"position": [0.15, 0, 1.0]}, "pois": [{"name": "edge", "position": [0.14, 0.01, 0.05]}]},
    {"name": "handle", "kind": "moveable", "shape": {"box": {"size": [0.06, 0.02, 0.03]}}, "mass_kg": 0.05,
     "pose": {"position": [0.27, 0.03, 1.0]}, "pois": [{"name": "grip", "position": [0.03, 0.01, 0]}]}
  ],
  "poi_sets": [{"name": "handle_grip", "points": ["handle/grip"]}],
  "dof_chains": [
    {"name": "door_hinge", "child": "door", "parent": "dashboard",
     "dofs": [{"type": "rotational", "axis": [0, 0, 1], "anchor": [0, 0, 1.0], "range": [0, 0]}],
     "configurations": {"closed": [0], "open": [90]}},
    {"name": "handle_lever", "child": "handle", "parent": "door",
     "dofs": [{"type": "rotational", "axis": [0, 0, 1], "anchor": [0.24, 0.03, 1.0], "range": [0, 40]}],
     "configurations": {"initial": [0], "handle_open": [40]}},
    {"name": "slide", "child": "door", "parent": "dashboard",
     "dofs": [{"type": "translational", "axis": [1, 0, 0], "range": [0, 0.3]}], "configurations": {"out": [0.3]}}
  ],
  "rules": [
    {"name": "handle_unlocks_door",
     "conditions": [{"type": "DofValueBiggerThanParam1", "chain": "handle_lever", "dof_index": 0, "param1": 30}],
     "results": [{"type": "DofSetParam_rangeMax", "chain": "door_hinge", "dof_index": 0, "param1": 90}]}
  ]
})";

const sim::SceneDescription& compartment() {
  static const sim::SceneDescription scene = api::parse_scene(json::parse(kStorageCompartment));
  return scene;
}

// Seed §6.2.1: locate the storage compartment's handle, reach it with the right index fingertip,
// open the compartment (grasp the handle, pull it past 30 deg); 2 s per task.
const char* const kAutomotive = R"({
  "reference_arm": "right",
  "root": {"name": "open_storage_compartment", "children": [
    {"name": "locate", "action": {"type": "look", "poi": "handle/grip"}, "target_time_s": 2},
    {"name": "reach", "action": {"type": "reach", "ik_chain": "right_arm_index", "poi_set": "handle_grip"}, "target_time_s": 2},
    {"name": "open", "children": [
      {"name": "grasp", "action": {"type": "grasp", "bone": "RightHand", "object": "handle", "ik_chain": "right_arm_index",
                                   "poi_set": "handle_grip", "tolerance_m": 0.02}, "target_time_s": 2},
      {"name": "pull", "action": {"type": "pull", "ik_chain": "right_arm_index", "poi_set": "handle_grip",
                                  "dof_chain": "handle_lever", "configuration": "handle_open", "at_least": 30}, "target_time_s": 2}
    ]}
  ]}
})";

// Figure 58 in the rules form, with a scenario chain and a pose; canonical (as scenario_to_json writes).
const char* const kFigure58 = R"({
  "reference_arm": "left",
  "ik_chains": [{"name": "right_index", "root_joint": "RightShoulder_joint",
                 "effectors": [{"name": "RightIndexFingertip", "poi": "RightIndexFingertip"}], "method": "numerical"}],
  "poses": {"rest": {"RightShoulder_joint": [10, -20, 30], "RightElbow_joint": [45, 0]}},
  "root": {"name": "storage", "children": [
    {"name": "rest", "target_time_s": 1.5, "rules": [
      {"name": "apply", "conditions": [{"type": "OnLoadScenario"}], "results": [{"type": "ApplyPose", "pose": "rest", "duration_s": 1.5}]},
      {"name": "rested", "conditions": [{"type": "TimeSinceTaskStarted_GreaterThan", "value": 1.5}, {"type": "HumanoidIsFree"},
                                        {"type": "DistanceAll_CurrentAnglesToSpecificPose_LessThan", "pose": "rest", "value": 5}],
       "results": [{"type": "SetTaskState", "state": "Succeeded"}]},
      {"name": "not_rested", "conditions": [{"type": "DistanceAll_CurrentAnglesToSpecificPose_GreaterThan", "pose": "rest", "value": 5},
                                            {"type": "TimesTaskHasBeenCalled_GreaterThan", "task": "storage/rest", "value": 400}],
       "results": [{"type": "DisplayMessage", "message": "cannot rest"}, {"type": "SetTaskState", "state": "Failed", "message": "no rest"}]}]},
    {"name": "reach_handle", "target_time_s": 2, "rules": [
      {"name": "Task Rule 1", "conditions": [{"type": "TimesRuleHasBeenCalled", "value": 0}],
       "results": [{"type": "MoveEndEffectorsToPoiSet", "ik_chain": "right_index", "poi_set": "handle_grip", "duration_s": 2}]},
      {"name": "Task Rule 2", "conditions": [{"type": "TimeSinceTaskStarted_GreaterThan", "value": 2},
                                             {"type": "DistanceAverage_EndEffectorsFromPoiSet_LessThan", "ik_chain": "right_index", "poi_set": "handle_grip", "value": 0.01}],
       "results": [{"type": "SetTaskState", "state": "Succeeded"}]},
      {"name": "Task Rule 3", "conditions": [{"type": "TimeSinceTaskStarted_GreaterThan", "value": 2},
                                             {"type": "DistanceAverage_EndEffectorsFromPoiSet_GreaterThan", "ik_chain": "right_index", "poi_set": "handle_grip", "value": 0.01}],
       "results": [{"type": "ReportFailure_CannotReach", "ik_chain": "right_index", "poi_set": "handle_grip", "message": "too far"},
                   {"type": "SetTaskState", "state": "Failed"}]},
      {"name": "watch", "conditions": [{"type": "RuleStateIs", "rule": "Task Rule 1", "state": "Running"}, {"type": "TaskJustStarted"},
                                       {"type": "TimeSinceRuleStarted_GreaterThan", "rule": "Task Rule 1", "value": 0.5},
                                       {"type": "TimesRuleHasBeenCalled_GreaterThan", "value": 3}, {"type": "TaskNotStarted", "task": "rest"},
                                       {"type": "DofValue_GreaterThan", "dof_chain": "handle_lever", "dof_index": 0, "value": 35},
                                       {"type": "DofValue_LessThan", "dof_chain": "slide", "dof_index": 0, "value": 0.25},
                                       {"type": "L0_PassAsTrue"}, {"type": "L0_ComparePoseValid", "pose": "rest"}, {"type": "L0_ComparePoseInvalid", "pose": "rest"}],
       "results": [{"type": "SetRuleState", "rule": "watch", "state": "Succeeded"}, {"type": "ApplyPoseInstantly", "pose": "rest"},
                   {"type": "FollowPoiSetPath", "ik_chain": "right_index", "poi_set": "handle_grip", "dof_chain": "handle_lever", "configuration": "handle_open", "duration_s": 1},
                   {"type": "AttachBoneToMoveable", "bone": "RightHand", "object": "handle"}, {"type": "DeAttachBoneFromMoveable", "bone": "RightHand", "object": "handle"},
                   {"type": "DeAttachAllMoveables"}, {"type": "ReportFailure_CannotPull", "dof_chain": "handle_lever", "configuration": "handle_open"},
                   {"type": "ReportFailure_CannotPush", "dof_chain": "slide", "configuration": "out", "message": "stuck"},
                   {"type": "LookAt", "poi": "handle/grip", "duration_s": 0.5}, {"type": "WalkTo", "position": [1, 2], "duration_s": 3}]}]}
  ]}
})";

json automotive() { return json::parse(kAutomotive); }
json figure58() { return json::parse(kFigure58); }

template <class Parse>
std::vector<api::FieldError> errors_of(Parse parse) {
  try {
    parse();
  } catch (const api::DocumentError& e) {
    return e.errors();
  }
  ADD_FAILURE() << "the document parsed";
  return {};
}

std::string dump(const std::vector<api::FieldError>& errors) {
  std::string out;
  for (const auto& e : errors) out += e.pointer + ": " + e.message + "\n";
  return out;
}

const api::FieldError* at(const std::vector<api::FieldError>& errors, const std::string& pointer) {
  for (const auto& e : errors)
    if (e.pointer == pointer) return &e;
  return nullptr;
}

void expect_error(const std::vector<api::FieldError>& errors, const std::string& pointer, const std::string& message_part) {
  const api::FieldError* e = at(errors, pointer);
  ASSERT_NE(e, nullptr) << "no error at " << pointer << " in\n" << dump(errors);
  EXPECT_NE(e->message.find(message_part), std::string::npos) << pointer << ": " << e->message;
}

std::vector<api::FieldError> scenario_errors_of(const json& doc, const sim::SceneDescription* scene = &compartment()) {
  return errors_of([&] { api::parse_scenario(doc, "/scenario", scene); });
}

/// A one-leaf scenario: {"name": "t", <leaf members>}.
json leaf(json members) {
  members["name"] = "t";
  return {{"root", std::move(members)}};
}
json rules_leaf(json rules) { return leaf({{"rules", std::move(rules)}}); }
json ok_rules() {
  return json::parse(R"([
    {"name": "ok", "conditions": [{"type": "L0_PassAsTrue"}], "results": [{"type": "SetTaskState", "state": "Succeeded"}]},
    {"name": "ko", "conditions": [{"type": "TimeSinceTaskStarted_GreaterThan", "value": 5}], "results": [{"type": "SetTaskState", "state": "Failed"}]}])");
}

// Exact equality of descriptions (sim's structs have no operator==).
void expect_same(const sim::TaskDescription& a, const sim::TaskDescription& b, const std::string& path = "") {
  const std::string p = path + "/" + a.name;
  SCOPED_TRACE(p);
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.target_time_s, b.target_time_s);
  ASSERT_EQ(a.children.size(), b.children.size());
  for (std::size_t i = 0; i < a.children.size(); ++i) expect_same(a.children[i], b.children[i], p);
  ASSERT_EQ(a.rules.size(), b.rules.size());
  for (std::size_t i = 0; i < a.rules.size(); ++i) {
    const sim::TaskRule &x = a.rules[i], &y = b.rules[i];
    EXPECT_EQ(x.name, y.name);
    ASSERT_EQ(x.conditions.size(), y.conditions.size());
    for (std::size_t k = 0; k < x.conditions.size(); ++k) {
      const sim::TaskCondition &c = x.conditions[k], &d = y.conditions[k];
      SCOPED_TRACE(x.name + " condition " + std::to_string(k));
      EXPECT_EQ(c.type, d.type);
      EXPECT_EQ(c.rule, d.rule);
      EXPECT_EQ(c.task, d.task);
      EXPECT_EQ(c.value, d.value);
      EXPECT_EQ(c.ik_chain, d.ik_chain);
      EXPECT_EQ(c.poi_set, d.poi_set);
      EXPECT_EQ(c.pose, d.pose);
      EXPECT_EQ(c.dof_chain, d.dof_chain);
      EXPECT_EQ(c.dof_index, d.dof_index);
      EXPECT_EQ(c.state, d.state);
    }
    ASSERT_EQ(x.results.size(), y.results.size());
    for (std::size_t k = 0; k < x.results.size(); ++k) {
      const sim::TaskResult &r = x.results[k], &s = y.results[k];
      SCOPED_TRACE(x.name + " result " + std::to_string(k));
      EXPECT_EQ(r.type, s.type);
      EXPECT_EQ(r.message, s.message);
      EXPECT_EQ(r.state, s.state);
      EXPECT_EQ(r.rule, s.rule);
      EXPECT_EQ(r.ik_chain, s.ik_chain);
      EXPECT_EQ(r.poi_set, s.poi_set);
      EXPECT_EQ(r.duration_s, s.duration_s);
      EXPECT_EQ(r.pose, s.pose);
      EXPECT_EQ(r.dof_chain, s.dof_chain);
      EXPECT_EQ(r.configuration, s.configuration);
      EXPECT_EQ(r.bone, s.bone);
      EXPECT_EQ(r.object, s.object);
      EXPECT_EQ(r.poi, s.poi);
      EXPECT_EQ(r.position_m, s.position_m);
    }
  }
}

void expect_same(const sim::ScenarioDescription& a, const sim::ScenarioDescription& b) {
  EXPECT_EQ(a.reference_arm, b.reference_arm);
  ASSERT_EQ(a.ik_chains.size(), b.ik_chains.size());
  for (std::size_t i = 0; i < a.ik_chains.size(); ++i) {
    EXPECT_EQ(a.ik_chains[i].name, b.ik_chains[i].name);
    EXPECT_EQ(a.ik_chains[i].root_joint, b.ik_chains[i].root_joint);
    EXPECT_EQ(a.ik_chains[i].method, b.ik_chains[i].method);
    ASSERT_EQ(a.ik_chains[i].effectors.size(), b.ik_chains[i].effectors.size());
    for (std::size_t e = 0; e < a.ik_chains[i].effectors.size(); ++e) {
      EXPECT_EQ(a.ik_chains[i].effectors[e].name, b.ik_chains[i].effectors[e].name);
      EXPECT_EQ(a.ik_chains[i].effectors[e].poi, b.ik_chains[i].effectors[e].poi);
    }
  }
  EXPECT_EQ(a.poses, b.poses);
  expect_same(a.root, b.root);
}

const sim::TaskDescription& child(const sim::TaskDescription& t, const std::string& name) {
  for (const auto& c : t.children)
    if (c.name == name) return c;
  throw std::out_of_range(name);
}


void collect_keys(const json& doc, std::set<std::string>& out) {
  if (doc.is_object())
    for (const auto& [k, v] : doc.items()) {
      out.insert(k);
      collect_keys(v, out);
    }
  else if (doc.is_array())
    for (const json& v : doc) collect_keys(v, out);
}

void schema_property_names(const json& node, std::set<std::string>& out) {
  if (node.is_object()) {
    if (const auto p = node.find("properties"); p != node.end() && p->is_object())
      for (const auto& [k, v] : p->items()) {
        out.insert(k);
        schema_property_names(v, out);
      }
    for (const auto& [k, v] : node.items())
      if (k != "properties" && k != "if") schema_property_names(v, out);
  } else if (node.is_array()) {
    for (const json& v : node) schema_property_names(v, out);
  }
}

std::vector<std::string> strings(std::span<const std::string_view> names) { return {names.begin(), names.end()}; }
std::vector<std::string> sorted(std::vector<std::string> v) {
  std::sort(v.begin(), v.end());
  return v;
}

/// The keys the parser accepts for an element, read from its unknown-key message.
std::vector<std::string> accepted_keys(const std::vector<api::FieldError>& errors, const std::string& pointer) {
  const api::FieldError* e = at(errors, pointer);
  if (e == nullptr) {
    ADD_FAILURE() << "no error at " << pointer << " in\n" << dump(errors);
    return {};
  }
  const std::size_t open = e->message.find("(valid: ");
  std::string list = e->message.substr(open + 8, e->message.size() - open - 9);
  std::vector<std::string> out;
  for (std::size_t start = 0; start <= list.size();) {
    const std::size_t comma = list.find(", ", start);
    out.push_back(list.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 2;
  }
  return out;
}

}  // namespace

// ---- scenario ------------------------------------------------------------------------------------

TEST(ScenarioDocument, AutomotiveScenarioOfSection621ExpandsIntoRulesTheTaskManagerRuns) {
  const sim::ScenarioDescription s = api::parse_scenario(automotive(), "/scenario", &compartment());
  EXPECT_EQ(s.reference_arm, sim::Side::Right);
  ASSERT_EQ(s.root.children.size(), 3u);
  const sim::TaskDescription& open = child(s.root, "open");
  for (const sim::TaskDescription* t : {&child(s.root, "locate"), &child(s.root, "reach"), &child(open, "grasp"), &child(open, "pull")}) {
    SCOPED_TRACE(t->name);
    EXPECT_EQ(t->target_time_s, 2.0);
    EXPECT_TRUE(std::any_of(t->rules.begin(), t->rules.end(), sim::is_success_rule));
    EXPECT_TRUE(std::any_of(t->rules.begin(), t->rules.end(), sim::is_failure_rule));
  }
  // The pull is done past 30 deg of the (rotational) handle lever: the threshold is in radians.
  const sim::TaskRule& moved = child(open, "pull").rules[1];
  ASSERT_EQ(moved.name, "moved");
  EXPECT_EQ(moved.conditions.back().type, sim::TaskConditionType::DofValue_GreaterThan);
  EXPECT_DOUBLE_EQ(moved.conditions.back().value, deg_to_rad(30));
  EXPECT_EQ(moved.conditions.back().dof_chain, "handle_lever");
  // The grasp keeps its tolerance; the reach has Figure 58's 1 cm.
  EXPECT_EQ(child(open, "grasp").rules[0].conditions[1].value, 0.02);
  EXPECT_EQ(child(s.root, "reach").rules[1].conditions.back().value, 0.01);

  // The rule engine runs it: the hand is at the handle, the lever at 35 deg.
  sim::TaskManager tm(s);
  sim::testing::ScriptedEnvironment env;
  env.distance_m = 0.0;
  env.dofs[{"handle_lever", 0}] = deg_to_rad(35);
  for (int i = 0; i < 10000 && !tm.finished(); ++i) tm.update(i * 0.005, env);
  EXPECT_EQ(tm.root_state(), sim::TaskState::Succeeded);
  std::vector<sim::TaskResultType> performed;
  for (const auto& x : env.performed) performed.push_back(x.type);
  using R = sim::TaskResultType;
  // The grasp names no grip posture: the right hand closes into the grip the Grasp Module plans at
  // the PoI set (an ApplyPose with the hand, the object and the set, no pose), then holds.
  EXPECT_EQ(performed, (std::vector<R>{R::LookAt, R::MoveEndEffectorsToPoiSet, R::ApplyPose, R::AttachBoneToMoveable, R::FollowPoiSetPath}));
  const sim::TaskResult& close = env.performed.at(2);
  EXPECT_TRUE(close.pose.empty());
  EXPECT_EQ(close.bone, "RightHand");
  EXPECT_EQ(close.object, "handle");
  EXPECT_FALSE(close.poi_set.empty());
  EXPECT_TRUE(s.poses.empty()) << "no posture added for the grasp";
  for (const auto& t : tm.tasks()) {
    if (t.leaf) { EXPECT_EQ(t.target_time_s, 2.0) << t.path; }
  }
}

TEST(ScenarioDocument, ExpandedActionsWriteTheRulesFormWhichParsesBackToTheSameDescription) {
  const sim::ScenarioDescription s = api::parse_scenario(automotive(), "/scenario", &compartment());
  const json written = api::scenario_to_json(s, &compartment());
  EXPECT_FALSE(written["root"]["children"][0].contains("action"));
  EXPECT_EQ(written["root"]["children"][2]["children"][1]["rules"][1]["conditions"][2]["value"], 30);  // degrees again
  const sim::ScenarioDescription back = api::parse_scenario(written, "/scenario", &compartment());
  expect_same(s, back);
  EXPECT_EQ(api::scenario_to_json(back, &compartment()), written);
}

TEST(ScenarioDocument, Figure58RulesFormParsesInRadiansAndRoundTripsExactly) {
  const sim::ScenarioDescription s = api::parse_scenario(figure58(), "/scenario", &compartment());
  EXPECT_EQ(s.reference_arm, sim::Side::Left);
  ASSERT_EQ(s.ik_chains.size(), 1u);
  EXPECT_EQ(s.ik_chains[0].method, sim::IkMethod::Numerical);
  EXPECT_EQ(s.poses.at("rest").at("RightShoulder_joint"), (std::vector<double>{deg_to_rad(10), deg_to_rad(-20), deg_to_rad(30)}));
  const sim::TaskDescription& rest = child(s.root, "rest");
  EXPECT_EQ(rest.rules[1].conditions[2].value, deg_to_rad(5));  // DistanceAll threshold: degrees
  const sim::TaskDescription& reach = child(s.root, "reach_handle");
  ASSERT_EQ(reach.rules.size(), 4u);
  EXPECT_EQ(reach.rules[0].conditions[0].type, sim::TaskConditionType::TimesRuleHasBeenCalled);
  EXPECT_EQ(reach.rules[1].conditions[1].value, 0.01);
  EXPECT_EQ(reach.rules[3].conditions[5].value, deg_to_rad(35));  // rotational DoF
  EXPECT_EQ(reach.rules[3].conditions[6].value, 0.25);            // translational DoF: metres
  EXPECT_EQ(reach.rules[3].results[9].position_m, (std::vector<double>{1, 2}));
  EXPECT_EQ(reach.rules[2].results[0].message, "too far");
  EXPECT_NO_THROW(sim::TaskManager{s});

  // JSON -> description -> JSON is the identity on the rules form, and back again.
  EXPECT_EQ(api::scenario_to_json(s, &compartment()), figure58()) << api::scenario_to_json(s, &compartment()).dump(1);
  expect_same(api::parse_scenario(api::scenario_to_json(s, &compartment()), "/scenario", &compartment()), s);
}

TEST(ScenarioDocument, WithoutASceneDofThresholdsAreKeptAsGivenAndSceneNamesUnchecked) {
  json doc = figure58();
  const sim::ScenarioDescription s = api::parse_scenario(doc);  // no scene
  EXPECT_EQ(child(s.root, "reach_handle").rules[3].conditions[5].value, 35.0);
  EXPECT_EQ(api::scenario_to_json(s), doc);
  doc["root"]["children"][1]["rules"][0]["results"][0]["poi_set"] = "nowhere";
  EXPECT_NO_THROW(api::parse_scenario(doc));
  expect_error(scenario_errors_of(doc), "/scenario/root/children/1/rules/0/results/0/poi_set", "unknown PoI set \"nowhere\" (the scene's: handle_grip)");
}

TEST(ScenarioDocument, ATaskWithoutAFailureRuleIsRefusedWithItsPointer) {
  json doc = figure58();
  json& rules = doc["root"]["children"][1]["rules"];
  rules.erase(2);  // "Task Rule 3", the failure rule
  const auto errors = scenario_errors_of(doc);
  ASSERT_EQ(errors.size(), 1u) << dump(errors);
  expect_error(errors, "/scenario/root/children/1/rules", "this one has no failure rule");
  // A mistake in a condition of the same task does not hide it; an unreadable result might be the
  // failure rule's SetTaskState, so it does.
  rules[0]["conditions"][0]["type"] = "TimesRuleWasCalled";
  auto more = scenario_errors_of(doc);
  EXPECT_EQ(more.size(), 2u) << dump(more);
  expect_error(more, "/scenario/root/children/1/rules", "this one has no failure rule");
  rules[1]["results"][0]["type"] = "SetTaskStat";
  more = scenario_errors_of(doc);
  EXPECT_EQ(at(more, "/scenario/root/children/1/rules"), nullptr) << dump(more);

  // The Task Manager refuses such a description too.
  sim::ScenarioDescription s = api::parse_scenario(figure58(), "/scenario", &compartment());
  s.root.children[1].rules.erase(s.root.children[1].rules.begin() + 2);
  EXPECT_THROW(sim::TaskManager{s}, sim::ScenarioError);
}

TEST(ScenarioDocument, FiveMistakesAreReportedTogetherWithTheirPointers) {
  json doc = figure58();
  doc["reference_arm"] = "middle";                                                         // 1: enum
  doc["poses"]["rest"]["RightElbow_joint"] = json::array({45});                            // 2: DoF count
  doc["root"]["children"][0]["rules"][0]["results"][0]["duration_s"] = "soon";            // 3: type
  doc["root"]["children"][1]["rules"][1]["conditions"][0]["seconds"] = 2;                  // 4: unknown key
  doc["root"]["children"][1]["rules"][2]["results"][0]["ik_chain"] = "left_tentacle";      // 5: ik-chain name
  const auto errors = scenario_errors_of(doc);
  EXPECT_EQ(errors.size(), 5u) << dump(errors);
  expect_error(errors, "/scenario/reference_arm", "unknown reference arm \"middle\" (valid: right, left)");
  expect_error(errors, "/scenario/poses/rest/RightElbow_joint", "must be an array of 2 angles (deg), one per DoF of RightElbow_joint");
  expect_error(errors, "/scenario/root/children/0/rules/0/results/0/duration_s", "must be a number >= 0 s, got string \"soon\"");
  expect_error(errors, "/scenario/root/children/1/rules/1/conditions/0/seconds", "unknown key \"seconds\" (valid: type, task, value)");
  expect_error(errors, "/scenario/root/children/1/rules/2/results/0/ik_chain", "unknown ik-chain \"left_tentacle\"");
  EXPECT_NE(at(errors, "/scenario/root/children/1/rules/2/results/0/ik_chain")->message.find("right_arm_index, right_body_index, right_index"), std::string::npos);
}

TEST(ScenarioDocument, UnknownConditionResultAndActionTypesListTheValidOnes) {
  json rules = ok_rules();
  rules[0]["conditions"][0]["type"] = "HandIsNearHandle";
  rules[0]["results"].push_back({{"type", "Teleport"}});
  auto errors = scenario_errors_of(rules_leaf(rules));
  expect_error(errors, "/scenario/root/rules/0/conditions/0/type",
               "unknown condition type \"HandIsNearHandle\" (valid: TaskJustStarted, TaskNotStarted, TimeSinceRuleStarted_GreaterThan, ");
  expect_error(errors, "/scenario/root/rules/0/conditions/0/type", "L0_ComparePoseValid, L0_ComparePoseInvalid, TargetVisible_GreaterThan, SoundAudible)");
  expect_error(errors, "/scenario/root/rules/0/results/1/type", "unknown result type \"Teleport\" (valid: DisplayMessage, SetTaskState, ");
  expect_error(errors, "/scenario/root/rules/0/results/1/type", "LookAt, WalkTo)");
  EXPECT_EQ(errors.size(), 2u) << dump(errors);

  errors = scenario_errors_of(leaf({{"action", {{"type", "fly"}}}}));
  ASSERT_EQ(errors.size(), 1u) << dump(errors);
  expect_error(errors, "/scenario/root/action/type", "unknown action type \"fly\" (valid: look, reach, grasp, release, push, pull, walk, pose, wait)");
  expect_error(scenario_errors_of(rules_leaf(json::array({{{"name", "r"}, {"conditions", {{{"value", 1}}}}, {"results", json::array()}}}))),
               "/scenario/root/rules/0/conditions/0/type", "is required (valid: TaskJustStarted, ");
}

TEST(ScenarioDocument, PoseAnglesAndPoseThresholdsInDegreesAreConvertedToRadians) {
  json doc = leaf({{"action", {{"type", "pose"}, {"pose", "wave"}, {"tolerance_deg", 4}}}});
  doc["poses"] = {{"wave", {{"LeftShoulder_joint", {90, 0, -45}}, {"Head_joint", json::array({15, 0, 0})}}}};
  const sim::ScenarioDescription s = api::parse_scenario(doc);
  EXPECT_EQ(s.poses.at("wave").at("LeftShoulder_joint"), (std::vector<double>{deg_to_rad(90), 0.0, deg_to_rad(-45)}));
  const sim::TaskRule& posed = s.root.rules[1];
  EXPECT_EQ(posed.conditions.back().type, sim::TaskConditionType::DistanceAll_CurrentAnglesToSpecificPose_LessThan);
  EXPECT_EQ(posed.conditions.back().value, deg_to_rad(4));
  const json written = api::scenario_to_json(s);
  EXPECT_EQ(written["poses"]["wave"]["LeftShoulder_joint"], json::array({90, 0, -45}));
  EXPECT_EQ(written["root"]["rules"][1]["conditions"][2]["value"], 4);

  doc["poses"]["wave"]["LeftShoulder"] = {1, 2, 3};
  doc["poses"]["wave"]["Head_joint"] = {"up", 0, 0};
  const auto errors = scenario_errors_of(doc);
  expect_error(errors, "/scenario/poses/wave/LeftShoulder", "unknown joint \"LeftShoulder\"");
  expect_error(errors, "/scenario/poses/wave/Head_joint/0", "must be a number in deg, got string \"up\"");
}

TEST(ScenarioDocument, IkChainsCompileAgainstTheSkeletonWithPointersUnderTheChain) {
  json doc = leaf({{"action", {{"type", "reach"}, {"ik_chain", "thumb"}, {"poi_set", "handle_grip"}}}});
  doc["ik_chains"] = json::parse(R"([
    {"name": "thumb", "root_joint": "RightWrist_joint", "effectors": [{"poi": "RightThumbFingertip"}]},
    {"name": "bad_root", "root_joint": "RightWing_joint", "effectors": [{"poi": "RightIndexFingertip"}]},
    {"name": "bad_poi", "root_joint": "RightShoulder_joint", "effectors": [{"name": "tip", "poi": "RightClaw"}]},
    {"name": "not_322", "root_joint": "LowerTorso_joint", "effectors": [{"poi": "RightIndexFingertip"}], "method": "analytical"},
    {"name": "thumb", "root_joint": "RightWrist_joint", "effectors": [{"poi": "RightThumbFingertip"}], "method": "quantum"}])");
  const auto errors = scenario_errors_of(doc);
  EXPECT_EQ(errors.size(), 5u) << dump(errors);
  expect_error(errors, "/scenario/ik_chains/1/root_joint", "unknown joint 'RightWing_joint'");
  expect_error(errors, "/scenario/ik_chains/2/effectors/0/poi", "unknown point of interest 'RightClaw'");
  expect_error(errors, "/scenario/ik_chains/3/method", "3-2-2");
  expect_error(errors, "/scenario/ik_chains/4/method", "unknown ik method \"quantum\" (valid: numerical, analytical)");
  expect_error(errors, "/scenario/ik_chains/4/name", "duplicate ik-chain name \"thumb\"");

  while (doc["ik_chains"].size() > 1) doc["ik_chains"].erase(1);
  const sim::ScenarioDescription s = api::parse_scenario(doc, "/scenario", &compartment());
  EXPECT_EQ(s.ik_chains[0].effectors[0].name, "RightThumbFingertip");  // named after its PoI
  EXPECT_EQ(s.ik_chains[0].method, sim::IkMethod::Automatic);
  EXPECT_FALSE(api::scenario_to_json(s)["ik_chains"][0].contains("method"));
}

TEST(ScenarioDocument, ActionMistakesPointAtTheActionMembers) {
  // Missing members: sim::action_errors, at .../action/<member>.
  auto errors = scenario_errors_of(leaf({{"action", {{"type", "reach"}, {"ik_chain", "right_arm_index"}}}}));
  ASSERT_EQ(errors.size(), 1u) << dump(errors);
  expect_error(errors, "/scenario/root/action/poi_set", "the reach action needs the PoI set to reach");
  errors = scenario_errors_of(leaf({{"action", {{"type", "pull"}, {"ik_chain", "right_arm_index"}, {"poi_set", "handle_grip"},
                                                {"dof_chain", "handle_lever"}, {"configuration", "handle_open"}}}}));
  expect_error(errors, "/scenario/root/action/at_least", "give exactly one of at_least or at_most");
  errors = scenario_errors_of(leaf({{"action", {{"type", "look"}, {"poi", "handle/grip"}, {"ik_chain", "right_arm_index"}}}}));
  expect_error(errors, "/scenario/root/action/ik_chain", "unknown key \"ik_chain\" (valid: type, poi)");

  // Errors of the expanded rules (structure, avatar and scene names) come back at the action.
  errors = scenario_errors_of(leaf({{"action", {{"type", "pose"}, {"pose", "wave"}}}, {"target_time_s", -1}}));
  expect_error(errors, "/scenario/root/action/pose", "unknown pose \"wave\" (the scenario defines no poses)");
  expect_error(errors, "/scenario/root/target_time_s", "must be a number > 0 s, got -1");
  errors = scenario_errors_of(leaf({{"action", {{"type", "push"}, {"ik_chain", "left_elbow"}, {"poi_set", "handle_grip"},
                                                {"dof_chain", "lid"}, {"configuration", "shut"}, {"at_most", 5}}}}));
  EXPECT_EQ(errors.size(), 2u) << dump(errors);  // each once, though several expanded rules name them
  expect_error(errors, "/scenario/root/action/ik_chain", "unknown ik-chain \"left_elbow\"");
  expect_error(errors, "/scenario/root/action/dof_chain", "unknown DoF-chain \"lid\" (the scene's: door_hinge, handle_lever, slide)");
  errors = scenario_errors_of(leaf({{"action", {{"type", "grasp"}, {"bone", "RightClaw"}, {"object", "dashboard"},
                                                {"ik_chain", "right_arm"}, {"poi_set", "handle_grip"}}}}));
  expect_error(errors, "/scenario/root/action/bone", "unknown bone \"RightClaw\"");
  expect_error(errors, "/scenario/root/action/object", "unknown moveable object \"dashboard\" (the scene's moveables: door, handle)");
  errors = scenario_errors_of(leaf({{"action", {{"type", "look"}, {"poi", "handle/knob"}}}}));
  expect_error(errors, "/scenario/root/action/poi", "object \"handle\" has no PoI \"knob\"");
  errors = scenario_errors_of(leaf({{"action", {{"type", "pull"}, {"ik_chain", "right_arm_index"}, {"poi_set", "handle_grip"},
                                                {"dof_chain", "handle_lever"}, {"dof", 2}, {"configuration", "handle_open"}, {"at_least", 30}}}}));
  expect_error(errors, "/scenario/root/action/dof", "DoF-chain \"handle_lever\" has 1 DoF (indices 0..0)");
}

TEST(ScenarioDocument, TaskShapeAndStructureMistakesAreReported) {
  json doc = {{"root", {{"name", "root"}, {"children", json::array({
      {{"name", "a"}, {"rules", ok_rules()}, {"action", {{"type", "wait"}, {"seconds", 1}}}},
      {{"name", "b"}},
      {{"name", "a"}, {"action", {{"type", "wait"}}}},
      {{"name", "c/d"}, {"rules", ok_rules()}},
      {{"name", "e"}, {"rules", ok_rules()}, {"colour", "red"}}})}}}};
  const auto errors = scenario_errors_of(doc);
  expect_error(errors, "/scenario/root/children/0", "a task has exactly one of children, action or rules, got action and rules");
  expect_error(errors, "/scenario/root/children/1", "a task needs one of children (a composite task), action (a high-level action) or rules");
  expect_error(errors, "/scenario/root/children/2/action/seconds", "is required");
  expect_error(errors, "/scenario/root/children/2/name", "duplicate task name \"a\" among siblings");
  expect_error(errors, "/scenario/root/children/3/name", "task names cannot contain '/'");
  expect_error(errors, "/scenario/root/children/4/colour", "unknown key \"colour\" (valid: name, children, action, rules, target_time_s)");
  EXPECT_EQ(errors.size(), 6u) << dump(errors);
  expect_error(scenario_errors_of(json::object()), "/scenario/root", "is required");
  expect_error(scenario_errors_of(json::array()), "/scenario", "must be an object with the keys reference_arm, ik_chains, poses, root");
}

TEST(ScenarioDocument, AnEmbeddedScenarioAddsItsErrorsToTheJobsCollector) {
  api::ErrorCollector errors;
  errors.add("/params/level", "earlier");
  (void)api::parse_scenario(leaf({{"rules", "none"}}), "/job/scenario", errors);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors.errors()[1].pointer, "/job/scenario/root/rules");
}

// ---- avatar --------------------------------------------------------------------------------------

TEST(AvatarDocument, DefaultsStandAtTheOriginFacingPlusXWithAFreeRoot) {
  const api::AvatarSpec a = api::parse_avatar(json::object());
  EXPECT_FALSE(a.mesh_asset.has_value());
  EXPECT_EQ(a.root_position_m, sim::Vec3::Zero());
  EXPECT_FALSE(a.root_height_given);
  EXPECT_EQ(a.heading_rad, 0.0);
  EXPECT_FALSE(a.fixed_root);
  EXPECT_EQ(a.initial_pose, api::InitialPose::Standing);
  const sim::Skeleton skeleton = sim::build_skeleton();
  EXPECT_EQ(a.root_position(skeleton).z(), skeleton.standing_root_height_m);
  EXPECT_EQ(api::avatar_to_json(a), json::parse(R"({"root": {"position": [0, 0, null], "heading_deg": 0, "fixed": false}, "initial_pose": "standing"})"));
  EXPECT_EQ(api::parse_avatar(api::avatar_to_json(a)), a);

  // Seated: the root is fixed unless the document says otherwise; z given is kept.
  const api::AvatarSpec seated = api::parse_avatar(json::parse(R"({"mesh": "asset-7", "root": {"position": [0.4, -0.3, 0.55], "heading_deg": 90}, "initial_pose": "seated"})"));
  EXPECT_EQ(seated.mesh_asset, "asset-7");
  EXPECT_TRUE(seated.fixed_root);
  EXPECT_TRUE(seated.root_height_given);
  EXPECT_EQ(seated.root_position(skeleton), sim::Vec3(0.4, -0.3, 0.55));
  EXPECT_EQ(seated.heading_rad, deg_to_rad(90));
  EXPECT_EQ(api::parse_avatar(api::avatar_to_json(seated)), seated);
  EXPECT_FALSE(api::parse_avatar(json::parse(R"({"root": {"fixed": false}, "initial_pose": "seated"})")).fixed_root);
  EXPECT_FALSE(api::parse_avatar(json::parse(R"({"root": {"position": [1, 2]}})")).root_height_given);
}

TEST(AvatarDocument, ACustomInitialPoseIsInDegreesPerDofOfTheSkeletonsJoints) {
  const json doc = json::parse(R"({"initial_pose": {"RightShoulder_joint": [30, 0, 0], "RightElbow_joint": [90, 0]}, "root": {"fixed": true}})");
  const api::AvatarSpec a = api::parse_avatar(doc);
  EXPECT_EQ(a.initial_pose, api::InitialPose::Custom);
  EXPECT_EQ(a.custom_pose.at("RightElbow_joint"), (std::vector<double>{deg_to_rad(90), 0.0}));
  EXPECT_TRUE(a.fixed_root);
  EXPECT_EQ(api::avatar_to_json(a)["initial_pose"], doc["initial_pose"]);
  EXPECT_EQ(api::parse_avatar(api::avatar_to_json(a)), a);
}

TEST(AvatarDocument, MistakesAreReportedTogetherWithTheirPointers) {
  const json doc = json::parse(R"({"mesh": "", "skin": "pale",
    "root": {"position": [0, "a", "b"], "heading_deg": "north", "fixed": "yes", "height": 1},
    "initial_pose": "kneeling"})");
  const auto errors = errors_of([&] { api::parse_avatar(doc); });
  expect_error(errors, "/avatar/mesh", "must be the asset id of a skinned mesh");
  expect_error(errors, "/avatar/skin", "unknown key \"skin\" (valid: mesh, root, initial_pose)");
  expect_error(errors, "/avatar/root/position/1", "must be a number");
  expect_error(errors, "/avatar/root/position/2", "must be a number (m) or null (the standing height)");
  expect_error(errors, "/avatar/root/heading_deg", "must be a number in deg");
  expect_error(errors, "/avatar/root/fixed", "must be true or false, got string \"yes\"");
  expect_error(errors, "/avatar/root/height", "unknown key \"height\" (valid: position, heading_deg, fixed)");
  expect_error(errors, "/avatar/initial_pose", "unknown initial pose \"kneeling\" (valid: standing, seated)");
  EXPECT_EQ(errors.size(), 8u) << dump(errors);
  const auto pose_errors = errors_of([&] { api::parse_avatar(json::parse(R"({"initial_pose": {"Tail_joint": [1], "Neck_joint": 3}, "root": {"position": [1]}})")); });
  expect_error(pose_errors, "/avatar/initial_pose/Tail_joint", "unknown joint \"Tail_joint\"");
  expect_error(pose_errors, "/avatar/initial_pose/Neck_joint", "must be an array of");
  expect_error(pose_errors, "/avatar/root/position", "must be [x, y, z]");
  expect_error(errors_of([&] { api::parse_avatar(json::parse(R"({"initial_pose": 3})")); }), "/avatar/initial_pose",
               "must be \"standing\", \"seated\" or an object");
}

// ---- schemas -------------------------------------------------------------------------------------

TEST(ScenarioSchemas, ListEveryKeyTheParsersAcceptAndNoOther) {
  const json scenario_schema = read_schema("scenario.schema.json");
  const json avatar_schema = read_schema("avatar.schema.json");
  EXPECT_EQ(scenario_schema["$schema"], "https://json-schema.org/draft/2020-12/schema");
  EXPECT_EQ(avatar_schema["$schema"], "https://json-schema.org/draft/2020-12/schema");

  json all_actions = {{"name", "actions"}, {"children", json::array()}};
  for (const json& a : json::parse(R"([
      {"type": "look", "poi": "handle/grip"}, {"type": "reach", "ik_chain": "right_arm", "poi_set": "handle_grip", "tolerance_m": 0.02},
      {"type": "grasp", "bone": "RightHand", "object": "handle", "ik_chain": "right_arm", "poi_set": "handle_grip", "tolerance_m": 0.02},
      {"type": "release", "bone": "RightHand", "object": "handle"},
      {"type": "push", "ik_chain": "right_arm", "poi_set": "handle_grip", "dof_chain": "slide", "configuration": "out", "dof": 0, "at_most": 0.1},
      {"type": "pull", "ik_chain": "right_arm", "poi_set": "handle_grip", "dof_chain": "slide", "configuration": "out", "at_least": 0.2},
      {"type": "walk", "to": [1, 2, 0]}, {"type": "pose", "pose": "rest", "tolerance_deg": 3}, {"type": "wait", "seconds": 1}])"))
    all_actions["children"].push_back({{"name", a["type"]}, {"action", a}, {"target_time_s", 1}});
  json with_actions = figure58();
  with_actions["root"]["children"].push_back(all_actions);
  with_actions["root"]["children"].push_back(json::parse(R"({"name": "senses", "rules": [
      {"name": "noticed", "conditions": [{"type": "SoundAudible", "sound": "chime"}, {"type": "TargetVisible_GreaterThan", "object": "handle", "value": 0.5}],
       "results": [{"type": "SetTaskState", "state": "Succeeded"}]},
      {"name": "missed", "conditions": [{"type": "TimeSinceTaskStarted_GreaterThan", "value": 1}], "results": [{"type": "SetTaskState", "state": "Failed"}]}]})"));

  const std::vector<json> scenarios = {automotive(), figure58(), with_actions, api::scenario_to_json(api::parse_scenario(with_actions, "/scenario", &compartment()))};
  for (const json& d : scenarios) {
    ASSERT_NO_THROW(api::parse_scenario(d, "/scenario", &compartment()));
    EXPECT_EQ(unlisted_keys(scenario_schema, d), std::vector<std::string>{});
  }
  const std::vector<json> avatars = {json::object(), json::parse(R"({"mesh": "a", "root": {"position": [1, 2, 0.5], "heading_deg": 10, "fixed": true}, "initial_pose": {"RightElbow_joint": [10, 0]}})"),
                                     api::avatar_to_json(api::AvatarSpec{})};
  for (const json& d : avatars) {
    ASSERT_NO_THROW(api::parse_avatar(d));
    EXPECT_EQ(unlisted_keys(avatar_schema, d), std::vector<std::string>{});
  }
  std::set<std::string> used, listed;
  for (const json& d : scenarios) collect_keys(d, used);
  schema_property_names(scenario_schema, listed);
  for (const std::string& k : listed) EXPECT_TRUE(used.count(k)) << "scenario schema key never accepted: " << k;
  used.clear();
  listed.clear();
  for (const json& d : avatars) collect_keys(d, used);
  schema_property_names(avatar_schema, listed);
  for (const std::string& k : listed) EXPECT_TRUE(used.count(k)) << "avatar schema key never accepted: " << k;

  json typo = figure58();
  typo["root"]["children"][0]["rules"][0]["conditions"][0]["vaule"] = 1;
  EXPECT_EQ(unlisted_keys(scenario_schema, typo), std::vector<std::string>{"/root/children/0/rules/0/conditions/0/vaule"});
}

TEST(ScenarioSchemas, EnumsAndPerTypeMembersEqualTheParsers) {
  const json schema = read_schema("scenario.schema.json");
  const json& defs = schema["$defs"];
  EXPECT_EQ(defs["condition_type"]["enum"].get<std::vector<std::string>>(), strings(api::task_condition_type_names()));
  EXPECT_EQ(defs["result_type"]["enum"].get<std::vector<std::string>>(), strings(api::task_result_type_names()));
  EXPECT_EQ(defs["action_type"]["enum"].get<std::vector<std::string>>(), strings(api::action_type_names()));
  EXPECT_EQ(defs["state"]["enum"].get<std::vector<std::string>>(), strings(api::task_state_names()));
  EXPECT_EQ(defs["ik_method"]["enum"].get<std::vector<std::string>>(), strings(api::ik_method_names()));
  EXPECT_EQ(schema["properties"]["reference_arm"]["enum"].get<std::vector<std::string>>(), strings(api::reference_arm_names()));
  EXPECT_EQ(api::task_condition_type_names().size(), static_cast<std::size_t>(sim::kTaskConditionTypeCount));
  EXPECT_EQ(api::task_result_type_names().size(), static_cast<std::size_t>(sim::kTaskResultTypeCount));

  // Each type's member group in the schema is what the parser accepts for it: an unknown key's
  // message lists the valid ones.
  struct Element {
    const char* def;
    const char* type_enum;
  };
  for (const Element& element : {Element{"condition", "condition_type"}, Element{"result", "result_type"}, Element{"action", "action_type"}}) {
    std::vector<std::string> covered;
    for (const json& branch : defs[element.def]["allOf"]) {
      const auto members = branch["then"]["propertyNames"]["enum"].get<std::vector<std::string>>();
      for (const json& t : branch["if"]["properties"]["type"]["enum"]) {
        const std::string type = t.get<std::string>();
        covered.push_back(type);
        SCOPED_TRACE(type);
        const json probe = {{"type", type}, {"zz_unknown", 1}};
        json doc;
        std::string pointer;
        if (std::string(element.def) == "action") {
          doc = leaf({{"action", probe}});
          pointer = "/scenario/root/action/zz_unknown";
        } else {
          json rules = ok_rules();
          rules[0][std::string(element.def) + "s"].push_back(probe);
          doc = rules_leaf(rules);
          pointer = "/scenario/root/rules/0/" + std::string(element.def) + "s/1/zz_unknown";
        }
        EXPECT_EQ(accepted_keys(scenario_errors_of(doc), pointer), members);
        for (const json& k : branch["then"]["required"]) EXPECT_NE(std::find(members.begin(), members.end(), k.get<std::string>()), members.end()) << k;
      }
    }
    EXPECT_EQ(sorted(covered), sorted(defs[element.type_enum]["enum"].get<std::vector<std::string>>())) << element.def;
  }

  const json avatar = read_schema("avatar.schema.json");
  EXPECT_EQ(avatar["properties"]["initial_pose"]["oneOf"][0]["enum"].get<std::vector<std::string>>(), strings(api::initial_pose_names()));
  const json defaults = api::avatar_to_json(api::AvatarSpec{});
  EXPECT_EQ(avatar["properties"]["initial_pose"]["default"], defaults["initial_pose"]);
  EXPECT_EQ(avatar["properties"]["root"]["properties"]["position"]["default"], defaults["root"]["position"]);
  EXPECT_EQ(avatar["properties"]["root"]["properties"]["heading_deg"]["default"], defaults["root"]["heading_deg"]);
}
