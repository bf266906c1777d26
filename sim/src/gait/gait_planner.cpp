// Avatar locomotion (seed §3.3.2.3, Eq. 45-48): see gait_planner.hpp.
#include "veritas/sim/gait_planner.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace veritas::sim {
namespace {

double planar_distance(const Vec3& a, const Vec3& b) { return std::hypot(b.x() - a.x(), b.y() - a.y()); }

Vec3 left_of(double heading_rad) { return Vec3(-std::sin(heading_rad), std::cos(heading_rad), 0.0); }

// The path as a polyline with its arc lengths (m).
struct Polyline {
  const std::vector<Vec3>& points;
  std::vector<double> arc;
  explicit Polyline(const std::vector<Vec3>& p) : points(p), arc(p.size(), 0.0) {
    for (std::size_t n = 1; n < p.size(); ++n) arc[n] = arc[n - 1] + planar_distance(p[n - 1], p[n]);
  }
  double length() const { return arc.empty() ? 0.0 : arc.back(); }
  std::size_t segment_at(double s) const {  // the segment [n, n + 1] holding arc length s
    const auto it = std::upper_bound(arc.begin(), arc.end(), s);
    const auto n = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - arc.begin()) - 1));
    return std::min(n, points.size() >= 2 ? points.size() - 2 : 0);
  }
  Vec3 at(double s) const {
    if (points.size() < 2) return points.front();
    const std::size_t n = segment_at(s);
    const double len = arc[n + 1] - arc[n];
    const double u = len > 0 ? std::clamp((s - arc[n]) / len, 0.0, 1.0) : 0.0;
    return points[n] + u * (points[n + 1] - points[n]);
  }
};

// Eq. 46-47: the first point q of the path beyond arc length s_from at planar distance `length`
// from p; the path's end (and its arc length) when the end is nearer.
std::pair<Vec3, double> point_at_distance(const Polyline& path, const Vec3& p, double s_from, double length) {
  for (std::size_t n = path.segment_at(s_from); n + 1 < path.points.size(); ++n) {
    const double s0 = std::max(s_from, path.arc[n]);
    const Vec3 a = path.at(s0), b = path.points[n + 1];
    const double seg = path.arc[n + 1] - s0;
    if (seg <= 0) continue;
    const double ex = b.x() - a.x(), ey = b.y() - a.y(), dx = a.x() - p.x(), dy = a.y() - p.y();
    const double qa = ex * ex + ey * ey, qb = 2 * (dx * ex + dy * ey), qc = dx * dx + dy * dy - length * length;
    if (qc >= 0) return {a, s0};
    const double disc = qb * qb - 4 * qa * qc;
    const double u = (-qb + std::sqrt(std::max(0.0, disc))) / (2 * qa);
    if (u <= 1.0) return {a + u * (b - a), s0 + u * seg};
  }
  return {path.points.back(), path.length()};
}

// Step 2: the deviation surface S(v_p, T), the area between the chord p -> q and the path from
// p's arc length to q's, as a fan of triangles from p (absolute areas: an S-shaped stretch
// counts both of its lobes).
double deviation_area(const Polyline& path, const Vec3& p, double s_p, const Vec3& q, double s_q) {
  std::vector<Vec3> arc_points;
  arc_points.push_back(path.at(s_p));
  for (std::size_t n = 0; n < path.points.size(); ++n)
    if (path.arc[n] > s_p && path.arc[n] < s_q) arc_points.push_back(path.points[n]);
  arc_points.push_back(q);
  double area = 0.0;
  for (std::size_t n = 0; n + 1 < arc_points.size(); ++n) {
    const Vec3 a = arc_points[n] - p, b = arc_points[n + 1] - p;
    area += 0.5 * std::abs(a.x() * b.y() - a.y() * b.x());
  }
  return area;
}

void check_parameters(const WalkParameters& w) {
  if (!(w.max_deviation_area_m2 > 0.0)) throw std::invalid_argument("max_deviation_area_m2: must be > 0");
  if (!(w.step_shortening_factor > 0.0 && w.step_shortening_factor < 1.0)) throw std::invalid_argument("step_shortening_factor: must be in (0, 1)");
  if (!(w.min_step_fraction > 0.0 && w.min_step_fraction <= 1.0)) throw std::invalid_argument("min_step_fraction: must be in (0, 1]");
  if (!(w.step_width_m >= 0.0)) throw std::invalid_argument("step_width_m: must be >= 0");
  if (!(w.sample_period_s > 0.0)) throw std::invalid_argument("sample_period_s: must be > 0");
}

}  // namespace

