// Comparing designs (api/compare_document.hpp): user models present in every job side by side,
// the better job per metric by the documented rule, ties and missing values naming none.
#include "veritas/api/compare_document.hpp"

#include <gtest/gtest.h>

using namespace veritas;
using nlohmann::json;

namespace {

// A results summary (CONTRACT §4) with one value for every metric of every body location.
json summary(const std::vector<std::string>& users, double torque, double comfort, double success_rate) {
  json list = json::array();
  for (const std::string& u : users) {
    json locations = json::object();
    for (const char* l : {"lower_torso", "middle_torso", "upper_torso", "shoulder", "elbow", "wrist"})
      locations[l] = {{"mean_torque_nm", {{"mean", torque}, {"sd", 0.5}}},
                      {"angular_impulse_nms", {{"mean", torque * 2}, {"sd", 0.1}}},
                      {"energy_j", {{"mean", 1.0}, {"sd", 0.0}}},
                      {"rom_comfort", {{"mean", comfort}, {"sd", 0.0}}},
                      {"rom_torque_comfort", {{"mean", comfort}, {"sd", 0.0}}}};
    list.push_back({{"name", u}, {"runs", 2}, {"success_rate", success_rate}, {"duration_s", {{"mean", 3.5}, {"sd", 0.1}}}, {"body_locations", locations}});
  }
  return {{"job", "x"}, {"status", "succeeded"}, {"level", 1}, {"user_models", list}};
}

}  // namespace

TEST(CompareDocument, LowerEffortAndHigherComfortAreBetter) {
  const json doc = api::compare_document({{"A", "handle", summary({"elderly"}, 5.0, 0.6, 1.0)}, {"B", "push", summary({"elderly"}, 4.0, 0.8, 0.5)}});
  EXPECT_EQ(doc["jobs"], json::parse(R"([{"id":"A","name":"handle","status":"succeeded"},{"id":"B","name":"push","status":"succeeded"}])"));
  ASSERT_EQ(doc["user_models"].size(), 1u);
  const json& u = doc["user_models"][0];
  EXPECT_EQ(u["name"], "elderly");
  EXPECT_EQ(u["success_rate"], json::parse(R"({"A":1.0,"B":0.5})"));
  EXPECT_EQ(u["duration_s"], json::parse(R"({"A":3.5,"B":3.5})"));
  EXPECT_EQ(u["better"]["success_rate"], "A");
  const json& shoulder = u["body_locations"]["shoulder"];
  EXPECT_EQ(shoulder["mean_torque_nm"]["values"]["A"], json::parse(R"({"mean":5.0,"sd":0.5})"));
  EXPECT_EQ(shoulder["mean_torque_nm"]["better"], "B");
  EXPECT_DOUBLE_EQ(shoulder["mean_torque_nm"]["difference"].get<double>(), 1.0);
  EXPECT_EQ(shoulder["angular_impulse_nms"]["better"], "B");
  EXPECT_EQ(shoulder["rom_comfort"]["better"], "B");
  EXPECT_EQ(shoulder["rom_torque_comfort"]["better"], "B");
  EXPECT_EQ(u["body_locations"].size(), 6u);
}

TEST(CompareDocument, ATieNamesNoBetterJob) {
  const json doc = api::compare_document({{"A", "a", summary({"elderly"}, 5.0, 0.6, 1.0)}, {"B", "b", summary({"elderly"}, 5.0, 0.6, 1.0)}});
  const json& u = doc["user_models"][0];
  EXPECT_TRUE(u["better"]["success_rate"].is_null());
  EXPECT_TRUE(u["body_locations"]["wrist"]["energy_j"]["better"].is_null());
  EXPECT_EQ(u["body_locations"]["wrist"]["energy_j"]["difference"], 0.0);
  // Three jobs: the best two tie, so none is named, though the third is worse.
  const json three = api::compare_document({{"A", "a", summary({"u"}, 5.0, 0.6, 1.0)}, {"B", "b", summary({"u"}, 5.0, 0.6, 1.0)}, {"C", "c", summary({"u"}, 9.0, 0.1, 0.0)}});
  EXPECT_TRUE(three["user_models"][0]["body_locations"]["elbow"]["mean_torque_nm"]["better"].is_null());
  EXPECT_DOUBLE_EQ(three["user_models"][0]["body_locations"]["elbow"]["mean_torque_nm"]["difference"].get<double>(), 4.0);
}

TEST(CompareDocument, UserModelsMissingFromSomeJobAreUnmatched) {
  const json doc = api::compare_document({{"A", "a", summary({"elderly", "hemiparesis"}, 5.0, 0.6, 1.0)}, {"B", "b", summary({"fully-capable", "elderly"}, 4.0, 0.8, 1.0)}});
  ASSERT_EQ(doc["user_models"].size(), 1u);
  EXPECT_EQ(doc["user_models"][0]["name"], "elderly");
  EXPECT_EQ(doc["unmatched"], json::parse(R"([{"name":"hemiparesis","jobs":["A"]},{"name":"fully-capable","jobs":["B"]}])"));
}

TEST(CompareDocument, MissingMetricsAreLeftOutAndNameNoBetterJob) {
  json level0 = summary({"elderly"}, 5.0, 0.6, 1.0);
  level0["user_models"][0]["body_locations"] = json::object();
  level0["user_models"][0]["duration_s"] = nullptr;
  const json doc = api::compare_document({{"A", "a", level0}, {"B", "b", summary({"elderly"}, 4.0, 0.8, 1.0)}});
  const json& u = doc["user_models"][0];
  EXPECT_TRUE(u["duration_s"]["A"].is_null());
  EXPECT_EQ(u["body_locations"]["shoulder"]["mean_torque_nm"]["values"].size(), 1u);
  EXPECT_TRUE(u["body_locations"]["shoulder"]["mean_torque_nm"]["better"].is_null());
  // Summaries of unexpected shape do not throw.
  EXPECT_NO_THROW((void)api::compare_document({{"A", "a", json::array()}, {"B", "b", json{{"user_models", 3}}}}));
  EXPECT_NO_THROW((void)api::compare_document({}));
}
