// The user model (CONTRACT §5; seed §2.1.1, §3.2.1.2, §3.2.4.3, §6.2): the five presets of the
// seed's experiments parse, build skeletons and differ from the fully capable user as the seed says;
// the right arm reaches the automotive storage compartment except for the rheumatoid-arthritis user,
// who reaches it once the seat moves closer; every mistake of a document is reported at once; round
// trips are lossless; the JSON Schema agrees with the parser.
#include "veritas/api/user_model_document.hpp"
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/user_model.hpp"

#include <gtest/gtest.h>

#include "schema_walk.hpp"
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

using namespace veritas;
using nlohmann::json;
using veritas::testing::unlisted_keys;
using sim::deg_to_rad;
using sim::Vec3;

namespace {

const std::vector<std::string> kPresets = {"cataract-glare", "deuteranomaly", "deuteranopia", "elderly", "fully-capable", "glaucoma", "hemiparesis", "low-frequency-rising", "macular-degeneration", "noise-induced-mild", "noise-induced-severe", "otitis", "otosclerosis", "presbycusis-mild", "presbycusis-moderate", "profound-residual-low", "protanomaly", "protanopia", "rheumatoid-arthritis", "spinal-cord-injury", "tritanomaly", "tritanopia"};

sim::Skeleton preset_skeleton(const std::string& name) { return sim::build_user_skeleton(api::preset_user_model(name)); }

const sim::Joint& joint(const sim::Skeleton& s, const std::string& name) {
  const int j = s.find_joint(name);
  EXPECT_GE(j, 0) << name;
  return s.joints.at(static_cast<std::size_t>(j));
}
const sim::Dof& dof(const sim::Skeleton& s, const std::string& name, std::size_t k) { return joint(s, name).dofs.at(k); }

std::vector<api::FieldError> errors_of(const json& document) {
  try {
    api::parse_user_model(document, "/user_models/0");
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
void expect_error(const std::vector<api::FieldError>& errors, const std::string& pointer, const std::string& part) {
  const auto it = std::find_if(errors.begin(), errors.end(), [&](const api::FieldError& e) { return e.pointer == pointer; });
  ASSERT_NE(it, errors.end()) << "no error at " << pointer << " in\n" << dump(errors);
  EXPECT_NE(it->message.find(part), std::string::npos) << pointer << ": " << it->message;
}

// ---- the right arm's reach (seed §6.2.1) -------------------------------------------------------

/// The closest the right index fingertip gets to `target` (world) with the body seated upright and
/// only the right arm moving (shoulder: 3 DoF, elbow flexion, wrist flexion) within the user's
/// ranges of motion: a coarse grid over the ranges, then a pattern search from the best cells.
double closest_right_index_approach(const sim::Skeleton& s, const Vec3& target) {
  sim::Configuration c = sim::Configuration::seated(s);
  const sim::Joint& shoulder = joint(s, "RightShoulder_joint");
  const sim::Joint& elbow = joint(s, "RightElbow_joint");
  const sim::Joint& wrist = joint(s, "RightWrist_joint");
  const std::array<const sim::Dof*, 5> dofs = {&shoulder.dofs[0], &shoulder.dofs[1], &shoulder.dofs[2], &elbow.dofs[0], &wrist.dofs[0]};
  const std::array<double*, 5> q = {&c.joint_angles(shoulder)[0], &c.joint_angles(shoulder)[1], &c.joint_angles(shoulder)[2],
                                    &c.joint_angles(elbow)[0], &c.joint_angles(wrist)[0]};
  const int poi = s.find_poi("RightIndexFingertip");
  const int bone = s.pois[static_cast<std::size_t>(poi)].bone;
  // Only the shoulder, elbow and wrist move: the frame above the shoulder and the fingertip in the
  // hand's frame are fixed, so each evaluation composes three joints instead of the whole path
  // from the root (the grid below evaluates ~10^5 postures; under AddressSanitizer that mattered).
  const sim::Pose3 above_shoulder = sim::bone_frame(s, c, shoulder.parent_bone);
  const Vec3 tip_in_hand = sim::bone_frame(s, c, wrist.child_bone).inverse() * (sim::bone_frame(s, c, bone) * s.pois[static_cast<std::size_t>(poi)].offset_m);
  EXPECT_EQ(elbow.parent_bone, shoulder.child_bone);
  EXPECT_EQ(wrist.parent_bone, elbow.child_bone);
  const std::array<const sim::Joint*, 3> arm = {&shoulder, &elbow, &wrist};
  // The answer depends only on these numbers: many presets (the senses') share the fully capable
  // arm, so each distinct arm is searched once.
  std::vector<double> key(target.data(), target.data() + 3);
  const auto add = [&](const auto& m) { key.insert(key.end(), m.data(), m.data() + m.size()); };
  add(above_shoulder.matrix());
  add(tip_in_hand);
  for (const sim::Joint* j : arm) {
    add(j->offset_m);
    add(c.joint_angles(*j));
    for (const sim::Dof& d : j->dofs) key.insert(key.end(), {d.axis.x(), d.axis.y(), d.axis.z(), d.min_rad, d.max_rad});
  }
  static std::map<std::vector<double>, double> searched;
  if (const auto it = searched.find(key); it != searched.end()) return it->second;
  long evaluations = 0;
  const auto distance = [&](const std::array<double, 5>& x) {
    for (std::size_t i = 0; i < 5; ++i) *q[i] = std::clamp(x[i], dofs[i]->min_rad, dofs[i]->max_rad);
    sim::Pose3 frame = above_shoulder;
    for (const sim::Joint* j : arm) {  // as bone_frame composes them (forward_kinematics.cpp)
      frame.translation() = frame * j->offset_m;
      frame.linear() = frame.linear() * sim::joint_rotation(*j, c.joint_angles(*j));
    }
    const Vec3 tip = frame * tip_in_hand;
    if (++evaluations % 4096 == 1) {  // now and then, against the whole path
      EXPECT_LT((sim::bone_frame(s, c, bone) * s.pois[static_cast<std::size_t>(poi)].offset_m - tip).norm(), 1e-12);
    }
    return (tip - target).norm();
  };
  const std::array<int, 5> steps = {19, 19, 7, 13, 3};
  std::vector<std::pair<double, std::array<double, 5>>> cells;
  std::array<int, 5> i{};
  for (i[0] = 0; i[0] < steps[0]; ++i[0])
    for (i[1] = 0; i[1] < steps[1]; ++i[1])
      for (i[2] = 0; i[2] < steps[2]; ++i[2])
        for (i[3] = 0; i[3] < steps[3]; ++i[3])
          for (i[4] = 0; i[4] < steps[4]; ++i[4]) {
            std::array<double, 5> x{};
            for (std::size_t k = 0; k < 5; ++k)
              x[k] = dofs[k]->min_rad + (dofs[k]->max_rad - dofs[k]->min_rad) * i[k] / (steps[k] - 1);
            cells.emplace_back(distance(x), x);
          }
  std::partial_sort(cells.begin(), cells.begin() + 8, cells.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  double best = cells.front().first;
  for (std::size_t n = 0; n < 8; ++n) {
    auto [d, x] = cells[n];
    for (double step = deg_to_rad(8); step > deg_to_rad(0.05); step *= 0.5)
      for (bool improved = true; improved;) {
        improved = false;
        for (std::size_t k = 0; k < 5; ++k)
          for (const double sign : {1.0, -1.0}) {
            std::array<double, 5> y = x;
            y[k] = std::clamp(y[k] + sign * step, dofs[k]->min_rad, dofs[k]->max_rad);
            const double dy = distance(y);
            if (dy < d - 1e-7) {
              d = dy;
              x = y;
              improved = true;
            }
          }
      }
    best = std::min(best, d);
  }
  searched[key] = best;
  return best;
}

/// The storage compartment's handle (seed §6.2.1, Figure 59) relative to the seated driver's right
/// shoulder: 0.64 m ahead, 0.28 m to the right, 5 cm below (dashboard height): 0.70 m away, about the
/// length of the arm (0.70 m shoulder to index fingertip for 1.75 m), so that only a nearly straight
/// arm raised to about 85 deg reaches it. Moving the seat 0.15 m forward brings it to 0.57 m.
const Vec3 kHandleFromShoulder(0.64, -0.28, -0.05);
const Vec3 kSeatForward(0.15, 0.0, 0.0);
constexpr double kReachTolerance_m = 0.01;

Vec3 seated_right_shoulder(const sim::Skeleton& s) {
  return sim::forward_kinematics(s, sim::Configuration::seated(s)).joint_position(s, s.find_joint("RightShoulder_joint"));
}

// ---- schema walk (as documents_test.cpp) --------------------------------------------------------

json read_schema() { return veritas::testing::read_schema("user_model.schema.json"); }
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
      if (k != "properties") schema_property_names(v, out);
  } else if (node.is_array()) {
    for (const json& v : node) schema_property_names(v, out);
  }
}

/// A user model using every member the parser knows.
json everything_document() {
  return json::parse(R"({
    "name": "everything",
    "anthropometry": {"sex": "female", "height_m": 1.62, "mass_kg": 58},
    "joints": {
      "RightShoulder_joint": {"rom_deg": [[-40, 120], null, [-60, 50]], "comfort_deg": [20, null, 0], "agility": [0.8, 0.8, null],
                              "torque": {"min_nm": 2, "base_nm": 60, "factor": 0.8}},
      "LeftKnee_joint": {"rom_deg": [[0, 110], null]}
    },
    "strength": [{"bone": "LeftHand", "posture": {"LeftElbow_joint": [90, 0]}, "mass_kg": 5},
                 {"bone": "Head", "posture": "seated", "mass_kg": 0.5}],
    "gait": {"cadence_steps_per_min": 100, "step_length_m": {"left": 0.6, "right": 0.58}, "stance_fraction": 0.63, "max_turn_deg": 40},
    "look": {"max_head_velocity_deg_s": 150, "max_eye_velocity_deg_s": 400},
    "vision": {"impairments": [{"type": "deuteranomaly", "severity": 0.6}, {"type": "glaucoma", "severity": 0.4, "remaining_field_deg": 20}]},
    "hearing": {"audiogram_db_hl": {"left": {"125": 5, "250": 5, "500": 10, "750": 10, "1000": 15, "1500": 20, "2000": 25, "3000": 30,
                                             "4000": 40, "6000": 45, "8000": 50},
                                    "right": {"4000": 35}}},
    "cognition": {"pre_action_delay_s": 0.4, "in_action_factor": 1.5},
    "sources": [{"claim": "test", "source": "none"}]
  })");
}

}  // namespace

