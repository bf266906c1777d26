// Run results as stored documents (api/run_result_document.hpp): every field of a real run
// survives dump() and parse() bit for bit, the study rebuilt from them summarises the same, and a
// broken document is refused at its pointer.
#include "veritas/api/run_result_document.hpp"

#include "veritas/api/document_error.hpp"
#include "veritas/api/job_document.hpp"
#include "veritas/api/results_document.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

using namespace veritas;
using nlohmann::json;

namespace {

json load(const std::string& name) {
  std::ifstream in(std::string(VERITAS_TEST_DATA_DIR) + "/" + name);
  std::stringstream s;
  s << in.rdbuf();
  return json::parse(s.str());
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same(const std::optional<double>& a, const std::optional<double>& b, const std::string& what) {
  ASSERT_EQ(a.has_value(), b.has_value()) << what;
  if (a) {
    EXPECT_TRUE(same_bits(*a, *b)) << what << ": " << *a << " vs " << *b;
  }
}

void expect_same(const sim::HumanFactorMetrics& a, const sim::HumanFactorMetrics& b, const std::string& what) {
  EXPECT_TRUE(same_bits(a.mean_torque_nm, b.mean_torque_nm)) << what;
  EXPECT_TRUE(same_bits(a.angular_impulse_nms, b.angular_impulse_nms)) << what;
  EXPECT_TRUE(same_bits(a.energy_j, b.energy_j)) << what;
  EXPECT_TRUE(same_bits(a.kinetic_energy_j, b.kinetic_energy_j)) << what;
  EXPECT_TRUE(same_bits(a.potential_energy_j, b.potential_energy_j)) << what;
  EXPECT_TRUE(same_bits(a.rom_comfort, b.rom_comfort)) << what;
  EXPECT_TRUE(same_bits(a.rom_torque_comfort, b.rom_torque_comfort)) << what;
  EXPECT_TRUE(same_bits(a.max_torque_nm, b.max_torque_nm)) << what;
  EXPECT_EQ(a.steps, b.steps) << what;
  EXPECT_TRUE(same_bits(a.duration_s, b.duration_s)) << what;
  EXPECT_EQ(a.torques_estimated, b.torques_estimated) << what;
}

void expect_same(const sim::JointHumanFactors& a, const sim::JointHumanFactors& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) expect_same(a[i], b[i], what + "[" + std::to_string(i) + "]");
}

void expect_same(const sim::RunResult& a, const sim::RunResult& b) {
  EXPECT_EQ(a.succeeded, b.succeeded);
  EXPECT_EQ(a.end_reason, b.end_reason);
  EXPECT_EQ(a.level, b.level);
  EXPECT_TRUE(same_bits(a.time_step_s, b.time_step_s));
  EXPECT_TRUE(same_bits(a.duration_s, b.duration_s));
  EXPECT_EQ(a.steps, b.steps);
  ASSERT_EQ(a.tasks.size(), b.tasks.size());
  for (std::size_t i = 0; i < a.tasks.size(); ++i) {
    EXPECT_EQ(a.tasks[i].path, b.tasks[i].path);
    EXPECT_EQ(a.tasks[i].state, b.tasks[i].state);
    expect_same(a.tasks[i].start_s, b.tasks[i].start_s, "start_s");
    expect_same(a.tasks[i].end_s, b.tasks[i].end_s, "end_s");
    expect_same(a.tasks[i].target_time_s, b.tasks[i].target_time_s, "target_time_s");
    EXPECT_EQ(a.tasks[i].leaf, b.tasks[i].leaf);
  }
  ASSERT_EQ(a.failures.size(), b.failures.size());
  for (std::size_t i = 0; i < a.failures.size(); ++i) {
    EXPECT_EQ(a.failures[i].task, b.failures[i].task);
    EXPECT_EQ(a.failures[i].reason, b.failures[i].reason);
    expect_same(a.failures[i].distance_m, b.failures[i].distance_m, "distance_m");
    EXPECT_EQ(a.failures[i].message, b.failures[i].message);
    EXPECT_TRUE(same_bits(a.failures[i].time_s, b.failures[i].time_s));
    EXPECT_EQ(a.failures[i].joint, b.failures[i].joint);
  }
  ASSERT_EQ(a.events.size(), b.events.size());
  for (std::size_t i = 0; i < a.events.size(); ++i) {
    EXPECT_EQ(a.events[i].task, b.events[i].task);
    EXPECT_EQ(a.events[i].state, b.events[i].state);
    EXPECT_TRUE(same_bits(a.events[i].time_s, b.events[i].time_s));
    EXPECT_EQ(a.events[i].message, b.events[i].message);
  }
  EXPECT_EQ(a.messages, b.messages);
  expect_same(a.joints, b.joints, "joints");
  ASSERT_EQ(a.per_task.size(), b.per_task.size());
  for (const auto& [path, joints] : a.per_task) {
    ASSERT_TRUE(b.per_task.count(path)) << path;
    expect_same(joints, b.per_task.at(path), path);
  }
  EXPECT_EQ(a.reference_arm, b.reference_arm);
  EXPECT_EQ(a.torques_estimated, b.torques_estimated);
  EXPECT_EQ(a.planned_motions, b.planned_motions);
  ASSERT_EQ(a.grasps.size(), b.grasps.size());
  for (std::size_t i = 0; i < a.grasps.size(); ++i) {
    EXPECT_EQ(a.grasps[i].object, b.grasps[i].object);
    EXPECT_EQ(a.grasps[i].poi, b.grasps[i].poi);
    EXPECT_EQ(a.grasps[i].configuration, b.grasps[i].configuration);
    EXPECT_EQ(a.grasps[i].finger_contacts, b.grasps[i].finger_contacts);
    EXPECT_TRUE(same_bits(a.grasps[i].palm_distance_m, b.grasps[i].palm_distance_m));
    EXPECT_TRUE(same_bits(a.grasps[i].score, b.grasps[i].score));
  }
  ASSERT_EQ(a.visibility.size(), b.visibility.size());
  for (std::size_t i = 0; i < a.visibility.size(); ++i) {
    EXPECT_EQ(a.visibility[i].object, b.visibility[i].object);
    EXPECT_TRUE(same_bits(a.visibility[i].t_s, b.visibility[i].t_s));
    EXPECT_EQ(a.visibility[i].eye, b.visibility[i].eye);
    EXPECT_EQ(a.visibility[i].target_pixels, b.visibility[i].target_pixels);
    EXPECT_TRUE(same_bits(a.visibility[i].visible_share, b.visibility[i].visible_share));
    EXPECT_TRUE(same_bits(a.visibility[i].michelson_contrast, b.visibility[i].michelson_contrast));
  }
  ASSERT_EQ(a.sounds.size(), b.sounds.size());
  for (std::size_t i = 0; i < a.sounds.size(); ++i) {
    EXPECT_EQ(a.sounds[i].sound, b.sounds[i].sound);
    EXPECT_TRUE(same_bits(a.sounds[i].t_s, b.sounds[i].t_s));
    EXPECT_TRUE(same_bits(a.sounds[i].left_sensation_level_db, b.sounds[i].left_sensation_level_db));
    EXPECT_TRUE(same_bits(a.sounds[i].right_sensation_level_db, b.sounds[i].right_sensation_level_db));
    EXPECT_EQ(a.sounds[i].audible, b.sounds[i].audible);
  }
  EXPECT_EQ(a.notes, b.notes);
}

// The study of the drawer job, run by run (as the server's workers run it).
struct DrawerStudy {
  sim::StudySpec spec;
  sim::StudyResult result;
};

const DrawerStudy& drawer_study() {
  static const DrawerStudy study = [] {
    DrawerStudy s;
    s.spec = api::validate_job(load("drawer-job.json"), {});
    s.result.name = s.spec.name;
    s.result.level = s.spec.params.level;
    s.result.time_step_s = s.spec.params.time_step_s;
    for (std::size_t u = 0; u < s.spec.users.size(); ++u) {
      sim::UserRuns runs = sim::user_runs_of(s.spec, static_cast<int>(u));
      for (int r = 0; r < s.spec.repetitions; ++r) {
        runs.runs.push_back(sim::run_simulation(sim::run_setup(s.spec, static_cast<int>(u), r)));
        runs.seeds.push_back(sim::run_seed(s.spec.params.seed, static_cast<int>(u), r));
      }
      s.result.users.push_back(std::move(runs));
    }
    return s;
  }();
  return study;
}

sim::RunResult through_text(const sim::RunResult& r) { return api::run_result_from_json(json::parse(api::run_result_to_json(r).dump())); }

}  // namespace

