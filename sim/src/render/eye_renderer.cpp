#include "veritas/sim/eye_view.hpp"

#include "veritas/sim/forward_kinematics.hpp"

#include "../vision/srgb_tables.hpp"

#include <GL/osmesa.h>
#include <GL/gl.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

// Under AddressSanitizer: Mesa's OSMesa keeps a framebuffer record per context that it never frees
// (about 160 bytes per context, plus 320 once per process; not per frame or per size: measured in
// the sanitizer build). LeakSanitizer is told to ignore allocations made inside libOSMesa only.
// It lives here because this object file is linked into every program that renders (a separate
// file of the static library would not be: nothing else references it).
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VERITAS_RENDER_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define VERITAS_RENDER_ASAN 1
#endif
#ifdef VERITAS_RENDER_ASAN
extern "C" const char* __lsan_default_suppressions() { return "leak:libOSMesa.so\n"; }
#endif

namespace veritas::sim {

namespace {

constexpr std::uint32_t kAvatarCode = 0xFFFFFFu;  // id codes: 0 background, index + 1 objects

std::uint32_t id_code(int object_index) { return static_cast<std::uint32_t>(object_index) + 1u; }

int id_of_code(std::uint32_t code) {
  if (code == 0u) return kEyeViewBackgroundId;
  if (code == kAvatarCode) return kEyeViewAvatarId;
  return static_cast<int>(code) - 1;
}

/// GL's perspective projection for the pinhole of eye_camera.hpp (square pixels).
Eigen::Matrix4d projection_matrix(const EyeCamera& camera) {
  const double fx = 1.0 / std::tan(0.5 * deg_to_rad(camera.horizontal_fov_deg));
  const double fy = fx * camera.width_px / camera.height_px;
  const double n = camera.near_m, f = camera.far_m;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = fx;
  p(1, 1) = fy;
  p(2, 2) = -(f + n) / (f - n);
  p(2, 3) = -2.0 * f * n / (f - n);
  p(3, 2) = -1.0;
  return p;
}

/// World to GL eye space (x right, y up, looking down -z).
Eigen::Matrix4d view_matrix(const EyeCamera& camera) {
  const Mat3 axes = eye_camera_axes(camera);  // right, up, forward
  Mat3 r;
  r.row(0) = axes.col(0).transpose();
  r.row(1) = axes.col(1).transpose();
  r.row(2) = -axes.col(2).transpose();
  Eigen::Matrix4d v = Eigen::Matrix4d::Identity();
  v.topLeftCorner<3, 3>() = r;
  v.topRightCorner<3, 1>() = -r * camera.position_m;
  return v;
}

/// Per-corner colours of a mesh lit by the scene's light (eye_scene.hpp): Lambert in linear light.
void lit_colors(const RenderMesh& mesh, const std::array<double, 3>& color, const Mat3& rotation, const EyeLight& light,
                std::vector<std::uint8_t>& out) {
  const detail::SrgbTables& t = detail::srgb_tables();
  const Vec3 l = rotation.transpose() * light.direction_to_light;  // into the mesh's frame
  const float lx = static_cast<float>(l.x()), ly = static_cast<float>(l.y()), lz = static_cast<float>(l.z());
  float linear[3];
  for (std::size_t k = 0; k < 3; ++k) linear[k] = t.decode[static_cast<std::size_t>(std::lround(color[k] * 255.0))];
  const float ambient = static_cast<float>(light.ambient), diffuse = static_cast<float>(light.diffuse);
  const std::size_t corners = mesh.corner_count();
  out.resize(3 * corners);
  const float* n = mesh.normals.data();
  for (std::size_t i = 0; i < corners; ++i, n += 3) {
    const float lambert = n[0] * lx + n[1] * ly + n[2] * lz;
    const float k = ambient + diffuse * (lambert > 0.0f ? lambert : 0.0f);
    for (std::size_t c = 0; c < 3; ++c) out[3 * i + c] = t.encode_clamped(linear[c] * k);
  }
}

void load_model_view(const Eigen::Matrix4d& view, const Pose3& model) {
  const Eigen::Matrix4d m = view * model.matrix();
  glLoadMatrixd(m.data());  // Eigen is column-major, as GL wants
}

void draw(const RenderMesh& mesh) {
  glVertexPointer(3, GL_FLOAT, 0, mesh.positions_m.data());
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(mesh.corner_count()));
}

}  // namespace

struct EyeRenderer::Context {
  OSMesaContext gl = nullptr;
  std::vector<std::uint8_t> pixels;  // RGBA, row 0 at the bottom (OSMesa's default)
  std::vector<std::uint8_t> colors;  // scratch: per-corner colours
};

EyeRenderer::EyeRenderer() : context_(std::make_unique<Context>()) {
  // Before the first context: llvmpipe reads it when its screen is made (once per process).
  setenv("LP_NUM_THREADS", "0", 0);
  context_->gl = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!context_->gl) throw std::runtime_error("OSMesa could not create a GL context for the eye views");
}