TEST(UserModelPresets, EveryPresetOfTheSeedsExperimentsParsesAndBuildsASkeleton) {
  EXPECT_EQ(api::preset_names(), kPresets);
  for (const std::string& name : kPresets) {
    SCOPED_TRACE(name);
    const sim::UserModel m = api::preset_user_model(name);
    EXPECT_EQ(m.name, name);
    EXPECT_FALSE(m.sources.empty()) << "every preset says where its numbers come from";
    const sim::Skeleton s = sim::build_user_skeleton(m);
    EXPECT_EQ(s.joints.size(), 50u);
    for (const sim::Joint& j : s.joints)
      for (const sim::Dof& d : j.dofs) {
        EXPECT_LE(d.min_rad, d.max_rad) << j.name;
        EXPECT_GE(d.comfort_rad, d.min_rad) << j.name << " " << d.name;
        EXPECT_LE(d.comfort_rad, d.max_rad) << j.name << " " << d.name;
      }
    // Seated and standing stay possible for every user (the experiments' postures).
    EXPECT_TRUE(sim::within_range_of_motion(s, sim::Configuration::seated(s)));
    EXPECT_TRUE(sim::within_range_of_motion(s, sim::Configuration::standing(s)));
  }
}

TEST(UserModelPresets, FullyCapableIsExactlyTheParametricDefaultSkeleton) {
  const sim::Skeleton a = preset_skeleton("fully-capable");
  const sim::Skeleton b = sim::build_skeleton();
  const sim::Skeleton c = sim::build_user_skeleton(sim::UserModel{});
  for (const sim::Skeleton* x : {&a, &c}) {
    ASSERT_EQ(x->joints.size(), b.joints.size());
    ASSERT_EQ(x->bones.size(), b.bones.size());
    EXPECT_EQ(x->dof_count, b.dof_count);
    for (std::size_t j = 0; j < b.joints.size(); ++j) {
      const sim::Joint& p = x->joints[j];
      const sim::Joint& q = b.joints[j];
      EXPECT_EQ(p.name, q.name);
      EXPECT_EQ(p.offset_m, q.offset_m);
      EXPECT_EQ(p.torque.min_nm, q.torque.min_nm) << q.name;
      EXPECT_EQ(p.torque.base_nm, q.torque.base_nm) << q.name;
      EXPECT_EQ(p.torque.factor, q.torque.factor) << q.name;
      ASSERT_EQ(p.dofs.size(), q.dofs.size());
      for (std::size_t k = 0; k < q.dofs.size(); ++k) {
        EXPECT_EQ(p.dofs[k].axis, q.dofs[k].axis);
        EXPECT_EQ(p.dofs[k].min_rad, q.dofs[k].min_rad) << q.name;
        EXPECT_EQ(p.dofs[k].max_rad, q.dofs[k].max_rad) << q.name;
        EXPECT_EQ(p.dofs[k].comfort_rad, q.dofs[k].comfort_rad) << q.name;
        EXPECT_EQ(p.dofs[k].agility, q.dofs[k].agility) << q.name;
      }
    }
    for (std::size_t i = 0; i < b.bones.size(); ++i) {
      EXPECT_EQ(x->bones[i].mass_kg, b.bones[i].mass_kg);
      EXPECT_EQ(x->bones[i].com_m, b.bones[i].com_m);
    }
  }
  EXPECT_EQ(api::preset_user_model("fully-capable").cognition.in_action_factor, 1.0);
}