TEST(RunResultDocument, EveryFieldOfARealRunRoundTripsBitForBit) {
  const DrawerStudy& s = drawer_study();
  int runs = 0;
  for (const sim::UserRuns& u : s.result.users)
    for (const sim::RunResult& r : u.runs) {
      ASSERT_FALSE(r.tasks.empty());
      ASSERT_FALSE(r.joints.empty());
      ASSERT_FALSE(r.per_task.empty());
      ASSERT_FALSE(r.events.empty());
      expect_same(r, through_text(r));
      ++runs;
    }
  EXPECT_EQ(runs, 6);
}

TEST(RunResultDocument, TheRebuiltStudySummarisesExactlyAsTheOriginal) {
  const DrawerStudy& s = drawer_study();
  sim::StudyResult rebuilt;
  rebuilt.name = s.result.name;
  rebuilt.level = s.result.level;
  rebuilt.time_step_s = s.result.time_step_s;
  for (std::size_t u = 0; u < s.result.users.size(); ++u) {
    sim::UserRuns r = sim::user_runs_of(s.spec, static_cast<int>(u));  // as the server rebuilds it from the job spec
    r.seeds = s.result.users[u].seeds;
    for (const sim::RunResult& run : s.result.users[u].runs) r.runs.push_back(through_text(run));
    rebuilt.users.push_back(std::move(r));
  }
  std::vector<const sim::Skeleton*> skeletons;
  for (const sim::StudyUser& u : s.spec.users) skeletons.push_back(&u.skeleton);
  EXPECT_EQ(api::results_summary(rebuilt, skeletons, "job-1", "succeeded"), api::results_summary(s.result, skeletons, "job-1", "succeeded"));
  for (std::size_t u = 0; u < rebuilt.users.size(); ++u)
    for (int r = 0; r < s.spec.repetitions; ++r)
      EXPECT_EQ(api::run_document(rebuilt, *skeletons[u], static_cast<int>(u), r), api::run_document(s.result, *skeletons[u], static_cast<int>(u), r));
}

