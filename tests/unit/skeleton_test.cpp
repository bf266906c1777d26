#include "veritas/sim/configuration.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/skeleton.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

using namespace veritas::sim;

namespace {
const Skeleton& male() {
  static const Skeleton s = build_skeleton({Anthropometry::Sex::Male, 1.75, 75.0});
  return s;
}
}  // namespace

TEST(Skeleton, HasTheSeeds51BonesIn10GroupsWithTable2Names) {
  const Skeleton& s = male();
  ASSERT_EQ(s.bones.size(), 51u);
  std::map<BoneGroup, std::set<std::string>> groups;
  for (const Bone& b : s.bones) groups[b.group].insert(b.name);
  EXPECT_EQ(groups.size(), 10u);
  EXPECT_EQ(groups[BoneGroup::Torso], (std::set<std::string>{"UpperTorso", "MiddleTorso", "LowerTorso", "RootBone", "Pelvis"}));
  EXPECT_EQ(groups[BoneGroup::Head], (std::set<std::string>{"Head", "Neck"}));
  EXPECT_EQ(groups[BoneGroup::RightArm], (std::set<std::string>{"RightUpperArm", "RightLowerArm"}));
  EXPECT_EQ(groups[BoneGroup::LeftLeg], (std::set<std::string>{"LeftUpperLeg", "LeftLowerLeg"}));
  EXPECT_EQ(groups[BoneGroup::RightFoot], (std::set<std::string>{"RightFoot", "RightToes"}));
  std::set<std::string> left_hand{"LeftHand"};
  for (const char* f : {"Thumb", "Index", "Middle", "Ring", "Pinky"})
    for (const char* l : {"A", "B", "C"}) left_hand.insert(std::string("Left") + f + "Finger" + l);
  EXPECT_EQ(groups[BoneGroup::LeftHand], left_hand);  // the thumb is A, B, C (seed typo fixed)
  EXPECT_EQ(s.bones[0].name, "RootBone");
}

TEST(Skeleton, Has50JointsWithTheDofCountsOfFigures12To14) {
  const Skeleton& s = male();
  ASSERT_EQ(s.joints.size(), 50u);
  auto dofs = [&](const char* name) {
    const int j = s.find_joint(name);
    EXPECT_GE(j, 0) << name;
    return j < 0 ? -1 : static_cast<int>(s.joints[static_cast<std::size_t>(j)].dofs.size());
  };
  for (const char* n : {"LowerTorso_joint", "MiddleTorso_joint", "UpperTorso_joint", "Pelvis_joint", "Neck_joint", "Head_joint",
                        "LeftShoulder_joint", "RightShoulder_joint", "LeftUpperLeg_joint", "RightUpperLeg_joint"})
    EXPECT_EQ(dofs(n), 3) << n;
  for (const char* n : {"LeftElbow_joint", "RightElbow_joint", "LeftWrist_joint", "RightWrist_joint", "LeftKnee_joint",
                        "RightKnee_joint", "LeftAnkle_joint", "RightAnkle_joint"})
    EXPECT_EQ(dofs(n), 2) << n;
  EXPECT_EQ(dofs("LeftToes_joint"), 1);
  EXPECT_EQ(dofs("RightToes_joint"), 1);
  for (BoneGroup hand : {BoneGroup::LeftHand, BoneGroup::RightHand}) {
    int hand_dofs = 0;
    for (const Joint& j : s.joints)
      if (s.bones[static_cast<std::size_t>(j.child_bone)].group == hand && j.name.find("Wrist") == std::string::npos)
        hand_dofs += static_cast<int>(j.dofs.size());
    EXPECT_EQ(hand_dofs, 19);
  }
  EXPECT_EQ(s.dof_count, 86);
}