TEST(UserModelPresets, ElderlyIsWeakerAtEveryJointItStatesAndMildlyLessMobile) {
  const sim::UserModel m = api::preset_user_model("elderly");
  const sim::Skeleton full = sim::build_skeleton();
  const sim::Skeleton old = sim::build_user_skeleton(m);
  // The joints it states: torque factors given, and the limb joints its strength statements load.
  std::set<std::string> stated;
  for (const auto& [name, o] : m.joints)
    if (o.torque_factor) stated.insert(name);
  sim::Skeleton plain = full;
  sim::apply_joint_overrides(plain, m);
  std::vector<sim::StrengthStatement> statements;
  for (const auto& st : m.strength) statements.push_back(sim::to_strength_statement(plain, st));
  const sim::DynamicsTrainingResult trained = sim::train_dynamics(plain, statements, sim::kDefaultTrainerGravity, sim::kUserModelTrainingScope);
  for (std::size_t j = 0; j < plain.joints.size(); ++j)
    if (trained.trained[j]) stated.insert(plain.joints[j].name);
  for (const char* name : {"RightShoulder_joint", "RightElbow_joint", "LeftShoulder_joint", "LeftElbow_joint", "RightKnee_joint"})
    EXPECT_TRUE(stated.count(name)) << name;
  for (const std::string& name : stated) {
    EXPECT_LT(joint(old, name).torque.max_nm(), joint(full, name).torque.max_nm()) << name;
    EXPECT_GT(joint(old, name).torque.factor, 0.4) << name << ": decreased, not lost";
  }
  // Shoulder and elbow factors from the trainer are about 0.7 (7 kg with the arm forward, 13 kg
  // with the elbow at 90 deg).
  EXPECT_NEAR(joint(old, "RightShoulder_joint").torque.factor, 0.7, 0.05);
  EXPECT_NEAR(joint(old, "LeftElbow_joint").torque.factor, 0.7, 0.05);
  // Mild: every range it changes is smaller, by at most a quarter of the normal range.
  for (const auto& [name, o] : m.joints)
    for (std::size_t k = 0; k < o.rom_rad.size(); ++k) {
      if (!o.rom_rad[k]) continue;
      const double normal = dof(full, name, k).max_rad - dof(full, name, k).min_rad;
      const double now = dof(old, name, k).max_rad - dof(old, name, k).min_rad;
      EXPECT_LT(now, normal) << name << " " << k;
      EXPECT_GE(now, 0.75 * normal) << name << " " << k;
    }
  EXPECT_LT(dof(old, "RightShoulder_joint", 0).max_rad, dof(full, "RightShoulder_joint", 0).max_rad);
  EXPECT_GT(m.cognition.in_action_factor, 1.0);
  EXPECT_GT(m.hearing.left_db_hl.at(4000), 40.0);  // ISO 7029, man aged 72
}

