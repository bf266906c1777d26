// Analytical IK of the 3-2-2-DoF limbs (seed §3.2.3.4, Table 5), after Tolani, Goswami & Badler
// (2000) "Real-time inverse kinematics techniques for anthropomorphic limbs", Graphical Models
// 62(5): the first joint is spherical (3 DoF), the middle joint's flexion sets the reach, and its
// second DoF (pronation / tibial rotation, along the middle->end offset) with the end joint's two
// DoF forms a spherical wrist. As in Tolani et al., the middle flexion follows from the distance
// first joint -> end joint, the remaining freedom is the swivel angle of the limb about that line,
// and the joint limits bound the swivel to arcs; we take the swivel within the range of motion
// nearest the current posture.
#include "veritas/sim/analytical_ik.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string>

namespace veritas::sim {

namespace {

constexpr double kAxisTolerance = 1e-9;       // perpendicular / parallel tests on unit axes
constexpr double kRangeTolerance_rad = 1e-9;  // accepted excess over a limit before clamping
constexpr double kReachedPosition_m = 1e-6;
constexpr double kReachedOrientation_rad = 1e-6;
constexpr double kFirstWeight = 100.0;  // range excess of the angles that move the end joint (position first)
constexpr double kSeedStep_rad = 0.05;  // first step of the search on the range excess
constexpr double kFiniteStep_rad = 1e-6;  // swivel step of the finite-difference derivative
constexpr double kMaxNewtonStep_rad = 0.5;
constexpr double kConverged_rad = 1e-7;      // swivel precision after the arc search
constexpr double kQuickTolerance_rad = 1e-5;  // near the current swivel: the angles move by about as much
constexpr double kCoarse_rad = 1e-5;          // no finer search than this for a swivel whose range
constexpr double kClearlyInfeasible_rad = 1e-3;  // excess is still above this

bool perpendicular(const Vec3& a, const Vec3& b) { return std::abs(a.dot(b)) <= kAxisTolerance; }

// The 2*pi-shift of `angle` (from atan2/asin: in [-pi, pi]) nearest to [lo, hi]; `excess` its
// distance to the range (0 inside).
inline double fit_into_range(double angle, double lo, double hi, double& excess) {
  if (angle >= lo && angle <= hi) {
    excess = 0.0;
    return angle;
  }
  const double shifted = angle < lo ? angle + 2.0 * kPi : angle - 2.0 * kPi;
  const double e = angle < lo ? lo - angle : angle - hi;
  const double es = shifted < lo ? lo - shifted : shifted > hi ? shifted - hi : 0.0;
  excess = std::min(e, es);
  return es < e ? shifted : angle;
}

// decompose_euler (rotation.cpp) for a rotation already expressed in the axes' basis:
// r = Rx(a) Ry(b) Rz(c), both branches, times the basis handedness.
inline void decompose_xyz(const Mat3& r, double handed, std::array<double, 3>& first, std::array<double, 3>& second) {
  const double sb = std::clamp(r(0, 2), -1.0, 1.0);
  const double b = std::asin(sb);
  const double cb = std::sqrt(std::max(0.0, 1.0 - sb * sb));
  if (cb < 1e-12) {  // gimbal lock: only a +- c is defined; all of it in c
    first = {0.0, handed * b, handed * std::atan2(r(1, 0), r(1, 1))};
    second = first;
    return;
  }
  const double a = std::atan2(-r(1, 2), r(2, 2)), c = std::atan2(-r(0, 1), r(0, 0));
  first = {handed * a, handed * b, handed * c};
  // The other branch: atan2(-y, -x) = atan2(y, x) -+ pi.
  const double b2 = b >= 0.0 ? kPi - b : -kPi - b;  // wrap_angle(pi - b) for b in [-pi/2, pi/2]
  second = {handed * (a > 0.0 ? a - kPi : a + kPi), handed * b2, handed * (c > 0.0 ? c - kPi : c + kPi)};
}

// Angle of the rotation a^T b (rad), robust near 0 and pi.
double rotation_angle_between(const Mat3& a, const Mat3& b) {
  const Quat d(a.transpose() * b);
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

}  // namespace

// One middle-joint flexion theta and its swivel family: R1(phi) = Rot(n, phi) R1a
// maps v0 = L1 + R(a, theta) L2 onto n. Precomputed in the Euler bases B1 (first joint) and Bw
// (wrist): B1^T R1(phi) B1 = Rot(m, phi) q1, with m = h1 B1^T n; the wrist group in its basis is
// Bw^T R(a,theta)^T R1^T R_end Bw = w1 (B1^T R1 B1)^T w2.
struct AnalyticalIk::Flexion {
  double theta_rad = 0.0;
  Vec3 n = Vec3::UnitZ();
  Vec3 m = Vec3::UnitZ();
  Mat3 q1 = Mat3::Identity(), w1 = Mat3::Identity(), w2 = Mat3::Identity();
  double swivel_current_rad = 0.0;  ///< the member nearest the current first-joint rotation
};

struct AnalyticalIk::Candidate {
  std::array<double, 7> q{};
  double cost = 0.0;       ///< squared distance (rad^2) to the current chain angles
  double violation = 0.0;  ///< weighted range-of-motion excess (rad)
  bool feasible = false;
  double swivel_rad = 0.0;
  int flexion = 0;
};

namespace {
// Feasible first, then nearest the current posture; otherwise least range excess.
struct Part {
  double cost = 0.0, violation = 0.0, excess_max = 0.0;
};
inline bool better_part(const Part& a, const Part& b) {
  const bool fa = a.excess_max <= kRangeTolerance_rad, fb = b.excess_max <= kRangeTolerance_rad;
  if (fa != fb) return fa;
  return fa ? a.cost < b.cost : a.violation < b.violation;
}
template <class C>
bool better(const C& a, const C& b) {
  if (a.feasible != b.feasible) return a.feasible;
  return a.feasible ? a.cost < b.cost : a.violation < b.violation;
}
}  // namespace

AnalyticalIk::AnalyticalIk(const Skeleton& skeleton, IkChain chain) : skeleton_(&skeleton), chain_(std::move(chain)) {
  if (!chain_.is_three_two_two())
    throw IkChainError("/method", "analytical IK needs the 3-2-2-DoF structure of Table 5 (chain '" + chain_.name +
                                      "': three joints with 3, 2 and 2 DoF in a line, one effector on the last)");
  for (std::size_t i = 0; i < 3; ++i) joint_[i] = &skeleton.joints[static_cast<std::size_t>(chain_.joints[i])];
  std::size_t k = 0;
  for (const Joint* j : joint_)
    for (const Dof& d : j->dofs) {
      axis_[k] = d.axis.normalized();
      min_rad_[k] = d.min_rad;
      max_rad_[k] = d.max_rad;
      ++k;
    }
  p1_m_ = joint_[0]->offset_m;
  l1_m_ = joint_[1]->offset_m;
  l2_m_ = joint_[2]->offset_m;
  effector_m_ = chain_.effectors[0].offset_m;

  const std::string& first = joint_[0]->name;
  const std::string& middle = joint_[1]->name;
  const std::string& end = joint_[2]->name;
  if (!perpendicular(axis_[0], axis_[1]) || !perpendicular(axis_[1], axis_[2]) || !perpendicular(axis_[0], axis_[2]))
    throw IkChainError("/method", "analytical IK: the three axes of " + first + " must be mutually perpendicular (spherical joint)");
  if (l2_m_.norm() < 1e-9 || axis_[4].cross(l2_m_).norm() > kAxisTolerance * l2_m_.norm())
    throw IkChainError("/method", "analytical IK: the second axis of " + middle + " must point along the offset to " + end +
                                      " (pronation / tibial rotation through the end joint)");
  if (!perpendicular(axis_[4], axis_[5]) || !perpendicular(axis_[5], axis_[6]) || !perpendicular(axis_[4], axis_[6]))
    throw IkChainError("/method", "analytical IK: the second axis of " + middle + " and the two axes of " + end +
                                      " must be mutually perpendicular (spherical wrist)");
  first_basis_ << axis_[0], axis_[1], axis_[2];
  wrist_basis_ << axis_[4], axis_[5], axis_[6];
  first_handed_ = first_basis_.determinant() > 0 ? 1.0 : -1.0;
  wrist_handed_ = wrist_basis_.determinant() > 0 ? 1.0 : -1.0;
  // Reach: |L1 + R(a,t) L2|^2 = |L1|^2 + |L2|^2 + 2 L1.L2par + 2 (A cos t + B sin t).
  const Vec3& a = axis_[3];
  const Vec3 l2_par = a.dot(l2_m_) * a;
  const Vec3 l2_perp = l2_m_ - l2_par;
  reach_c0_m2_ = l1_m_.squaredNorm() + l2_m_.squaredNorm() + 2.0 * l1_m_.dot(l2_par);
  reach_a_m2_ = l1_m_.dot(l2_perp);
  reach_b_m2_ = l1_m_.dot(a.cross(l2_perp));
  if (std::hypot(reach_a_m2_, reach_b_m2_) < 1e-12)
    throw IkChainError("/method", "analytical IK: the flexion of " + middle + " does not change the reach of " + end);

  for (int b = joint_[0]->parent_bone; b != skeleton.root_bone();) {
    const int j = skeleton.bones[static_cast<std::size_t>(b)].parent_joint;
    base_joints_.insert(base_joints_.begin(), j);
    b = skeleton.joints[static_cast<std::size_t>(j)].parent_bone;
  }
}

// Same operations as forward_kinematics (Eq. 2), restricted to the path to the chain.
Pose3 AnalyticalIk::base_frame(const Configuration& configuration) const {
  Pose3 f = Pose3::Identity();
  f.linear() = configuration.root_orientation.normalized().toRotationMatrix();
  f.translation() = configuration.root_position_m;
  for (const int j : base_joints_) {
    const Joint& joint = skeleton_->joints[static_cast<std::size_t>(j)];
    Pose3 child;
    child.translation() = f * joint.offset_m;
    child.linear() = f.linear() * joint_rotation(joint, configuration.joint_angles(joint));
    f = child;
  }
  return f;
}

Pose3 AnalyticalIk::effector_frame(const Configuration& configuration) const {
  return effector_frame(base_frame(configuration), configuration);
}

Pose3 AnalyticalIk::effector_frame(Pose3 f, const Configuration& configuration) const {
  for (const Joint* joint : joint_) {
    Pose3 child;
    child.translation() = f * joint->offset_m;
    child.linear() = f.linear() * joint_rotation(*joint, configuration.joint_angles(*joint));
    f = child;
  }
  f.translation() = f * effector_m_;
  return f;
}

AnalyticalIk::Candidate AnalyticalIk::evaluate(const Flexion& flexion, int flexion_index, double swivel_rad,
                                               const std::array<double, 7>& current) const {
  const Mat3 r1 = Eigen::AngleAxisd(swivel_rad, flexion.m).toRotationMatrix() * flexion.q1;  // B1^T R1 B1
  const Mat3 rw = flexion.w1 * r1.transpose() * flexion.w2;                                   // wrist, in Bw
  std::array<std::array<double, 3>, 2> first{}, wrist{};
  decompose_xyz(r1, first_handed_, first[0], first[1]);
  decompose_xyz(rw, wrist_handed_, wrist[0], wrist[1]);
  // Cost and excess add up over the angles: pick each group's branch on its own.
  Candidate c;
  c.swivel_rad = swivel_rad;
  c.flexion = flexion_index;
  c.q[3] = flexion.theta_rad;
  {
    const double dq = flexion.theta_rad - current[3];
    c.cost = dq * dq;
  }
  const auto group = [&](const std::array<std::array<double, 3>, 2>& branches, std::size_t first_dof, double weight) {
    Part best;
    std::array<double, 3> best_q{};
    for (std::size_t b = 0; b < 2; ++b) {
      Part p;
      std::array<double, 3> q{};
      for (std::size_t i = 0; i < 3; ++i) {
        const std::size_t k = first_dof + i;
        double e = 0.0;
        q[i] = fit_into_range(branches[b][i], min_rad_[k], max_rad_[k], e);
        p.violation += weight * e;
        p.excess_max = std::max(p.excess_max, e);
        const double dq = q[i] - current[k];
        p.cost += dq * dq;
      }
      if (b == 0 || better_part(p, best)) {
        best = p;
        best_q = q;
      }
    }
    for (std::size_t i = 0; i < 3; ++i) c.q[first_dof + i] = best_q[i];
    c.cost += best.cost;
    c.violation += best.violation;
    return best.excess_max;
  };
  const double e1 = group(first, 0, kFirstWeight);
  const double e2 = group(wrist, 4, 1.0);
  c.feasible = std::max(e1, e2) <= kRangeTolerance_rad;
  return c;
}

IkResult AnalyticalIk::solve(Configuration& configuration, const Pose3& target) const {
  std::array<double, 7> current{};
  {
    std::size_t k = 0;
    for (const Joint* j : joint_)
      for (const double a : configuration.joint_angles(*j)) current[k++] = std::isfinite(a) ? a : 0.0;
  }
  const auto write = [&](const std::array<double, 7>& q) {
    std::size_t k = 0;
    for (const Joint* j : joint_)
      for (double& a : configuration.joint_angles(*j)) {
        a = std::clamp(std::isfinite(q[k]) ? q[k] : current[k], min_rad_[k], max_rad_[k]);
        ++k;
      }
  };
  const Pose3 base = base_frame(configuration);
  const auto report = [&]() {
    const Pose3 reached = effector_frame(base, configuration);
    IkResult result;
    result.distance_m = (reached.translation() - target.translation()).norm();
    result.orientation_rad = rotation_angle_between(target.linear(), reached.linear());
    if (!std::isfinite(result.distance_m)) result.distance_m = std::numeric_limits<double>::max();
    if (!std::isfinite(result.orientation_rad)) result.orientation_rad = kPi;
    result.reached = result.distance_m <= kReachedPosition_m && result.orientation_rad <= kReachedOrientation_rad;
    return result;
  };
  if (!target.matrix().allFinite() || !base.matrix().allFinite()) {  // nothing to aim at: keep the posture
    write(current);
    return report();
  }
  const Mat3 r1_current = joint_rotation(*joint_[0], std::span<const double>(current.data(), 3));

  // End bone frame from the target, in the base frame; w = end joint centre.
  const Mat3 base_r_t = base.linear().transpose();
  const Mat3 target_in_base = base_r_t * target.linear();
  const Vec3 w_m = base_r_t * (target.translation() - target.linear() * effector_m_ - base.translation());
  const Vec3 reach_m = w_m - p1_m_;
  const double d_m = reach_m.norm();

  // Middle flexion from the reach: A cos t + B sin t = K, within the range of motion.
  std::array<double, 2> thetas{};
  int theta_count = 0;
  {
    const double a = reach_a_m2_, b = reach_b_m2_;
    const double r = std::hypot(a, b), phase = std::atan2(b, a);
    const double k = 0.5 * (d_m * d_m - reach_c0_m2_);
    const double lo = min_rad_[3], hi = max_rad_[3];
    if (std::abs(k) <= r) {
      const double half = std::acos(std::clamp(k / r, -1.0, 1.0));
      for (const double t : {phase + half, phase - half}) {
        double e = 0.0;
        const double fitted = fit_into_range(wrap_angle(t), lo, hi, e);
        if (e > kRangeTolerance_rad) continue;
        const double clamped = std::clamp(fitted, lo, hi);
        if (theta_count == 1 && std::abs(clamped - thetas[0]) < 1e-12) continue;
        thetas[static_cast<std::size_t>(theta_count++)] = clamped;
      }
    }
    if (theta_count == 0) {  // out of reach within the range of motion: the nearest reach (straightest or most bent)
      double best_t = lo, best_gap = std::abs(a * std::cos(lo) + b * std::sin(lo) - k);
      for (const double t : {hi, phase, phase + kPi, phase - kPi, phase + 2.0 * kPi, phase - 2.0 * kPi}) {
        if (t < lo || t > hi) continue;
        const double gap = std::abs(a * std::cos(t) + b * std::sin(t) - k);
        if (gap < best_gap) {
          best_gap = gap;
          best_t = t;
        }
      }
      thetas[0] = best_t;
      theta_count = 1;
    }
  }

  // Swivel families; the limb is aimed at w (the closest posture when w is out of reach).
  std::array<Flexion, 2> flexions;
  const Mat3 w2 = first_basis_.transpose() * target_in_base * wrist_basis_;
  for (int i = 0; i < theta_count; ++i) {
    Flexion& f = flexions[static_cast<std::size_t>(i)];
    f.theta_rad = thetas[static_cast<std::size_t>(i)];
    const Mat3 r_flex = axis_rotation(axis_[3], f.theta_rad);
    const Vec3 v0_now = r1_current * (l1_m_ + r_flex * l2_m_);
    const bool has_v0 = v0_now.norm() > 1e-12;
    if (d_m > 1e-12) f.n = reach_m / d_m;
    else if (has_v0) f.n = v0_now.normalized();  // no direction to aim at: keep the current one
    const Mat3 q = has_v0 ? Quat::FromTwoVectors(v0_now, f.n).toRotationMatrix() : Mat3::Identity();
    // Swivel nearest the current first-joint rotation: argmax over phi of tr(Rot(n, phi) q).
    const Vec3& n = f.n;
    const double alpha = q.trace() - n.dot(q * n);
    const double beta = n.x() * (q(1, 2) - q(2, 1)) + n.y() * (q(2, 0) - q(0, 2)) + n.z() * (q(0, 1) - q(1, 0));
    f.swivel_current_rad = std::abs(alpha) + std::abs(beta) > 1e-15 ? std::atan2(beta, alpha) : 0.0;
    f.m = first_handed_ * (first_basis_.transpose() * n);
    f.q1 = first_basis_.transpose() * (q * r1_current) * first_basis_;
    f.w1 = wrist_basis_.transpose() * r_flex.transpose() * first_basis_;
    f.w2 = w2;
  }

  const auto eval = [&](int flexion, double swivel_rad) {
    return evaluate(flexions[static_cast<std::size_t>(flexion)], flexion, swivel_rad, current);
  };
  // Local search along the swivel: Gauss-Newton on the squared angle distance to the current
  // posture when feasible (derivative dq/dphi by a finite difference, then by secants; the step is
  // halved until it improves, which also converges onto a range boundary); a shrinking pattern
  // search on the range excess when not feasible.
  const auto refine = [&](Candidate at, double pattern_step_rad, double tolerance_rad, int budget) {
    double h = pattern_step_rad;
    Candidate previous;
    bool secant = false;
    while (budget > 0) {
      if (at.feasible) {
        const Candidate* other = &previous;
        Candidate probe;
        if (!secant) {
          probe = eval(at.flexion, at.swivel_rad + kFiniteStep_rad);
          --budget;
          other = &probe;
        }
        const double dphi = other->swivel_rad - at.swivel_rad;
        double jj = 0.0, jr = 0.0;
        for (std::size_t k = 0; k < 7; ++k) {
          const double j = (other->q[k] - at.q[k]) / dphi;
          jj += j * j;
          jr += j * (at.q[k] - current[k]);
        }
        if (!(jj > 1e-12)) {
          if (!secant) break;
          secant = false;
          continue;
        }
        double step = std::clamp(-jr / jj, -kMaxNewtonStep_rad, kMaxNewtonStep_rad);
        if (std::abs(step) < tolerance_rad) break;
        bool improved = false;
        for (; std::abs(step) >= tolerance_rad && budget > 0; step *= 0.5) {
          const Candidate trial = eval(at.flexion, at.swivel_rad + step);
          --budget;
          if (better(trial, at)) {
            previous = at;
            at = trial;
            improved = true;
            break;
          }
        }
        if (!improved && !secant) break;
        secant = improved;  // a failed secant step is retried with a fresh derivative
      } else {
        if (h < tolerance_rad || (h < kCoarse_rad && at.violation > kClearlyInfeasible_rad)) break;
        const Candidate l = eval(at.flexion, at.swivel_rad - h), r = eval(at.flexion, at.swivel_rad + h);
        budget -= 2;
        const Candidate& m = better(l, r) ? l : r;
        if (better(m, at)) at = m;
        else h *= 0.5;
      }
    }
    return at;
  };

  Candidate best;
  bool have = false;
  const auto consider = [&](const Candidate& c) {
    if (!have || better(c, best)) best = c;
    have = true;
  };

  // 1. The swivel of the current posture, refined towards the nearest angles.
  for (int i = 0; i < theta_count; ++i) {
    const Candidate c = eval(i, flexions[static_cast<std::size_t>(i)].swivel_current_rad);
    consider(c.feasible ? refine(c, 0.0, kQuickTolerance_rad, 12) : c);
  }

  // 2. Otherwise the feasible swivel arcs in closed form (after Tolani et al.): in the Euler bases every
  //    matrix element of the first joint and of the wrist group is A cos(phi) + B sin(phi) + C, so
  //    each angle meets each of its limits where such an expression vanishes. Between consecutive
  //    roots feasibility does not change: one swivel per arc tells. The nearest end (to the current
  //    swivel) of each feasible arc, then the local search from the best. Nothing feasible: the local
  //    search on the range excess from the arcs of least excess (the closest posture).
  if (!best.feasible) {
    constexpr int kMaxRoots = 24;  // 6 angles x 2 limits x 2 roots
    constexpr int kSeeds = 3;
    std::array<Candidate, kSeeds> seeds;
    int seed_count = 0;
    for (int i = 0; i < theta_count; ++i) {
      const Flexion& f = flexions[static_cast<std::size_t>(i)];
      const double phi0 = f.swivel_current_rad;
      // B1^T R1(phi) B1 = cos(phi) P + sin(phi) Q + S;  wrist: w1 (.)^T w2 of the same.
      const Mat3 mm = f.m * f.m.transpose();
      Mat3 cross;
      cross << 0, -f.m.z(), f.m.y(), f.m.z(), 0, -f.m.x(), -f.m.y(), f.m.x(), 0;
      const std::array<Mat3, 3> first_pqs = {(Mat3::Identity() - mm) * f.q1, cross * f.q1, mm * f.q1};
      const std::array<Mat3, 3> wrist_pqs = {f.w1 * first_pqs[0].transpose() * f.w2, f.w1 * first_pqs[1].transpose() * f.w2,
                                             f.w1 * first_pqs[2].transpose() * f.w2};
      std::array<double, kMaxRoots> roots{};
      int root_count = 0;
      const auto add_roots = [&](double a, double b, double c) {  // a cos + b sin + c = 0
        const double r = std::hypot(a, b);
        if (!(r > 1e-14) || std::abs(c) > r) return;
        const double base_phi = std::atan2(b, a), half = std::acos(std::clamp(-c / r, -1.0, 1.0));
        for (const double phi : {base_phi + half, base_phi - half})
          if (root_count < kMaxRoots) {
            double t = std::fmod(phi - phi0, 2.0 * kPi);  // as an offset in [0, 2 pi) from phi0
            if (t < 0.0) t += 2.0 * kPi;
            roots[static_cast<std::size_t>(root_count++)] = t;
          }
      };
      const auto limits_of = [&](const std::array<Mat3, 3>& pqs, double handed, std::size_t first_dof) {
        const Mat3 &p = pqs[0], &q = pqs[1], &sm = pqs[2];
        for (const double limit : {min_rad_[first_dof], max_rad_[first_dof]}) {  // outer angle atan2(-m12, m22)
          const double ca = std::cos(handed * limit), sa = std::sin(handed * limit);
          add_roots(-p(1, 2) * ca - p(2, 2) * sa, -q(1, 2) * ca - q(2, 2) * sa, -sm(1, 2) * ca - sm(2, 2) * sa);
        }
        for (const double limit : {min_rad_[first_dof + 1], max_rad_[first_dof + 1]})  // middle angle asin(m02)
          add_roots(p(0, 2), q(0, 2), sm(0, 2) - std::sin(handed * limit));
        for (const double limit : {min_rad_[first_dof + 2], max_rad_[first_dof + 2]}) {  // inner angle atan2(-m01, m00)
          const double cc = std::cos(handed * limit), sc = std::sin(handed * limit);
          add_roots(-p(0, 1) * cc - p(0, 0) * sc, -q(0, 1) * cc - q(0, 0) * sc, -sm(0, 1) * cc - sm(0, 0) * sc);
        }
      };
      limits_of(first_pqs, first_handed_, 0);
      limits_of(wrist_pqs, wrist_handed_, 4);
      std::sort(roots.begin(), roots.begin() + root_count);
      const int arcs = std::max(root_count, 1);
      for (int k = 0; k < arcs; ++k) {
        const double lo = root_count == 0 ? 0.0 : roots[static_cast<std::size_t>(k)];
        const double hi = root_count == 0 ? 2.0 * kPi
                          : k + 1 < root_count ? roots[static_cast<std::size_t>(k + 1)]
                                               : roots[0] + 2.0 * kPi;
        if (hi - lo < 1e-13) continue;
        const Candidate mid = eval(i, phi0 + 0.5 * (lo + hi));
        if (mid.feasible) {
          // The end nearer the current swivel (offset 0 = 2 pi), just inside the arc.
          const double inset = std::min(1e-6, 0.25 * (hi - lo));
          const Candidate end = eval(i, phi0 + (lo < 2.0 * kPi - hi ? lo + inset : hi - inset));
          consider(mid);
          consider(end);
          continue;
        }
        consider(mid);
        if (seed_count < kSeeds) {
          seeds[static_cast<std::size_t>(seed_count++)] = mid;
          continue;
        }
        auto worst = std::max_element(seeds.begin(), seeds.end(), [](const Candidate& x, const Candidate& y) { return better(x, y); });
        if (better(mid, *worst)) *worst = mid;
      }
    }
    if (best.feasible) {
      consider(refine(best, 0.0, kConverged_rad, 40));
    } else {
      for (int k = 0; k < seed_count; ++k) consider(refine(seeds[static_cast<std::size_t>(k)], kSeedStep_rad, kConverged_rad, 50));
    }
  }

  // Clamp (the tolerated excess, or the closest posture when nothing is feasible); report by FK.
  write(best.q);
  return report();
}

}  // namespace veritas::sim