TEST(Skeleton, HierarchyHasTwoRootJointsOnTheRootBoneAndParentsFirst) {
  const Skeleton& s = male();
  std::set<std::string> roots;
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    const Joint& joint = s.joints[j];
    if (joint.parent_joint < 0) {
      roots.insert(joint.name);
      EXPECT_EQ(joint.parent_bone, 0);
    } else {
      EXPECT_LT(joint.parent_joint, static_cast<int>(j)) << joint.name;
      EXPECT_EQ(s.joints[static_cast<std::size_t>(joint.parent_joint)].child_bone, joint.parent_bone);
    }
    EXPECT_EQ(s.bones[static_cast<std::size_t>(joint.child_bone)].parent_joint, static_cast<int>(j));
  }
  EXPECT_EQ(roots, (std::set<std::string>{"LowerTorso_joint", "Pelvis_joint"}));
  EXPECT_EQ(s.bones[0].parent_joint, -1);
}

TEST(Skeleton, ThreeDofJointsHavePerpendicularAxesAndComfortWithinRange) {
  for (const Joint& j : male().joints) {
    for (std::size_t a = 0; a < j.dofs.size(); ++a) {
      const Dof& d = j.dofs[a];
      EXPECT_NEAR(d.axis.norm(), 1.0, 1e-12);
      EXPECT_LT(d.min_rad, d.max_rad) << j.name;
      EXPECT_GE(d.comfort_rad, d.min_rad) << j.name;
      EXPECT_LE(d.comfort_rad, d.max_rad) << j.name;
      EXPECT_GT(d.agility, 0.0);
      for (std::size_t b = a + 1; b < j.dofs.size(); ++b) EXPECT_NEAR(d.axis.dot(j.dofs[b].axis), 0.0, 1e-12) << j.name;
    }
    EXPECT_GT(j.torque.min_nm, 0.0) << j.name;  // the seed: tau_min must be > 0
    EXPECT_DOUBLE_EQ(j.torque.max_nm(), j.torque.min_nm + j.torque.factor * j.torque.base_nm);  // Eq. 1
  }
}

TEST(Skeleton, RangesOfMotionFollowAaos) {
  const Skeleton& s = male();
  const Joint& shoulder = s.joints[static_cast<std::size_t>(s.find_joint("RightShoulder_joint"))];
  EXPECT_NEAR(rad_to_deg(shoulder.dofs[0].max_rad), 180.0, 1e-9);   // flexion
  EXPECT_NEAR(rad_to_deg(shoulder.dofs[0].min_rad), -60.0, 1e-9);   // extension
  EXPECT_NEAR(rad_to_deg(shoulder.dofs[1].max_rad), 180.0, 1e-9);   // abduction
  EXPECT_NEAR(rad_to_deg(shoulder.dofs[2].max_rad), 70.0, 1e-9);    // medial rotation
  EXPECT_NEAR(rad_to_deg(shoulder.dofs[2].min_rad), -90.0, 1e-9);   // lateral rotation
  const Joint& elbow = s.joints[static_cast<std::size_t>(s.find_joint("LeftElbow_joint"))];
  EXPECT_NEAR(rad_to_deg(elbow.dofs[0].max_rad), 150.0, 1e-9);
  EXPECT_NEAR(rad_to_deg(elbow.dofs[1].max_rad), 80.0, 1e-9);
  const Joint& knee = s.joints[static_cast<std::size_t>(s.find_joint("LeftKnee_joint"))];
  EXPECT_NEAR(rad_to_deg(knee.dofs[0].max_rad), 135.0, 1e-9);
}

