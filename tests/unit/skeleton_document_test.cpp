#include "veritas/api/skeleton_document.hpp"

#include <nlohmann/json.hpp>
#include <gtest/gtest.h>

#include <set>

using namespace veritas;

TEST(SkeletonDocument, HasTheContractKeysForEveryBoneJointAndPoi) {
  const sim::Skeleton s = sim::build_skeleton();
  const nlohmann::json d = api::skeleton_document(s, sim::default_ik_chains());
  ASSERT_EQ(d["bones"].size(), 51u);
  ASSERT_EQ(d["joints"].size(), 50u);
  ASSERT_EQ(d["pois"].size(), 26u);
  EXPECT_EQ(d["bone_groups"].size(), 10u);
  for (const auto& b : d["bones"])
    for (const char* k : {"name", "parent", "group", "mass_fraction", "shape"}) EXPECT_TRUE(b.contains(k)) << k;
  for (const auto& j : d["joints"]) {
    for (const char* k : {"name", "parent_bone", "child_bone", "dof", "axes", "rom_deg", "comfort_deg"}) EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_EQ(j["axes"].size(), j["dof"].get<std::size_t>());
    EXPECT_EQ(j["rom_deg"].size(), j["dof"].get<std::size_t>());
  }
  for (const auto& p : d["pois"])
    for (const char* k : {"name", "bone", "look_at", "up"}) EXPECT_TRUE(p.contains(k)) << k;
  EXPECT_TRUE(d["bones"][0]["parent"].is_null());
  double sum = 0;
  for (const auto& b : d["bones"]) sum += b["mass_fraction"].get<double>();
  EXPECT_NEAR(sum, 1.0, 1e-9);
}

TEST(SkeletonDocument, RangesAreInDegreesAndChainsListTheirJoints) {
  const sim::Skeleton s = sim::build_skeleton();
  const nlohmann::json d = api::skeleton_document(s, sim::default_ik_chains());
  for (const auto& j : d["joints"])
    if (j["name"] == "RightElbow_joint") {
      EXPECT_NEAR(j["rom_deg"][0][1].get<double>(), 150.0, 1e-9);
      EXPECT_EQ(j["parent_bone"], "RightUpperArm");
    }
  std::set<std::string> names;
  for (const auto& c : d["ik_chains"]) {
    names.insert(c["name"].get<std::string>());
    if (c["name"] == "right_arm") {
      EXPECT_EQ(c["method"], "analytical");
      EXPECT_EQ(c["joints"], nlohmann::json({"RightShoulder_joint", "RightElbow_joint", "RightWrist_joint"}));
    }
  }
  EXPECT_TRUE(names.count("right_body_index"));
  EXPECT_TRUE(names.count("left_leg"));
}
