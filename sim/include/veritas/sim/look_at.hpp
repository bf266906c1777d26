#pragma once
// The LookAt module (seed §3.4.1, Figure 5): head and eye coordination towards a 3D target point
// (a PoI of the scene). It turns the neck and head joints and the eyeballs within the user's
// ranges of motion, no faster than the user's "maximum allowable head and neck joint angular
// velocity" and "maximum allowable eyeball angular velocity" (§3.4.1; LookCapabilities), and says
// where each eye's line of sight goes (the seed's two lines of Figure 38, green on the target,
// red off it) and whether the target lies in each eye's remaining field of view.
//
// The split of a gaze turn (the seed gives none; estimates, see docs/simulation.md "LookAt"):
// - the eyes alone take a target within kEyeOnlyRangeRad of where the head points (Stahl 1999's
//   "eye-only range" of horizontal gaze shifts, about 16-20 degrees, estimate 20);
// - the head and neck take the rest, shared in proportion to each joint's range on that side
//   (Head_joint rotation 45 degrees against Neck_joint's 15, flexion 20 against 25), each DoF
//   clamped to the user's range of motion; lateral flexion goes back to neutral;
// - when head and neck are at their limits the eyes turn further, up to kEyeRangeRad in yaw and in
//   pitch (the oculomotor range, about 45-55 degrees, Guitton & Volle 1987; estimate 45);
// - what is still left is the angle the target stays off the line of sight (out of sight).
// The torso does not turn for a look (§3.4.1: "the head and neck joints and ... the eyeballs").
//
// The eyes have no joints in the skeleton (LeftEye and RightEye are PoIs of the Head bone, Table 3):
// their yaw (left positive) and pitch (down positive) in the head are this module's state, moved
// with the same progress profile and over the same time as the head's motion.
//
// Timing: the Motion Manager moves along the key postures with the warped progress s(t) of its
// TimeWarp (motion_interpolation.hpp); a DoF's rate is dtheta/ds * ds/dt, so the shortest motion
// time that keeps every head and neck DoF under the head velocity and each eye under the eye
// velocity is max(|dtheta/ds|) * max(ds/dt) / v_max (the bell's max(ds/dt) is 2.40 times its mean).
// The look's duration is the larger of the task's target time and that minimum.
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/motion_interpolation.hpp"
#include "veritas/sim/skeleton.hpp"
#include "veritas/sim/user_model.hpp"

#include <array>
#include <optional>
#include <vector>

