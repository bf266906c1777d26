#include "veritas/api/scene_document.hpp"

#include "veritas/sim/scene_validation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace veritas::api {

using nlohmann::json;
using sim::Vec3;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Degrees in documents, radians inside, for rotational DoFs only (translational values are m).
double to_rad(double v, bool angular) { return angular ? sim::deg_to_rad(v) : v; }
double to_deg(double v, bool angular) { return angular ? degrees_for_document(v) : v; }

constexpr std::array<std::string_view, 3> kKinds = {"static", "moveable", "floor"};
constexpr std::array<std::string_view, 5> kShapes = {"box", "sphere", "capsule", "cylinder", "mesh"};
constexpr std::array<std::string_view, 2> kDofTypes = {"rotational", "translational"};
constexpr std::size_t kConditionCount = static_cast<std::size_t>(sim::RuleConditionType::AlwaysTrue) + 1;
constexpr std::size_t kResultCount = static_cast<std::size_t>(sim::RuleResultType::DofSetParam_velocSpring) + 1;

template <std::size_t N, class Name>
std::array<std::string_view, N> names_of(Name name) {
  std::array<std::string_view, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = name(i);
  return out;
}
const std::array<std::string_view, kConditionCount> kConditions =
    names_of<kConditionCount>([](std::size_t i) { return sim::rule_condition_type_name(static_cast<sim::RuleConditionType>(i)); });
const std::array<std::string_view, kResultCount> kResults =
    names_of<kResultCount>([](std::size_t i) { return sim::rule_result_type_name(static_cast<sim::RuleResultType>(i)); });

// ---- JSON -> description ------------------------------------------------------------------------


/// An array of exactly n numbers.
bool read_numbers(const json& v, const std::string& p, ErrorCollector& errors, double* out, std::size_t n, std::string_view what) {
  if (!v.is_array() || v.size() != n) {
    errors.add(p, "must be an array of " + std::to_string(n) + " numbers " + std::string(what));
    return false;
  }
  bool ok = true;
  for (std::size_t i = 0; i < n; ++i) ok = read_number(v[i], pointer_append(p, i), errors, out[i]) && ok;
  return ok;
}

bool read_vec3(const json& v, const std::string& p, ErrorCollector& errors, Vec3& out, std::string_view what = "[x, y, z]") {
  std::array<double, 3> x{};
  if (!read_numbers(v, p, errors, x.data(), 3, what)) return false;
  out = Vec3(x[0], x[1], x[2]);
  return true;
}

bool vec3_member(const ObjectReader& r, std::string_view key, Vec3& out, bool required = false, std::string_view what = "[x, y, z]") {
  const json* v = required ? r.require(key) : r.find(key);
  return v != nullptr && read_vec3(*v, r.pointer(key), r.errors(), out, what);
}

/// Within `choices`, the one key the object has ("shape": {"box": {...}}); reports none, several
/// or an unknown one. Returns the index or choices.size().
std::size_t one_of(const json& v, const std::string& p, ErrorCollector& errors, std::span<const std::string_view> choices,
                   std::string_view what) {
  if (!v.is_object() || v.empty()) {
    errors.add(p, "must be an object with one " + std::string(what) + " key (valid: " + join_names(choices) + ")");
    return choices.size();
  }
  std::size_t found = choices.size();
  for (const auto& [key, _] : v.items()) {
    std::size_t i = 0;
    while (i < choices.size() && choices[i] != key) ++i;
    if (i == choices.size()) {
      errors.add(pointer_append(p, key), "unknown " + std::string(what) + " \"" + key + "\" (valid: " + join_names(choices) + ")");
    } else if (found != choices.size()) {
      errors.add(p, "must have exactly one " + std::string(what) + ", got " + std::string(choices[found]) + " and " + key);
      return choices.size();
    } else {
      found = i;
    }
  }
  return found;
}

