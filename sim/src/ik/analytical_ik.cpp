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
constexpr double kBoundInset_rad = 1e-8;  // refinement bounds: this far inside the feasible arcs
constexpr double kSectorMargin_rad = 1e-8;  // widening of the ranges for the cheap feasibility test (> kRangeTolerance_rad)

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

// First and second derivatives of the raw angles of decompose_xyz's first branch for
// r(phi) with derivatives r1, r2; false at gimbal lock. (The other branch: the middle one negated.)
inline bool euler_derivatives(const Mat3& r, const Mat3& r1, const Mat3& r2, std::array<double, 3>& d1,
                              std::array<double, 3>& d2) {
  const double sb = r(0, 2), cb2 = 1.0 - sb * sb;
  if (!(cb2 > 1e-18)) return false;
  const double cb = std::sqrt(cb2);
  // atan2(y, x)' = (x y' - y x') / (x^2 + y^2); and its derivative.
  const auto atan2_d = [](double x, double y, double x1, double y1, double x2, double y2, double& a1, double& a2) {
    const double inv = 1.0 / (x * x + y * y);
    a1 = (x * y1 - y * x1) * inv;
    a2 = ((x * y2 - y * x2) - 2.0 * a1 * (x * x1 + y * y1)) * inv;
  };
  atan2_d(r(2, 2), -r(1, 2), r1(2, 2), -r1(1, 2), r2(2, 2), -r2(1, 2), d1[0], d2[0]);
  d1[1] = r1(0, 2) / cb;  // asin(m02)' ; cb b'' - sb b'^2 = m02''
  d2[1] = (r2(0, 2) + sb * d1[1] * d1[1]) / cb;
  atan2_d(r(0, 0), -r(0, 1), r1(0, 0), -r1(0, 1), r2(0, 0), -r2(0, 1), d1[2], d2[2]);
  return std::isfinite(d1[0] + d2[0] + d1[2] + d2[2]);
}

// joint_rotation (configuration.cpp) inlined: the product of the DoF rotations (Eq. 4).
inline Mat3 joint_rotation_inline(const Joint& joint, std::span<const double> angles_rad) {
  Mat3 r = Eigen::AngleAxisd(angles_rad[0], joint.dofs[0].axis).toRotationMatrix();
  for (std::size_t d = 1; d < joint.dofs.size(); ++d) r = r * Eigen::AngleAxisd(angles_rad[d], joint.dofs[d].axis).toRotationMatrix();
  return r;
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
  // B1^T R1(phi) B1 = cos(phi) P + sin(phi) Q + S, and the wrist group w1 (.)^T w2 likewise:
  // {P, Q, S} of the first joint and of the wrist, so that a swivel costs one sincos.
  std::array<Mat3, 3> first_pqs{}, wrist_pqs{};
};

