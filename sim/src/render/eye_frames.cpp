#include "veritas/sim/eye_frames.hpp"

#include "veritas/sim/eye_camera.hpp"
#include "veritas/sim/image_codec.hpp"
#include "veritas/sim/vision_filter.hpp"

#include <stdexcept>

namespace veritas::sim {

std::string_view eye_name(Eye eye) { return eye == Eye::Left ? "left" : "right"; }

EyeFrameRecorder::EyeFrameRecorder(EyeRenderer& renderer, const SceneDescription& scene, const Skeleton& skeleton,
                                   const VisionCapabilities& vision, const EyeFrameSettings& settings)
    : renderer_(&renderer), scene_(build_eye_scene(scene, &skeleton)), vision_(vision), settings_(settings) {
  if (!(settings.every_s > 0.0)) throw std::invalid_argument("every_s: must be > 0 s");
  if (!settings.left && !settings.right) throw std::invalid_argument("eyes: none asked for");
}

std::vector<EyeFrame> EyeFrameRecorder::due(const Simulation& simulation) {
  std::vector<EyeFrame> out;
  const double t = simulation.time_s();
  // Half a step of slack: the step clock is a product of the step count, not a sum.
  if (t + 1e-9 < next_s_) return out;
  while (next_s_ <= t + 1e-9) next_s_ += settings_.every_s;

  const std::vector<std::pair<std::string, Pose3>> named = simulation.object_poses();  // scene order
  poses_.clear();
  for (const auto& [name, pose] : named) poses_.push_back(pose);
  const std::array<LineOfSight, 2> sights = simulation.lines_of_sight();
  for (Eye eye : {Eye::Left, Eye::Right}) {
    if ((eye == Eye::Left && !settings_.left) || (eye == Eye::Right && !settings_.right)) continue;
    const EyeCamera camera = eye_camera(sights[static_cast<std::size_t>(eye)], settings_.size);
    const EyeView view = renderer_->render(camera, scene_, poses_, &simulation.configuration());
    // The filters' field angles are about the image centre: the camera's line of sight.
    const cv::Mat seen = filter_vision(view.bgr, vision_, VisionView{camera.horizontal_fov_deg});
    out.push_back({t, eye, index_++, view.bgr.cols, view.bgr.rows, encode_png(seen)});
  }
  return out;
}

}  // namespace veritas::sim
