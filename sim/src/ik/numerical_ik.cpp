// Numerical IK (seed §3.2.3.2-3): damped least squares over position-only end effectors
// (Eq. 12-24), agility factors and comfort angles (Eq. 25), joint limits kept at every step, and
// seeded random restarts.
#include "veritas/sim/numerical_ik.hpp"

#include "veritas/sim/forward_kinematics.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace veritas::sim {

namespace {

// A DoF closer than this to a limit counts as sitting on it (requirement: limits always kept).
constexpr double kOnLimit_rad = 1e-9;
// How often a step is recomputed after removing DoFs that push outward against their limits.
constexpr int kLimitPasses = 3;
// Keeps U + lambda^2 I positive definite even with damping_m = 0 (Eq. 23).
constexpr double kMinDamping2_m2 = 1e-12;
// An attempt has stalled when its best distance has not dropped by kStallRelative within
// kStallWindow iterations.
constexpr int kStallWindow = 10;
// How far inside its range a DoF resting on a limit starts an attempt.
constexpr double kLimitInset_rad = 0.1;
constexpr double kStallRelative = 0.01;

double clamp_to(double angle_rad, double min_rad, double max_rad) {
  return std::min(std::max(angle_rad, min_rad), max_rad);
}

}  // namespace

NumericalIk::NumericalIk(const Skeleton& skeleton, IkChain chain) : skeleton_(&skeleton), chain_(std::move(chain)) {
  const std::size_t joint_count = chain_.joints.size();
  if (joint_count == 0) throw std::invalid_argument("numerical IK: the chain has no joints");
  if (chain_.parent_in_chain.size() != joint_count || chain_.first_dof.size() != joint_count)
    throw std::invalid_argument("numerical IK: malformed chain '" + chain_.name + "' (compile it with compile_ik_chain)");
  if (chain_.effectors.empty()) throw std::invalid_argument("numerical IK: the chain has no effectors");
  if (chain_.dof_count > kMaxDofs || static_cast<int>(chain_.effectors.size()) > kMaxEffectors)
    throw std::invalid_argument("numerical IK: chain '" + chain_.name + "' exceeds " + std::to_string(kMaxDofs) +
                                " DoF or " + std::to_string(kMaxEffectors) + " effectors");

  joints_.resize(joint_count);
  int dof = 0;
  for (std::size_t i = 0; i < joint_count; ++i) {
    const int sj = chain_.joints[i];
    if (sj < 0 || sj >= static_cast<int>(skeleton.joints.size()))
      throw std::invalid_argument("numerical IK: chain joint index out of range");
    const Joint& joint = skeleton.joints[static_cast<std::size_t>(sj)];
    const int parent = chain_.parent_in_chain[i];
    if (parent >= static_cast<int>(i) || chain_.first_dof[i] != dof)
      throw std::invalid_argument("numerical IK: chain '" + chain_.name + "' is not in parents-first order");
    // Only the chain's root may hang from a bone outside the chain (that bone's frame is base_).
    if (parent < 0 && i != 0) throw std::invalid_argument("numerical IK: chain '" + chain_.name + "' has more than one root");
    JointData& jd = joints_[i];
    jd.offset_m = joint.offset_m;
    jd.parent = parent;
    jd.first_dof = dof;
    jd.dof_count = static_cast<int>(joint.dofs.size());
    for (const Dof& d : joint.dofs)
      dofs_.push_back({d.axis, d.min_rad, d.max_rad, d.comfort_rad, d.agility, static_cast<int>(i)});
    dof += jd.dof_count;
  }
  if (dof != chain_.dof_count) throw std::invalid_argument("numerical IK: chain DoF count does not match the skeleton");

  for (std::size_t k = 0; k < chain_.effectors.size(); ++k) {
    const IkChain::Effector& e = chain_.effectors[k];
    if (e.chain_joint < 0 || e.chain_joint >= static_cast<int>(joint_count))
      throw std::invalid_argument("numerical IK: effector '" + e.name + "' is not moved by a chain joint");
    effectors_.push_back({e.offset_m, e.chain_joint});
    // Eq. 20 is zero for joints that do not move the effector: mark the ones that do.
    for (int j = e.chain_joint; j >= 0; j = joints_[static_cast<std::size_t>(j)].parent)
      joints_[static_cast<std::size_t>(j)].effectors_below |= 1u << k;
  }
}