namespace veritas::sim {

/// Eyes alone within this angle of where the head points (Stahl 1999, about 16-20 deg; estimate).
inline constexpr double kEyeOnlyRangeRad = 0.349065850398865915;  // 20 degrees
/// The eye's range in the head, in yaw and in pitch (Guitton & Volle 1987, 45-55 deg; estimate).
inline constexpr double kEyeRangeRad = 0.785398163397448310;  // 45 degrees
/// The target is on the line of sight within this angle (the fovea, about 2 deg across; estimate).
inline constexpr double kLineOfSightToleranceRad = 0.0174532925199432958;  // 1 degree

/// A normal monocular field, degrees from the line of sight along each meridian (Spector 1990,
/// "Visual Fields", Clinical Methods 3rd ed. ch. 116: about 60 nasal, 90-100 temporal, 60 up,
/// 70-75 down; Traquair 1938 and Roenne 1915 give 60 / 107 / 70 / 80). Between the meridians
/// the limit follows an ellipse through the two nearest semi-axes (estimate).
struct VisualField {
  double nasal_deg = 60.0;
  double temporal_deg = 100.0;
  double up_deg = 60.0;
  double down_deg = 70.0;
  /// Glaucoma's `remaining_field_deg` (the smallest when several are listed): the field is also
  /// within this radius of the line of sight. None: the normal field.
  std::optional<double> remaining_field_deg;
};
/// The user's field: the normal one, narrowed by each glaucoma impairment's remaining_field_deg.
VisualField visual_field_of(const VisionCapabilities& vision);

enum class Eye { Left, Right };

/// One eye's line of sight (Figure 38): from the eye, along `direction` (unit, world).
struct LineOfSight {
  Vec3 origin_m = Vec3::Zero();
  Vec3 direction = Vec3::UnitX();
  /// The eye's axes in the world: x the line of sight, y to the eye's left, z up.
  Quat orientation = Quat::Identity();
};

/// The eye's yaw (left positive) and pitch (down positive) in the head, radians.
struct EyeAngles {
  double yaw_rad = 0.0;
  double pitch_rad = 0.0;
};

/// Where the eye PoIs of the skeleton are and what they look along.
struct EyeGeometry {
  int head_bone = -1;
  int neck_joint = -1, head_joint = -1;
  std::array<int, 2> eye_poi{-1, -1};  ///< LeftEye, RightEye
  /// Throws std::invalid_argument when the skeleton lacks Head, Neck_joint, Head_joint or the eye PoIs.
  static EyeGeometry of(const Skeleton& skeleton);
};

/// The line of sight of `eye` with the body in `configuration` and the eye at `angles` in the head.
LineOfSight line_of_sight(const Skeleton& skeleton, const EyeGeometry& eyes, const Configuration& configuration, Eye eye,
                          const EyeAngles& angles);

/// Angle (rad) between the line of sight and the direction from the eye to `target_m`.
double angle_off_line_of_sight_rad(const LineOfSight& sight, const Vec3& target_m);
/// Whether `target_m` is inside the eye's field around its line of sight (nasal and temporal sides
/// told apart by `eye`).
bool in_visual_field(const LineOfSight& sight, Eye eye, const Vec3& target_m, const VisualField& field);

struct LookAtParameters {
  LookCapabilities capabilities;
  VisualField field;
  /// How the Motion Manager will move the head (its options): the profile sets the peak rate.
  Interpolation interpolation = Interpolation::Slerp;
  TimeWarp warp{TimeWarp::Kind::Bell};
};

/// What one look achieves, for the Simulation and for tests.
struct LookAtResult {
  Vec3 target_m = Vec3::Zero();
  /// The posture the look ends in: `start` with the neck and head joints turned (within ranges).
  Configuration final_configuration;
  std::vector<int> joints;  ///< Neck_joint, Head_joint: the joints the motion moves
  std::array<EyeAngles, 2> start_eyes{}, final_eyes{};  ///< by Eye
  std::array<LineOfSight, 2> final_sight{};
  std::array<double, 2> angle_off_rad{};  ///< the target off each final line of sight
  std::array<bool, 2> in_field{};         ///< the target inside each eye's field at the end
  /// Both lines of sight on the target (within kLineOfSightToleranceRad).
  bool target_in_sight = false;
  /// The angle left over (rad): the larger of the two eyes' angles off the target; 0 in sight.
  double residual_angle_rad = 0.0;
  /// Shortest motion time within the velocities, and the look's (max of it and the target time).
  double min_duration_s = 0.0;
  double duration_s = 0.0;
  /// Largest |dtheta/ds| of a head or neck DoF and of an eye along the motion (rad per unit progress).
  double head_travel_rad = 0.0, eye_travel_rad = 0.0;
};

/// The look from `start` (eyes at `start_eyes`) at `target_m` (world) with a target time.
/// Throws std::invalid_argument for a non-finite target or a target time < 0.
LookAtResult look_at(const Skeleton& skeleton, const Configuration& start, const std::array<EyeAngles, 2>& start_eyes, const Vec3& target_m,
                     double target_time_s, const LookAtParameters& parameters);

/// The eyes' angles at progress `s` in [0, 1] of the look (they move with the head's progress).
std::array<EyeAngles, 2> eye_angles_at(const LookAtResult& look, double s);

}  // namespace veritas::sim
