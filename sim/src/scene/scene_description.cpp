#include "veritas/sim/scene_description.hpp"

#include <array>

namespace veritas::sim {

namespace {
constexpr std::array<std::string_view, 7> kConditionNames = {
    "DofValueBiggerThanParam1",       "DofValueSmallerThanParam1", "DofValueBiggerOrEqualToParam1",
    "DofValueSmallerOrEqualToParam1", "DofChainIsActive",          "DofChainIsNotActive",
    "AlwaysTrue"};
constexpr std::array<std::string_view, 8> kResultNames = {
    "DofChainActivate",     "DofChainDeactivate",   "MoveableCannotCollideWithMoveable",
    "MoveableCannotCollideWithStatic", "DofSetParam_rangeMin", "DofSetParam_rangeMax",
    "DofSetParam_fResist",  "DofSetParam_velocSpring"};
}  // namespace

std::string_view rule_condition_type_name(RuleConditionType type) { return kConditionNames[static_cast<std::size_t>(type)]; }
std::string_view rule_result_type_name(RuleResultType type) { return kResultNames[static_cast<std::size_t>(type)]; }

std::optional<RuleConditionType> rule_condition_type_from_name(std::string_view name) {
  for (std::size_t i = 0; i < kConditionNames.size(); ++i)
    if (kConditionNames[i] == name) return static_cast<RuleConditionType>(i);
  return std::nullopt;
}

std::optional<RuleResultType> rule_result_type_from_name(std::string_view name) {
  for (std::size_t i = 0; i < kResultNames.size(); ++i)
    if (kResultNames[i] == name) return static_cast<RuleResultType>(i);
  return std::nullopt;
}

std::string_view object_kind_name(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::Static: return "static";
    case ObjectKind::Moveable: return "moveable";
    case ObjectKind::Floor: return "floor";
  }
  return "static";
}

}  // namespace veritas::sim
