#include "veritas/sim/ik_chain.hpp"

#include <gtest/gtest.h>

using namespace veritas::sim;

namespace {
const Skeleton& skel() {
  static const Skeleton s = build_skeleton();
  return s;
}
std::string field_of(const IkChainSpec& spec) {
  try {
    compile_ik_chain(skel(), spec);
  } catch (const IkChainError& e) {
    return e.field();
  }
  return "no error";
}
IkEffectorSpec poi(const std::string& name) { return {name, name, "", Vec3::Zero()}; }
}  // namespace

TEST(IkChain, ArmChainRunsFromTheShoulderToTheFingertip) {
  const IkChain c = compile_ik_chain(skel(), {"arm", "RightShoulder_joint", {}, {poi("RightIndexFingertip")}});
  std::vector<std::string> names;
  for (int j : c.joints) names.push_back(skel().joints[static_cast<std::size_t>(j)].name);
  EXPECT_EQ(names, (std::vector<std::string>{"RightShoulder_joint", "RightElbow_joint", "RightWrist_joint", "RightIndexA_joint",
                                             "RightIndexB_joint", "RightIndexC_joint"}));
  EXPECT_EQ(c.dof_count, 3 + 2 + 2 + 2 + 1 + 1);
  EXPECT_EQ(c.parent_in_chain, (std::vector<int>{-1, 0, 1, 2, 3, 4}));
  EXPECT_EQ(c.effectors[0].chain_joint, 5);
  EXPECT_FALSE(c.is_three_two_two());
}

TEST(IkChain, Figure20ChainHasNineJointsFromTheLowerTorso) {
  const IkChain c = compile_ik_chain(skel(), {"body", "LowerTorso_joint", {}, {poi("RightIndexFingertip")}});
  EXPECT_EQ(c.joints.size(), 9u);
  EXPECT_EQ(c.dof_count, 20);
}

TEST(IkChain, Table5ChainsAreThreeTwoTwo) {
  for (const IkChainSpec& spec : default_ik_chains()) {
    const IkChain c = compile_ik_chain(skel(), spec);
    EXPECT_EQ(c.is_three_two_two(), spec.method == IkMethod::Analytical) << spec.name;
  }
}

TEST(IkChain, BadChainsNameTheOffendingField) {
  EXPECT_EQ(field_of({"x", "Nope_joint", {}, {poi("RightPalm")}}), "/root_joint");
  EXPECT_EQ(field_of({"x", "RightShoulder_joint", {}, {}}), "/effectors");
  EXPECT_EQ(field_of({"x", "RightShoulder_joint", {}, {poi("NoSuchPoi")}}), "/effectors/0/poi");
  // An effector not below the root: its parent is not an ik-joint.
  EXPECT_EQ(field_of({"x", "RightShoulder_joint", {}, {poi("RightPalm"), poi("LeftPalm")}}), "/effectors/1");
  // Explicit joints: Head_joint is not connected to an arm chain (Figure 20's example).
  EXPECT_EQ(field_of({"x", "RightShoulder_joint", {"RightElbow_joint", "Head_joint"}, {poi("RightPalm")}}), "/joints/1");
  // A gap (the elbow missing) breaks connectedness.
  EXPECT_EQ(field_of({"x", "RightShoulder_joint", {"RightShoulder_joint", "RightWrist_joint"}, {poi("RightPalm")}}), "/joints/1");
  // The effector's parent joint must be in the chain.
  EXPECT_EQ(field_of({"x", "RightShoulder_joint", {"RightShoulder_joint", "RightElbow_joint"}, {poi("RightPalm")}}), "/effectors/0");
  EXPECT_EQ(field_of({"x", "RightShoulder_joint", {"RightElbow_joint", "RightElbow_joint"}, {poi("RightPalm")}}), "/joints/1");
  IkChainSpec analytical{"x", "RightShoulder_joint", {}, {poi("RightIndexFingertip")}, IkMethod::Analytical};
  EXPECT_EQ(field_of(analytical), "/method");
}

TEST(IkChain, EffectorMayBeAPointOnABone) {
  const IkChain c = compile_ik_chain(skel(), {"palm3", "RightShoulder_joint", {}, {poi("RightPalm"), {"tip", "", "RightHand", Vec3(0, 0, -0.1)}}});
  EXPECT_EQ(c.effectors.size(), 2u);
  EXPECT_EQ(c.effectors[1].bone, skel().find_bone("RightHand"));
  EXPECT_EQ(c.joints.size(), 3u);
}