// "Heavy" (spinal cord injury) is taken as less than "severe" (rheumatoid arthritis): in §6.2.1 only
// the rheumatoid-arthritis user could not reach the compartment.
TEST(UserModelPresets, ShoulderRangesShrinkFromFullyCapableToSpinalCordInjuryToRheumatoidArthritis) {
  const sim::Skeleton full = sim::build_skeleton();
  const sim::Skeleton sci = preset_skeleton("spinal-cord-injury");
  const sim::Skeleton ra = preset_skeleton("rheumatoid-arthritis");
  for (const char* side : {"RightShoulder_joint", "LeftShoulder_joint"})
    for (std::size_t k : {0u, 1u}) {  // flexion, abduction
      SCOPED_TRACE(std::string(side) + " " + dof(full, side, k).name);
      EXPECT_LT(dof(sci, side, k).max_rad, dof(full, side, k).max_rad - deg_to_rad(60));  // heavy
      EXPECT_LT(dof(ra, side, k).max_rad, dof(sci, side, k).max_rad - deg_to_rad(40));    // severe: the most
      EXPECT_LE(dof(ra, side, k).max_rad, deg_to_rad(60));
      EXPECT_LT(dof(ra, side, k).max_rad - dof(ra, side, k).min_rad, dof(sci, side, k).max_rad - dof(sci, side, k).min_rad);
    }
}

