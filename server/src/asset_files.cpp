#include "asset_files.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace veritas::server {

namespace fs = std::filesystem;

nlohmann::json MeshInfo::to_json() const {
  return {{"vertices", vertices},
          {"triangles", triangles},
          {"bounds", {{"min", {min[0], min[1], min[2]}}, {"max", {max[0], max[1], max[2]}}}}};
}

MeshInfo import_mesh(const std::string& data, const std::string& format) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFileFromMemory(data.data(), data.size(),
                                                     aiProcess_Triangulate | aiProcess_JoinIdenticalVertices,
                                                     format.c_str());
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE))
    throw std::runtime_error(std::string("assimp cannot read this ") + format + " file: " + importer.GetErrorString());
  MeshInfo info;
  for (int k = 0; k < 3; ++k) {
    info.min[k] = std::numeric_limits<double>::infinity();
    info.max[k] = -std::numeric_limits<double>::infinity();
  }
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    info.vertices += mesh->mNumVertices;
    for (unsigned f = 0; f < mesh->mNumFaces; ++f)
      if (mesh->mFaces[f].mNumIndices == 3) ++info.triangles;
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      const double xyz[3] = {p.x, p.y, p.z};
      for (int k = 0; k < 3; ++k) {
        info.min[k] = std::min(info.min[k], xyz[k]);
        info.max[k] = std::max(info.max[k], xyz[k]);
      }
    }
  }
  if (info.vertices == 0) throw std::runtime_error("assimp read the " + format + " file but it holds no mesh vertices");
  return info;
}

AssetFiles::AssetFiles(storage::Store& store, std::string directory) : store_(store), directory_(std::move(directory)) {
  fs::create_directories(directory_);
}

void AssetFiles::write(const storage::AssetRecord& asset, const std::string& data) {
  const fs::path final_path = fs::path(directory_) / (asset.id + "." + asset.format);
  const fs::path tmp = final_path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, final_path);
}

void AssetFiles::remove(const std::string& asset_id, const std::string& format) {
  std::error_code ec;
  fs::remove(fs::path(directory_) / (asset_id + "." + format), ec);
}

std::optional<std::string> AssetFiles::path(const storage::Scope& scope, const std::string& asset_id) {
  const auto asset = store_.get_asset(scope, asset_id);
  if (!asset) return std::nullopt;
  const fs::path p = fs::path(directory_) / (asset->id + "." + asset->format);
  if (!fs::exists(p)) {
    const auto data = store_.asset_data(scope, asset_id);
    if (!data) return std::nullopt;
    write(*asset, *data);
  }
  return p.string();
}

api::AssetResolver AssetFiles::resolver(const storage::Scope& scope) {
  return [this, scope](const std::string& id) { return path(scope, id); };
}

}  // namespace veritas::server