struct AnalyticalIk::Candidate {
  std::array<double, 7> q{};
  double cost = 0.0;       ///< squared distance (rad^2) to the current chain angles
  double violation = 0.0;  ///< weighted range-of-motion excess (rad)
  bool feasible = false;
  double swivel_rad = 0.0;
  int flexion = 0;
  // Feasible candidates evaluated with derivatives: the cost's first and second derivative along
  // the swivel (halved) and the Gauss-Newton curvature sum (dq/dphi)^2; `derivative` false when undefined.
  bool derivative = false;
  double grad = 0.0, curvature = 0.0, jj = 0.0;
  double cos_swivel = 1.0, sin_swivel = 0.0;
  std::array<std::size_t, 2> branch{};  ///< Euler branch taken for the first joint and the wrist
  // Swivel interval known to be feasible around it (from the closed-form arcs); infinite if unknown.
  double bound_lo_rad = -std::numeric_limits<double>::infinity(), bound_hi_rad = std::numeric_limits<double>::infinity();
  int arc = -1;  ///< the closed-form arc it was taken from (step 2), -1 otherwise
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
// Gauss-Newton terms of the squared angle distance to `current` along the swivel, with dq/dphi
// taken from two nearby candidates: jj = sum (dq/dphi)^2, jr = sum (dq/dphi)(q - current).
template <class C, class A>
void secant_terms(const C& at, const C& other, const A& current, double& jj, double& jr) {
  const double dphi = other.swivel_rad - at.swivel_rad;
  for (std::size_t k = 0; k < 7; ++k) {
    const double j = (other.q[k] - at.q[k]) / dphi;
    jj += j * j;
    jr += j * (at.q[k] - current[k]);
  }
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

  for (std::size_t g = 0; g < 6; ++g) {
    const std::size_t dof = g < 3 ? g : g + 1;
    const double handed = g < 3 ? first_handed_ : wrist_handed_;
    const double lo = handed > 0 ? min_rad_[dof] : -max_rad_[dof], hi = handed > 0 ? max_rad_[dof] : -min_rad_[dof];
    Sector& sec = sector_[g];
    sec.full = hi - lo + 2.0 * kSectorMargin_rad >= 2.0 * kPi;
    sec.wide = hi - lo + 2.0 * kSectorMargin_rad > kPi;
    sec.cos_lo = std::cos(lo - kSectorMargin_rad);
    sec.sin_lo = std::sin(lo - kSectorMargin_rad);
    sec.cos_hi = std::cos(hi + kSectorMargin_rad);
    sec.sin_hi = std::sin(hi + kSectorMargin_rad);
    for (std::size_t side = 0; side < 2; ++side) {
      const double limit = handed * (side == 0 ? min_rad_[dof] : max_rad_[dof]);
      limit_cos_[g][side] = std::cos(limit);
      limit_sin_[g][side] = std::sin(limit);
    }
  }

  for (int b = joint_[0]->parent_bone; b != skeleton.root_bone();) {
    const int j = skeleton.bones[static_cast<std::size_t>(b)].parent_joint;
    base_joints_.insert(base_joints_.begin(), j);
    b = skeleton.joints[static_cast<std::size_t>(j)].parent_bone;
  }
}

// Whether some Euler branch of the group (first joint or wrist, in its basis) may have all three
// angles within the (widened) range: a conservative test without transcendental functions.
bool AnalyticalIk::may_be_feasible(const Mat3& m, std::size_t first_sector) const {
  const double sb = m(0, 2), cb2 = 1.0 - sb * sb;
  if (!(cb2 > 1e-18)) return true;  // gimbal lock (or NaN): let the full evaluation decide
  const double cb = std::sqrt(cb2);
  const auto in = [&](std::size_t g, double x, double y) {  // the direction of (x, y) within sector g
    const Sector& sec = sector_[first_sector + g];
    if (sec.full) return true;
    const bool after_lo = sec.cos_lo * y - sec.sin_lo * x >= 0.0, before_hi = x * sec.sin_hi - y * sec.cos_hi >= 0.0;
    return sec.wide ? after_lo || before_hi : after_lo && before_hi;
  };
  const double ax = m(2, 2), ay = -m(1, 2), cx = m(0, 0), cy = -m(0, 1);
  return (in(0, ax, ay) && in(1, cb, sb) && in(2, cx, cy)) || (in(0, -ax, -ay) && in(1, -cb, sb) && in(2, -cx, -cy));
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
    child.linear() = f.linear() * (joint.dofs.empty() ? Mat3::Identity() : joint_rotation_inline(joint, configuration.joint_angles(joint)));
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
    child.linear() = f.linear() * joint_rotation_inline(*joint, configuration.joint_angles(*joint));
    f = child;
  }
  f.translation() = f * effector_m_;
  return f;
}

AnalyticalIk::Candidate AnalyticalIk::evaluate(const Flexion& flexion, int flexion_index, double swivel_rad,
                                               const std::array<double, 7>& current) const {
  const double cs = std::cos(swivel_rad), sn = std::sin(swivel_rad);
  const Mat3 r1 = cs * flexion.first_pqs[0] + sn * flexion.first_pqs[1] + flexion.first_pqs[2];  // B1^T R1 B1
  const Mat3 rw = cs * flexion.wrist_pqs[0] + sn * flexion.wrist_pqs[1] + flexion.wrist_pqs[2];  // wrist, in Bw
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
  c.cos_swivel = cs;
  c.sin_swivel = sn;
  std::array<std::size_t, 2>& branch = c.branch;
  const auto group = [&](const std::array<std::array<double, 3>, 2>& branches, std::size_t first_dof, double weight,
                         std::size_t& chosen) {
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
        chosen = b;
      }
    }
    for (std::size_t i = 0; i < 3; ++i) c.q[first_dof + i] = best_q[i];
    c.cost += best.cost;
    c.violation += best.violation;
    return best.excess_max;
  };
  const double e1 = group(first, 0, kFirstWeight, branch[0]);
  const double e2 = group(wrist, 4, 1.0, branch[1]);
  c.feasible = std::max(e1, e2) <= kRangeTolerance_rad;
  return c;
}