sim::ObjectShape parse_shape(const json& v, const std::string& p, ErrorCollector& errors) {
  const std::size_t which = one_of(v, p, errors, kShapes, "shape");
  if (which == kShapes.size()) return sim::BoxShape{};
  const std::string sp = pointer_append(p, kShapes[which]);
  const json& body = v.at(std::string(kShapes[which]));
  switch (which) {
    case 0: {
      sim::BoxShape box;
      const ObjectReader r(body, sp, errors, {"size"});
      vec3_member(r, "size", box.size_m, true, "[x, y, z] (m, full edge lengths)");
      return box;
    }
    case 1: {
      sim::SphereShape sphere;
      const ObjectReader r(body, sp, errors, {"radius"});
      r.number("radius", sphere.radius_m, {.unit = "m"}, true);
      return sphere;
    }
    case 2: {
      sim::CapsuleShape capsule;
      const ObjectReader r(body, sp, errors, {"radius", "length"});
      r.number("radius", capsule.radius_m, {.unit = "m"}, true);
      r.number("length", capsule.length_m, {.unit = "m"}, true);
      return capsule;
    }
    case 3: {
      sim::CylinderShape cylinder;
      const ObjectReader r(body, sp, errors, {"radius", "length"});
      r.number("radius", cylinder.radius_m, {.unit = "m"}, true);
      r.number("length", cylinder.length_m, {.unit = "m"}, true);
      return cylinder;
    }
    default: {
      sim::MeshShape mesh;
      const ObjectReader r(body, sp, errors, {"asset", "scale"});
      r.string("asset", mesh.asset_path, true);
      if (const json* s = r.find("scale")) {
        double uniform = 1.0;
        if (s->is_number()) {
          if (read_number(*s, r.pointer("scale"), errors, uniform)) mesh.scale = Vec3::Constant(uniform);
        } else if (!s->is_array()) {
          errors.add(r.pointer("scale"), "must be a number (uniform) or an array of 3 numbers [x, y, z]");
        } else {
          read_vec3(*s, r.pointer("scale"), errors, mesh.scale);
        }
      }
      return mesh;
    }
  }
}

// "euler_deg": [roll, pitch, yaw] about the fixed x, y, z axes: R = Rz(yaw) Ry(pitch) Rx(roll).
sim::Quat euler_deg_to_quat(double roll_deg, double pitch_deg, double yaw_deg) {
  return sim::Quat(Eigen::AngleAxisd(sim::deg_to_rad(yaw_deg), Vec3::UnitZ()) *
                   Eigen::AngleAxisd(sim::deg_to_rad(pitch_deg), Vec3::UnitY()) *
                   Eigen::AngleAxisd(sim::deg_to_rad(roll_deg), Vec3::UnitX()));
}

constexpr std::array<std::string_view, 2> kRotations = {"quat", "euler_deg"};

sim::ObjectPose parse_pose(const json& v, const std::string& p, ErrorCollector& errors) {
  sim::ObjectPose pose;
  const ObjectReader r(v, p, errors, {"position", "rotation"});
  vec3_member(r, "position", pose.position_m, false, "[x, y, z] (m)");
  if (const json* rot = r.find("rotation")) {
    const std::string rp = r.pointer("rotation");
    const std::size_t which = one_of(*rot, rp, errors, kRotations, "rotation");
    if (which == 0) {
      std::array<double, 4> q{};
      if (read_numbers(rot->at("quat"), pointer_append(rp, "quat"), errors, q.data(), 4, "[w, x, y, z]"))
        pose.rotation = sim::Quat(q[0], q[1], q[2], q[3]);
    } else if (which == 1) {
      std::array<double, 3> e{};
      if (read_numbers(rot->at("euler_deg"), pointer_append(rp, "euler_deg"), errors, e.data(), 3,
                       "[roll, pitch, yaw] (deg, about the fixed x, y, z axes)"))
        pose.rotation = euler_deg_to_quat(e[0], e[1], e[2]);
    }
  }
  return pose;
}

