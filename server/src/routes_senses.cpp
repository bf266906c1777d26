// The sense filters (CONTRACT §2; seed §3.4.2, §3.5): an image or a sound through a user's vision
// or hearing profile. Parsing and HTTP only; the filters are the simulator's (vision_filter.hpp,
// hearing_filter.hpp).
#include "routes.hpp"

#include "veritas/api/user_model_document.hpp"
#include "veritas/sim/hearing_filter.hpp"
#include "veritas/sim/image_codec.hpp"
#include "veritas/sim/vision_filter.hpp"
#include "veritas/sim/wav_file.hpp"

#include <array>
#include <cmath>
#include <string_view>

namespace veritas::server {

using nlohmann::json;

namespace {

HttpError unprocessable(const std::string& title, const std::string& pointer, const std::string& message) {
  return HttpError{http::status::unprocessable_entity, title, message, {{pointer, message}}, std::nullopt};
}

/// The media type without parameters, lower case ("image/png; x=y" -> "image/png").
std::string media_type(const Request& request) {
  std::string type(request[http::field::content_type]);
  type = type.substr(0, type.find(';'));
  while (!type.empty() && type.back() == ' ') type.pop_back();
  for (char& c : type) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return type;
}

template <std::size_t N>
void require_media_type(const Request& request, const std::array<std::string_view, N>& accepted, const std::string& what) {
  const std::string type = media_type(request);
  for (const std::string_view a : accepted)
    if (type == a) return;
  std::string list;
  for (const std::string_view a : accepted) list += (list.empty() ? "" : ", ") + std::string(a);
  throw HttpError{http::status::unsupported_media_type, "Unsupported media type",
                  "the body must be " + what + " (Content-Type: " + list + "), got \"" + type + "\"", {{"/headers/Content-Type", "must be one of: " + list}},
                  std::nullopt};
}

/// The user model a filter reads: `?profile=PRESET` ("preset:NAME" too) or the user model's
/// `member` object ("vision" or "hearing") as JSON in `header`. Errors point into the query or
/// into the header ("/headers/X-Vision-Profile/impairments/0/severity").
sim::UserModel sense_profile(const RequestContext& ctx, const std::string& member, const std::string& header) {
  const auto preset = ctx.query_value("profile");
  const auto field = ctx.request.find(header);
  const bool has_header = field != ctx.request.end();
  if (preset && has_header)
    throw unprocessable("Two profiles", "/query/profile", "give either ?profile= or the " + header + " header, not both");
  if (!preset && !has_header)
    throw unprocessable("No profile", "/query/profile",
                        "give the profile as ?profile=PRESET or as the user model's " + member + " object (JSON) in the " + header + " header");
  if (preset) {
    std::string name = *preset;
    if (name.rfind("preset:", 0) == 0) name = name.substr(7);
    const auto names = api::preset_names();
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw unprocessable("Unknown preset", "/query/profile", "unknown preset \"" + name + "\" (valid: " + list + ")");
    }
    return api::preset_user_model(name);
  }
  const std::string pointer = "/headers/" + header;
  const json value = json::parse(field->value(), nullptr, false);
  if (value.is_discarded())
    throw HttpError{http::status::bad_request, "Malformed JSON", "the " + header + " header must be JSON: the user model's " + member + " object",
                    {{pointer, "is not valid JSON"}}, std::nullopt};
  try {
    return api::parse_user_model(json{{member, value}});
  } catch (const api::DocumentError& e) {
    // "/vision/impairments/0/severity" -> "/headers/X-Vision-Profile/impairments/0/severity".
    std::vector<api::FieldError> errors;
    for (const api::FieldError& f : e.errors()) {
      const std::string prefix = "/" + member;
      errors.push_back({f.pointer.rfind(prefix, 0) == 0 ? pointer + f.pointer.substr(prefix.size()) : pointer + f.pointer, f.message});
    }
    throw api::DocumentError(std::move(errors));
  }
}

double fov_deg(const RequestContext& ctx) {
  const auto text = ctx.query_value("fov_deg");
  if (!text) return 60.0;
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(*text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text->size() || !std::isfinite(v) || v <= 0.0 || v >= 180.0)
    throw unprocessable("Bad query", "/query/fov_deg", "must be the image's horizontal field of view in degrees, a number > 0 and < 180, got \"" + *text + "\"");
  return v;
}

constexpr std::array<std::string_view, 2> kImageTypes = {"image/png", "image/jpeg"};
constexpr std::array<std::string_view, 4> kWavTypes = {"audio/wav", "audio/x-wav", "audio/wave", "audio/vnd.wave"};

}  // namespace

void register_sense_routes(App& app) {
  auto& r = app.router;
  r.add(http::verb::post, "/api/v1/vision/filter", Access::Key, [](RequestContext& ctx) {
    require_media_type(ctx.request, kImageTypes, "a PNG or JPEG image");
    const sim::UserModel user = sense_profile(ctx, "vision", "X-Vision-Profile");
    const sim::VisionView view{fov_deg(ctx)};
    cv::Mat image;
    try {
      image = sim::decode_image(ctx.request.body());
    } catch (const sim::ImageError& e) {
      if (e.kind() == sim::ImageError::Kind::TooLarge) throw HttpError{http::status::payload_too_large, "Image too large", e.what(), {}, std::nullopt};
      throw unprocessable("Unreadable image", "", e.what());
    }
    return text_response(http::status::ok, sim::encode_png(sim::filter_vision(image, user.vision, view)), "image/png");
  }, Work::Cpu);
  r.add(http::verb::post, "/api/v1/hearing/filter", Access::Key, [](RequestContext& ctx) {
    require_media_type(ctx.request, kWavTypes, "a WAV file");
    const sim::UserModel user = sense_profile(ctx, "hearing", "X-Hearing-Profile");
    sim::WavFile wav;
    try {
      wav = sim::read_wav(ctx.request.body());
    } catch (const sim::WavError& e) {
      throw unprocessable("Unreadable WAV file", "", e.what());
    }
    return text_response(http::status::ok, sim::write_wav(sim::filter_hearing(wav.audio, user.hearing), wav.format), "audio/wav");
  }, Work::Cpu);
}

}  // namespace veritas::server