void NumericalIk::chain_fk(const double* angles, Mat3* rotations, Vec3* positions, Vec3* axes, Vec3* effectors) const {
  // Eq. 2-4 on the chain only: T_child = T_parent · P_i · prod_d rot(axis_d, angle_d).
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const JointData& jd = joints_[j];
    const bool from_base = jd.parent < 0;
    const Mat3& parent_rotation = from_base ? base_.linear() : rotations[jd.parent];
    const Vec3& parent_position = from_base ? base_.translation() : positions[jd.parent];
    positions[j] = parent_position + parent_rotation * jd.offset_m;
    Mat3 r = parent_rotation;
    for (int d = 0; d < jd.dof_count; ++d) {
      const int n = jd.first_dof + d;
      const DofData& dd = dofs_[static_cast<std::size_t>(n)];
      axes[n] = r * dd.axis;  // a_n of Eq. 20: after the joint's earlier DoFs
      r = r * Eigen::AngleAxisd(angles[n], dd.axis).toRotationMatrix();
    }
    rotations[j] = r;
  }
  for (std::size_t k = 0; k < effectors_.size(); ++k) {
    const EffectorData& e = effectors_[k];
    effectors[k] = positions[e.chain_joint] + rotations[e.chain_joint] * e.offset_m;
  }
}

void NumericalIk::effector_positions(std::span<const double> angles, std::span<Vec3> out) const {
  if (angles.size() != static_cast<std::size_t>(chain_.dof_count) || out.size() != effectors_.size())
    throw std::invalid_argument("numerical IK: effector_positions needs one angle per chain DoF and one output per effector");
  std::array<Mat3, kMaxDofs> rotations;
  std::array<Vec3, kMaxDofs> positions, axes;
  chain_fk(angles.data(), rotations.data(), positions.data(), axes.data(), out.data());
}

void NumericalIk::gather(const Configuration& configuration, std::span<double> angles) const {
  if (angles.size() != static_cast<std::size_t>(chain_.dof_count) ||
      configuration.dof_angles_rad.size() != static_cast<std::size_t>(skeleton_->dof_count))
    throw std::invalid_argument("numerical IK: gather needs one angle per chain DoF and a whole-body configuration");
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const Joint& joint = skeleton_->joints[static_cast<std::size_t>(chain_.joints[j])];
    for (int d = 0; d < joints_[j].dof_count; ++d)
      angles[static_cast<std::size_t>(joints_[j].first_dof + d)] =
          configuration.dof_angles_rad[static_cast<std::size_t>(joint.first_dof + d)];
  }
}

void NumericalIk::scatter(std::span<const double> angles, Configuration& configuration) const {
  if (angles.size() != static_cast<std::size_t>(chain_.dof_count) ||
      configuration.dof_angles_rad.size() != static_cast<std::size_t>(skeleton_->dof_count))
    throw std::invalid_argument("numerical IK: scatter needs one angle per chain DoF and a whole-body configuration");
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const Joint& joint = skeleton_->joints[static_cast<std::size_t>(chain_.joints[j])];
    for (int d = 0; d < joints_[j].dof_count; ++d)
      configuration.dof_angles_rad[static_cast<std::size_t>(joint.first_dof + d)] =
          angles[static_cast<std::size_t>(joints_[j].first_dof + d)];
  }
}

void NumericalIk::set_base(const Configuration& configuration) const {
  const int parent_bone = skeleton_->joints[static_cast<std::size_t>(chain_.joints.front())].parent_bone;
  base_ = bone_frame(*skeleton_, configuration, parent_bone);
}