sim::ObjectDescription parse_object(const json& v, const std::string& p, ErrorCollector& errors) {
  sim::ObjectDescription o;
  const ObjectReader r(v, p, errors, {"name", "kind", "shape", "pose", "mass_kg", "color", "pois"});
  if (!r.is_object()) return o;
  r.string("name", o.name, true);
  std::size_t kind = 0;
  if (r.choice("kind", kKinds, "kind", kind, true)) o.kind = static_cast<sim::ObjectKind>(kind);
  if (const json* s = r.require("shape")) o.shape = parse_shape(*s, r.pointer("shape"), errors);
  if (const json* pose = r.find("pose")) o.pose = parse_pose(*pose, r.pointer("pose"), errors);
  r.number("mass_kg", o.mass_kg, {.min = 0.0, .unit = "kg"});
  if (const json* c = r.find("color")) {
    const std::string cp = r.pointer("color");
    if (!c->is_array() || c->size() < 3 || c->size() > 4) {
      errors.add(cp, "must be an array [r, g, b] or [r, g, b, a] of numbers in [0, 1]");
    } else {
      for (std::size_t i = 0; i < c->size(); ++i) read_number((*c)[i], pointer_append(cp, i), errors, o.color[i], {.min = 0.0, .max = 1.0, .unit = ""});
      if (c->size() == 3) o.color[3] = 1.0;
    }
  }
  for_each_item(r, "pois", false, [&](const json& item, const std::string& ip) {
    sim::PoiDescription poi;
    const ObjectReader pr(item, ip, errors, {"name", "position", "look_at", "up"});
    pr.string("name", poi.name, true);
    vec3_member(pr, "position", poi.position_m, true, "[x, y, z] (m, object frame)");
    Vec3 x;
    if (vec3_member(pr, "look_at", x, false, "[x, y, z] (m, object frame)")) poi.look_at_m = x;
    if (vec3_member(pr, "up", x, false, "[x, y, z] (a direction, object frame)")) poi.up = x;
    o.pois.push_back(std::move(poi));
  });
  return o;
}

/// A bound of a range: a number (deg for rotational DoFs, m for translational) or null (none).
void read_bound(const json& v, const std::string& p, ErrorCollector& errors, double& out, double unbounded, bool angular) {
  if (v.is_null()) {
    out = unbounded;
    return;
  }
  double x = 0.0;
  if (v.is_number()) {
    if (read_number(v, p, errors, x)) out = to_rad(x, angular);
  } else {
    errors.add(p, "must be a number or null (no stop)");
  }
}

sim::DofElement parse_dof(const json& v, const std::string& p, ErrorCollector& errors) {
  sim::DofElement e;
  const ObjectReader r(v, p, errors, {"type", "axis", "anchor", "range", "spring", "resistance"});
  if (!r.is_object()) return e;
  std::size_t type = 0;
  if (r.choice("type", kDofTypes, "DoF type", type, true)) e.type = static_cast<sim::DofType>(type);
  const bool rotational = e.type == sim::DofType::Rotational;
  vec3_member(r, "axis", e.axis, true, "[x, y, z] (a direction, world frame)");
  vec3_member(r, "anchor", e.anchor_m, false, "[x, y, z] (m, world frame)");
  if (const json* range = r.find("range")) {
    const std::string rp = r.pointer("range");
    if (!range->is_array() || range->size() != 2) {
      errors.add(rp, std::string("must be [min, max] (") + (rotational ? "deg" : "m") + ", null for no stop)");
    } else {
      read_bound((*range)[0], pointer_append(rp, 0), errors, e.range_min, -kInf, rotational);
      read_bound((*range)[1], pointer_append(rp, 1), errors, e.range_max, kInf, rotational);
    }
  }
  if (const json* s = r.find("spring")) {
    sim::DofSpring spring;
    const ObjectReader sr(*s, r.pointer("spring"), errors, {"velocity", "max_force"});
    if (sr.number("velocity", spring.velocity, {.unit = rotational ? "deg/s" : "m/s"}, true)) spring.velocity = to_rad(spring.velocity, rotational);
    sr.number("max_force", spring.max_force, {.min = 0.0, .unit = rotational ? "N m" : "N"}, true);
    if (sr.is_object()) e.spring = spring;
  }
  r.number("resistance", e.resistance, {.min = 0.0, .unit = rotational ? "N m" : "N"});
  return e;
}

sim::DofChainDescription parse_chain(const json& v, const std::string& p, ErrorCollector& errors) {
  sim::DofChainDescription c;
  const ObjectReader r(v, p, errors, {"name", "child", "parent", "active", "dofs", "configurations"});
  if (!r.is_object()) return c;
  r.string("name", c.name, true);
  r.string("child", c.child, true);
  r.string("parent", c.parent, true);
  r.boolean("active", c.active);
  for_each_item(r, "dofs", true, [&](const json& item, const std::string& ip) { c.dofs.push_back(parse_dof(item, ip, errors)); });
  if (const json* cfg = r.find("configurations")) {
    const std::string cp = r.pointer("configurations");
    if (!cfg->is_object()) {
      errors.add(cp, "must be an object {\"NAME\": [one value per DoF (deg or m)]}");
    } else {
      for (const auto& [name, values] : cfg->items()) {
        const std::string np = pointer_append(cp, name);
        if (!values.is_array()) {
          errors.add(np, "must be an array of one value per DoF (deg for rotational, m for translational)");
          continue;
        }
        std::vector<double> out(values.size(), 0.0);
        for (std::size_t i = 0; i < values.size(); ++i)
          if (read_number(values[i], pointer_append(np, i), errors, out[i]) && i < c.dofs.size() &&
              c.dofs[i].type == sim::DofType::Rotational)
            out[i] = sim::deg_to_rad(out[i]);
        c.configurations[name] = std::move(out);
      }
    }
  }
  return c;
}

