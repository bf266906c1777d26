// Gait cycles (seed §3.3.2.2): the normative sagittal curves and the user's timing.
#include "veritas/sim/gait_cycle.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace veritas::sim {
namespace {

// Normal walking at free speed, sagittal plane, degrees, every 5 % of the stride from the right
// heel strike (0 %) to the next (100 %, equal to 0 %); toe-off at 60 %. ESTIMATE: read off the
// mean curves published by Perry & Burnfield ("Gait Analysis: Normal and Pathological Function",
// 2nd ed., 2010, ch. 4-6) and Winter ("The Biomechanics and Motor Control of Human Gait", 2nd ed.,
// 1991, the natural-cadence ensemble), not digitised from their data; the peaks are REFERENCE.md's:
// hip flexion about 30 (terminal swing) and extension about 10 (terminal stance), knee about 15 in
// loading response and about 60 in initial swing, ankle dorsiflexion about 10 (terminal stance) and
// plantarflexion about 20 (just after toe-off).
constexpr int kSamples = 20;  // 0 %, 5 %, ..., 95 % (100 % is 0 %)
constexpr std::array<double, kSamples> kHipFlexionDeg{
    30, 29, 26, 22, 17, 12, 7, 3, -1, -5,     // 0-45 %: loading response, mid stance, terminal stance
    -10, -8, -2, 5, 13, 20, 26, 29, 30, 30};  // 50-95 %: pre-swing, initial, mid and terminal swing
constexpr std::array<double, kSamples> kKneeFlexionDeg{
    3, 10, 15, 15, 12, 9, 6, 4, 3, 4,     // loading-response peak about 15 at 10-15 %
    7, 16, 36, 50, 58, 60, 52, 36, 18, 7};  // initial-swing peak about 60 at 75 %
constexpr std::array<double, kSamples> kAnkleDorsiflexionDeg{
    0, -5, -3, 0, 3, 5, 7, 8, 9, 10,     // plantarflexion after heel strike, then dorsiflexion to about 10
    8, 0, -15, -20, -12, -5, -1, 0, 1, 0};  // push-off: about 20 plantarflexion at 65 %
constexpr double kTableStanceFraction = 0.6;

// Periodic uniform Catmull-Rom through the table (smooth, through every sample).
double table_value(const std::array<double, kSamples>& table, double t) {
  const double x = (t - std::floor(t)) * kSamples;
  const int i = static_cast<int>(std::floor(x)) % kSamples;
  const double u = x - std::floor(x);
  auto at = [&](int n) { return table[static_cast<std::size_t>(((n % kSamples) + kSamples) % kSamples)]; };
  const double p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
  return 0.5 * ((2 * p1) + (-p0 + p2) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u * u + (-p0 + 3 * p1 - 3 * p2 + p3) * u * u * u);
}

double wrap01(double t) { return t - std::floor(t); }

}  // namespace

std::string_view foot_name(Foot foot) { return foot == Foot::Left ? "left" : "right"; }

LegAngles normative_leg_angles(double t) {
  LegAngles a;
  a.hip_flexion_rad = deg_to_rad(table_value(kHipFlexionDeg, t));
  a.knee_flexion_rad = deg_to_rad(table_value(kKneeFlexionDeg, t));
  a.ankle_dorsiflexion_rad = deg_to_rad(table_value(kAnkleDorsiflexionDeg, t));
  return a;
}

GaitCycle::GaitCycle(const GaitCapabilities& gait) : gait_(gait) {
  auto check = [](double value, double lo, double hi, bool hi_inclusive, const char* field, const char* unit) {
    if (!(value > lo) || !(hi_inclusive ? value <= hi : value < hi))
      throw std::invalid_argument(std::string(field) + ": must be a number > " + std::to_string(lo) + (hi_inclusive ? " and <= " : " and < ") +
                                  std::to_string(hi) + " " + unit + ", got " + std::to_string(value));
  };
  check(gait.cadence_steps_per_min, 0.0, 240.0, true, "/gait/cadence_steps_per_min", "steps/min");
  check(gait.step_length_left_m, 0.0, 2.0, true, "/gait/step_length_m/left", "m");
  check(gait.step_length_right_m, 0.0, 2.0, true, "/gait/step_length_m/right", "m");
  check(gait.stance_fraction, 0.0, 1.0, false, "/gait/stance_fraction", "(of the gait cycle)");
  check(rad_to_deg(gait.max_turn_rad), 0.0, 180.0, true, "/gait/max_turn_deg", "deg");
}

double GaitCycle::toe_off_time(Foot foot) const { return wrap01(heel_strike_time(foot) + gait_.stance_fraction); }

double GaitCycle::double_support_fraction() const { return std::max(0.0, 2.0 * (gait_.stance_fraction - 0.5)); }

LegAngles GaitCycle::leg_angles(Foot foot, double t) const {
  // The leg's own cycle time, then the user's stance/swing split onto the table's.
  const double own = wrap01(t - heel_strike_time(foot));
  const double s = gait_.stance_fraction;
  const double table_t = own < s ? kTableStanceFraction * own / s : kTableStanceFraction + (1.0 - kTableStanceFraction) * (own - s) / (1.0 - s);
  return normative_leg_angles(table_t);
}

}  // namespace veritas::sim
