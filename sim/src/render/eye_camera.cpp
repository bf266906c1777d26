#include "veritas/sim/eye_camera.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace veritas::sim {

namespace {

void require(bool ok, const char* field, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string("eye camera ") + field + ": " + what);
}

double focal_px(const EyeCamera& camera) { return 0.5 * camera.width_px / std::tan(0.5 * deg_to_rad(camera.horizontal_fov_deg)); }

}  // namespace

void validate_eye_camera(const EyeCamera& camera) {
  require(camera.width_px >= 1 && camera.width_px <= 4096, "width_px", "must be in 1..4096, got " + std::to_string(camera.width_px));
  require(camera.height_px >= 1 && camera.height_px <= 4096, "height_px", "must be in 1..4096, got " + std::to_string(camera.height_px));
  require(camera.horizontal_fov_deg > 0.0 && camera.horizontal_fov_deg < 180.0, "horizontal_fov_deg",
          "must be in (0, 180) deg, got " + std::to_string(camera.horizontal_fov_deg));
  require(camera.position_m.allFinite(), "position_m", "must be finite");
  require(camera.look_direction.allFinite() && camera.look_direction.norm() > 1e-12, "look_direction", "must be finite and non-zero");
  require(camera.up.allFinite() && camera.up.normalized().cross(camera.look_direction.normalized()).norm() > 1e-6, "up",
          "must be finite and not along look_direction");
  require(std::isfinite(camera.near_m) && std::isfinite(camera.far_m) && camera.near_m > 0.0 && camera.far_m > camera.near_m, "near_m",
          "need 0 < near_m < far_m");
}

EyeCamera eye_camera(const LineOfSight& sight, const EyeViewSize& size) {
  EyeCamera camera;
  camera.position_m = sight.origin_m;
  camera.look_direction = sight.direction;
  camera.up = sight.orientation * Vec3::UnitZ();
  camera.horizontal_fov_deg = size.horizontal_fov_deg;
  camera.width_px = size.width_px;
  camera.height_px = size.height_px;
  return camera;
}

std::array<EyeCamera, 2> eye_cameras(const Skeleton& skeleton, const Configuration& configuration, const std::array<EyeAngles, 2>& eye_angles,
                                     const EyeViewSize& size) {
  const EyeGeometry eyes = EyeGeometry::of(skeleton);
  return {eye_camera(line_of_sight(skeleton, eyes, configuration, Eye::Left, eye_angles[0]), size),
          eye_camera(line_of_sight(skeleton, eyes, configuration, Eye::Right, eye_angles[1]), size)};
}

Mat3 eye_camera_axes(const EyeCamera& camera) {
  const Vec3 forward = camera.look_direction.normalized();
  const Vec3 right = forward.cross(camera.up).normalized();
  Mat3 axes;
  axes.col(0) = right;
  axes.col(1) = right.cross(forward);
  axes.col(2) = forward;
  return axes;
}

std::optional<Eigen::Vector2d> project_to_pixel(const EyeCamera& camera, const Vec3& point_m) {
  const Vec3 local = eye_camera_axes(camera).transpose() * (point_m - camera.position_m);
  if (local.z() <= 0.0) return std::nullopt;
  const double f = focal_px(camera);
  return Eigen::Vector2d(0.5 * camera.width_px + f * local.x() / local.z(), 0.5 * camera.height_px - f * local.y() / local.z());
}

}  // namespace veritas::sim