double NumericalIk::iterate(std::span<double> angles, std::span<const double> previous, std::span<const Vec3> targets,
                            const NumericalIkOptions& options) const {
  const int dof_count = chain_.dof_count;
  const int effector_count = static_cast<int>(effectors_.size());
  if (angles.size() != static_cast<std::size_t>(dof_count) || previous.size() != angles.size() ||
      targets.size() != effectors_.size())
    throw std::invalid_argument("numerical IK: iterate needs one angle per chain DoF (now and previous) and one target per effector");

  // Everything below lives on the stack with fixed capacities: no heap use per iteration.
  using JacobianMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRows, kMaxDofs>;
  using UMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRows, kMaxRows>;
  using TaskVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows, 1>;
  using DofVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDofs, 1>;
  std::array<Mat3, kMaxDofs> rotations;
  std::array<Vec3, kMaxDofs> positions, axes;
  std::array<Vec3, kMaxEffectors> effectors;
  chain_fk(angles.data(), rotations.data(), positions.data(), axes.data(), effectors.data());

  // Delta E (Eq. 18): per effector towards its target, at most max_step_m (keeps Eq. 18 linear).
  const int rows = 3 * effector_count;
  const double max_step_m = options.max_step_m > 0.0 ? options.max_step_m : std::numeric_limits<double>::infinity();
  TaskVec delta_e(rows);
  double max_distance_m = 0.0;
  for (int k = 0; k < effector_count; ++k) {
    Vec3 d = targets[static_cast<std::size_t>(k)] - effectors[static_cast<std::size_t>(k)];
    const double distance_m = d.norm();
    max_distance_m = std::max(max_distance_m, distance_m);
    if (distance_m > max_step_m) d *= max_step_m / distance_m;
    delta_e.segment<3>(3 * k) = d;
  }

  // Jacobian (Eq. 16, 20-21) with the agility weights of Eq. 25 on its columns.
  JacobianMat jacobian(rows, dof_count);
  DofVec weights(dof_count);
  for (int n = 0; n < dof_count; ++n) {
    const DofData& dd = dofs_[static_cast<std::size_t>(n)];
    const JointData& jd = joints_[static_cast<std::size_t>(dd.chain_joint)];
    // Eq. 25, read with its branches swapped (a project decision): the printed equation applies s_n
    // when the last step moved phi_n towards its comfort angle psi_n, which with s_n < 1 makes a joint
    // slow to come back and leaves it further from comfort, the opposite of Figure 24. Here
    //   c_n = 1    if (phi_n(t) - phi_n(t-1)) (psi_n - phi_n(t-1)) > 0  (last step towards comfort),
    //   c_n = s_n  otherwise (away from comfort, or no previous step as in an attempt's first iteration),
    // so a low-agility joint is reluctant to leave its comfort angle. The weighted column serves both
    // J J^T (Eq. 22) and J^T (Eq. 24), and the step of DoF n is scaled by c_n once more (weighted
    // least norm), so that the effect the step predicts is the effect it has.
    double weight = 1.0;
    if (options.use_agility) {
      const double moved = angles[static_cast<std::size_t>(n)] - previous[static_cast<std::size_t>(n)];
      const double to_comfort = dd.comfort_rad - previous[static_cast<std::size_t>(n)];
      weight = moved * to_comfort > 0.0 ? 1.0 : (std::isfinite(dd.agility) ? std::max(0.0, dd.agility) : 1.0);
    }
    if (!(dd.max_rad > dd.min_rad)) weight = 0.0;  // a DoF with no range of motion cannot move
    weights[n] = weight;
    const Vec3& axis = axes[static_cast<std::size_t>(n)];
    const Vec3& joint_position = positions[static_cast<std::size_t>(dd.chain_joint)];
    for (int k = 0; k < effector_count; ++k) {
      if (jd.effectors_below >> k & 1u)  // Eq. 20: a_n x (e_k - p_n)
        jacobian.block<3, 1>(3 * k, n) = weight * axis.cross(effectors[static_cast<std::size_t>(k)] - joint_position);
      else
        jacobian.block<3, 1>(3 * k, n).setZero();
    }
  }

  // Damped least squares (Eq. 22-24): dPhi = J^T (J J^T + lambda^2 I)^-1 dE. A DoF on a limit whose
  // update points outward is taken out (column zeroed) and the step recomputed, so the others move on.
  const double damping2_m2 = std::isfinite(options.damping_m) ? options.damping_m * options.damping_m : 0.0;
  UMat u(rows, rows);
  TaskVec y(rows);
  DofVec delta_phi(dof_count);
  Eigen::LDLT<UMat> ldlt(rows);
  for (int pass = 0; pass <= kLimitPasses; ++pass) {
    u.noalias() = jacobian.lazyProduct(jacobian.transpose());        // Eq. 22
    u.diagonal().array() += damping2_m2 + kMinDamping2_m2;          // Eq. 23
    ldlt.compute(u);
    y = ldlt.solve(delta_e);
    delta_phi.noalias() = jacobian.transpose().lazyProduct(y);      // Eq. 24
    delta_phi.array() *= weights.array();
    if (pass == kLimitPasses) break;
    bool removed = false;
    for (int n = 0; n < dof_count; ++n) {
      const DofData& dd = dofs_[static_cast<std::size_t>(n)];
      const double a = angles[static_cast<std::size_t>(n)];
      if (delta_phi[n] != 0.0 && ((a <= dd.min_rad + kOnLimit_rad && delta_phi[n] < 0.0) ||
                                  (a >= dd.max_rad - kOnLimit_rad && delta_phi[n] > 0.0))) {
        jacobian.col(n).setZero();
        removed = true;
      }
    }
    if (!removed) break;
  }

  if (delta_phi.allFinite())
    for (int n = 0; n < dof_count; ++n) {
      const DofData& dd = dofs_[static_cast<std::size_t>(n)];
      double& a = angles[static_cast<std::size_t>(n)];
      a = clamp_to(a + delta_phi[n], dd.min_rad, dd.max_rad);
    }
  return max_distance_m;
}

