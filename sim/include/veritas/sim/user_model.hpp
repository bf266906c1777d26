#pragma once
// The virtual user model (seed §2.1.1, §3.2.1.2, §3.2.4.3, §3.6; CONTRACT §5 "User model"): what a
// user can do, as changes to the fully capable default. Everything omitted keeps the default, so a
// default-constructed UserModel is the fully capable adult male of build_skeleton() and
// build_user_skeleton(UserModel{}) equals build_skeleton() exactly.
//
// Angles are radians here (degrees in documents). Field names in errors are the CONTRACT's JSON
// members ("/joints/RightShoulder_joint/rom_deg/0"), so that the document parser can place them
// under its base pointer.
#include "veritas/sim/cognition.hpp"
#include "veritas/sim/dynamics_trainer.hpp"
#include "veritas/sim/skeleton.hpp"

#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace veritas::sim {

/// Changes to one joint. Each per-DoF vector is empty (nothing changed) or has one entry per DoF
/// of the joint; an empty optional keeps that DoF's default.
struct JointOverride {
  struct Range {
    double min_rad = 0.0;
    double max_rad = 0.0;
    bool operator==(const Range&) const = default;
  };
  std::vector<std::optional<Range>> rom_rad;       ///< range of motion per DoF
  std::vector<std::optional<double>> comfort_rad;  ///< comfort angle per DoF (inside the range)
  std::vector<std::optional<double>> agility;      ///< agility factor per DoF (> 0)
  std::optional<double> torque_min_nm;             ///< tau_min of Eq. 1 (>= 0; the seed warns against 0)
  std::optional<double> torque_base_nm;            ///< tau_base of Eq. 1 (>= 0)
  std::optional<double> torque_factor;             ///< f_tau of Eq. 1 (>= 0)
  bool operator==(const JointOverride&) const = default;
};

/// "This person can just hold `mass_kg` in `posture` with `bone`" (seed §3.2.4.3) by names; turned
/// into the trainer's StrengthStatement for a skeleton by to_strength_statement().
struct UserStrengthStatement {
  std::string bone;
  /// "standing" or "seated" (Configuration::standing / seated); empty when `posture_rad` is the
  /// posture: the standing zero posture with these joints set (joint name -> angle per DoF).
  std::string posture_name = "standing";
  std::map<std::string, std::vector<double>> posture_rad;
  double mass_kg = 0.0;
  bool operator==(const UserStrengthStatement&) const = default;
};

/// CONTRACT §5 `gait` (consumed by the Gait module, seed §3.3.2). Defaults: a healthy adult man
/// (REFERENCE.md: cadence 105-120 steps/min, step length 0.66-0.79 m, stance about 60 %).
struct GaitCapabilities {
  double cadence_steps_per_min = 110.0;  ///< > 0, <= 240
  double step_length_left_m = 0.75;      ///< > 0, <= 2
  double step_length_right_m = 0.75;     ///< > 0, <= 2
  double stance_fraction = 0.6;          ///< of the gait cycle, > 0 and < 1
  double max_turn_rad = deg_to_rad(45.0);  ///< largest heading change per step, > 0, <= pi
  bool operator==(const GaitCapabilities&) const = default;
};

/// CONTRACT §5 `look` (consumed by the LookAt module, seed §3.3.3).
struct LookCapabilities {
  double max_head_velocity_rad_s = deg_to_rad(250.0);  ///< > 0
  double max_eye_velocity_rad_s = deg_to_rad(500.0);   ///< > 0 (saccade peak velocities, Bahill et al. 1975)
  bool operator==(const LookCapabilities&) const = default;
};

/// One vision impairment (CONTRACT §5 `vision.impairments[]`); the Vision module reads `type`,
/// `severity` and its own extra numeric `parameters` (members other than type and severity).
struct VisionImpairment {
  std::string type;  ///< one of vision_impairment_types()
  double severity = 1.0;  ///< 0..1
  std::map<std::string, double> parameters;
  bool operator==(const VisionImpairment&) const = default;
};
struct VisionCapabilities {
  std::vector<VisionImpairment> impairments;  ///< empty: normal vision
  bool operator==(const VisionCapabilities&) const = default;
};
/// protanopia, deuteranopia, tritanopia, protanomaly, deuteranomaly, tritanomaly, glaucoma,
/// macular_degeneration, glare.
std::span<const std::string_view> vision_impairment_types();