TEST(Skeleton, Has26PoisOnTheBonesOfTable3) {
  const Skeleton& s = male();
  ASSERT_EQ(s.pois.size(), 26u);
  const std::map<std::string, std::string> table3 = {
      {"LeftEye", "Head"}, {"LeftEar", "Head"}, {"RightEye", "Head"}, {"RightEar", "Head"}, {"Mouth", "Head"},
      {"LeftPalm", "LeftHand"}, {"LeftIndexFingertip", "LeftIndexFingerC"}, {"LeftMiddleFingertip", "LeftMiddleFingerC"},
      {"LeftRingFingertip", "LeftRingFingerC"}, {"LeftPinkyFingertip", "LeftPinkyFingerC"},
      {"LeftThumbFingertip", "LeftThumbFingerC"}, {"RightPalm", "RightHand"},
      {"RightIndexFingertip", "RightIndexFingerC"}, {"RightMiddleFingertip", "RightMiddleFingerC"},
      {"RightRingFingertip", "RightRingFingerC"}, {"RightPinkyFingertip", "RightPinkyFingerC"},
      {"RightThumbFingertip", "RightThumbFingerC"}, {"LeftHeel", "LeftFoot"}, {"LeftFootCenter", "LeftFoot"},
      {"LeftToes", "LeftFoot"}, {"RightHeel", "RightFoot"}, {"RightFootCenter", "RightFoot"}, {"RightToes", "RightFoot"},
      {"LeftButtock", "Pelvis"}, {"RightButtock", "Pelvis"}, {"BodyCenter", "RootBone"}};
  for (const auto& [poi, bone] : table3) {
    const int p = s.find_poi(poi);
    ASSERT_GE(p, 0) << poi;
    EXPECT_EQ(s.bones[static_cast<std::size_t>(s.pois[static_cast<std::size_t>(p)].bone)].name, bone) << poi;
  }
  const Poi& eye = s.pois[static_cast<std::size_t>(s.find_poi("LeftEye"))];
  EXPECT_TRUE(eye.look_at && eye.up);
  const Poi& palm = s.pois[static_cast<std::size_t>(s.find_poi("RightPalm"))];
  EXPECT_TRUE(palm.look_at && palm.up);
  EXPECT_FALSE(s.pois[static_cast<std::size_t>(s.find_poi("LeftHeel"))].look_at);
  EXPECT_EQ(s.find_bone("RightIndexC"), s.find_bone("RightIndexFingerC"));  // Table 3's short name
}

TEST(Anthropometry, TotalMassEqualsBodyMassAndRootIsMassless) {
  for (auto sex : {Anthropometry::Sex::Male, Anthropometry::Sex::Female})
    for (double mass : {45.0, 75.0, 120.0}) {
      const Skeleton s = build_skeleton({sex, 1.68, mass});
      EXPECT_NEAR(s.total_mass_kg(), mass, 1e-9 * mass);
      EXPECT_EQ(s.bones[0].mass_kg, 0.0);
      EXPECT_EQ(s.bones[0].shape.kind, Shape::Kind::Point);
      for (std::size_t b = 1; b < s.bones.size(); ++b) EXPECT_GT(s.bones[b].mass_kg, 0.0) << s.bones[b].name;
    }
}

TEST(Anthropometry, SegmentMassesAndCentresOfMassAreDeLeva1996) {
  const Skeleton s = build_skeleton({Anthropometry::Sex::Male, 1.80, 80.0});
  auto mass = [&](std::initializer_list<const char*> names) {
    double m = 0;
    for (const char* n : names) m += s.bones[static_cast<std::size_t>(s.find_bone(n))].mass_fraction;
    return m;
  };
  EXPECT_NEAR(mass({"RightUpperArm"}), 0.0271, 1e-9);
  EXPECT_NEAR(mass({"RightLowerArm"}), 0.0162, 1e-9);
  EXPECT_NEAR(mass({"LeftUpperLeg"}), 0.1416, 1e-9);
  EXPECT_NEAR(mass({"LeftLowerLeg"}), 0.0433, 1e-9);
  EXPECT_NEAR(mass({"Head", "Neck"}), 0.0694, 1e-9);
  EXPECT_NEAR(mass({"UpperTorso", "MiddleTorso", "LowerTorso", "Pelvis"}), 0.4346, 1e-9);
  EXPECT_NEAR(mass({"LeftFoot", "LeftToes"}), 0.0137, 1e-9);
  double hand = 0;
  for (const Bone& b : s.bones)
    if (b.group == BoneGroup::RightHand) hand += b.mass_fraction;
  EXPECT_NEAR(hand, 0.0061, 1e-9);
  // CoM of the upper arm at 57.72 % of its length from the shoulder.
  const int ua = s.find_bone("RightUpperArm");
  const int elbow = s.find_joint("RightElbow_joint");
  const double length = s.joints[static_cast<std::size_t>(elbow)].offset_m.norm();
  EXPECT_NEAR(-s.bones[static_cast<std::size_t>(ua)].com_m.z() / length, 0.5772, 1e-9);

  const Skeleton f = build_skeleton({Anthropometry::Sex::Female, 1.65, 60.0});
  // de Leva's female fractions add up to 0.9999; the builder spreads the rest by volume.
  EXPECT_NEAR(f.bones[static_cast<std::size_t>(f.find_bone("LeftUpperLeg"))].mass_fraction, 0.1478, 2e-5);
}