/// The DoF a rule names, when it resolves (unit conversion of its param1); otherwise nullptr and
/// the semantic checks report it.
const sim::DofElement* find_dof(const sim::SceneDescription& s, const std::string& chain, int index) {
  for (const sim::DofChainDescription& c : s.dof_chains)
    if (c.name == chain) return index >= 0 && static_cast<std::size_t>(index) < c.dofs.size() ? &c.dofs[static_cast<std::size_t>(index)] : nullptr;
  return nullptr;
}
bool is_rotational(const sim::SceneDescription& s, const std::string& chain, int index) {
  const sim::DofElement* e = find_dof(s, chain, index);
  return e != nullptr && e->type == sim::DofType::Rotational;
}

// Members of each rule element by type (Tables 8 and 9).
enum class Params { None, Chain, Dof, Objects };

Params condition_params(sim::RuleConditionType t) {
  using C = sim::RuleConditionType;
  switch (t) {
    case C::DofValueBiggerThanParam1:
    case C::DofValueSmallerThanParam1:
    case C::DofValueBiggerOrEqualToParam1:
    case C::DofValueSmallerOrEqualToParam1: return Params::Dof;
    case C::DofChainIsActive:
    case C::DofChainIsNotActive: return Params::Chain;
    case C::AlwaysTrue: break;
  }
  return Params::None;
}

Params result_params(sim::RuleResultType t) {
  using R = sim::RuleResultType;
  switch (t) {
    case R::DofChainActivate:
    case R::DofChainDeactivate: return Params::Chain;
    case R::MoveableCannotCollideWithMoveable:
    case R::MoveableCannotCollideWithStatic: return Params::Objects;
    default: return Params::Dof;
  }
}

std::span<const std::string_view> keys_of(Params p) {
  static constexpr std::array<std::string_view, 4> all = {"type", "chain", "dof_index", "param1"};
  static constexpr std::array<std::string_view, 3> objects = {"type", "object_a", "object_b"};
  switch (p) {
    case Params::None: return std::span(all).first(1);
    case Params::Chain: return std::span(all).first(2);
    case Params::Dof: return std::span(all).first(4);
    case Params::Objects: return objects;
  }
  return {};
}

struct RuleElement {
  std::size_t type = 0;
  bool typed = false;
  std::string chain;
  int dof_index = 0;
  double param1 = 0.0;
  std::string object_a, object_b;
};

/// One condition or result: "type" first, then the members its type takes (others are unknown
/// keys); param1 is read by the caller, whose unit depends on the type.
template <class ParamsOf>
RuleElement parse_rule_element(const json& v, const std::string& p, ErrorCollector& errors, std::span<const std::string_view> types,
                               std::string_view what, ParamsOf params_of) {
  RuleElement x;
  if (!v.is_object()) {
    errors.add(p, "must be an object {\"type\", ...} (" + std::string(what) + "s: " + join_names(types) + ")");
    return x;
  }
  const auto t = v.find("type");
  if (t == v.end()) {
    errors.add(pointer_append(p, "type"), "is required (valid: " + join_names(types) + ")");
    return x;
  }
  if (!read_choice(*t, pointer_append(p, "type"), errors, types, what, x.type)) return x;
  x.typed = true;
  const Params params = params_of(x.type);
  const ObjectReader r(v, p, errors, keys_of(params));
  if (params == Params::Chain || params == Params::Dof) r.string("chain", x.chain, true);
  if (params == Params::Dof) {
    std::int64_t index = 0;
    if (r.integer("dof_index", index, 0, 1000)) x.dof_index = static_cast<int>(index);
  }
  if (params == Params::Objects) {
    r.string("object_a", x.object_a, true);
    r.string("object_b", x.object_b, true);
  }
  return x;
}