TEST(RunResultDocument, TheRebuiltStudyKeepsEachUsersPlacement) {
  // The placement is the job spec's, not the stored run's: the server rebuilds it from the spec
  // (sim::user_runs_of), and the summary and run documents name it as veritas-sim does.
  const sim::StudySpec spec = api::validate_job(load("moved-user-job.json"), {});
  const sim::StudyResult original = sim::run_study(spec);
  sim::StudyResult rebuilt;
  rebuilt.name = original.name;
  rebuilt.level = original.level;
  rebuilt.time_step_s = original.time_step_s;
  for (std::size_t u = 0; u < spec.users.size(); ++u) {
    sim::UserRuns r = sim::user_runs_of(spec, static_cast<int>(u));
    r.seeds = original.users[u].seeds;
    for (const sim::RunResult& run : original.users[u].runs) r.runs.push_back(through_text(run));
    rebuilt.users.push_back(std::move(r));
  }
  const std::vector<const sim::Skeleton*> skeletons = {&spec.users[0].skeleton, &spec.users[1].skeleton};
  const json summary = api::results_summary(rebuilt, skeletons, "job-1", "succeeded");
  EXPECT_EQ(summary, api::results_summary(original, skeletons, "job-1", "succeeded"));
  EXPECT_EQ(summary["user_models"][0]["placement"]["overridden"], false);
  EXPECT_EQ(summary["user_models"][1]["placement"]["overridden"], true);
  EXPECT_EQ(summary["user_models"][1]["placement"]["root"]["position"][0], 0.0);
  for (int u : {0, 1}) EXPECT_EQ(api::run_document(rebuilt, *skeletons[static_cast<std::size_t>(u)], u, 0), api::run_document(original, *skeletons[static_cast<std::size_t>(u)], u, 0));
}

