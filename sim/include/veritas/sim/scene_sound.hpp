#pragma once
// What a scene sound (SceneDescription::sounds) brings to each of the user's ears, and whether
// each ear hears it (seed §3.5; issue 12 item 7).
//
// Propagation: free-field spherical spreading from a point source, L(d) = L(d_ref) - 20 log10(d / d_ref)
// (the geometric divergence of ISO 9613-2:1996 §7.1, Eq. 7, taken relative to the reference
// distance): 6 dB less per doubling of distance. The distance is floored at kMinSoundDistance_m,
// where a point source is no longer a fair model (the level would grow without bound). Left out
// (estimate: small indoors at a few metres): air absorption (ISO 9613-1: about 5 dB/km at 1 kHz),
// reflections and reverberation (a room adds level far from the source), obstacles, and the head's
// own shadow and pinna gain (up to 10-20 dB at the far ear above 2 kHz, Shaw 1974): each ear gets
// the free-field level at its position, and the audibility threshold is ISO 389-7's free-field one.
#include "veritas/sim/audibility.hpp"
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/scene_description.hpp"
#include "veritas/sim/skeleton.hpp"
#include "veritas/sim/user_model.hpp"

#include <array>
#include <string_view>

namespace veritas::sim {

class Scene;

/// Below this distance from the source (m) the level is that at this distance.
inline constexpr double kMinSoundDistance_m = 0.1;

struct SoundAtEars {
  double left_db_spl = 0.0;
  double right_db_spl = 0.0;
  double left_distance_m = 0.0;   ///< source to ear, before the floor
  double right_distance_m = 0.0;
};

/// The free-field level (dB SPL) at `distance_m` from a source of `level_db_spl` at `reference_distance_m`.
double spherical_spreading_level_db_spl(double level_db_spl, double reference_distance_m, double distance_m);

/// The level of `sound`, sounding at `source_m`, at each ear (world positions, m).
SoundAtEars sound_at_ears(const SoundDescription& sound, const Vec3& source_m, const Vec3& left_ear_m, const Vec3& right_ear_m);

/// Each ear hears the sound's frequency at the level that reaches it (tone_audibility, ear by ear).
ToneAudibility scene_sound_audibility(const HearingCapabilities& hearing, const SoundDescription& sound, const SoundAtEars& levels);

/// The world positions of the left and right ear: the skeleton's LeftEar and RightEar PoIs on the
/// Head bone (Table 3; 150 mm apart for a 1.75 m body, scaled with stature), moved by the head.
/// Throws std::invalid_argument when the skeleton has no such PoIs.
std::array<Vec3, 2> ear_positions_m(const Skeleton& skeleton, const Configuration& configuration);

/// Where the sound is now: its PoI's world position (it follows its object) or its fixed position.
/// Throws std::out_of_range for a source the scene does not have (validate_scene() rules it out).
Vec3 sound_source_position_m(const SoundDescription& sound, const Scene& scene);

/// The scene's sound named `name`, or nullptr.
const SoundDescription* find_sound(const SceneDescription& scene, std::string_view name);

/// All of the above: whether each ear of a user whose body is `configuration` hears the sound now.
ToneAudibility scene_sound_audibility(const HearingCapabilities& hearing, const SoundDescription& sound, const Scene& scene,
                                      const Skeleton& skeleton, const Configuration& configuration);

}  // namespace veritas::sim