TEST(UserModelPresets, HemiparesisReducesElbowAndShoulderFlexionOnTheRightSideOnly) {
  const sim::Skeleton full = sim::build_skeleton();
  const sim::Skeleton h = preset_skeleton("hemiparesis");
  EXPECT_LT(dof(h, "RightShoulder_joint", 0).max_rad, dof(full, "RightShoulder_joint", 0).max_rad - deg_to_rad(45));
  EXPECT_LT(dof(h, "RightElbow_joint", 0).max_rad, dof(full, "RightElbow_joint", 0).max_rad - deg_to_rad(30));
  EXPECT_LT(joint(h, "RightElbow_joint").torque.factor, 1.0);
  for (const char* name : {"LeftShoulder_joint", "LeftElbow_joint"}) {
    EXPECT_EQ(dof(h, name, 0).max_rad, dof(full, name, 0).max_rad) << name;
    EXPECT_EQ(joint(h, name).torque.factor, 1.0) << name;
  }
  const sim::UserModel m = api::preset_user_model("hemiparesis");
  EXPECT_LT(m.gait.step_length_right_m, m.gait.step_length_left_m);
}

// Seed §6.2.1: every user but the one with rheumatoid arthritis reaches the storage compartment
// with the right index finger; that user reaches it once the seat moves towards it.
TEST(UserModelPresets, OnlyRheumatoidArthritisMissesTheCompartmentHandleUntilTheSeatMovesCloser) {
  for (const std::string& name : kPresets) {
    const sim::Skeleton s = preset_skeleton(name);
    const Vec3 shoulder = seated_right_shoulder(s);
    const double far = closest_right_index_approach(s, shoulder + kHandleFromShoulder);
    const double near = closest_right_index_approach(s, shoulder + kHandleFromShoulder - kSeatForward);
    std::cout << name << ": closest approach " << far * 100 << " cm, seat 0.15 m closer " << near * 100 << " cm\n";
    EXPECT_LT(near, kReachTolerance_m) << name;
    if (name == "rheumatoid-arthritis") EXPECT_GT(far, 2.0 * kReachTolerance_m) << name;
    else EXPECT_LT(far, kReachTolerance_m) << name;
  }
}