TEST(RunResultDocument, OptionalsNonFiniteValuesAndEverySideSurvive) {
  sim::RunResult r;
  r.succeeded = false;
  r.end_reason = "physics_instability";
  r.level = 2;
  r.time_step_s = 0.001;
  r.duration_s = std::numeric_limits<double>::infinity();
  r.steps = 123456789012L;
  r.tasks.push_back({"a/b", sim::TaskState::Failed, 0.1, std::nullopt, 2.5, true});
  r.failures.push_back({"a/b", "cannot_reach", std::numeric_limits<double>::quiet_NaN(), "too far", -0.0, "LeftShoulder_joint"});
  r.failures.push_back({"a", "max_sim_time", std::nullopt, "", 120.0, ""});
  r.events.push_back({"a", sim::TaskState::Running, 0.0, "started \"quoted\"\n"});
  r.messages = {"a/b: hello", "ünïcode ✓"};
  sim::HumanFactorMetrics m;
  m.mean_torque_nm = 1.0 / 3.0;
  m.kinetic_energy_j = -std::numeric_limits<double>::infinity();
  m.steps = 7;
  m.torques_estimated = true;
  r.joints = {m, sim::HumanFactorMetrics{}};
  r.per_task["a/b"] = {m};
  r.per_task["a/~/c"] = {};
  r.torques_estimated = true;
  r.planned_motions = 2;
  r.grasps.push_back({"bar", "bar/front", "power", 7, 0.0123456789, 2.25});
  r.grasps.push_back({"cup \"handle\"", "cup/rim", "pinch", 0, 0.0, 0.0});
  r.visibility.push_back({"handle", 1.25, sim::Eye::Right, 314, 0.3333333333333333, 0.125});
  r.sounds.push_back({"chime", 0.5, 12.25, -3.5, true});
  r.notes = {"note"};
  for (sim::Side side : {sim::Side::Center, sim::Side::Left, sim::Side::Right}) {
    r.reference_arm = side;
    expect_same(r, through_text(r));
  }
  EXPECT_EQ(api::run_result_to_json(r)["duration_s"], "Infinity");
}

TEST(RunResultDocument, ABrokenDocumentIsRefusedAtThePointerOfItsFirstProblem) {
  const json good = api::run_result_to_json(drawer_study().result.users[0].runs[0]);
  const auto pointer_of = [](const json& d) -> std::string {
    try {
      (void)api::run_result_from_json(d);
    } catch (const api::DocumentError& e) {
      return e.errors().at(0).pointer;
    }
    return "(accepted)";
  };
  EXPECT_EQ(pointer_of(good), "(accepted)");
  EXPECT_EQ(pointer_of(json::array()), "");
  json d = good;
  d.erase("steps");
  EXPECT_EQ(pointer_of(d), "/steps");
  d = good;
  d["tasks"][1]["state"] = "Sleeping";
  EXPECT_EQ(pointer_of(d), "/tasks/1/state");
  d = good;
  d["joints"][4]["energy_j"] = "lots";
  EXPECT_EQ(pointer_of(d), "/joints/4/energy_j");
  d = good;
  d["per_task"][d["per_task"].begin().key()][0]["steps"] = -1;
  EXPECT_EQ(pointer_of(d).rfind("/per_task/", 0), 0u);
  d = good;
  d["reference_arm"] = "both";
  EXPECT_EQ(pointer_of(d), "/reference_arm");
  d = good;
  d["level"] = 3;
  EXPECT_EQ(pointer_of(d), "/level");
  EXPECT_THROW((void)api::run_result_from_json(json::object()), std::runtime_error);
}
