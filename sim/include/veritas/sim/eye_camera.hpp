#pragma once
// An eye's camera for the eye views (issue 12 item 2; seed §3.4): a pinhole at the eye PoI looking
// along the eye's line of sight (look_at.hpp), its up vector the head's, the horizontal field of
// view in degrees and the image size in pixels (square pixels: the vertical field of view follows
// from the aspect ratio). The image centre is the line of sight, as the vision filters assume
// (vision_filter.hpp: field angles become pixel radii around the centre).
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/look_at.hpp"
#include "veritas/sim/math.hpp"
#include "veritas/sim/skeleton.hpp"

#include <Eigen/Core>

#include <array>
#include <optional>

namespace veritas::sim {

/// The size and field of view of the eye views (the run's `params.vision` width and height; the
/// field of view is not in that document yet: 60 degrees, as the 2D filter's `fov_deg` default).
struct EyeViewSize {
  int width_px = 320;
  int height_px = 240;
  double horizontal_fov_deg = 60.0;
};

/// Eye frames in a run (CONTRACT §2 frames, the job's `params.vision`): every `every_s` of simulated
/// time from t = 0, each eye asked for rendered at `size` and filtered through the user's vision.
struct EyeFrameSettings {
  double every_s = 1.0;  ///< > 0
  EyeViewSize size;
  bool left = true;
  bool right = true;
};

struct EyeCamera {
  Vec3 position_m = Vec3::Zero();
  Vec3 look_direction = Vec3::UnitX();  ///< world; need not be unit
  Vec3 up = Vec3::UnitZ();              ///< world; made orthogonal to look_direction
  double horizontal_fov_deg = 60.0;     ///< in (0, 180)
  int width_px = 320;                   ///< 1..4096
  int height_px = 240;                  ///< 1..4096
  double near_m = 0.01;                 ///< nearest depth drawn (the eye is at the head's surface)
  double far_m = 100.0;                 ///< farthest depth drawn
};

/// Throws std::invalid_argument naming the field ("horizontal_fov_deg", "width_px", ...) for a
/// camera that cannot be rendered: a size outside 1..4096, a field of view outside (0, 180), a
/// zero or non-finite direction, an up vector along the look direction, near/far not 0 < near < far.
void validate_eye_camera(const EyeCamera& camera);

/// The camera of an eye whose line of sight is `sight` (its orientation's z axis is the up vector).
EyeCamera eye_camera(const LineOfSight& sight, const EyeViewSize& size = {});

/// Both eyes' cameras (by Eye: left, right) with the body in `configuration` and the eyes at
/// `eye_angles` in the head (the LookAt module's state; zeros look straight ahead of the head).
/// Throws std::invalid_argument when the skeleton has no eye PoIs (EyeGeometry::of).
std::array<EyeCamera, 2> eye_cameras(const Skeleton& skeleton, const Configuration& configuration,
                                     const std::array<EyeAngles, 2>& eye_angles = {}, const EyeViewSize& size = {});

/// The camera's axes in the world: columns right, up (orthogonal to the look direction), forward.
Mat3 eye_camera_axes(const EyeCamera& camera);

/// Pinhole projection of a world point to continuous image coordinates: x from the left edge, y
/// from the top edge, pixel (i, j) covering [i, i + 1) x [j, j + 1); nullopt for a point not in
/// front of the eye (depth <= 0). Points outside the image still get coordinates.
std::optional<Eigen::Vector2d> project_to_pixel(const EyeCamera& camera, const Vec3& point_m);

}  // namespace veritas::sim
