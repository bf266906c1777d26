// SoundAudible in runs (issue 12 item 7): a chime declared in the scene reaches the user's ears
// where the head is; a task that needs it heard succeeds for a fully capable user and fails with
// cannot_hear for a user with profound hearing loss; the farther the chime, the less above threshold.
#include "veritas/api/user_model_document.hpp"
#include "veritas/sim/high_level_actions.hpp"
#include "veritas/sim/simulation.hpp"

#include <gtest/gtest.h>

using namespace veritas;
using namespace veritas::sim;

namespace {

const Skeleton& skeleton() {
  static const Skeleton s = build_skeleton();
  return s;
}

/// A speaker `distance_m` ahead of the standing avatar at head height with a 1 kHz chime of 60 dB
/// SPL at 1 m (a car's door-ajar chime is of that order: estimate).
SceneDescription speaker_ahead(double distance_m) {
  SceneDescription s;
  ObjectDescription floor;
  floor.name = "floor";
  floor.kind = ObjectKind::Floor;
  floor.shape = BoxShape{Vec3(8, 8, 0.1)};
  floor.pose.position_m = Vec3(0, 0, -0.05);
  s.objects.push_back(floor);
  ObjectDescription speaker;
  speaker.name = "speaker";
  speaker.kind = ObjectKind::Static;
  speaker.shape = BoxShape{Vec3(0.1, 0.1, 0.1)};
  speaker.pose.position_m = Vec3(distance_m, 0, 1.6);
  speaker.pois.push_back(PoiDescription{"cone", Vec3(-0.05, 0, 0), std::nullopt, std::nullopt});
  s.objects.push_back(speaker);
  SoundDescription chime;
  chime.name = "chime";
  chime.frequency_hz = 1000.0;
  chime.level_db_spl = 60.0;
  chime.source = "speaker/cone";
  s.sounds.push_back(chime);
  return s;
}

/// Hear the chime within 0.3 s.
ScenarioDescription hear_the_chime() {
  TaskDescription hear;
  hear.name = "hear";
  TaskCondition audible;
  audible.type = TaskConditionType::SoundAudible;
  audible.sound = "chime";
  TaskResult succeed;
  succeed.type = TaskResultType::SetTaskState;
  succeed.state = TaskState::Succeeded;
  hear.rules.push_back({"heard", {audible}, {succeed}});
  TaskCondition late;
  late.type = TaskConditionType::TimeSinceTaskStarted_GreaterThan;
  late.value = 0.3;
  TaskResult fail = succeed;
  fail.state = TaskState::Failed;
  hear.rules.push_back({"not_heard", {late}, {fail}});
  ScenarioDescription s;
  s.root = hear;
  return s;
}

RunSetup setup(const std::string& preset, double distance_m) {
  RunSetup r;
  r.skeleton = &skeleton();
  r.scene = speaker_ahead(distance_m);
  r.scenario = hear_the_chime();
  r.avatar.fixed_root = true;
  r.hearing = api::preset_user_model(preset).hearing;
  r.params.level = 1;
  r.params.max_sim_time_s = 2.0;
  return r;
}

}  // namespace

TEST(SoundRun, AFullyCapableUserHearsTheChimeAndAProfoundlyDeafUserFailsWithCannotHear) {
  const RunResult full = run_simulation(setup("fully-capable", 1.0));
  EXPECT_TRUE(full.succeeded);
  ASSERT_EQ(full.sounds.size(), 1u);
  EXPECT_TRUE(full.sounds[0].audible);
  EXPECT_GT(full.sounds[0].left_sensation_level_db, 40.0);

  const RunResult deaf = run_simulation(setup("profound-residual-low", 1.0));
  EXPECT_FALSE(deaf.succeeded);
  ASSERT_EQ(deaf.failures.size(), 1u);
  EXPECT_EQ(deaf.failures[0].task, "hear");
  EXPECT_EQ(deaf.failures[0].reason, "cannot_hear");
  EXPECT_NE(deaf.failures[0].message.find("\"chime\""), std::string::npos) << deaf.failures[0].message;
  ASSERT_EQ(deaf.sounds.size(), 1u);
  EXPECT_FALSE(deaf.sounds[0].audible);
  EXPECT_LT(deaf.sounds[0].right_sensation_level_db, 0.0);
}

TEST(SoundRun, AFartherChimeReachesTheEarsLessAboveThreshold) {
  const RunResult near = run_simulation(setup("presbycusis-moderate", 1.0));
  const RunResult far = run_simulation(setup("presbycusis-moderate", 4.0));
  ASSERT_EQ(near.sounds.size(), 1u);
  ASSERT_EQ(far.sounds.size(), 1u);
  // Four times the distance: 12 dB less (spherical spreading), within the head's size.
  EXPECT_NEAR(near.sounds[0].left_sensation_level_db - far.sounds[0].left_sensation_level_db, 12.0, 1.0);
}

TEST(SoundRun, AnUnknownSoundIsRefusedNamingTheFieldAndTheSceneSounds) {
  RunSetup s = setup("fully-capable", 1.0);
  s.scenario.root.rules[0].conditions[0].sound = "siren";
  const std::vector<SimulationError> errors = simulation_errors(s);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().field(), "/scenario/root/rules/0/conditions/0/sound");
  EXPECT_NE(std::string(errors.front().what()).find("chime"), std::string::npos) << errors.front().what();
}
