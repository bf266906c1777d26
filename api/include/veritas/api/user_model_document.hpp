#pragma once
// The user-model document (CONTRACT §5 "User model"; seed §2.1.1) <-> sim::UserModel, and the
// presets of presets/*.json compiled into the library. Angles in degrees (radians inside), every
// member optional (the fully capable default). Schema: api/schemas/user_model.schema.json; fields,
// defaults and the presets' numbers: docs/user_models.md.
#include "veritas/api/document_error.hpp"
#include "veritas/sim/user_model.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace veritas::api {

/// Reads a user-model document, reporting every error at once under `base_pointer` (types and
/// ranges first, then sim::user_model_errors: joint and bone names, DoF counts, min <= max, comfort
/// inside the range, ...). The "sources" member (documentation: [{"claim","source"}]) is accepted
/// in every user model and has no effect. Throws DocumentError.
sim::UserModel parse_user_model(const nlohmann::json& document, const std::string& base_pointer = "");
/// As above, adding the errors to `errors` (for the job document); returns what could be read.
sim::UserModel parse_user_model(const nlohmann::json& document, const std::string& base_pointer, ErrorCollector& errors);

/// A job's `user_models[i]` entry (CONTRACT §5): "preset:NAME" (an unknown name is reported with
/// the valid ones), {"preset": "NAME", "avatar"?} or a user-model object with an optional "avatar".
/// The "avatar" member (the user's own placement) is the job's to read: parse_job, with
/// parse_avatar_overrides; here it is only allowed.
sim::UserModel resolve_user_model(const nlohmann::json& entry, const std::string& base_pointer);
sim::UserModel resolve_user_model(const nlohmann::json& entry, const std::string& base_pointer, ErrorCollector& errors);

/// Every member written (joints and strength as the model states them);
/// parse_user_model(user_model_to_json(m)) == m.
nlohmann::json user_model_to_json(const sim::UserModel& model);

/// The presets compiled in, sorted: the seed's five (elderly, fully-capable, hemiparesis,
/// rheumatoid-arthritis, spinal-cord-injury) and the vision and hearing ones (docs/senses.md).
std::vector<std::string> preset_names();
/// The JSON text of a preset; throws std::out_of_range naming the valid presets.
const std::string& preset_json(const std::string& name);
/// The parsed preset (throws as preset_json, or DocumentError for a broken preset file).
sim::UserModel preset_user_model(const std::string& name);

}  // namespace veritas::api