// Targets (or a root transform) that are not finite have no closest posture: solve() then returns
// reached = false, distance_m = std::numeric_limits<double>::max() and leaves the configuration as it
// was. Every other outcome has a finite distance_m.
IkResult NumericalIk::solve(Configuration& configuration, std::span<const Vec3> targets, Rng& rng,
                            const NumericalIkOptions& options) const {
  if (targets.size() != effectors_.size())
    throw std::invalid_argument("numerical IK: chain '" + chain_.name + "' has " + std::to_string(effectors_.size()) +
                                " effectors but " + std::to_string(targets.size()) + " targets were given");
  if (configuration.dof_angles_rad.size() != static_cast<std::size_t>(skeleton_->dof_count))
    throw std::invalid_argument("numerical IK: the configuration does not match the skeleton");

  IkResult result;
  const bool finite_targets = std::all_of(targets.begin(), targets.end(), [](const Vec3& t) { return t.allFinite(); });
  if (finite_targets) set_base(configuration);
  if (!finite_targets || !base_.matrix().allFinite()) {
    result.distance_m = std::numeric_limits<double>::max();
    return result;
  }

  const std::size_t n = static_cast<std::size_t>(chain_.dof_count);
  std::array<double, kMaxDofs> current{}, previous{}, before{}, best{};
  const std::span<double> current_span(current.data(), n);
  gather(configuration, current_span);
  for (std::size_t i = 0; i < n; ++i) {  // start within the range of motion, never from a NaN
    const DofData& dd = dofs_[i];
    if (!std::isfinite(current[i])) current[i] = dd.comfort_rad;
    current[i] = clamp_to(current[i], dd.min_rad, dd.max_rad);
  }

  std::array<Vec3, kMaxEffectors> reached_at;
  const auto distance_of = [&](const std::array<double, kMaxDofs>& angles) {
    effector_positions(std::span<const double>(angles.data(), n), std::span<Vec3>(reached_at.data(), effectors_.size()));
    double d = 0.0;
    for (std::size_t k = 0; k < effectors_.size(); ++k) d = std::max(d, (targets[k] - reached_at[k]).norm());
    return d;
  };

  double best_distance_m = std::numeric_limits<double>::infinity();
  const int max_restarts = std::max(0, options.max_restarts);
  const int max_iterations = std::max(0, options.max_iterations);
  for (int attempt = 0; attempt <= max_restarts; ++attempt) {
    if (attempt == 1) {
      // First restart from the comfort posture: mid-range and away from the straight-limb singularity
      // (a hanging arm cannot shorten its reach to first order), where most stalled attempts start.
      for (std::size_t i = 0; i < n; ++i) current[i] = dofs_[i].comfort_rad;
      ++result.restarts;
    } else if (attempt > 1) {  // random restart: uniform within the range of motion, from the run's Rng
      for (std::size_t i = 0; i < n; ++i)
        current[i] = dofs_[i].max_rad > dofs_[i].min_rad ? rng.uniform(dofs_[i].min_rad, dofs_[i].max_rad) : dofs_[i].min_rad;
      ++result.restarts;
    }
    if (attempt == 0 && distance_of(current) > options.tolerance_m)
      // A DoF resting on a limit (a straight elbow or knee) is a singularity the step cannot leave:
      // start a little inside the range instead.
      for (std::size_t i = 0; i < n; ++i) {
        const double inset = std::min(kLimitInset_rad, 0.1 * (dofs_[i].max_rad - dofs_[i].min_rad));
        current[i] = clamp_to(current[i], dofs_[i].min_rad + inset, dofs_[i].max_rad - inset);
      }
    previous = current;  // no previous step: Eq. 25 weights every column by its agility
    double stall_reference_m = std::numeric_limits<double>::infinity();
    int without_progress = 0;
    bool converged = false;
    for (int it = 0; it < max_iterations; ++it) {
      before = current;
      const double d = iterate(current_span, std::span<const double>(previous.data(), n), targets, options);
      ++result.iterations;
      if (d < best_distance_m) {
        best_distance_m = d;
        best = before;
      }
      if (d <= options.tolerance_m) {
        converged = true;
        break;
      }
      previous = before;
      if (d < stall_reference_m * (1.0 - kStallRelative)) {
        stall_reference_m = d;
        without_progress = 0;
      } else if (++without_progress >= kStallWindow) {
        break;  // stalled: try a random restart
      }
    }
    if (!converged) {  // the posture after the last step has not been measured yet
      const double d = distance_of(current);
      if (d < best_distance_m) {
        best_distance_m = d;
        best = current;
      }
    }
    if (best_distance_m <= options.tolerance_m) break;
  }

  scatter(std::span<const double>(best.data(), n), configuration);
  result.reached = best_distance_m <= options.tolerance_m;
  result.distance_m = best_distance_m;
  return result;
}

}  // namespace veritas::sim