// The cost's derivatives along the swivel at a candidate (its branches fixed).
void AnalyticalIk::differentiate(const Flexion& flexion, Candidate& c, const std::array<double, 7>& current) const {
  c.jj = c.grad = c.curvature = 0.0;
  c.derivative = false;
  if (!c.feasible) return;
  const double cs = c.cos_swivel, sn = c.sin_swivel;
  const Mat3 r1 = cs * flexion.first_pqs[0] + sn * flexion.first_pqs[1] + flexion.first_pqs[2];
  const Mat3 rw = cs * flexion.wrist_pqs[0] + sn * flexion.wrist_pqs[1] + flexion.wrist_pqs[2];
  const std::array<std::size_t, 2>& branch = c.branch;
  {
    // d/dphi (cos P + sin Q + S) = -sin P + cos Q; d2/dphi2 = -(cos P + sin Q).
    bool ok = true;
    for (std::size_t g = 0; g < 2 && ok; ++g) {
      const std::array<Mat3, 3>& pqs = g == 0 ? flexion.first_pqs : flexion.wrist_pqs;
      const Mat3 m1 = cs * pqs[1] - sn * pqs[0];
      const Mat3 m2 = pqs[2] - (g == 0 ? r1 : rw);
      std::array<double, 3> d1{}, d2{};
      ok = euler_derivatives(g == 0 ? r1 : rw, m1, m2, d1, d2);
      const double handed = g == 0 ? first_handed_ : wrist_handed_;
      const double sign_mid = branch[g] == 0 ? 1.0 : -1.0;
      for (std::size_t i = 0; i < 3; ++i) {
        const std::size_t k = g == 0 ? i : 4 + i;
        const double s1 = handed * (i == 1 ? sign_mid : 1.0);
        const double q1 = s1 * d1[i], q2 = s1 * d2[i], r = c.q[k] - current[k];
        c.jj += q1 * q1;
        c.grad += r * q1;
        c.curvature += q1 * q1 + r * q2;
      }
    }
    c.derivative = ok;
  }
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
  const Mat3 r1_current = joint_rotation_inline(*joint_[0], std::span<const double>(current.data(), 3));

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
    const Mat3 mm = f.m * f.m.transpose();
    Mat3 cross;
    cross << 0, -f.m.z(), f.m.y(), f.m.z(), 0, -f.m.x(), -f.m.y(), f.m.x(), 0;
    f.first_pqs = {(Mat3::Identity() - mm) * f.q1, cross * f.q1, mm * f.q1};
    for (std::size_t k = 0; k < 3; ++k) f.wrist_pqs[k] = f.w1 * f.first_pqs[k].transpose() * f.w2;
  }

  const auto eval = [&](int flexion, double swivel_rad) {
    return evaluate(flexions[static_cast<std::size_t>(flexion)], flexion, swivel_rad, current);
  };
  // Local search along the swivel on the squared angle distance to the current posture, among
  // feasible swivels: the step is halved until it improves, which also converges onto a range
  // boundary. dq/dphi is analytic (a finite difference at gimbal lock). `newton`: Newton steps
  // (Gauss-Newton where the curvature is not positive), within the candidate's known feasible
  // interval. Otherwise the Gauss-Newton steps of the posture's own swivel search: the derivative
  // at the start, then secants through the last two iterates, a fresh derivative when they fail.
  const auto refine_feasible = [&](Candidate at, double tolerance_rad, int budget, bool newton) {
    const Flexion& flexion = flexions[static_cast<std::size_t>(at.flexion)];
    bool differentiated = false;  // at's derivatives: computed only when a step needs them
    Candidate previous;
    bool secant = false;
    while (budget > 0) {
      double step = 0.0;
      if (!secant && !differentiated) {
        differentiate(flexion, at, current);
        differentiated = true;
      }
      if (secant || !at.derivative) {
        const Candidate* other = &previous;
        Candidate probe;
        if (!secant) {
          probe = eval(at.flexion, at.swivel_rad + kFiniteStep_rad);
          --budget;
          other = &probe;
        }
        double jj = 0.0, jr = 0.0;
        secant_terms(at, *other, current, jj, jr);
        if (!(jj > 1e-12)) {
          if (!secant) break;
          secant = false;
          continue;
        }
        step = -jr / jj;
      } else {
        if (!(at.jj > 1e-12)) break;
        step = newton && at.curvature > 1e-3 * at.jj ? -at.grad / at.curvature : -at.grad / at.jj;
      }
      step = std::clamp(step, -kMaxNewtonStep_rad, kMaxNewtonStep_rad);
      step = std::clamp(step, at.bound_lo_rad - at.swivel_rad, at.bound_hi_rad - at.swivel_rad);
      bool improved = false;
      for (; std::abs(step) >= tolerance_rad && budget > 0; step *= 0.5) {
        Candidate trial = eval(at.flexion, at.swivel_rad + step);
        --budget;
        if (better(trial, at)) {
          differentiated = false;
          trial.bound_lo_rad = at.bound_lo_rad;
          trial.bound_hi_rad = at.bound_hi_rad;
          previous = at;
          at = trial;
          improved = true;
          break;
        }
      }
      if (newton) {
        if (!improved) break;
        continue;
      }
      if (!improved && !secant) break;
      secant = improved;  // a failed secant step is retried with a fresh derivative
    }
    return at;
  };
  // Local search along the swivel: Gauss-Newton on the squared angle distance to the current
  // posture when feasible (derivative dq/dphi by a finite difference, then by secants; the step is
  // halved until it improves, which also converges onto a range boundary); a shrinking pattern
  // search on the range excess when not feasible.
  const auto refine = [&](Candidate at, double pattern_step_rad, double tolerance_rad, int budget) {
    double h = pattern_step_rad;
    Candidate before_move;
    int moved = 0;  // the last pattern step: +1 to the right, -1 to the left, 0 none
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
        double jj = 0.0, jr = 0.0;
        secant_terms(at, *other, current, jj, jr);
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
        // After a move by h the point h back is the previous iterate: evaluated already.
        const Candidate l = moved == 1 ? before_move : eval(at.flexion, at.swivel_rad - h);
        const Candidate r = moved == -1 ? before_move : eval(at.flexion, at.swivel_rad + h);
        budget -= 2;
        const bool right = !better(l, r);
        const Candidate& m = right ? r : l;
        if (better(m, at)) {
          before_move = at;
          moved = right ? 1 : -1;
          at = m;
        } else {
          h *= 0.5;
          moved = 0;
        }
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
    consider(c.feasible ? refine_feasible(c, kQuickTolerance_rad, 12, false) : c);
  }

  // 2. Otherwise the feasible swivel arcs in closed form (after Tolani et al.): in the Euler bases every
  //    matrix element of the first joint and of the wrist group is A cos(phi) + B sin(phi) + C, so
  //    each angle meets each of its limits where such an expression vanishes. Between consecutive
  //    roots feasibility does not change: one swivel per arc tells. The nearest end (to the current
  //    swivel) of each feasible arc, then the local search from the best. Nothing feasible: the local
  //    search on the range excess from the arcs of least excess (the closest posture).
  //    Speed: a conservative test without transcendental functions (may_be_feasible, at the arc's
  //    midpoint in closed form) skips the arcs that cannot be feasible; only if none is feasible are
  //    all arcs evaluated (for the seeds). The local search from the best is Newton with analytic
  //    derivatives, bounded by the run of feasible arcs around it, so it stops on a range boundary
  //    without halving its way there.
  if (!best.feasible) {
    constexpr int kMaxRoots = 24;  // 6 angles x 2 limits x 2 roots
    constexpr int kSeeds = 3;
    std::array<Candidate, kSeeds> seeds;
    int seed_count = 0;
    // Limit crossings as offsets t in [0, 2 pi) from the current swivel, with the unit vector
    // (cos, sin) of their swivel (in closed form: no sincos for the arcs' midpoints).
    struct Root {
      double t = 0.0, c = 1.0, s = 0.0;
    };
    std::array<std::array<Root, kMaxRoots>, 2> all_roots{};
    std::array<int, 2> root_counts{};
    std::array<std::array<bool, kMaxRoots>, 2> arc_feasible{};  // pass 1: the arc (or a negligible one) is feasible
    for (int i = 0; i < theta_count; ++i) {
      const Flexion& f = flexions[static_cast<std::size_t>(i)];
      const double phi0 = f.swivel_current_rad;
      const std::array<Mat3, 3>& first_pqs = f.first_pqs;
      const std::array<Mat3, 3>& wrist_pqs = f.wrist_pqs;
      std::array<Root, kMaxRoots>& roots = all_roots[static_cast<std::size_t>(i)];
      int root_count = 0;
      const auto add_roots = [&](double a, double b, double c) {  // a cos + b sin + c = 0
        const double r = std::sqrt(a * a + b * b);
        if (!(r > 1e-14) || std::abs(c) > r) return;
        const double ch = std::clamp(-c / r, -1.0, 1.0), sh = std::sqrt(std::max(0.0, 1.0 - ch * ch));
        const double ca = a / r, sa = b / r;
        const double base_phi = std::atan2(b, a), half = std::acos(ch);
        for (const double sign : {1.0, -1.0})
          if (root_count < kMaxRoots) {
            double t = base_phi + sign * half - phi0;  // as an offset in [0, 2 pi) from phi0
            while (t < 0.0) t += 2.0 * kPi;
            while (t >= 2.0 * kPi) t -= 2.0 * kPi;
            roots[static_cast<std::size_t>(root_count++)] = {t, ca * ch - sign * sa * sh, sa * ch + sign * ca * sh};
          }
      };
      const auto limits_of = [&](const std::array<Mat3, 3>& pqs, std::size_t g0) {
        const Mat3 &p = pqs[0], &q = pqs[1], &sm = pqs[2];
        for (std::size_t side = 0; side < 2; ++side) {  // outer angle atan2(-m12, m22)
          const double ca = limit_cos_[g0][side], sa = limit_sin_[g0][side];
          add_roots(-p(1, 2) * ca - p(2, 2) * sa, -q(1, 2) * ca - q(2, 2) * sa, -sm(1, 2) * ca - sm(2, 2) * sa);
        }
        for (std::size_t side = 0; side < 2; ++side)  // middle angle asin(m02)
          add_roots(p(0, 2), q(0, 2), sm(0, 2) - limit_sin_[g0 + 1][side]);
        for (std::size_t side = 0; side < 2; ++side) {  // inner angle atan2(-m01, m00)
          const double cc = limit_cos_[g0 + 2][side], sc = limit_sin_[g0 + 2][side];
          add_roots(-p(0, 1) * cc - p(0, 0) * sc, -q(0, 1) * cc - q(0, 0) * sc, -sm(0, 1) * cc - sm(0, 0) * sc);
        }
      };
      limits_of(first_pqs, 0);
      limits_of(wrist_pqs, 3);
      std::sort(roots.begin(), roots.begin() + root_count, [](const Root& x, const Root& y) { return x.t < y.t; });
      root_counts[static_cast<std::size_t>(i)] = root_count;
    }
    // Arcs of one flexion; with `prefilter`, only those that pass the cheap feasibility test are evaluated.
    const auto scan = [&](int i, bool prefilter) {
      const Flexion& f = flexions[static_cast<std::size_t>(i)];
      const double phi0 = f.swivel_current_rad;
      const std::array<Root, kMaxRoots>& roots = all_roots[static_cast<std::size_t>(i)];
      const int root_count = root_counts[static_cast<std::size_t>(i)];
      const int arcs = std::max(root_count, 1);
      for (int k = 0; k < arcs; ++k) {
        const double lo = root_count == 0 ? 0.0 : roots[static_cast<std::size_t>(k)].t;
        const double hi = root_count == 0 ? 2.0 * kPi
                          : k + 1 < root_count ? roots[static_cast<std::size_t>(k + 1)].t
                                               : roots[0].t + 2.0 * kPi;
        arc_feasible[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] = hi - lo < 1e-13;
        if (hi - lo < 1e-13) continue;
        const double phi_mid = phi0 + 0.5 * (lo + hi);
        if (prefilter) {
          // The midpoint's (cos, sin): the bisector of the ends' unit vectors.
          double cs = 0.0, sn = 0.0;
          if (root_count == 0) {
            cs = -std::cos(phi0);
            sn = -std::sin(phi0);
          } else {
            const Root& a = roots[static_cast<std::size_t>(k)];
            const Root& b = roots[static_cast<std::size_t>(k + 1 < root_count ? k + 1 : 0)];
            cs = a.c + b.c;
            sn = a.s + b.s;
            const double norm2 = cs * cs + sn * sn;
            if (!(norm2 > 1e-12)) {  // a half circle: a quarter turn from its start
              cs = -a.s;
              sn = a.c;
            } else {
              const double inv = (hi - lo > kPi ? -1.0 : 1.0) / std::sqrt(norm2);
              cs *= inv;
              sn *= inv;
            }
          }
          const Mat3 r1 = cs * f.first_pqs[0] + sn * f.first_pqs[1] + f.first_pqs[2];
          if (!may_be_feasible(r1, 0)) continue;
          const Mat3 rw = cs * f.wrist_pqs[0] + sn * f.wrist_pqs[1] + f.wrist_pqs[2];
          if (!may_be_feasible(rw, 3)) continue;
        }
        Candidate mid = eval(i, phi_mid);
        if (mid.feasible) {
          arc_feasible[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] = true;
          // The end nearer the current swivel (offset 0 = 2 pi), just inside the arc.
          const double inset = std::min(1e-6, 0.25 * (hi - lo));
          Candidate end = eval(i, phi0 + (lo < 2.0 * kPi - hi ? lo + inset : hi - inset));
          mid.arc = end.arc = k;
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
    };
    // The infeasible arcs matter only when no arc is feasible: then all of them, for the seeds.
    const Candidate before = best;
    for (int i = 0; i < theta_count; ++i) scan(i, true);
    if (!best.feasible) {
      best = before;
      seed_count = 0;
      for (int i = 0; i < theta_count; ++i) scan(i, false);
    }
    if (best.feasible) {
      if (best.arc >= 0) {  // the run of feasible arcs around it bounds the search
        const std::size_t i = static_cast<std::size_t>(best.flexion);
        const int n = root_counts[i];
        const std::array<Root, kMaxRoots>& roots = all_roots[i];
        const auto arc_lo = [&](int k) { return roots[static_cast<std::size_t>(k)].t; };
        const auto arc_hi = [&](int k) { return k + 1 < n ? roots[static_cast<std::size_t>(k + 1)].t : roots[0].t + 2.0 * kPi; };
        double lo = arc_lo(best.arc), hi = arc_hi(best.arc);
        int covered = 1;
        for (int k = best.arc; covered < n && arc_feasible[i][static_cast<std::size_t>((k + 1) % n)]; ++covered) {
          k = (k + 1) % n;
          hi += arc_hi(k) - arc_lo(k);
        }
        for (int k = best.arc; covered < n && arc_feasible[i][static_cast<std::size_t>((k + n - 1) % n)]; ++covered) {
          k = (k + n - 1) % n;
          lo -= arc_hi(k) - arc_lo(k);
        }
        if (covered < n) {
          const double phi0 = flexions[i].swivel_current_rad;
          const double inset = std::min(kBoundInset_rad, 0.25 * (hi - lo));
          best.bound_lo_rad = std::min(phi0 + lo + inset, best.swivel_rad);
          best.bound_hi_rad = std::max(phi0 + hi - inset, best.swivel_rad);
        }
      }
      consider(refine_feasible(best, kConverged_rad, 40, true));
    } else {
      for (int k = 0; k < seed_count; ++k) consider(refine(seeds[static_cast<std::size_t>(k)], kSeedStep_rad, kConverged_rad, 50));
    }
  }

  // Clamp (the tolerated excess, or the closest posture when nothing is feasible); report by FK.
  write(best.q);
  return report();
}

}  // namespace veritas::sim
