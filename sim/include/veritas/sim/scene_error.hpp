#pragma once
// A scene that cannot be built (seed §4; CONTRACT §5): `field` is a JSON pointer into the scene
// document ("/objects/3/mass_kg", "/dof_chains/2/child", "/rules/0/conditions/1/dof_index").
#include <stdexcept>
#include <string>

namespace veritas::sim {

class SceneError : public std::invalid_argument {
 public:
  SceneError(std::string field, const std::string& message)
      : std::invalid_argument(field + ": " + message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

}  // namespace veritas::sim
