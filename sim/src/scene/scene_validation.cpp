#include "veritas/sim/scene_validation.hpp"

#include <cmath>
#include <map>
#include <set>

namespace veritas::sim {

namespace {

// JSON pointer escaping of a key (RFC 6901).
std::string escape_key(std::string_view key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

std::string at(std::string_view base, std::size_t index) { return std::string(base) + "/" + std::to_string(index); }

// Collects every error; each check returns whether it passed, so that checks depending on it
// (a DoF index needs its chain) can be skipped rather than reported twice.
class Checks {
 public:
  explicit Checks(const SceneDescription& scene) : scene_(scene) {}

  std::vector<SceneError> run() {
    finite("/gravity", scene_.gravity_m_s2);
    objects();
    poi_sets();
    chains();
    rules();
    sounds();
    return std::move(errors_);
  }

 private:
  bool fail(const std::string& field, const std::string& message) {
    errors_.emplace_back(field, message);
    return false;
  }
  bool finite(const std::string& field, double value) { return std::isfinite(value) || fail(field, "must be a finite number"); }
  bool finite(const std::string& field, const Vec3& v) { return v.allFinite() || fail(field, "must be three finite numbers"); }
  bool positive(const std::string& field, double value) {
    return (std::isfinite(value) && value > 0.0) || fail(field, "must be a finite number > 0");
  }

  void shape(const std::string& base, const ObjectShape& shape) {
    if (const auto* box = std::get_if<BoxShape>(&shape)) {
      if (!box->size_m.allFinite() || (box->size_m.array() <= 0.0).any()) fail(base + "/box/size", "must be three finite lengths > 0 (m)");
    } else if (const auto* sphere = std::get_if<SphereShape>(&shape)) {
      positive(base + "/sphere/radius", sphere->radius_m);
    } else if (const auto* capsule = std::get_if<CapsuleShape>(&shape)) {
      const bool radius = positive(base + "/capsule/radius", capsule->radius_m);
      if (positive(base + "/capsule/length", capsule->length_m) && radius && capsule->length_m < 2.0 * capsule->radius_m)
        fail(base + "/capsule/length",
             "is end to end, caps included: must be >= 2 * radius (" + std::to_string(2.0 * capsule->radius_m) + " m)");
    } else if (const auto* cylinder = std::get_if<CylinderShape>(&shape)) {
      positive(base + "/cylinder/radius", cylinder->radius_m);
      positive(base + "/cylinder/length", cylinder->length_m);
    } else if (const auto* mesh = std::get_if<MeshShape>(&shape)) {
      if (mesh->asset_path.empty()) fail(base + "/mesh/asset", "must name a mesh file");
      if (!mesh->scale.allFinite() || (mesh->scale.array() == 0.0).any())
        fail(base + "/mesh/scale", "must be finite and non-zero on every axis");
    }
  }

  void objects() {
    for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
      const ObjectDescription& o = scene_.objects[i];
      const std::string base = at("/objects", i);
      if (o.name.empty()) fail(base + "/name", "must not be empty");
      else if (o.name.find('/') != std::string::npos) fail(base + "/name", "must not contain '/' (PoIs are named \"object/poi\")");
      else if (!objects_.emplace(o.name, i).second) fail(base + "/name", "duplicate object name \"" + o.name + "\"");
      shape(base + "/shape", o.shape);
      finite(base + "/pose/position", o.pose.position_m);
      const Eigen::Vector4d q = o.pose.rotation.coeffs();
      if (!q.allFinite() || q.norm() < 1e-9) fail(base + "/pose/rotation", "must be a finite, non-zero quaternion [w, x, y, z]");
      if (o.kind == ObjectKind::Moveable && !(std::isfinite(o.mass_kg) && o.mass_kg > 0.0))
        fail(base + "/mass_kg", "a moveable object needs a finite mass > 0 (kg)");
      for (std::size_t c = 0; c < o.color.size(); ++c) finite(base + "/color/" + std::to_string(c), o.color[c]);
      std::set<std::string, std::less<>> pois;
      for (std::size_t p = 0; p < o.pois.size(); ++p) {
        const PoiDescription& poi = o.pois[p];
        const std::string pb = at(base + "/pois", p);
        if (poi.name.empty()) fail(pb + "/name", "must not be empty");
        else if (!pois.insert(poi.name).second) fail(pb + "/name", "duplicate PoI name \"" + poi.name + "\" on object \"" + o.name + "\"");
        finite(pb + "/position", poi.position_m);
        if (poi.look_at_m && finite(pb + "/look_at", *poi.look_at_m) && (*poi.look_at_m - poi.position_m).norm() < 1e-9)
          fail(pb + "/look_at", "must differ from the PoI's position");
        if (poi.up && finite(pb + "/up", *poi.up) && poi.up->norm() < 1e-9) fail(pb + "/up", "must be a non-zero direction");
      }
    }
  }

  const ObjectDescription* object_named(const std::string& field, const std::string& name) {
    const auto it = objects_.find(name);
    if (it == objects_.end()) {
      fail(field, "unknown object \"" + name + "\"");
      return nullptr;
    }
    return &scene_.objects[it->second];
  }

  void poi_exists(const std::string& field, const std::string& object_poi) {
    const auto slash = object_poi.find('/');
    if (slash == std::string::npos) {
      fail(field, "must be \"object/poi\", got \"" + object_poi + "\"");
      return;
    }
    const ObjectDescription* o = object_named(field, object_poi.substr(0, slash));
    if (o == nullptr) return;
    const std::string poi = object_poi.substr(slash + 1);
    for (const PoiDescription& p : o->pois)
      if (p.name == poi) return;
    std::string names;
    for (const PoiDescription& p : o->pois) names += (names.empty() ? "" : ", ") + p.name;
    fail(field, "object \"" + o->name + "\" has no PoI \"" + poi + "\" (it has: " + (names.empty() ? "none" : names) + ")");
  }

  void poi_sets() {
    std::set<std::string, std::less<>> sets;
    for (std::size_t i = 0; i < scene_.poi_sets.size(); ++i) {
      const std::string base = at("/poi_sets", i);
      const PoiSetDescription& s = scene_.poi_sets[i];
      if (s.name.empty()) fail(base + "/name", "must not be empty");
      else if (!sets.insert(s.name).second) fail(base + "/name", "duplicate PoI set name \"" + s.name + "\"");
      if (s.points.empty()) fail(base + "/points", "a PoI set needs at least one point");
      for (std::size_t p = 0; p < s.points.size(); ++p) poi_exists(at(base + "/points", p), s.points[p]);
    }
  }

  // DoF-chains (§4.3).
  void chains() {
    for (std::size_t i = 0; i < scene_.dof_chains.size(); ++i) {
      const DofChainDescription& c = scene_.dof_chains[i];
      const std::string base = at("/dof_chains", i);
      if (c.name.empty()) fail(base + "/name", "must not be empty");
      else if (!chains_.emplace(c.name, i).second) fail(base + "/name", "duplicate DoF-chain name \"" + c.name + "\"");
      const ObjectDescription* child = object_named(base + "/child", c.child);
      if (child != nullptr && child->kind != ObjectKind::Moveable)
        fail(base + "/child", "the child (start element) \"" + c.child + "\" must be a moveable object, it is " +
                                  std::string(object_kind_name(child->kind)) + " (§4.3)");
      if (object_named(base + "/parent", c.parent) != nullptr && c.parent == c.child)
        fail(base + "/parent", "must differ from the child \"" + c.child + "\"");
      if (c.dofs.empty()) fail(base + "/dofs", "a DoF-chain needs at least one DoF element (rotational or translational)");
      for (std::size_t d = 0; d < c.dofs.size(); ++d) dof(at(base + "/dofs", d), c.dofs[d]);
      for (const auto& [name, values] : c.configurations) {
        const std::string cb = base + "/configurations/" + escape_key(name);
        if (values.size() != c.dofs.size())
          fail(cb, "has " + std::to_string(values.size()) + " values, the chain has " + std::to_string(c.dofs.size()) + " DoFs");
        for (std::size_t v = 0; v < values.size(); ++v) finite(at(cb, v), values[v]);
      }
    }
  }

  void dof(const std::string& db, const DofElement& e) {
    if (finite(db + "/axis", e.axis) && e.axis.norm() < 1e-9) fail(db + "/axis", "must be a non-zero direction");
    finite(db + "/anchor", e.anchor_m);
    if (std::isnan(e.range_min) || std::isnan(e.range_max)) fail(db + "/range", "must be two numbers [min, max]");
    else if (e.range_min > e.range_max) fail(db + "/range", "min must not exceed max");
    else if (e.type == DofType::Rotational) {
      const auto outside = [](double v) { return std::isfinite(v) && (v < -kPi - 1e-12 || v > kPi + 1e-12); };
      if (outside(e.range_min) || outside(e.range_max))
        fail(db + "/range", "a rotational range must lie within [-180, 180] degrees (or be unbounded)");
    }
    if (e.spring) {
      finite(db + "/spring/velocity", e.spring->velocity);
      if (!std::isfinite(e.spring->max_force) || e.spring->max_force < 0.0) fail(db + "/spring/max_force", "must be a finite number >= 0");
    }
    if (!std::isfinite(e.resistance) || e.resistance < 0.0) fail(db + "/resistance", "must be a finite number >= 0");
  }

  const DofChainDescription* chain_named(const std::string& field, const std::string& name) {
    const auto it = chains_.find(name);
    if (it == chains_.end()) {
      std::string names;
      for (const auto& [n, _] : chains_) names += (names.empty() ? "" : ", ") + n;
      fail(field, "unknown DoF-chain \"" + name + "\" (chains: " + (names.empty() ? "none" : names) + ")");
      return nullptr;
    }
    return &scene_.dof_chains[it->second];
  }

  /// The DoF element named by chain and index, or nullptr (reported).
  const DofElement* dof_named(const std::string& base, const std::string& chain, int index) {
    const DofChainDescription* c = chain_named(base + "/chain", chain);
    if (c == nullptr) return nullptr;
    if (index < 0 || static_cast<std::size_t>(index) >= c->dofs.size()) {
      fail(base + "/dof_index", c->dofs.empty() ? "DoF-chain \"" + chain + "\" has no DoFs"
                                                : "DoF-chain \"" + chain + "\" has DoF indices 0.." + std::to_string(c->dofs.size() - 1));
      return nullptr;
    }
    return &c->dofs[static_cast<std::size_t>(index)];
  }

  // Scene rules (§4.5, Tables 8 and 9).
  void rules() {
    for (std::size_t i = 0; i < scene_.rules.size(); ++i) {
      const SceneRule& r = scene_.rules[i];
      const std::string base = at("/rules", i);
      if (r.conditions.empty()) fail(base + "/conditions", "a scene rule needs at least one condition (§4.5)");
      if (r.results.empty()) fail(base + "/results", "a scene rule needs at least one result (§4.5)");
      for (std::size_t k = 0; k < r.conditions.size(); ++k) condition(at(base + "/conditions", k), r.conditions[k]);
      for (std::size_t k = 0; k < r.results.size(); ++k) result(at(base + "/results", k), r.results[k]);
    }
  }

  void condition(const std::string& cb, const RuleCondition& c) {
    switch (c.type) {
      case RuleConditionType::DofValueBiggerThanParam1:
      case RuleConditionType::DofValueSmallerThanParam1:
      case RuleConditionType::DofValueBiggerOrEqualToParam1:
      case RuleConditionType::DofValueSmallerOrEqualToParam1:
        dof_named(cb, c.chain, c.dof_index);
        finite(cb + "/param1", c.param1);
        break;
      case RuleConditionType::DofChainIsActive:
      case RuleConditionType::DofChainIsNotActive: chain_named(cb + "/chain", c.chain); break;
      case RuleConditionType::AlwaysTrue: break;
    }
  }

  void result(const std::string& xb, const RuleResult& x) {
    switch (x.type) {
      case RuleResultType::DofChainActivate:
      case RuleResultType::DofChainDeactivate: chain_named(xb + "/chain", x.chain); break;
      case RuleResultType::MoveableCannotCollideWithMoveable:
      case RuleResultType::MoveableCannotCollideWithStatic: {
        const ObjectDescription* a = object_named(xb + "/object_a", x.object_a);
        const ObjectDescription* b = object_named(xb + "/object_b", x.object_b);
        if (a != nullptr && a->kind != ObjectKind::Moveable) fail(xb + "/object_a", "\"" + a->name + "\" must be a moveable object");
        if (b == nullptr) break;
        if (x.type == RuleResultType::MoveableCannotCollideWithMoveable && b->kind != ObjectKind::Moveable)
          fail(xb + "/object_b", "\"" + b->name + "\" must be a moveable object");
        if (x.type == RuleResultType::MoveableCannotCollideWithStatic && b->kind == ObjectKind::Moveable)
          fail(xb + "/object_b", "\"" + b->name + "\" must be a static or floor object");
        break;
      }
      case RuleResultType::DofSetParam_rangeMin:
      case RuleResultType::DofSetParam_rangeMax:
      case RuleResultType::DofSetParam_fResist:
      case RuleResultType::DofSetParam_velocSpring: {
        const DofElement* e = dof_named(xb, x.chain, x.dof_index);
        if (std::isnan(x.param1)) {
          fail(xb + "/param1", "must be a number");
          break;
        }
        const bool range = x.type == RuleResultType::DofSetParam_rangeMin || x.type == RuleResultType::DofSetParam_rangeMax;
        if (!range && !finite(xb + "/param1", x.param1)) break;
        if (x.type == RuleResultType::DofSetParam_fResist && x.param1 < 0.0) fail(xb + "/param1", "a resistance must be >= 0");
        if (e != nullptr && range && e->type == DofType::Rotational && std::isfinite(x.param1) && std::abs(x.param1) > kPi + 1e-12)
          fail(xb + "/param1", "a rotational range bound must lie within [-180, 180] degrees");
        break;
      }
    }
  }

  // Scene sounds (veritas/sim/scene_sound.hpp).
  void sounds() {
    std::set<std::string, std::less<>> names;
    for (std::size_t i = 0; i < scene_.sounds.size(); ++i) {
      const SoundDescription& s = scene_.sounds[i];
      const std::string base = at("/sounds", i);
      if (s.name.empty()) fail(base + "/name", "must not be empty");
      else if (!names.insert(s.name).second) fail(base + "/name", "duplicate sound name \"" + s.name + "\"");
      within(base + "/frequency_hz", s.frequency_hz, kSoundFrequencyMinHz, kSoundFrequencyMaxHz, "Hz");
      within(base + "/level_db_spl", s.level_db_spl, kSoundLevelMinDbSpl, kSoundLevelMaxDbSpl, "dB SPL");
      positive(base + "/reference_distance_m", s.reference_distance_m);
      if (s.source.empty() == !s.position_m.has_value()) {
        fail(base + "/source", "give exactly one of source (\"object/poi\") and position ([x, y, z], m, world)");
      } else if (s.position_m) {
        finite(base + "/position", *s.position_m);
      } else {
        poi_exists(base + "/source", s.source);
      }
    }
  }

  bool within(const std::string& field, double value, double min, double max, const std::string& unit) {
    return (std::isfinite(value) && value >= min && value <= max) ||
           fail(field, "must be a number in [" + number_text(min) + ", " + number_text(max) + "] " + unit);
  }
  static std::string number_text(double v) {
    std::string t = std::to_string(v);
    t.erase(t.find_last_not_of('0') + 1);
    if (!t.empty() && t.back() == '.') t.pop_back();
    return t;
  }

  const SceneDescription& scene_;
  std::vector<SceneError> errors_;
  std::map<std::string, std::size_t, std::less<>> objects_;
  std::map<std::string, std::size_t, std::less<>> chains_;
};

}  // namespace

std::vector<SceneError> scene_errors(const SceneDescription& scene) { return Checks(scene).run(); }

void validate_scene(const SceneDescription& scene) {
  std::vector<SceneError> errors = scene_errors(scene);
  if (!errors.empty()) throw errors.front();
}

}  // namespace veritas::sim
