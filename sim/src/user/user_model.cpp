#include "veritas/sim/user_model.hpp"

#include "veritas/sim/configuration.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace veritas::sim {

namespace {

constexpr std::array<std::string_view, 9> kVisionTypes = {"protanopia",  "deuteranopia", "tritanopia",
                                                          "protanomaly", "deuteranomaly", "tritanomaly",
                                                          "glaucoma",    "macular_degeneration", "glare"};
/// The one parameter of the field impairments (degrees from the line of sight), its upper bound.
struct VisionParameter {
  std::string_view type;
  std::string_view name;
  double max_deg;
  const char* unit;
};
constexpr std::array<VisionParameter, 2> kVisionParameters = {{
    {"glaucoma", "remaining_field_deg", 120.0, "deg: radius of the remaining field around the line of sight"},
    {"macular_degeneration", "scotoma_deg", 60.0, "deg: radius of the central scotoma"},
}};
constexpr std::array<int, 11> kAudiogramHz = {125, 250, 500, 750, 1000, 1500, 2000, 3000, 4000, 6000, 8000};

std::string num(double v) {
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%.6g", v);
  return text.data();
}
std::string deg(double rad) { return num(rad_to_deg(rad)); }

std::string escape(std::string_view token) {
  std::string out;
  for (const char c : token) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}
std::string at(const std::string& base, std::string_view key) { return base + "/" + escape(key); }
std::string at(const std::string& base, std::size_t index) { return base + "/" + std::to_string(index); }

template <class Names>
std::string join(const Names& names) {
  std::string out;
  for (const auto& n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

std::string joint_names(const Skeleton& s) {
  std::vector<std::string> names;
  for (const Joint& j : s.joints) names.push_back(j.name);
  return join(names);
}
std::string bone_names(const Skeleton& s) {
  std::vector<std::string> names;
  for (const Bone& b : s.bones) names.push_back(b.name);
  return join(names);
}
std::string dof_list(const Joint& j) {
  std::vector<std::string> names;
  for (const Dof& d : j.dofs) names.push_back(d.name);
  return std::to_string(j.dofs.size()) + " (" + join(names) + ")";
}

bool finite(double v) { return std::isfinite(v); }

class Checker {
 public:
  std::vector<UserModelError> errors;
  void add(std::string field, const std::string& message) { errors.emplace_back(std::move(field), message); }
  /// A finite number within [min, max] (exclusive bounds when asked).
  void range(const std::string& field, double v, double min, double max, bool min_exclusive, bool max_exclusive,
             std::string_view unit) {
    const bool ok = finite(v) && (min_exclusive ? v > min : v >= min) && (max_exclusive ? v < max : v <= max);
    if (ok) return;
    std::string what = "must be a number ";
    what += min_exclusive ? "> " : ">= ";
    what += num(min);
    if (std::isfinite(max)) {
      what += max_exclusive ? " and < " : " and <= ";
      what += num(max);
    }
    if (!unit.empty()) what.append(" ").append(unit);
    what.append(", got ").append(num(v));
    add(field, what);
  }
};

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Builds the skeleton the model's joints are checked against (the default body when the
/// anthropometry itself is invalid: joint names and DoF counts do not depend on it).
Skeleton reference_skeleton(const Anthropometry& a) {
  const bool valid = a.height_m >= 0.5 && a.height_m <= 2.8 && a.mass_kg >= 10.0 && a.mass_kg <= 400.0;
  return build_skeleton(valid ? a : Anthropometry{.sex = a.sex});
}

void check_joints(const UserModel& m, const Skeleton& s, Checker& c) {
  for (const auto& [name, o] : m.joints) {
    const std::string jp = at("/joints", name);
    const int ji = s.find_joint(name);
    if (ji < 0 || s.joints[static_cast<std::size_t>(ji)].name != name) {
      c.add(jp, "unknown joint \"" + name + "\" (valid: " + joint_names(s) + ")");
      continue;
    }
    const Joint& j = s.joints[static_cast<std::size_t>(ji)];
    const std::size_t n = j.dofs.size();
    const std::string& joint_name = name;  // clang 14 cannot capture a structured binding
    const auto count = [&](std::size_t size, const char* key) {
      if (size == 0 || size == n) return true;
      c.add(at(jp, key), "must have one entry per DoF: " + joint_name + " has " + dof_list(j) + ", got " + std::to_string(size));
      return false;
    };
    const bool rom_ok = count(o.rom_rad.size(), "rom_deg");
    std::vector<double> lo(n), hi(n);
    for (std::size_t k = 0; k < n; ++k) {
      lo[k] = j.dofs[k].min_rad;
      hi[k] = j.dofs[k].max_rad;
    }
    if (rom_ok)
      for (std::size_t k = 0; k < o.rom_rad.size(); ++k) {
        if (!o.rom_rad[k]) continue;
        const auto [a, b] = *o.rom_rad[k];
        const std::string p = at(at(jp, "rom_deg"), k);
        if (!finite(a) || !finite(b)) {
          c.add(p, "must be finite [min, max] deg");
        } else if (a > b) {
          c.add(p, "min " + deg(a) + " deg > max " + deg(b) + " deg (" + j.dofs[k].name + ")");
        } else if (a < -kPi || b > kPi) {
          c.add(p, "must lie within [-180, 180] deg, got [" + deg(a) + ", " + deg(b) + "] (" + j.dofs[k].name + ")");
        } else {
          lo[k] = a;
          hi[k] = b;
        }
      }
    if (count(o.comfort_rad.size(), "comfort_deg"))
      for (std::size_t k = 0; k < o.comfort_rad.size(); ++k) {
        if (!o.comfort_rad[k]) continue;
        const double v = *o.comfort_rad[k];
        if (!finite(v) || v < lo[k] - 1e-12 || v > hi[k] + 1e-12)
          c.add(at(at(jp, "comfort_deg"), k), "comfort angle " + deg(v) + " deg lies outside the range of motion [" + deg(lo[k]) +
                                                  ", " + deg(hi[k]) + "] deg (" + j.dofs[k].name + ")");
      }
    if (count(o.agility.size(), "agility"))
      for (std::size_t k = 0; k < o.agility.size(); ++k)
        if (o.agility[k]) c.range(at(at(jp, "agility"), k), *o.agility[k], 0.0, kInf, true, false, "");
    const std::string tp = at(jp, "torque");
    if (o.torque_min_nm) c.range(at(tp, "min_nm"), *o.torque_min_nm, 0.0, kInf, false, false, "N m");
    if (o.torque_base_nm) c.range(at(tp, "base_nm"), *o.torque_base_nm, 0.0, kInf, false, false, "N m");
    if (o.torque_factor) c.range(at(tp, "factor"), *o.torque_factor, 0.0, kInf, false, false, "");
  }
}

void check_strength(const UserModel& m, const Skeleton& plain, Checker& c) {
  // Postures are checked against the user's own range of motion (the trainer assumes no stop is
  // engaged).
  Skeleton s = plain;
  apply_joint_overrides(s, m);
  for (std::size_t i = 0; i < m.strength.size(); ++i) {
    const UserStrengthStatement& st = m.strength[i];
    const std::string sp = at("/strength", i);
    const int bone = s.find_bone(st.bone);
    if (bone < 0) c.add(at(sp, "bone"), "unknown bone \"" + st.bone + "\" (valid: " + bone_names(s) + ")");
    c.range(at(sp, "mass_kg"), st.mass_kg, 0.0, 500.0, false, false, "kg");
    const std::string pp = at(sp, "posture");
    Configuration posture = Configuration::standing(s);
    if (st.posture_name == "seated") {
      posture = Configuration::seated(s);
    } else if (st.posture_name != "standing" && !st.posture_name.empty()) {
      c.add(pp, "unknown posture \"" + st.posture_name + "\" (valid: standing, seated, or an object {\"JOINT_NAME\": [deg per DoF]})");
      continue;
    }
    bool angles_ok = true;
    for (const auto& [name, angles] : st.posture_rad) {
      const std::string jp = at(pp, name);
      const int ji = s.find_joint(name);
      if (ji < 0 || s.joints[static_cast<std::size_t>(ji)].name != name) {
        c.add(jp, "unknown joint \"" + name + "\" (valid: " + joint_names(s) + ")");
        angles_ok = false;
        continue;
      }
      const Joint& j = s.joints[static_cast<std::size_t>(ji)];
      if (angles.size() != j.dofs.size()) {
        c.add(jp, "must have one angle per DoF: " + name + " has " + dof_list(j) + ", got " + std::to_string(angles.size()));
        angles_ok = false;
        continue;
      }
      for (std::size_t k = 0; k < angles.size(); ++k) posture.joint_angles(j)[k] = angles[k];
    }
    if (!angles_ok) continue;
    // Every DoF of the posture (named or set) must lie within the user's range of motion.
    for (const Joint& j : s.joints) {
      const auto q = posture.joint_angles(j);
      for (std::size_t k = 0; k < j.dofs.size(); ++k) {
        const Dof& d = j.dofs[k];
        if (q[k] >= d.min_rad - 1e-9 && q[k] <= d.max_rad + 1e-9) continue;
        const bool set = st.posture_rad.count(j.name) != 0;
        c.add(set ? at(at(pp, j.name), k) : pp, (set ? "" : "the " + (st.posture_name.empty() ? std::string("standing") : st.posture_name) +
                                                            " posture: ") +
                                                     j.name + " " + d.name + " " + deg(q[k]) + " deg lies outside the user's range of motion [" +
                                                     deg(d.min_rad) + ", " + deg(d.max_rad) + "] deg");
      }
    }
  }
}

void check_rest(const UserModel& m, Checker& c) {
  const CognitionParameters& g = m.cognition;
  c.range("/cognition/pre_action_delay_s", g.pre_action_delay_s, 0.0, kInf, false, false, "s");
  c.range("/cognition/in_action_factor", g.in_action_factor, 1.0, kInf, false, false, "(Eq. 49: f_in >= 1)");
  const GaitCapabilities& w = m.gait;
  c.range("/gait/cadence_steps_per_min", w.cadence_steps_per_min, 0.0, 240.0, true, false, "steps/min");
  c.range("/gait/step_length_m/left", w.step_length_left_m, 0.0, 2.0, true, false, "m");
  c.range("/gait/step_length_m/right", w.step_length_right_m, 0.0, 2.0, true, false, "m");
  c.range("/gait/stance_fraction", w.stance_fraction, 0.0, 1.0, true, true, "(of the gait cycle)");
  if (!(finite(w.max_turn_rad) && w.max_turn_rad > 0.0 && w.max_turn_rad <= kPi + 1e-12))
    c.add("/gait/max_turn_deg", "must be a number > 0 and <= 180 deg, got " + deg(w.max_turn_rad));
  if (!(finite(m.look.max_head_velocity_rad_s) && m.look.max_head_velocity_rad_s > 0.0))
    c.add("/look/max_head_velocity_deg_s", "must be a number > 0 deg/s, got " + deg(m.look.max_head_velocity_rad_s));
  if (!(finite(m.look.max_eye_velocity_rad_s) && m.look.max_eye_velocity_rad_s > 0.0))
    c.add("/look/max_eye_velocity_deg_s", "must be a number > 0 deg/s, got " + deg(m.look.max_eye_velocity_rad_s));
  for (UserModelError& e : vision_capability_errors(m.vision)) c.errors.push_back(std::move(e));
  const auto ear = [&](const std::map<int, double>& a, const char* side) {
    for (const auto& [hz, db] : a) {
      const std::string p = at(at("/hearing/audiogram_db_hl", side), std::to_string(hz));
      if (std::find(kAudiogramHz.begin(), kAudiogramHz.end(), hz) == kAudiogramHz.end()) {
        std::vector<std::string> names;
        for (const int f : kAudiogramHz) names.push_back(std::to_string(f));
        c.add(p, "unknown audiogram frequency " + std::to_string(hz) + " Hz (valid: " + join(names) + ")");
      } else {
        c.range(p, db, -10.0, 120.0, false, false, "dB HL");
      }
    }
  };
  ear(m.hearing.left_db_hl, "left");
  ear(m.hearing.right_db_hl, "right");
}

}  // namespace

std::vector<UserModelError> vision_capability_errors(const VisionCapabilities& vision) {
  Checker c;
  for (std::size_t i = 0; i < vision.impairments.size(); ++i) {
    const VisionImpairment& v = vision.impairments[i];
    const std::string vp = at("/vision/impairments", i);
    if (std::find(kVisionTypes.begin(), kVisionTypes.end(), v.type) == kVisionTypes.end())
      c.add(at(vp, "type"), "unknown vision impairment \"" + v.type + "\" (valid: " + join(kVisionTypes) + ")");
    c.range(at(vp, "severity"), v.severity, 0.0, 1.0, false, false, "");
    // The field parameters of the Vision Model (vision_filter.hpp): each type's own, required.
    const VisionParameter* own = nullptr;
    for (const VisionParameter& f : kVisionParameters)
      if (f.type == v.type) own = &f;
    for (const auto& [key, value] : v.parameters) {
      if (own == nullptr || key != own->name)
        c.add(at(vp, key), "unknown parameter \"" + key + "\" for " + v.type + " (valid: " +
                               (own != nullptr ? std::string(own->name) : std::string("none besides type and severity")) + ")");
      else c.range(at(vp, key), value, 0.0, own->max_deg, true, false, own->unit);
    }
    if (own != nullptr && v.parameters.count(std::string(own->name)) == 0)
      c.add(at(vp, own->name), std::string("is required for ") + v.type + " (" + own->unit + ")");
  }
  return std::move(c.errors);
}

std::span<const std::string_view> vision_impairment_types() { return kVisionTypes; }
std::span<const int> audiogram_frequencies_hz() { return kAudiogramHz; }

bool UserModel::operator==(const UserModel& o) const {
  const auto& a = anthropometry;
  const auto& b = o.anthropometry;
  return name == o.name && a.sex == b.sex && a.height_m == b.height_m && a.mass_kg == b.mass_kg && joints == o.joints &&
         strength == o.strength && cognition.pre_action_delay_s == o.cognition.pre_action_delay_s &&
         cognition.in_action_factor == o.cognition.in_action_factor && gait == o.gait && look == o.look && vision == o.vision &&
         hearing == o.hearing && sources == o.sources && description == o.description;
}

std::vector<UserModelError> user_model_errors(const UserModel& m) {
  Checker c;
  c.range("/anthropometry/height_m", m.anthropometry.height_m, 0.5, 2.8, false, false, "m");
  c.range("/anthropometry/mass_kg", m.anthropometry.mass_kg, 10.0, 400.0, false, false, "kg");
  const Skeleton s = reference_skeleton(m.anthropometry);
  check_joints(m, s, c);
  // Postures are checked against valid overrides only (a broken override is already reported).
  if (c.errors.empty() || std::none_of(c.errors.begin(), c.errors.end(), [](const UserModelError& e) {
        return e.field().rfind("/joints", 0) == 0;
      }))
    check_strength(m, s, c);
  check_rest(m, c);
  return std::move(c.errors);
}

void validate_user_model(const UserModel& model) {
  const std::vector<UserModelError> errors = user_model_errors(model);
  if (!errors.empty()) throw errors.front();
}

void apply_joint_overrides(Skeleton& s, const UserModel& m) {
  for (const auto& [name, o] : m.joints) {
    const int ji = s.find_joint(name);
    if (ji < 0) continue;
    Joint& j = s.joints[static_cast<std::size_t>(ji)];
    for (std::size_t k = 0; k < j.dofs.size(); ++k) {
      Dof& d = j.dofs[k];
      if (k < o.rom_rad.size() && o.rom_rad[k]) {
        d.min_rad = o.rom_rad[k]->min_rad;
        d.max_rad = o.rom_rad[k]->max_rad;
      }
      if (k < o.comfort_rad.size() && o.comfort_rad[k]) d.comfort_rad = *o.comfort_rad[k];
      else d.comfort_rad = std::clamp(d.comfort_rad, d.min_rad, std::max(d.min_rad, d.max_rad));  // default comfort kept inside a new range
      if (k < o.agility.size() && o.agility[k]) d.agility = *o.agility[k];
    }
    if (o.torque_min_nm) j.torque.min_nm = *o.torque_min_nm;
    if (o.torque_base_nm) j.torque.base_nm = *o.torque_base_nm;
    if (o.torque_factor) j.torque.factor = *o.torque_factor;
  }
}

StrengthStatement to_strength_statement(const Skeleton& s, const UserStrengthStatement& st, const std::string& field) {
  StrengthStatement out;
  out.bone = s.find_bone(st.bone);
  if (out.bone < 0) throw UserModelError(field + "/bone", "unknown bone \"" + st.bone + "\" (valid: " + bone_names(s) + ")");
  out.mass_kg = st.mass_kg;
  out.label = field;
  if (st.posture_name == "seated") out.posture = Configuration::seated(s);
  else if (st.posture_name == "standing" || st.posture_name.empty()) out.posture = Configuration::standing(s);
  else throw UserModelError(field + "/posture", "unknown posture \"" + st.posture_name + "\" (valid: standing, seated)");
  for (const auto& [name, angles] : st.posture_rad) {
    const int ji = s.find_joint(name);
    if (ji < 0) throw UserModelError(at(field + "/posture", name), "unknown joint \"" + name + "\" (valid: " + joint_names(s) + ")");
    const Joint& j = s.joints[static_cast<std::size_t>(ji)];
    if (angles.size() != j.dofs.size())
      throw UserModelError(at(field + "/posture", name), "must have one angle per DoF: " + name + " has " + dof_list(j) + ", got " +
                                                             std::to_string(angles.size()));
    std::copy(angles.begin(), angles.end(), out.posture.joint_angles(j).begin());
  }
  return out;
}

Skeleton build_user_skeleton(const UserModel& model) {
  validate_user_model(model);
  Skeleton s = build_skeleton(model.anthropometry);
  apply_joint_overrides(s, model);
  if (model.strength.empty()) return s;
  std::vector<StrengthStatement> statements;
  for (std::size_t i = 0; i < model.strength.size(); ++i)
    statements.push_back(to_strength_statement(s, model.strength[i], at("/strength", i)));
  const DynamicsTrainingResult trained = train_dynamics(s, statements, kDefaultTrainerGravity, kUserModelTrainingScope);
  Skeleton out = apply_dynamics_training(s, trained);
  // A factor stated for a joint is more specific than what the trainer infers for it.
  for (const auto& [name, o] : model.joints)
    if (o.torque_factor) out.joints[static_cast<std::size_t>(out.find_joint(name))].torque.factor = *o.torque_factor;
  return out;
}

}  // namespace veritas::sim