WalkPlan plan_steps(const GaitPath& path, double start_heading_rad, const GaitCycle& cycle, const WalkParameters& parameters) {
  check_parameters(parameters);
  if (path.spline_points_m.empty()) throw std::invalid_argument("path.spline_points_m: the path has no points");
  WalkPlan plan;
  plan.path = path;
  const Polyline line(plan.path.spline_points_m);
  const double step_s = cycle.step_duration_s();
  const double T = cycle.cycle_duration_s();
  const double toe_off_lead_s = std::max(0.0, cycle.capabilities().stance_fraction - 0.5) * T;
  const double max_turn = cycle.capabilities().max_turn_rad;
  constexpr double kArrived = 1e-3;  // m of path left

  // Per step: where the ground point starts and ends, the heading it ends with.
  struct Move {
    Vec3 from, to;
    double heading_from, heading_to;
  };
  std::vector<Move> moves;
  Vec3 p = line.points.front();
  double s_p = 0.0;
  double heading = start_heading_rad;
  Foot foot = parameters.first_foot;
  auto emit = [&](const Vec3& to, double heading_to, double length, bool shortened) {
    Footstep step;
    step.foot = foot;
    const double side = (foot == Foot::Left ? 0.5 : -0.5) * parameters.step_width_m;
    step.position_m = to + side * left_of(heading_to);
    step.heading_rad = heading_to;
    const double t_start = static_cast<double>(plan.footsteps.size()) * step_s;
    step.toe_off_time_s = t_start + toe_off_lead_s;
    step.heel_strike_time_s = t_start + step_s;
    step.step_length_m = length;
    step.shortened = shortened;
    plan.footsteps.push_back(step);
    moves.push_back({p, to, heading, heading_to});
    p = to;
    heading = heading_to;
    foot = foot == Foot::Left ? Foot::Right : Foot::Left;
  };
  // Turning on the spot towards `target`, at most max_turn per step, until within max_turn of it.
  auto turn_towards = [&](double target) {
    while (std::abs(wrap_angle(target - heading)) > max_turn + 1e-9) {
      const double turn = std::copysign(max_turn, wrap_angle(target - heading));
      emit(p, wrap_angle(heading + turn), 0.0, true);
    }
  };

  while (line.length() - s_p > kArrived) {
    const double full = cycle.step_length_m(foot);
    const double shortest = parameters.min_step_fraction * full;
    double length = full;
    bool shortened = false;
    std::pair<Vec3, double> q;
    double new_heading = heading;
    for (;;) {
      q = point_at_distance(line, p, s_p, length);  // Eq. 46-47
      new_heading = std::atan2(q.first.y() - p.y(), q.first.x() - p.x());
      const bool too_far_off = deviation_area(line, p, s_p, q.first, q.second) > parameters.max_deviation_area_m2;
      const bool too_sharp = std::abs(wrap_angle(new_heading - heading)) > max_turn + 1e-9;
      if (!too_far_off && !too_sharp) break;
      if (length <= shortest) {
        // Even the shortest step turns too much (a corner of the path, or the start): turn on the
        // spot first, then take it.
        if (too_sharp) turn_towards(new_heading);
        break;
      }
      length = std::max(shortest, parameters.step_shortening_factor * length);  // Eq. 48
      shortened = true;
    }
    emit(q.first, new_heading, planar_distance(p, q.first), shortened);
    s_p = q.second;
  }

  // The sampled trajectory and the legs' angles.
  plan.duration_s = static_cast<double>(plan.footsteps.size()) * step_s;
  const double right_phase_at_zero = parameters.first_foot == Foot::Right ? -step_s / T : 0.5 - step_s / T;
  const auto sample_count = static_cast<std::size_t>(std::floor(plan.duration_s / parameters.sample_period_s + 1e-9));
  plan.samples.reserve(sample_count + 2);
  for (std::size_t n = 0; n <= sample_count + 1; ++n) {
    double t = static_cast<double>(n) * parameters.sample_period_s;
    if (n == sample_count + 1) {
      if (plan.duration_s - static_cast<double>(sample_count) * parameters.sample_period_s < 1e-9) break;
      t = plan.duration_s;  // the end, exactly
    }
    WalkSample sample;
    sample.time_s = t;
    if (moves.empty()) {
      sample.ground_point_m = p;
      sample.heading_rad = heading;
    } else {
      const std::size_t m = std::min(moves.size() - 1, static_cast<std::size_t>(std::floor(t / step_s)));
      const double u = std::clamp((t - static_cast<double>(m) * step_s) / step_s, 0.0, 1.0);
      const Move& move = moves[m];
      sample.ground_point_m = move.from + u * (move.to - move.from);
      sample.heading_rad = wrap_angle(move.heading_from + u * wrap_angle(move.heading_to - move.heading_from));
      const double phase = t / T + right_phase_at_zero;
      // From standing and back to standing over the first and last step (estimate: the cycle has
      // no gait initiation or termination).
      const double fade = std::clamp(std::min(t, plan.duration_s - t) / step_s, 0.0, 1.0);
      for (const Foot f : {Foot::Left, Foot::Right}) {
        LegAngles a = cycle.leg_angles(f, phase);
        a.hip_flexion_rad *= fade;
        a.knee_flexion_rad *= fade;
        a.ankle_dorsiflexion_rad *= fade;
        (f == Foot::Left ? sample.left : sample.right) = a;
      }
    }
    plan.samples.push_back(sample);
  }
  return plan;
}

WalkResult plan_walk(const FloorGraph& graph, const WalkRequest& request, const GaitCycle& cycle, const WalkParameters& parameters) {
  check_parameters(parameters);
  WalkResult result;
  GaitPathResult found = find_gait_path(graph, request.start_m, request.goal_m, request.goal_name, parameters.path);
  if (!found.path) {
    result.no_path = std::move(found.no_path);
    return result;
  }
  result.plan = plan_steps(*found.path, request.start_heading_rad, cycle, parameters);
  return result;
}

}  // namespace veritas::sim