TEST(UserModelDocument, FiveMistakesAreReportedAtOnceWithPointers) {
  const json doc = json::parse(R"({
    "name": "broken",
    "anthropometry": {"sex": "other"},
    "joints": {
      "RightShoulder": {"rom_deg": [[0, 90], null, null]},
      "RightElbow_joint": {"rom_deg": [[100, 20], null], "comfort_deg": [80, 0, 0]},
      "LeftWrist_joint": {"agility": [0, 1]}
    }
  })");
  const std::vector<api::FieldError> errors = errors_of(doc);
  EXPECT_EQ(errors.size(), 5u) << dump(errors);
  expect_error(errors, "/user_models/0/anthropometry/sex", "unknown sex \"other\" (valid: male, female)");
  expect_error(errors, "/user_models/0/joints/RightShoulder", "unknown joint \"RightShoulder\" (valid: LowerTorso_joint");
  expect_error(errors, "/user_models/0/joints/RightShoulder", "RightShoulder_joint");
  expect_error(errors, "/user_models/0/joints/RightElbow_joint/rom_deg/0", "min 100 deg > max 20 deg (flexion)");
  expect_error(errors, "/user_models/0/joints/RightElbow_joint/comfort_deg", "RightElbow_joint has 2 (flexion, pronation), got 3");
  expect_error(errors, "/user_models/0/joints/LeftWrist_joint/agility/0", "> 0");
  // Cognition (Eq. 49: f_in >= 1) is checked as well.
  expect_error(errors_of(json::parse(R"({"cognition": {"in_action_factor": 0.5}})")), "/user_models/0/cognition/in_action_factor", ">= 1");
}

TEST(UserModelDocument, StrengthStatementsAreCheckedAgainstTheSkeletonAndTheUsersRange) {
  const std::vector<api::FieldError> errors = errors_of(json::parse(R"({
    "joints": {"RightShoulder_joint": {"rom_deg": [[-30, 60], null, null]}},
    "strength": [{"bone": "RightPaw", "mass_kg": 1},
                 {"bone": "RightHand", "posture": {"RightShoulder_joint": [90, 0, 0]}, "mass_kg": 2},
                 {"bone": "RightHand", "posture": {"RightElbow_joint": [90]}, "mass_kg": -1},
                 {"bone": "RightHand", "posture": "kneeling", "mass_kg": 1}]
  })"));
  EXPECT_EQ(errors.size(), 5u) << dump(errors);
  expect_error(errors, "/user_models/0/strength/0/bone", "unknown bone \"RightPaw\" (valid: RootBone");
  expect_error(errors, "/user_models/0/strength/1/posture/RightShoulder_joint/0", "lies outside the user's range of motion [-30, 60] deg");
  expect_error(errors, "/user_models/0/strength/2/posture/RightElbow_joint", "one angle per DoF: RightElbow_joint has 2");
  expect_error(errors, "/user_models/0/strength/2/mass_kg", ">= 0");
  expect_error(errors, "/user_models/0/strength/3/posture", "unknown posture \"kneeling\" (valid: standing, seated)");
}

