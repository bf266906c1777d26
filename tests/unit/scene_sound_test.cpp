// Scene sounds (issue 12 item 7): the level that reaches each ear by spherical spreading, where
// the ears are, whether each ear of a preset user hears a chime, and the scene's checks of sounds.
#include "veritas/api/user_model_document.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/physics_world.hpp"
#include "veritas/sim/scene.hpp"
#include "veritas/sim/scene_sound.hpp"
#include "veritas/sim/scene_validation.hpp"
#include "veritas/sim/user_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace veritas::sim;

namespace {

SoundDescription chime(double level_db_spl = 60.0, double frequency_hz = 1000.0) {
  SoundDescription s;
  s.name = "chime";
  s.frequency_hz = frequency_hz;
  s.level_db_spl = level_db_spl;
  s.reference_distance_m = 1.0;
  s.position_m = Vec3::Zero();
  return s;
}

/// The chime 1 m in front of the head (between the ears, at ear height) of a standing body.
struct Listener {
  Skeleton skeleton;
  Configuration configuration;
  std::array<Vec3, 2> ears;
  Vec3 front_m;

  explicit Listener(const UserModel& model)
      : skeleton(build_user_skeleton(model)), configuration(Configuration::standing(skeleton)) {
    ears = ear_positions_m(skeleton, configuration);
    front_m = 0.5 * (ears[0] + ears[1]) + Vec3(1.0, 0.0, 0.0);
  }
  ToneAudibility hears(const SoundDescription& sound) const {
    return scene_sound_audibility(model_hearing, sound, sound_at_ears(sound, front_m, ears[0], ears[1]));
  }
  HearingCapabilities model_hearing;
};

Listener listener(const std::string& preset) {
  const UserModel model = veritas::api::preset_user_model(preset);
  Listener l(model);
  l.model_hearing = model.hearing;
  return l;
}

}  // namespace

TEST(SceneSound, TheLevelFallsBy6DbPerDoublingOfDistance) {
  const SoundDescription s = chime(60.0);
  const Vec3 source(0, 0, 0);
  for (double d : {0.25, 0.5, 1.0, 2.0, 4.0}) {
    const SoundAtEars near = sound_at_ears(s, source, Vec3(d, 0, 0), Vec3(0, d, 0));
    const SoundAtEars far = sound_at_ears(s, source, Vec3(2 * d, 0, 0), Vec3(0, 0, 2 * d));
    EXPECT_NEAR(near.left_db_spl - far.left_db_spl, 20.0 * std::log10(2.0), 1e-12) << d;  // 6.02 dB
    EXPECT_NEAR(near.right_db_spl - far.right_db_spl, 6.0206, 1e-4) << d;
    EXPECT_DOUBLE_EQ(far.left_distance_m, 2 * d);
  }
  // At the reference distance the level is the declared one; 10 m away, 20 dB less.
  EXPECT_DOUBLE_EQ(spherical_spreading_level_db_spl(60.0, 1.0, 1.0), 60.0);
  EXPECT_NEAR(spherical_spreading_level_db_spl(60.0, 1.0, 10.0), 40.0, 1e-12);
  EXPECT_NEAR(spherical_spreading_level_db_spl(60.0, 0.5, 1.0), 60.0 - 6.0206, 1e-4);
}

TEST(SceneSound, AnEarAtTheSourceGetsTheLevelAtTheMinimumDistance) {
  const SoundDescription s = chime(60.0);
  const SoundAtEars at = sound_at_ears(s, Vec3::Zero(), Vec3::Zero(), Vec3(0.05, 0, 0));
  EXPECT_TRUE(std::isfinite(at.left_db_spl));
  EXPECT_DOUBLE_EQ(at.left_db_spl, 60.0 + 20.0);  // 0.1 m: 20 dB above the level at 1 m
  EXPECT_DOUBLE_EQ(at.right_db_spl, at.left_db_spl);
  EXPECT_DOUBLE_EQ(at.left_distance_m, 0.0);
}

TEST(SceneSound, TheNearerEarGetsMoreOfASoundFromTheSide) {
  const Listener l = listener("fully-capable");
  const Vec3 left_side = 0.5 * (l.ears[0] + l.ears[1]) + Vec3(0, 0.5, 0);
  const SoundAtEars at = sound_at_ears(chime(), left_side, l.ears[0], l.ears[1]);
  EXPECT_GT(at.left_db_spl, at.right_db_spl + 2.0);  // 0.425 m against 0.575 m: 2.6 dB, no head shadow
}

