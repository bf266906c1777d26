#pragma once
// Eye frames of a run (issue 12 item 5; seed §3.4): every EyeFrameSettings::every_s of simulated
// time, each eye's view rendered (eye_view.hpp) from where the run has the body, the eyes and the
// objects, filtered through the user model's vision (vision_filter.hpp) and encoded as PNG: what
// the virtual user saw. Part of the renderer's library (veritas_render): the worker processes and
// `veritas-sim run --out` record frames, the server only stores and serves them.
#include "veritas/sim/eye_scene.hpp"
#include "veritas/sim/eye_view.hpp"
#include "veritas/sim/simulation.hpp"
#include "veritas/sim/user_model.hpp"

#include <string>
#include <vector>

namespace veritas::sim {

struct EyeFrame {
  double t_s = 0.0;  ///< simulated time of the view
  Eye eye = Eye::Left;
  int index = 0;     ///< the frame's number in the run, from 0, in time order (left before right)
  int width_px = 0;
  int height_px = 0;
  std::string png;   ///< the filtered view
};

std::string_view eye_name(Eye eye);  ///< "left", "right"

/// One run's recorder: the scene and body tessellated once (build_eye_scene), a renderer borrowed
/// (one GL context per process: the caller keeps it across runs).
class EyeFrameRecorder {
 public:
  /// Throws std::invalid_argument for settings with every_s <= 0 or no eye, SceneError for an
  /// unreadable mesh.
  EyeFrameRecorder(EyeRenderer& renderer, const SceneDescription& scene, const Skeleton& skeleton, const VisionCapabilities& vision,
                   const EyeFrameSettings& settings);

  /// The frames due at the simulation's time: none, or one per eye when it has reached the next
  /// multiple of every_s (a step longer than every_s gives one set, not several).
  std::vector<EyeFrame> due(const Simulation& simulation);
  int frames_recorded() const { return index_; }

 private:
  EyeRenderer* renderer_;
  EyeScene scene_;
  VisionCapabilities vision_;
  EyeFrameSettings settings_;
  double next_s_ = 0.0;
  int index_ = 0;
  std::vector<Pose3> poses_;
};

}  // namespace veritas::sim
