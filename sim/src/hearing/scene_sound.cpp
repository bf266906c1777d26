#include "veritas/sim/scene_sound.hpp"

#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace veritas::sim {

double spherical_spreading_level_db_spl(double level_db_spl, double reference_distance_m, double distance_m) {
  // ISO 9613-2 Eq. 7 relative to d_ref: the 11 dB of its power-level form cancels out.
  return level_db_spl - 20.0 * std::log10(std::max(distance_m, kMinSoundDistance_m) / reference_distance_m);
}

SoundAtEars sound_at_ears(const SoundDescription& sound, const Vec3& source_m, const Vec3& left_ear_m, const Vec3& right_ear_m) {
  SoundAtEars out;
  out.left_distance_m = (left_ear_m - source_m).norm();
  out.right_distance_m = (right_ear_m - source_m).norm();
  out.left_db_spl = spherical_spreading_level_db_spl(sound.level_db_spl, sound.reference_distance_m, out.left_distance_m);
  out.right_db_spl = spherical_spreading_level_db_spl(sound.level_db_spl, sound.reference_distance_m, out.right_distance_m);
  return out;
}

ToneAudibility scene_sound_audibility(const HearingCapabilities& hearing, const SoundDescription& sound, const SoundAtEars& levels) {
  return {tone_audibility(hearing, sound.frequency_hz, levels.left_db_spl).left,
          tone_audibility(hearing, sound.frequency_hz, levels.right_db_spl).right};
}

std::array<Vec3, 2> ear_positions_m(const Skeleton& skeleton, const Configuration& configuration) {
  const int left = skeleton.find_poi("LeftEar"), right = skeleton.find_poi("RightEar");
  if (left < 0 || right < 0) throw std::invalid_argument("the skeleton has no LeftEar and RightEar PoIs (Table 3)");
  const auto position = [&](int index) {
    const Poi& poi = skeleton.pois[static_cast<std::size_t>(index)];
    return Vec3(bone_frame(skeleton, configuration, poi.bone) * poi.offset_m);
  };
  return {position(left), position(right)};
}

Vec3 sound_source_position_m(const SoundDescription& sound, const Scene& scene) {
  if (sound.source.empty()) {
    if (!sound.position_m) throw std::invalid_argument("sound \"" + sound.name + "\" has neither a source nor a position");
    return *sound.position_m;
  }
  return scene.poi_position(sound.source);
}

const SoundDescription* find_sound(const SceneDescription& scene, std::string_view name) {
  const auto it = std::find_if(scene.sounds.begin(), scene.sounds.end(), [&](const SoundDescription& s) { return s.name == name; });
  return it == scene.sounds.end() ? nullptr : &*it;
}

ToneAudibility scene_sound_audibility(const HearingCapabilities& hearing, const SoundDescription& sound, const Scene& scene,
                                      const Skeleton& skeleton, const Configuration& configuration) {
  const std::array<Vec3, 2> ears = ear_positions_m(skeleton, configuration);
  return scene_sound_audibility(hearing, sound, sound_at_ears(sound, sound_source_position_m(sound, scene), ears[0], ears[1]));
}

}  // namespace veritas::sim
