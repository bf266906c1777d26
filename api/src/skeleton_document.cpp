#include "veritas/api/skeleton_document.hpp"

#include <nlohmann/json.hpp>

namespace veritas::api {

using nlohmann::json;

namespace {
json vec(const sim::Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json shape_json(const sim::Bone& b) {
  json s{{"type", sim::shape_kind_name(b.shape.kind)}, {"center_m", vec(b.shape_pose.translation())}};
  switch (b.shape.kind) {
    case sim::Shape::Kind::Point: break;
    case sim::Shape::Kind::Box: s["size_m"] = vec(b.shape.box_size_m); break;
    case sim::Shape::Kind::Sphere: s["radius_m"] = b.shape.radius_m; break;
    case sim::Shape::Kind::Capsule:
      s["radius_m"] = b.shape.radius_m;
      s["length_m"] = b.shape.length_m;
      s["axis"] = vec(b.shape_pose.linear().col(2));
      break;
  }
  return s;
}

std::string_view method_name(sim::IkMethod m) {
  switch (m) {
    case sim::IkMethod::Numerical: return "numerical";
    case sim::IkMethod::Analytical: return "analytical";
    case sim::IkMethod::Automatic: break;
  }
  return "automatic";
}
}  // namespace

json skeleton_document(const sim::Skeleton& s, const std::vector<sim::IkChainSpec>& chains) {
  json bones = json::array();
  json groups = json::object();
  for (const sim::Bone& b : s.bones) {
    const json parent = b.parent_joint < 0
                            ? json(nullptr)
                            : json(s.bones[static_cast<std::size_t>(s.joints[static_cast<std::size_t>(b.parent_joint)].parent_bone)].name);
    bones.push_back({{"name", b.name},
                     {"parent", parent},
                     {"group", sim::bone_group_name(b.group)},
                     {"mass_fraction", b.mass_fraction},
                     {"mass_kg", b.mass_kg},
                     {"com_m", vec(b.com_m)},
                     {"shape", shape_json(b)}});
    groups[std::string(sim::bone_group_name(b.group))].push_back(b.name);
  }
  json joints = json::array();
  for (const sim::Joint& j : s.joints) {
    json axes = json::array(), rom = json::array(), comfort = json::array(), agility = json::array(), names = json::array();
    for (const sim::Dof& d : j.dofs) {
      axes.push_back(vec(d.axis));
      rom.push_back({sim::rad_to_deg(d.min_rad), sim::rad_to_deg(d.max_rad)});
      comfort.push_back(sim::rad_to_deg(d.comfort_rad));
      agility.push_back(d.agility);
      names.push_back(d.name);
    }
    joints.push_back({{"name", j.name},
                      {"parent_bone", s.bones[static_cast<std::size_t>(j.parent_bone)].name},
                      {"child_bone", s.bones[static_cast<std::size_t>(j.child_bone)].name},
                      {"parent_joint", j.parent_joint < 0 ? json(nullptr) : json(s.joints[static_cast<std::size_t>(j.parent_joint)].name)},
                      {"dof", j.dofs.size()},
                      {"dof_names", names},
                      {"axes", axes},
                      {"rom_deg", rom},
                      {"comfort_deg", comfort},
                      {"agility", agility},
                      {"offset_m", vec(j.offset_m)},
                      {"torque", {{"min_nm", j.torque.min_nm}, {"base_nm", j.torque.base_nm}, {"factor", j.torque.factor},
                                  {"max_nm", j.torque.max_nm()}}}});
  }
  json pois = json::array();
  for (const sim::Poi& p : s.pois)
    pois.push_back({{"name", p.name},
                    {"bone", s.bones[static_cast<std::size_t>(p.bone)].name},
                    {"offset_m", vec(p.offset_m)},
                    {"look_at", p.look_at ? vec(*p.look_at) : json(nullptr)},
                    {"up", p.up ? vec(*p.up) : json(nullptr)}});
  json ik = json::array();
  for (const sim::IkChainSpec& spec : chains) {
    const sim::IkChain c = sim::compile_ik_chain(s, spec);
    json effectors = json::array(), members = json::array();
    for (const auto& e : spec.effectors) {
      json ej{{"name", e.name}};
      if (!e.poi.empty()) ej["poi"] = e.poi;
      else ej["bone"] = e.bone, ej["offset_m"] = vec(e.offset_m);
      effectors.push_back(ej);
    }
    for (int j : c.joints) members.push_back(s.joints[static_cast<std::size_t>(j)].name);
    ik.push_back({{"name", spec.name}, {"root_joint", spec.root_joint}, {"effectors", effectors}, {"joints", members},
                  {"dof", c.dof_count}, {"method", method_name(spec.method)}});
  }
  return {{"anthropometry", {{"sex", s.anthropometry.sex == sim::Anthropometry::Sex::Female ? "female" : "male"},
                             {"height_m", s.anthropometry.height_m}, {"mass_kg", s.anthropometry.mass_kg}}},
          {"frame", "z up, x forward, y left; metres; zero angles = standing, arms at the sides, palms facing the thighs"},
          {"bones", bones},
          {"joints", joints},
          {"pois", pois},
          {"bone_groups", groups},
          {"ik_chains", ik},
          {"dof_count", s.dof_count}};
}

}  // namespace veritas::api