/// `untyped` collects the pointers of conditions and results whose type could not be read: they
/// stay in the description as placeholders (indices unchanged), their semantic errors are noise.
sim::SceneRule parse_rule(const json& v, const std::string& p, ErrorCollector& errors, const sim::SceneDescription& s,
                          std::vector<std::string>& untyped) {
  using R = sim::RuleResultType;
  sim::SceneRule rule;
  const ObjectReader r(v, p, errors, {"name", "conditions", "results"});
  if (!r.is_object()) return rule;
  r.string("name", rule.name, true);
  for_each_item(r, "conditions", true, [&](const json& item, const std::string& ip) {
    const RuleElement x = parse_rule_element(item, ip, errors, kConditions, "condition type",
                                             [](std::size_t t) { return condition_params(static_cast<sim::RuleConditionType>(t)); });
    if (!x.typed) untyped.push_back(ip);
    sim::RuleCondition c;
    c.type = static_cast<sim::RuleConditionType>(x.type);
    c.chain = x.chain;
    c.dof_index = x.dof_index;
    if (x.typed && condition_params(c.type) == Params::Dof) {
      const auto param = item.find("param1");
      if (param == item.end()) errors.add(pointer_append(ip, "param1"), "is required (deg for a rotational DoF, m for a translational one)");
      else if (read_number(*param, pointer_append(ip, "param1"), errors, c.param1)) c.param1 = to_rad(c.param1, is_rotational(s, c.chain, c.dof_index));
    }
    rule.conditions.push_back(c);
  });
  for_each_item(r, "results", true, [&](const json& item, const std::string& ip) {
    const RuleElement x = parse_rule_element(item, ip, errors, kResults, "result type",
                                             [](std::size_t t) { return result_params(static_cast<sim::RuleResultType>(t)); });
    if (!x.typed) untyped.push_back(ip);
    sim::RuleResult res;
    res.type = static_cast<R>(x.type);
    res.chain = x.chain;
    res.dof_index = x.dof_index;
    res.object_a = x.object_a;
    res.object_b = x.object_b;
    if (x.typed && result_params(res.type) == Params::Dof) {
      const std::string pp = pointer_append(ip, "param1");
      const bool range = res.type == R::DofSetParam_rangeMin || res.type == R::DofSetParam_rangeMax;
      const bool angular = res.type != R::DofSetParam_fResist;  // ranges in deg, velocSpring in deg/s
      const auto param = item.find("param1");
      if (param == item.end()) {
        errors.add(pp, "is required");
      } else if (range && param->is_null()) {
        res.param1 = res.type == R::DofSetParam_rangeMin ? -kInf : kInf;
      } else if (read_number(*param, pp, errors, res.param1,
                             res.type == R::DofSetParam_fResist ? NumberRange{.min = 0.0, .unit = "N m or N"} : NumberRange{})) {
        res.param1 = to_rad(res.param1, angular && is_rotational(s, res.chain, res.dof_index));
      }
    }
    rule.results.push_back(res);
  });
  return rule;
}

// A scene sound (veritas/sim/scene_sound.hpp); "exactly one of source and position" and the source
// PoI are sim::scene_errors()' checks.
sim::SoundDescription parse_sound(const json& v, const std::string& p, ErrorCollector& errors) {
  sim::SoundDescription sound;
  const ObjectReader r(v, p, errors, {"name", "frequency_hz", "level_db_spl", "reference_distance_m", "source", "position"});
  if (!r.is_object()) return sound;
  r.string("name", sound.name, true);
  r.number("frequency_hz", sound.frequency_hz, {.min = sim::kSoundFrequencyMinHz, .max = sim::kSoundFrequencyMaxHz, .unit = "Hz"}, true);
  r.number("level_db_spl", sound.level_db_spl, {.min = sim::kSoundLevelMinDbSpl, .max = sim::kSoundLevelMaxDbSpl, .unit = "dB SPL"}, true);
  r.number("reference_distance_m", sound.reference_distance_m, {.min = 0.0, .min_exclusive = true, .unit = "m"});
  r.string("source", sound.source);
  if (r.find("position") != nullptr) {
    Vec3 x = Vec3::Zero();
    vec3_member(r, "position", x, false, "[x, y, z] (m, world)");
    sound.position_m = x;  // also when unreadable: that error is the one to report, not a missing position
  }
  return sound;
}

// ---- description -> JSON ------------------------------------------------------------------------

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
json bound(double v, bool angular) { return std::isfinite(v) ? json(to_deg(v, angular)) : json(nullptr); }