TEST(UserModelDocument, UnknownPresetNamesTheValidOnes) {
  try {
    api::resolve_user_model(json("preset:athlete"), "/user_models/2");
    ADD_FAILURE() << "resolved";
  } catch (const api::DocumentError& e) {
    ASSERT_EQ(e.errors().size(), 1u);
    EXPECT_EQ(e.errors()[0].pointer, "/user_models/2");
    std::string valid;
    for (const std::string& name : kPresets) valid += (valid.empty() ? "preset:" : ", preset:") + name;
    EXPECT_EQ(e.errors()[0].message, "unknown preset \"athlete\" (valid: " + valid + ")");
  }
  EXPECT_THROW(api::resolve_user_model(json("elderly"), "/user_models/0"), api::DocumentError);
  EXPECT_THROW(api::resolve_user_model(json(3), "/user_models/0"), api::DocumentError);
  EXPECT_THROW(api::preset_json("athlete"), std::out_of_range);
  EXPECT_EQ(api::resolve_user_model(json("preset:elderly"), "/user_models/0"), api::preset_user_model("elderly"));
  EXPECT_EQ(api::resolve_user_model(json::object(), "/user_models/0"), api::parse_user_model(json::object()));
}

TEST(UserModelDocument, AJobEntryMayBeAPresetObjectAndCarryAnAvatar) {
  // The entry's "avatar" is the job's to read (parse_job); here it is only allowed.
  EXPECT_EQ(api::resolve_user_model(json::parse(R"({"preset": "elderly"})"), "/user_models/0"), api::preset_user_model("elderly"));
  EXPECT_EQ(api::resolve_user_model(json::parse(R"({"preset": "elderly", "avatar": {"root": {"position": [0.1, 0]}}})"), "/user_models/0"),
            api::preset_user_model("elderly"));
  EXPECT_EQ(api::resolve_user_model(json::parse(R"({"name": "tall", "anthropometry": {"height_m": 1.95}, "avatar": {}})"), "/user_models/0"),
            api::parse_user_model(json::parse(R"({"name": "tall", "anthropometry": {"height_m": 1.95}})")));
  // A standalone user model has no avatar; a preset object has nothing but preset and avatar.
  EXPECT_THROW(api::parse_user_model(json::parse(R"({"avatar": {}})")), api::DocumentError);
  try {
    api::resolve_user_model(json::parse(R"({"preset": "athlete", "name": "x"})"), "/user_models/1");
    ADD_FAILURE() << "resolved";
  } catch (const api::DocumentError& e) {
    ASSERT_EQ(e.errors().size(), 2u);
    EXPECT_EQ(e.errors()[0].pointer, "/user_models/1/name");
    EXPECT_EQ(e.errors()[0].message, "unknown key \"name\" (valid: preset, avatar)");
    EXPECT_EQ(e.errors()[1].pointer, "/user_models/1/preset");
    std::string valid;
    for (const std::string& name : kPresets) valid += (valid.empty() ? "" : ", ") + name;
    EXPECT_EQ(e.errors()[1].message, "unknown preset \"athlete\" (valid: " + valid + ")");
  }
}

