#pragma once
// The Hearing Model (seed §3.5): each ear's audiogram (dB HL per frequency, CONTRACT §5
// `hearing.audiogram_db_hl`) becomes a filter applied to any sound. Without loudness recruitment
// (the default; HearingFilterOptions turns it on, docs/senses.md), a tone at an audiogram frequency
// is attenuated by its hearing level; between the audiogram's frequencies by the level interpolated linearly in log2
// of the frequency, flat beyond its lowest and highest frequency. An ear with no frequency listed
// hears normally (0 dB HL).
//
// The filter is zero-phase, applied in the frequency domain with OpenCV's DFT over the whole
// sound (zero-padded so that the filter's short impulse response does not wrap around).
#include "veritas/sim/audio.hpp"
#include "veritas/sim/user_model.hpp"

#include <map>

namespace veritas::sim {

/// The hearing level (dB HL) of one ear's audiogram at `frequency_hz` (> 0), as above.
double hearing_level_db(const std::map<int, double>& audiogram_db_hl, double frequency_hz);

/// Loudness recruitment (Moore B.C.J. 2007, Cochlear Hearing Loss, 2nd ed., ch. 4: above a
/// cochlear loss's raised threshold loudness grows faster than normal and catches up with it near
/// the uncomfortable level). Modelled as a level-dependent attenuation, linear in the level
/// between threshold and the uncomfortable level (the linear shape is an estimate):
///   A = HL * clamp(1 - (L - T) / (UCL - T), 0, 1),  T = T0 + HL,  UCL = T0 + UCL_HL,
/// with T0 the normal free-field threshold (ISO 389-7) at the frequency, L the sound's level in
/// dB SPL: a tone at the impaired threshold loses HL (it sits at the normal threshold), one at
/// the uncomfortable level loses nothing. HL <= 0 or HL >= UCL_HL: A = HL (no range to recruit in).
struct HearingFilterOptions {
  bool loudness_recruitment = false;
  /// The calibration the level needs: the level (dB SPL) of a full-scale sine (amplitude 1.0).
  /// Estimate: 100 dB SPL, a loud playback; give the real one for a calibrated sound.
  double full_scale_db_spl = 100.0;
  /// Where a recruiting ear hears as a normal one: the uncomfortable loudness level, about
  /// 100 dB HL for normal and cochlear-impaired ears alike (Moore 2007, ch. 4; estimate).
  double uncomfortable_level_db_hl = 100.0;
};

/// The attenuation (dB) of a tone of `level_db_spl` at `frequency_hz` for an ear with
/// `hearing_level_db` there, with recruitment as above.
double recruited_attenuation_db(double hearing_level_db, double frequency_hz, double level_db_spl, double uncomfortable_level_db_hl = 100.0);

/// The sound as each ear hears it: a mono input gives two channels (left ear, right ear), a stereo
/// one has its channel 0 heard by the left ear and 1 by the right. Throws std::invalid_argument
/// for no channel, more than two, or channels of different lengths.
Audio filter_hearing(const Audio& input, const HearingCapabilities& hearing);
/// As above; with options.loudness_recruitment each bin's attenuation follows the level of the
/// sound, over the whole sound, in the third octave centred on the bin (a static expansion: a
/// sound whose level changes over time gets the attenuation of its mean level).
Audio filter_hearing(const Audio& input, const HearingCapabilities& hearing, const HearingFilterOptions& options);

}  // namespace veritas::sim