/// CONTRACT §5 `hearing.audiogram_db_hl`: threshold in dB HL per frequency (Hz) and ear. Between
/// the frequencies listed the Hearing Model interpolates linearly in log2 of the frequency, flat
/// beyond them; an ear with none listed hears normally (hearing_filter.hpp).
struct HearingCapabilities {
  std::map<int, double> left_db_hl;
  std::map<int, double> right_db_hl;
  bool operator==(const HearingCapabilities&) const = default;
};
/// The audiogram frequencies accepted (Hz): 125, 250, 500, 750, 1000, 1500, 2000, 3000, 4000, 6000, 8000.
std::span<const int> audiogram_frequencies_hz();

/// A documentation note of a user model ("sources": which numbers come from where). No effect.
struct UserModelSource {
  std::string claim;
  std::string source;
  bool operator==(const UserModelSource&) const = default;
};

struct UserModel {
  std::string name;
  Anthropometry anthropometry;
  std::map<std::string, JointOverride> joints;  ///< by joint name
  std::vector<UserStrengthStatement> strength;
  CognitionParameters cognition;
  GaitCapabilities gait;
  LookCapabilities look;
  VisionCapabilities vision;
  HearingCapabilities hearing;
  std::vector<UserModelSource> sources;
  std::string description;  ///< who it models, from which source (documentation, no effect)

  bool operator==(const UserModel& other) const;
};

/// One error of a user model; field() is a JSON pointer relative to the user model document
/// ("/joints/LeftElbow_joint/comfort_deg/1"), what() is "field: message".
class UserModelError : public std::invalid_argument {
 public:
  UserModelError(std::string field, const std::string& message)
      : std::invalid_argument(field + ": " + message), field_(std::move(field)), message_(message) {}
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }

 private:
  std::string field_;
  std::string message_;
};

/// Every semantic error of a user model: anthropometry out of range, unknown joint names (listing
/// the valid ones), per-DoF arrays of the wrong length (giving the joint's DoF count and names),
/// min > max, comfort outside the range, agility <= 0, negative torques, strength statements with
/// an unknown bone or posture joint, a posture outside the user's range of motion or a negative
/// mass, cognition, gait, look, vision and hearing values out of range. Empty when valid.
std::vector<UserModelError> user_model_errors(const UserModel& model);
/// Throws the first of user_model_errors(), if any.
void validate_user_model(const UserModel& model);

/// The vision part of user_model_errors() (fields "/vision/impairments/0/severity"): known types,
/// severity in [0, 1], each field impairment's own parameter (glaucoma `remaining_field_deg` in
/// (0, 120], macular_degeneration `scotoma_deg` in (0, 60]) present, no other parameter.
std::vector<UserModelError> vision_capability_errors(const VisionCapabilities& vision);

/// `skeleton` with the joint overrides of `model` applied (no validation, no training).
void apply_joint_overrides(Skeleton& skeleton, const UserModel& model);

/// The trainer's statement for `skeleton` (bone and joints by name; the load at the bone's default
/// PoI). Throws UserModelError for an unknown bone or joint or a wrong angle count.
StrengthStatement to_strength_statement(const Skeleton& skeleton, const UserStrengthStatement& statement,
                                        const std::string& field = "/strength/0");

/// The trainer's scope for user models: the limb (and neck) joints on each statement's path. The
/// torso keeps its factor: the trainer's statics cannot tell the seat or the other arm carrying the
/// trunk, and a torso trained to exactly one arm's need is a saturated inverted pendulum
/// (dynamics_trainer.hpp, TrainingScope).
inline constexpr TrainingScope kUserModelTrainingScope = TrainingScope::LimbOnly;

/// build_skeleton(model.anthropometry), then the joint overrides, then the strength statements
/// through the dynamics trainer (kUserModelTrainingScope). A joint whose `torque.factor` the model
/// states keeps that factor (the trainer's result for it is discarded). Throws UserModelError for
/// an invalid model (validate_user_model).
Skeleton build_user_skeleton(const UserModel& model);

}  // namespace veritas::sim