json shape_json(const sim::ObjectShape& shape) {
  struct Visitor {
    json operator()(const sim::BoxShape& b) const { return {{"box", {{"size", vec(b.size_m)}}}}; }
    json operator()(const sim::SphereShape& s) const { return {{"sphere", {{"radius", s.radius_m}}}}; }
    json operator()(const sim::CapsuleShape& c) const { return {{"capsule", {{"radius", c.radius_m}, {"length", c.length_m}}}}; }
    json operator()(const sim::CylinderShape& c) const { return {{"cylinder", {{"radius", c.radius_m}, {"length", c.length_m}}}}; }
    json operator()(const sim::MeshShape& m) const { return {{"mesh", {{"asset", m.asset_path}, {"scale", vec(m.scale)}}}}; }
  };
  return std::visit(Visitor{}, shape);
}

json object_json(const sim::ObjectDescription& o) {
  json pois = json::array();
  for (const sim::PoiDescription& p : o.pois) {
    json j{{"name", p.name}, {"position", vec(p.position_m)}};
    if (p.look_at_m) j["look_at"] = vec(*p.look_at_m);
    if (p.up) j["up"] = vec(*p.up);
    pois.push_back(std::move(j));
  }
  const sim::Quat& q = o.pose.rotation;
  return {{"name", o.name},
          {"kind", sim::object_kind_name(o.kind)},
          {"shape", shape_json(o.shape)},
          {"pose", {{"position", vec(o.pose.position_m)}, {"rotation", {{"quat", {q.w(), q.x(), q.y(), q.z()}}}}}},
          {"mass_kg", o.mass_kg},
          {"color", o.color},
          {"pois", std::move(pois)}};
}

json chain_json(const sim::DofChainDescription& c) {
  json dofs = json::array();
  for (const sim::DofElement& e : c.dofs) {
    const bool rotational = e.type == sim::DofType::Rotational;
    json d{{"type", kDofTypes[static_cast<std::size_t>(e.type)]},
           {"axis", vec(e.axis)},
           {"anchor", vec(e.anchor_m)},
           {"range", {bound(e.range_min, rotational), bound(e.range_max, rotational)}},
           {"resistance", e.resistance}};
    if (e.spring) d["spring"] = {{"velocity", to_deg(e.spring->velocity, rotational)}, {"max_force", e.spring->max_force}};
    dofs.push_back(std::move(d));
  }
  json configurations = json::object();
  for (const auto& [name, values] : c.configurations) {
    json v = json::array();
    for (std::size_t i = 0; i < values.size(); ++i)
      v.push_back(to_deg(values[i], i < c.dofs.size() && c.dofs[i].type == sim::DofType::Rotational));
    configurations[name] = std::move(v);
  }
  return {{"name", c.name}, {"child", c.child}, {"parent", c.parent}, {"active", c.active}, {"dofs", std::move(dofs)},
          {"configurations", std::move(configurations)}};
}

json rule_json(const sim::SceneRule& r, const sim::SceneDescription& s) {
  json conditions = json::array();
  for (const sim::RuleCondition& c : r.conditions) {
    json j{{"type", sim::rule_condition_type_name(c.type)}};
    const Params p = condition_params(c.type);
    if (p != Params::None) j["chain"] = c.chain;
    if (p == Params::Dof) {
      j["dof_index"] = c.dof_index;
      j["param1"] = to_deg(c.param1, is_rotational(s, c.chain, c.dof_index));
    }
    conditions.push_back(std::move(j));
  }
  json results = json::array();
  for (const sim::RuleResult& x : r.results) {
    json j{{"type", sim::rule_result_type_name(x.type)}};
    const Params p = result_params(x.type);
    if (p == Params::Chain || p == Params::Dof) j["chain"] = x.chain;
    if (p == Params::Objects) {
      j["object_a"] = x.object_a;
      j["object_b"] = x.object_b;
    }
    if (p == Params::Dof) {
      j["dof_index"] = x.dof_index;
      const bool angular = x.type != sim::RuleResultType::DofSetParam_fResist && is_rotational(s, x.chain, x.dof_index);
      j["param1"] = bound(x.param1, angular);
    }
    results.push_back(std::move(j));
  }
  return {{"name", r.name}, {"conditions", std::move(conditions)}, {"results", std::move(results)}};
}

}  // namespace

