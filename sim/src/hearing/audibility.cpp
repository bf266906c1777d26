#include "veritas/sim/audibility.hpp"

#include "veritas/sim/hearing_filter.hpp"

namespace veritas::sim {

double free_field_threshold_db_spl(double frequency_hz) {
  // ISO 389-7:2005, free field, frontal incidence, binaural listening, otologically normal
  // listeners aged 18-25 (values as commonly tabulated; check against the standard).
  static const std::map<int, double> kThreshold = {{125, 22.1}, {250, 11.4}, {500, 4.4},   {750, 2.4},
                                                   {1000, 2.4}, {1500, 2.4}, {2000, -1.3}, {3000, -5.8},
                                                   {4000, -5.4}, {6000, 4.3}, {8000, 12.6}};
  return hearing_level_db(kThreshold, frequency_hz);  // the same log2-linear interpolation
}

ToneAudibility tone_audibility(const HearingCapabilities& hearing, double frequency_hz, double level_db_spl) {
  const double normal = free_field_threshold_db_spl(frequency_hz);
  const auto ear = [&](const std::map<int, double>& audiogram) {
    EarAudibility e;
    e.sensation_level_db = level_db_spl - (normal + hearing_level_db(audiogram, frequency_hz));
    e.audible = e.sensation_level_db > 0.0;
    return e;
  };
  return {ear(hearing.left_db_hl), ear(hearing.right_db_hl)};
}

}  // namespace veritas::sim
