#pragma once
// The Hearing Model (seed §3.5): each ear's audiogram (dB HL per frequency, CONTRACT §5
// `hearing.audiogram_db_hl`) becomes a filter applied to any sound. Without loudness recruitment
// (not modelled: see docs/senses.md), a tone at an audiogram frequency is attenuated by its
// hearing level; between the audiogram's frequencies by the level interpolated linearly in log2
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

/// The sound as each ear hears it: a mono input gives two channels (left ear, right ear), a stereo
/// one has its channel 0 heard by the left ear and 1 by the right. Throws std::invalid_argument
/// for no channel, more than two, or channels of different lengths.
Audio filter_hearing(const Audio& input, const HearingCapabilities& hearing);

}  // namespace veritas::sim
