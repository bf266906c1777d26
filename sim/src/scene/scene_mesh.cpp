#include "veritas/sim/scene_mesh.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <utility>

namespace veritas::sim {

TriangleMesh load_triangle_mesh(const std::string& path, const Vec3& scale, const std::string& field) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0)
    throw SceneError(field, "assimp cannot read \"" + path + "\": " + importer.GetErrorString());
  TriangleMesh out;
  const bool mirrored = scale.x() * scale.y() * scale.z() < 0.0;  // keep the faces' winding outward
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if ((mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0) continue;
    const auto base = static_cast<std::uint32_t>(out.vertex_count());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      out.vertices_m.push_back(p.x * scale.x());
      out.vertices_m.push_back(p.y * scale.y());
      out.vertices_m.push_back(p.z * scale.z());
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines of a mixed mesh
      std::uint32_t a = base + face.mIndices[0], b = base + face.mIndices[1], c = base + face.mIndices[2];
      if (mirrored) std::swap(b, c);
      out.indices.insert(out.indices.end(), {a, b, c});
    }
  }
  if (out.indices.empty()) throw SceneError(field, "\"" + path + "\" holds no triangle (assimp read it, but found no faces)");
  return out;
}

}  // namespace veritas::sim