std::span<const std::string_view> object_kind_names() { return kKinds; }
std::span<const std::string_view> shape_names() { return kShapes; }
std::span<const std::string_view> dof_type_names() { return kDofTypes; }
std::span<const std::string_view> scene_condition_type_names() { return kConditions; }
std::span<const std::string_view> scene_result_type_names() { return kResults; }

sim::SceneDescription parse_scene(const json& document, const std::string& base, ErrorCollector& errors) {
  sim::SceneDescription s;
  ErrorCollector found;  // this document's errors, to hide semantic errors they cause
  const ObjectReader r(document, base, found, {"gravity", "objects", "poi_sets", "dof_chains", "rules", "sounds"});
  if (r.is_object()) {
    vec3_member(r, "gravity", s.gravity_m_s2, false, "[x, y, z] (m/s^2)");
    for_each_item(r, "objects", false, [&](const json& v, const std::string& p) { s.objects.push_back(parse_object(v, p, found)); });
    for_each_item(r, "poi_sets", false, [&](const json& v, const std::string& p) {
      sim::PoiSetDescription set;
      const ObjectReader sr(v, p, found, {"name", "points"});
      sr.string("name", set.name, true);
      for_each_item(sr, "points", true, [&](const json& point, const std::string& pp) {
        std::string name;
        read_string(point, pp, found, name);
        set.points.push_back(std::move(name));
      });
      s.poi_sets.push_back(std::move(set));
    });
    for_each_item(r, "dof_chains", false, [&](const json& v, const std::string& p) { s.dof_chains.push_back(parse_chain(v, p, found)); });
    std::vector<std::string> untyped;
    for_each_item(r, "rules", false, [&](const json& v, const std::string& p) { s.rules.push_back(parse_rule(v, p, found, s, untyped)); });
    for_each_item(r, "sounds", false, [&](const json& v, const std::string& p) { s.sounds.push_back(parse_sound(v, p, found)); });

    // The semantic checks, in the document's pointers; an error where the document already
    // has one (a missing name is also an empty one) is left out.
    std::vector<FieldError> semantic;
    for (const sim::SceneError& e : sim::scene_errors(s)) {
      const std::string pointer = base + e.field();
      std::string message = e.what();
      if (message.rfind(e.field() + ": ", 0) == 0) message.erase(0, e.field().size() + 2);
      const auto inside = [&](const std::string& element) { return pointer.rfind(element + "/", 0) == 0 || pointer == element; };
      if (!found.overlaps(pointer) && std::none_of(untyped.begin(), untyped.end(), inside)) semantic.push_back({pointer, std::move(message)});
    }
    for (FieldError& e : semantic) found.add(std::move(e));
  }
  for (const FieldError& e : found.errors()) errors.add(e);
  return s;
}

sim::SceneDescription parse_scene(const json& document, const std::string& base_pointer) {
  ErrorCollector errors;
  sim::SceneDescription s = parse_scene(document, base_pointer, errors);
  errors.throw_if_any();
  return s;
}

json scene_to_json(const sim::SceneDescription& s) {
  json objects = json::array();
  for (const auto& o : s.objects) objects.push_back(object_json(o));
  json sets = json::array();
  for (const auto& p : s.poi_sets) sets.push_back({{"name", p.name}, {"points", p.points}});
  json chains = json::array();
  for (const auto& c : s.dof_chains) chains.push_back(chain_json(c));
  json rules = json::array();
  for (const auto& r : s.rules) rules.push_back(rule_json(r, s));
  json out{{"gravity", vec(s.gravity_m_s2)}, {"objects", std::move(objects)}, {"poi_sets", std::move(sets)},
            {"dof_chains", std::move(chains)}, {"rules", std::move(rules)}};
  // Optional member (CONTRACT §5): written only when there are sounds, so other scenes read as before.
  if (!s.sounds.empty()) {
    json sounds = json::array();
    for (const sim::SoundDescription& x : s.sounds) {
      json j{{"name", x.name}, {"frequency_hz", x.frequency_hz}, {"level_db_spl", x.level_db_spl}, {"reference_distance_m", x.reference_distance_m}};
      if (!x.source.empty()) j["source"] = x.source;
      if (x.position_m) j["position"] = vec(*x.position_m);
      sounds.push_back(std::move(j));
    }
    out["sounds"] = std::move(sounds);
  }
  return out;
}

}  // namespace veritas::api