TEST(SceneSound, EarsAreEitherSideOfTheHeadAHeadBreadthApartAndMoveWithIt) {
  const Skeleton s = build_skeleton();  // 1.75 m
  Configuration c = Configuration::standing(s);
  const auto [left, right] = ear_positions_m(s, c);
  // The avatar faces +x, its left is +y (z up).
  EXPECT_GT(left.y(), 0.05);
  EXPECT_LT(right.y(), -0.05);
  EXPECT_NEAR((left - right).norm(), 0.150, 0.01);  // ear to ear (bitragion breadth about 14-15 cm)
  EXPECT_NEAR(left.x(), right.x(), 1e-9);
  EXPECT_NEAR(left.z(), right.z(), 1e-9);
  const Vec3 head = bone_frame(s, c, s.find_bone("Head")).translation();
  EXPECT_GT(left.z(), head.z());  // above the atlanto-occipital joint, near eye height
  const Vec3 eye = forward_kinematics(s, c).poi_position(s, s.find_poi("LeftEye"));
  EXPECT_NEAR(left.z(), eye.z(), 0.03);
  EXPECT_LT(left.x(), eye.x());  // behind the eyes

  // Turning the head 40 deg to the left (Head_joint rotation_left) turns the ear axis with it.
  const Joint& head_joint = s.joints[static_cast<std::size_t>(s.find_joint("Head_joint"))];
  c.joint_angles(head_joint)[2] = deg_to_rad(40.0);
  const auto [left_turned, right_turned] = ear_positions_m(s, c);
  const Vec3 axis = (left_turned - right_turned).normalized();
  EXPECT_NEAR(std::atan2(-axis.x(), axis.y()), deg_to_rad(40.0), 1e-9);
  EXPECT_NEAR((left_turned - right_turned).norm(), (left - right).norm(), 1e-12);

  // Moving the whole body moves the ears by as much.
  Configuration moved = Configuration::standing(s);
  moved.root_position_m += Vec3(1.0, -2.0, 0.0);
  EXPECT_TRUE(ear_positions_m(s, moved)[0].isApprox(left + Vec3(1.0, -2.0, 0.0), 1e-12));
}

TEST(SceneSound, EarsScaleWithStature) {
  Anthropometry tall;
  tall.height_m = 1.95;
  const Skeleton s = build_skeleton(tall);
  const auto ears = ear_positions_m(s, Configuration::standing(s));
  EXPECT_NEAR((ears[0] - ears[1]).norm(), 0.150 * 1.95 / 1.75, 0.01);
}

TEST(SceneSound, AChimeAt60DbSplOneMetreAwayIsHeardByBothEarsOfAFullyCapableUser) {
  const Listener l = listener("fully-capable");
  const ToneAudibility a = l.hears(chime(60.0));
  EXPECT_TRUE(a.left.audible);
  EXPECT_TRUE(a.right.audible);
  // 60 dB SPL at 1.0 m less a few hundredths of a dB (the ears are 7.5 cm off the line), above
  // the 2.4 dB SPL free-field threshold at 1 kHz.
  EXPECT_NEAR(a.left.sensation_level_db, 60.0 - 2.4, 0.1);
}

TEST(SceneSound, PresbycusisModerateStillHearsThe1kHzChimeButNotA4kHzBeepAsQuiet) {
  const Listener l = listener("presbycusis-moderate");
  // ISO 7029 median, men aged 80: 15.4 dB HL at 1 kHz, so the threshold is 17.8 dB SPL.
  const ToneAudibility chime_1k = l.hears(chime(60.0));
  EXPECT_TRUE(chime_1k.left.audible);
  EXPECT_TRUE(chime_1k.right.audible);
  EXPECT_NEAR(chime_1k.left.sensation_level_db, 60.0 - 2.4 - 15.4, 0.1);
  // 61.5 dB HL at 4 kHz: threshold 56.1 dB SPL; a 4 kHz beep at 50 dB SPL at 1 m is lost to both ears.
  const ToneAudibility beep_4k = l.hears(chime(50.0, 4000.0));
  EXPECT_FALSE(beep_4k.left.audible);
  EXPECT_FALSE(beep_4k.right.audible);
  EXPECT_FALSE(beep_4k.either());
  // A fully capable user hears that beep.
  EXPECT_TRUE(listener("fully-capable").hears(chime(50.0, 4000.0)).either());
}