EyeRenderer::~EyeRenderer() {
  if (OSMesaGetCurrentContext() == context_->gl) OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
  OSMesaDestroyContext(context_->gl);
}

EyeView EyeRenderer::render(const EyeCamera& camera, const EyeScene& scene, std::span<const Pose3> object_poses, const Configuration* avatar) {
  validate_eye_camera(camera);
  if (object_poses.size() != scene.objects.size())
    throw std::invalid_argument("eye view: " + std::to_string(object_poses.size()) + " object poses for " + std::to_string(scene.objects.size()) +
                                " objects");
  if (avatar && scene.skeleton && avatar->dof_angles_rad.size() != static_cast<std::size_t>(scene.skeleton->dof_count))
    throw std::invalid_argument("eye view: the avatar configuration has " + std::to_string(avatar->dof_angles_rad.size()) + " DoF angles for a skeleton of " +
                                std::to_string(scene.skeleton->dof_count));
  if (scene.objects.size() >= kAvatarCode - 1) throw std::invalid_argument("eye view: too many objects for the id buffer");
  const int w = camera.width_px, h = camera.height_px;
  Context& c = *context_;
  c.pixels.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4, 0);
  if (!OSMesaMakeCurrent(c.gl, c.pixels.data(), GL_UNSIGNED_BYTE, w, h)) throw std::runtime_error("OSMesa could not bind the eye view's buffer");

  std::vector<Pose3> body;
  if (avatar && scene.skeleton) body = forward_kinematics(*scene.skeleton, *avatar).bone_frames;
  const Eigen::Matrix4d view = view_matrix(camera);
  const Eigen::Matrix4d projection = projection_matrix(camera);

  glViewport(0, 0, w, h);
  glDisable(GL_LIGHTING);  // lit per vertex in linear light (lit_colors)
  glDisable(GL_DITHER);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);  // open meshes (a wall as one plane) show from both sides
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glShadeModel(GL_SMOOTH);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(projection.data());
  glMatrixMode(GL_MODELVIEW);
  glEnableClientState(GL_VERTEX_ARRAY);

  EyeView out;
  out.camera = camera;
  out.bgr.create(h, w, CV_8UC3);
  out.object_ids.create(h, w, CV_32SC1);

  // Pass 1: colour.
  const auto& bg = scene.background_color;
  glClearColor(static_cast<float>(bg[0]), static_cast<float>(bg[1]), static_cast<float>(bg[2]), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnableClientState(GL_COLOR_ARRAY);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    lit_colors(scene.objects[i].mesh, scene.objects[i].color, object_poses[i].linear(), scene.light, c.colors);
    load_model_view(view, object_poses[i]);
    glColorPointer(3, GL_UNSIGNED_BYTE, 0, c.colors.data());
    draw(scene.objects[i].mesh);
  }
  for (const EyeScene::BodyPart& part : scene.body) {
    if (body.empty()) break;
    const Pose3& frame = body[static_cast<std::size_t>(part.bone)];
    lit_colors(part.mesh, scene.avatar_color, frame.linear(), scene.light, c.colors);
    load_model_view(view, frame);
    glColorPointer(3, GL_UNSIGNED_BYTE, 0, c.colors.data());
    draw(part.mesh);
  }
  glDisableClientState(GL_COLOR_ARRAY);
  glFinish();  // OSMesa writes the user buffer when the frame is finished
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* src = c.pixels.data() + static_cast<std::size_t>(h - 1 - y) * static_cast<std::size_t>(w) * 4;
    std::uint8_t* dst = out.bgr.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x, src += 4, dst += 3) {
      dst[0] = src[2];
      dst[1] = src[1];
      dst[2] = src[0];
    }
  }

  // Pass 2: ids, unlit flat colours.
  glShadeModel(GL_FLAT);
  glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  const auto set_code = [](std::uint32_t code) {
    glColor3ub(static_cast<GLubyte>(code & 0xFFu), static_cast<GLubyte>((code >> 8) & 0xFFu), static_cast<GLubyte>((code >> 16) & 0xFFu));
  };
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    set_code(id_code(static_cast<int>(i)));
    load_model_view(view, object_poses[i]);
    draw(scene.objects[i].mesh);
  }
  if (!body.empty()) {
    set_code(kAvatarCode);
    for (const EyeScene::BodyPart& part : scene.body) {
      load_model_view(view, body[static_cast<std::size_t>(part.bone)]);
      draw(part.mesh);
    }
  }
  glFinish();
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* src = c.pixels.data() + static_cast<std::size_t>(h - 1 - y) * static_cast<std::size_t>(w) * 4;
    std::int32_t* dst = out.object_ids.ptr<std::int32_t>(y);
    for (int x = 0; x < w; ++x, src += 4)
      dst[x] = id_of_code(static_cast<std::uint32_t>(src[0]) | (static_cast<std::uint32_t>(src[1]) << 8) | (static_cast<std::uint32_t>(src[2]) << 16));
  }
  glDisableClientState(GL_VERTEX_ARRAY);
  return out;
}

}  // namespace veritas::sim
