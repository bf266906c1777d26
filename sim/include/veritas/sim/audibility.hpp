#pragma once
// Is a tone audible to a user, ear by ear (seed §3.5)? A tone of `level_db_spl` at the listener
// (free field, frontal incidence) is heard by an ear when it lies above that ear's threshold:
// the normal threshold in dB SPL (ISO 389-7:2005 free-field reference thresholds) plus the ear's
// hearing level in dB HL (hearing_level_db, interpolated as the filter does).
#include "veritas/sim/user_model.hpp"

namespace veritas::sim {

struct EarAudibility {
  bool audible = false;
  double sensation_level_db = 0.0;  ///< level above the ear's threshold (negative: below)
};

struct ToneAudibility {
  EarAudibility left;
  EarAudibility right;
  bool either() const { return left.audible || right.audible; }
};

/// ISO 389-7:2005 free-field binaural reference threshold (dB SPL) at `frequency_hz`, linear in
/// log2 of the frequency between its tabulated frequencies (125-8000 Hz), flat beyond.
double free_field_threshold_db_spl(double frequency_hz);

/// The tone `frequency_hz` at `level_db_spl` for each ear of `hearing`.
ToneAudibility tone_audibility(const HearingCapabilities& hearing, double frequency_hz, double level_db_spl);

}  // namespace veritas::sim