TEST(SceneSound, ProfoundResidualLowHearsNeitherEarOfThe1kHzChime) {
  const Listener l = listener("profound-residual-low");
  const ToneAudibility a = l.hears(chime(60.0));
  EXPECT_FALSE(a.left.audible);
  EXPECT_FALSE(a.right.audible);
  EXPECT_LT(a.left.sensation_level_db, 0.0);
}

TEST(SceneSound, ASourcePoiFollowsItsObjectAndAPositionStaysPut) {
  SceneDescription d;
  ObjectDescription dashboard;
  dashboard.name = "dashboard";
  dashboard.kind = ObjectKind::Static;
  dashboard.pose.position_m = Vec3(0.6, 0.0, 1.0);
  dashboard.pois.push_back({"speaker", Vec3(0.0, 0.2, 0.1), std::nullopt, std::nullopt});
  d.objects.push_back(dashboard);
  SoundDescription at_poi = chime();
  at_poi.position_m.reset();
  at_poi.source = "dashboard/speaker";
  d.sounds.push_back(at_poi);
  SoundDescription fixed = chime();
  fixed.name = "fan";
  fixed.position_m = Vec3(-1.0, 2.0, 0.5);
  d.sounds.push_back(fixed);
  PhysicsWorld world(Vec3(0, 0, -9.81), 0.005);
  const Scene scene(d, world);
  EXPECT_TRUE(sound_source_position_m(*find_sound(scene.description(), "chime"), scene).isApprox(Vec3(0.6, 0.2, 1.1), 1e-12));
  EXPECT_EQ(sound_source_position_m(*find_sound(scene.description(), "fan"), scene), Vec3(-1.0, 2.0, 0.5));
  EXPECT_EQ(find_sound(scene.description(), "siren"), nullptr);

  // All in one: a fully capable user standing at the origin hears the dashboard's chime.
  const Skeleton s = build_skeleton();
  const ToneAudibility a = scene_sound_audibility(HearingCapabilities{}, at_poi, scene, s, Configuration::standing(s));
  EXPECT_TRUE(a.left.audible && a.right.audible);
  EXPECT_GT(a.left.sensation_level_db, a.right.sensation_level_db);  // the speaker is on the user's left
}

TEST(SceneSound, BadSoundsAreSceneErrorsAtTheirPointers) {
  SceneDescription d;
  ObjectDescription box;
  box.name = "box";
  box.pois.push_back({"top", Vec3(0, 0, 0.5), std::nullopt, std::nullopt});
  d.objects.push_back(box);
  SoundDescription good = chime();
  d.sounds.push_back(good);
  EXPECT_TRUE(scene_errors(d).empty());

  SoundDescription a = chime();  // the same name
  a.frequency_hz = 19.0;
  a.level_db_spl = std::nan("");
  a.reference_distance_m = 0.0;
  SoundDescription b = chime();
  b.name = "";
  b.source = "box/bottom";
  b.position_m.reset();
  SoundDescription c = chime();
  c.name = "both";
  c.source = "box/top";  // and a position
  c.level_db_spl = 141.0;
  SoundDescription e = chime();
  e.name = "neither";
  e.position_m.reset();
  e.frequency_hz = 20001.0;
  d.sounds = {good, a, b, c, e};
  const std::vector<SceneError> errors = scene_errors(d);
  std::vector<std::string> fields;
  for (const SceneError& x : errors) fields.push_back(x.field());
  EXPECT_EQ(fields, (std::vector<std::string>{"/sounds/1/name", "/sounds/1/frequency_hz", "/sounds/1/level_db_spl",
                                              "/sounds/1/reference_distance_m", "/sounds/2/name", "/sounds/2/source",
                                              "/sounds/3/level_db_spl", "/sounds/3/source", "/sounds/4/frequency_hz",
                                              "/sounds/4/source"}));
  EXPECT_NE(std::string(errors[1].what()).find("must be a number in [20, 20000] Hz"), std::string::npos) << errors[1].what();
  EXPECT_NE(std::string(errors[2].what()).find("[-20, 140] dB SPL"), std::string::npos) << errors[2].what();
  EXPECT_NE(std::string(errors[5].what()).find("has no PoI \"bottom\" (it has: top)"), std::string::npos) << errors[5].what();
  EXPECT_NE(std::string(errors[7].what()).find("exactly one of source"), std::string::npos) << errors[7].what();
  EXPECT_THROW(validate_scene(d), SceneError);
}
