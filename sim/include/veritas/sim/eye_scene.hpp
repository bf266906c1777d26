#pragma once
// What the eye views draw (issue 12 item 2), tessellated once per run: every scene object's shape
// (tessellate_object_shape: the primitives and the assimp meshes the grasp module uses) with its
// document `color`, and the avatar's body as its bones' primitives (with a skeleton adapted to an
// avatar mesh, adapt_skeleton_to_mesh, the primitives fitted to that mesh). The renderer
// (eye_renderer.hpp) then needs only the poses of the moment.
//
// Light (one fixed directional light plus ambient, Lambertian, computed in linear light per
// vertex: the object's sRGB colour decoded, multiplied by ambient + diffuse max(0, n . l) and
// encoded again): a face turned full to the light shows its document colour, one turned away
// `ambient` of it in linear light. Between the vertices GL interpolates the encoded colours
// (Gouraud; exact at the vertices, an approximation across large faces). The default light comes from above, in front-left of a scene
// whose forward is +x (an estimate of an interior's ceiling light; nothing in the seed fixes it).
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/math.hpp"
#include "veritas/sim/scene_description.hpp"
#include "veritas/sim/scene_mesh.hpp"
#include "veritas/sim/skeleton.hpp"

#include <array>
#include <optional>
#include <vector>

namespace veritas::sim {

/// A triangle soup ready to draw: three corners per triangle, position and unit normal per corner,
/// in the shape's own frame. Normals are smoothed across edges sharper than the crease angle only
/// (a box keeps its flat faces, a sphere looks round).
struct RenderMesh {
  std::vector<float> positions_m;  ///< x, y, z per corner
  std::vector<float> normals;      ///< x, y, z per corner
  std::size_t corner_count() const { return positions_m.size() / 3; }
};

/// Faces meeting at more than this angle keep separate normals along their edge.
inline constexpr double kDefaultCreaseAngleDeg = 40.0;

RenderMesh render_mesh_of(const TriangleMesh& mesh, double crease_angle_deg = kDefaultCreaseAngleDeg);

struct EyeLight {
  Vec3 direction_to_light = Vec3(0.3, 0.4, 1.0).normalized();  ///< world, towards the light (estimate)
  double ambient = 0.3;   ///< share of the colour a face turned away from the light keeps (estimate)
  double diffuse = 0.7;   ///< added share on a face turned full to the light; ambient + diffuse <= 1
};

/// Object ids in the id buffer: a scene object's index, these for the rest.
inline constexpr int kEyeViewBackgroundId = -1;
inline constexpr int kEyeViewAvatarId = -2;

struct EyeSceneOptions {
  int tessellation_segments = 24;
  /// The avatar's colour (sRGB in [0, 1]): a light skin tone, for viewers only (estimate).
  std::array<double, 3> avatar_color{0.80, 0.64, 0.52};
  /// The head's bones are left out: the eyes sit inside the head's primitive, which would fill
  /// the view (the nose and brows a real eye sees are not modelled).
  bool draw_head = false;
  /// Where nothing is drawn (sRGB): a neutral grey, so that a view into nothing is not mistaken
  /// for field lost to glaucoma (black).
  std::array<double, 3> background_color{0.5, 0.5, 0.5};
  EyeLight light;
};

struct EyeScene {
  struct Object {
    RenderMesh mesh;                  ///< object frame
    std::array<double, 3> color{};    ///< sRGB, from the document (alpha ignored: drawn opaque)
  };
  struct BodyPart {
    int bone = -1;
    RenderMesh mesh;                  ///< the bone's primitive, in the bone frame (shape_pose applied)
  };
  std::vector<Object> objects;        ///< by object index (SceneDescription::objects order)
  std::optional<Skeleton> skeleton;   ///< the avatar's, when it is drawn
  std::vector<BodyPart> body;
  std::array<double, 3> avatar_color{};
  std::array<double, 3> background_color{};
  EyeLight light;
};

/// The scene's objects tessellated (SceneError naming the object's field for an unreadable mesh)
/// and, with a skeleton, the avatar's body. Throws std::invalid_argument for a light whose
/// ambient or diffuse is outside [0, 1] or whose direction is zero.
EyeScene build_eye_scene(const SceneDescription& scene, const Skeleton* avatar = nullptr, const EyeSceneOptions& options = {});

class Scene;
/// Every object's pose in a run's scene now, by object index (what EyeRenderer::render takes).
std::vector<Pose3> eye_scene_object_poses(const Scene& scene);

}  // namespace veritas::sim