TEST(UserModelDocument, RoundTripsAreLossless) {
  std::vector<json> docs = {everything_document(), json::object()};
  for (const std::string& name : kPresets) docs.push_back(json::parse(api::preset_json(name)));
  for (const json& doc : docs) {
    const sim::UserModel m = api::parse_user_model(doc);
    const json written = api::user_model_to_json(m);
    EXPECT_EQ(api::parse_user_model(written), m) << written.dump(1);
    EXPECT_EQ(api::user_model_to_json(api::parse_user_model(written)), written);
  }
  const sim::UserModel m = api::parse_user_model(everything_document());
  EXPECT_DOUBLE_EQ(m.joints.at("RightShoulder_joint").rom_rad[0]->max_rad, deg_to_rad(120));
  EXPECT_FALSE(m.joints.at("RightShoulder_joint").rom_rad[1].has_value());
  EXPECT_EQ(m.vision.impairments[1].parameters.at("remaining_field_deg"), 20.0);
  EXPECT_EQ(m.hearing.right_db_hl.at(4000), 35.0);
  EXPECT_EQ(api::user_model_to_json(m)["joints"]["RightShoulder_joint"]["rom_deg"][0], json::array({-40, 120}));
}

TEST(UserModelBuild, DefaultComfortMovesIntoANarrowedRangeAndAStatedFactorWinsOverTheTrainer) {
  sim::UserModel m;
  m.joints["RightElbow_joint"].rom_rad = {sim::JointOverride::Range{deg_to_rad(10), deg_to_rad(60)}, std::nullopt};
  m.joints["RightElbow_joint"].torque_factor = 0.3;
  m.strength.push_back({.bone = "RightHand", .posture_name = "", .posture_rad = {{"RightElbow_joint", {deg_to_rad(45), 0}}}, .mass_kg = 10});
  const sim::Skeleton s = sim::build_user_skeleton(m);
  EXPECT_DOUBLE_EQ(dof(s, "RightElbow_joint", 0).comfort_rad, deg_to_rad(60));  // default 80 deg, moved to the nearest end
  EXPECT_EQ(joint(s, "RightElbow_joint").torque.factor, 0.3);
  EXPECT_GT(joint(s, "RightShoulder_joint").torque.factor, 0.0);  // trained by the statement
  EXPECT_NE(joint(s, "RightShoulder_joint").torque.factor, 1.0);
  EXPECT_EQ(joint(s, "UpperTorso_joint").torque.factor, 1.0);     // torso out of the user-model scope
  m.joints["RightElbow_joint"].comfort_rad = {deg_to_rad(80), std::nullopt};
  EXPECT_THROW(sim::build_user_skeleton(m), sim::UserModelError);
}

TEST(UserModelSchema, ListsEveryKeyTheParserAcceptsAndNoOther) {
  const json schema = read_schema();
  std::vector<json> docs = {everything_document()};
  for (const std::string& name : kPresets) docs.push_back(json::parse(api::preset_json(name)));
  for (const json& d : docs) {
    api::parse_user_model(d);  // the parser accepts it
    std::vector<std::string> out;
    unlisted_keys(schema, schema, d, "", out);
    EXPECT_TRUE(out.empty()) << "not in the schema: " << (out.empty() ? "" : out.front());
    out.clear();
    unlisted_keys(schema, schema, api::user_model_to_json(api::parse_user_model(d)), "", out);
    EXPECT_TRUE(out.empty()) << "written but not in the schema: " << (out.empty() ? "" : out.front());
  }
  std::set<std::string> used, listed;
  const json everything = everything_document();  // kept: a range-for over a temporary's items() dangles
  collect_keys(everything, used);
  for (const auto& [joint_name, _] : everything["joints"].items()) used.insert(joint_name);
  schema_property_names(schema["properties"], listed);
  schema_property_names(schema["$defs"], listed);
  for (const std::string& k : listed) EXPECT_TRUE(used.count(k)) << "schema property the test document does not use: " << k;
  // And the parser refuses what the schema does not list.
  const std::vector<api::FieldError> errors = errors_of(json::parse(R"({"strenght": [], "gait": {"speed": 1}})"));
  expect_error(errors, "/user_models/0/strenght", "unknown key \"strenght\"");
  expect_error(errors, "/user_models/0/gait/speed", "unknown key \"speed\"");
}