TEST(Anthropometry, StandingBodyIsAsTallAsItsHeightWithSolesOnTheFloor) {
  for (double height : {1.50, 1.75, 1.95}) {
    const Skeleton s = build_skeleton({Anthropometry::Sex::Female, height, 60.0});
    const BodyPose pose = forward_kinematics(s, Configuration::standing(s));
    const Bone& head = s.bones[static_cast<std::size_t>(s.find_bone("Head"))];
    const double top = (pose.bone_frames[static_cast<std::size_t>(s.find_bone("Head"))] * head.shape_pose.translation()).z() +
                       head.shape.radius_m;
    EXPECT_GT(top, 0.95 * height);
    EXPECT_LT(top, 1.02 * height);
    const int foot = s.find_bone("LeftFoot");
    const Bone& fb = s.bones[static_cast<std::size_t>(foot)];
    const double sole = (pose.bone_frames[static_cast<std::size_t>(foot)] * fb.shape_pose.translation()).z() - 0.5 * fb.shape.box_size_m.z();
    EXPECT_NEAR(sole, 0.0, 1e-9);
    EXPECT_NEAR(pose.poi_position(s, s.find_poi("RightHeel")).z(), 0.0, 1e-9);
  }
}

TEST(Anthropometry, TallerBodiesHaveLongerSegments) {
  const Skeleton a = build_skeleton({Anthropometry::Sex::Male, 1.60, 70.0});
  const Skeleton b = build_skeleton({Anthropometry::Sex::Male, 1.90, 70.0});
  const int elbow = a.find_joint("RightElbow_joint");
  EXPECT_NEAR(b.joints[static_cast<std::size_t>(elbow)].offset_m.norm() / a.joints[static_cast<std::size_t>(elbow)].offset_m.norm(),
              1.90 / 1.60, 1e-12);
}

TEST(Anthropometry, InertiaOfPrimitivesIsPositiveDefinite) {
  for (const Bone& b : male().bones) {
    if (b.mass_kg == 0.0) continue;
    Eigen::SelfAdjointEigenSolver<Mat3> es(b.inertia_kgm2);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << b.name;
    // Triangle inequality of principal moments holds for every real body.
    const Vec3 e = es.eigenvalues();
    EXPECT_LE(e.maxCoeff(), e.sum() - e.maxCoeff() + 1e-15) << b.name;
  }
  Shape box;
  box.kind = Shape::Kind::Box;
  box.box_size_m = {1, 2, 3};
  EXPECT_NEAR(shape_inertia(box, 12.0)(0, 0), 13.0, 1e-12);
  Shape sph;
  sph.kind = Shape::Kind::Sphere;
  sph.radius_m = 0.5;
  EXPECT_NEAR(shape_inertia(sph, 10.0)(2, 2), 1.0, 1e-12);
}

TEST(Anthropometry, RejectsImpossibleBodies) {
  EXPECT_THROW(build_skeleton({Anthropometry::Sex::Male, -1.0, 70.0}), std::invalid_argument);
  EXPECT_THROW(build_skeleton({Anthropometry::Sex::Male, 1.7, 0.0}), std::invalid_argument);
  EXPECT_THROW(build_skeleton({Anthropometry::Sex::Male, std::nan(""), 70.0}), std::invalid_argument);
}
