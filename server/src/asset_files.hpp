#pragma once
// Mesh assets (CONTRACT §2 /assets): the bytes live in the store; the simulator and assimp read
// files, so each asset is also kept as data-dir/assets/<id>.<format>, rewritten from the store when
// missing. Imported with assimp on upload: a file it cannot read is refused with its reason.
#include "veritas/api/job_document.hpp"
#include "veritas/storage/store.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace veritas::server {

struct MeshInfo {
  long vertices = 0;
  long triangles = 0;
  double min[3] = {0, 0, 0};
  double max[3] = {0, 0, 0};
  nlohmann::json to_json() const;
};

/// Imports `data` (of `format`: obj, stl, gltf, glb, fbx, dae, ply) with assimp; throws
/// std::runtime_error with assimp's reason.
MeshInfo import_mesh(const std::string& data, const std::string& format);

class AssetFiles {
 public:
  AssetFiles(storage::Store& store, std::string directory);
  /// The file of the asset, if it is in scope (written from the store if missing).
  std::optional<std::string> path(const storage::Scope& scope, const std::string& asset_id);
  void write(const storage::AssetRecord& asset, const std::string& data);
  void remove(const std::string& asset_id, const std::string& format);
  /// A resolver for api::validate_job within `scope`.
  api::AssetResolver resolver(const storage::Scope& scope);

 private:
  storage::Store& store_;
  std::string directory_;
};

}  // namespace veritas::server
