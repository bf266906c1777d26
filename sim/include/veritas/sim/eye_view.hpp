#pragma once
// The eye views (issue 12 item 2; seed §3.4): what one eye sees, rendered off-screen with real
// OpenGL through Mesa's OSMesa (software rasteriser: no display, no GPU). Perspective, depth-tested,
// lit as eye_scene.hpp says, and beside the colour buffer an object-id buffer drawn in a second,
// unlit pass with flat colours that encode the id (24 bits; dithering and blending off, so that
// the codes come back exactly).
//
// One GL context per EyeRenderer, made in the constructor and destroyed in the destructor; use it
// from one thread (the worker processes render, the server does not). The library that holds the
// renderer (veritas_render) is the only one that links OSMesa.
//
// Determinism: llvmpipe's rasteriser threads are set to none (LP_NUM_THREADS=0, unless the process
// already set it) before the first context is made: the calling thread rasterises every tile, the
// workers (one per core already) do not start a thread pool per process, and the pixels depend on
// nothing but the inputs.
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/eye_camera.hpp"
#include "veritas/sim/eye_scene.hpp"

#include <opencv2/core/mat.hpp>

#include <memory>
#include <span>

namespace veritas::sim {

struct EyeView {
  cv::Mat bgr;         ///< CV_8UC3, sRGB in OpenCV's BGR order (what filter_vision takes), row 0 at the top
  cv::Mat object_ids;  ///< CV_32SC1: the object index, kEyeViewAvatarId, or kEyeViewBackgroundId
  EyeCamera camera;
};

/// What renders eye views for a run (the Simulation's target visibility): the EyeRenderer, in
/// the processes that have one. The Simulation itself links no GL.
class EyeViewSource {
 public:
  virtual ~EyeViewSource() = default;
  virtual EyeView render(const EyeCamera& camera, const EyeScene& scene, std::span<const Pose3> object_poses,
                         const Configuration* avatar = nullptr) = 0;
};

class EyeRenderer : public EyeViewSource {
 public:
  /// Makes the GL context. Throws std::runtime_error when OSMesa cannot.
  EyeRenderer();
  ~EyeRenderer() override;
  EyeRenderer(const EyeRenderer&) = delete;
  EyeRenderer& operator=(const EyeRenderer&) = delete;

  /// The view of `camera` (validate_eye_camera) on `scene` with the objects at `object_poses`
  /// (world, by object index: as many as scene.objects) and, when the scene holds a skeleton and
  /// `avatar` is given, the avatar's body in that configuration. Throws std::invalid_argument for
  /// a bad camera, a pose count that does not match or a configuration not of the scene's skeleton.
  EyeView render(const EyeCamera& camera, const EyeScene& scene, std::span<const Pose3> object_poses,
                 const Configuration* avatar = nullptr) override;

 private:
  struct Context;
  std::unique_ptr<Context> context_;
};

}  // namespace veritas::sim
