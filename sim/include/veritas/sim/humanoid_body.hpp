#pragma once
// The humanoid in the Open Dynamics Engine (seed §3.2.1, §3.2.4, §1.5.1): one rigid body per bone,
// one ODE joint per skeleton joint with angular motors and range-of-motion stops, torque limits of
// Eq. 1, inverse dynamics (Eq. 29-33), forward dynamics (Eq. 26-27), anti-gravity (Eq. 28),
// measured joint torques, a fixed root, bone-object attachments (ball joints) and level-1 kinematic
// bodies.
//
// Model and run state: the Skeleton (immutable) describes the body; a HumanoidBody is one run's
// bodies and joints in one PhysicsWorld, which must outlive it.
//
// Design (see humanoid_body.cpp for details):
//  - Root folding: the massless RootBone gets no body. The Pelvis is the ODE root body and
//    LowerTorso hangs on it by one 3-DoF ball joint whose relative rotation is
//    R_Pelvis_joint(q_p)^T * R_LowerTorso_joint(q_l). The Pelvis_joint angles q_p are carried by
//    the root: they are frozen at the last set_configuration() and read back unchanged, so the
//    root orientation read back is R_pelvis * R_Pelvis_joint(q_p)^T (exact round trip).
//    50 bodies for the 51 bones.
//  - 1 DoF -> dHinge, 2 DoF -> dUniversal (their own motors), 3 DoF -> dBall plus a user-mode
//    dAMotor on three orthonormal axes of the parent bone (the drive). Ranges of motion: one more
//    user-mode dAMotor per joint with no motor, on the DoF axes, whose angles (ODE's hinge and
//    universal angles, the Eq. 4 decomposition for 3 DoF) are set before every step; stops engage
//    ahead of a crossing and stay engaged while pressed (ODE's own stops chatter and, on a powered
//    joint, apply fmax as an explicit torque, which the gram-light finger bones cannot take).
//  - Inverse dynamics: Eq. 30 (per-DoF angle difference / dt) for 1- and 2-DoF joints; the
//    quaternion form Eq. 31-33 for 3-DoF joints (free of the Euler singularity at 90 deg shoulder
//    abduction, inside its range). Every motor axis is bounded by the joint's tau_max (Eq. 1).
//  - Self-collision (when the flags allow it): bones of different groups that overlap in the zero
//    posture are excluded pairs, neighbours by construction (the neck and the upper arms).
//  - No allocation per step; one step of the avatar costs ~10 us here besides ODE's QuickStep.
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/forward_kinematics.hpp"
#include "veritas/sim/physics_world.hpp"
#include "veritas/sim/simulation_level.hpp"
#include "veritas/sim/skeleton.hpp"

#include <ode/ode.h>

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <cstdint>
#include <span>
#include <vector>

namespace veritas::sim {

/// Outcome of a step: a failing step never throws (§1.5: a run reports, it does not crash).
enum class BodyStatus { Ok, PhysicsInstability };
inline constexpr const char* kPhysicsInstability = "physics_instability";

struct HumanoidBodyOptions {
  SimulationLevel level = SimulationLevel::Dynamic;
  bool fixed_root = false;    ///< seated avatars: the Pelvis fixed to the world
  bool anti_gravity = false;  ///< Eq. 28 on every body
  int owner_id_base = 1000;   ///< PhysicsWorld owner id of bone b is owner_id_base + b
  /// Inverse-dynamics target speeds are capped (rad/s): a large posture error is then closed over
  /// several steps instead of being demanded within one.
  double max_target_speed_rad_s = 30.0;
  /// Armature-like floor on every body's principal moments of inertia (kg m^2), added isotropically
  /// about the centre of mass; masses and centres of mass are unchanged. Only the finger phalanges
  /// (3e-8..2.4e-6 kg m^2) lie below the default: it stands for the reflected inertia of their
  /// tendon drive (forearm muscle and tendon, ~0.03 kg at a ~1-2 cm moment arm) and conditions the
  /// iterative solver (docs/physics.md). 0 keeps the bones' own inertia.
  double min_principal_inertia_kgm2 = 1e-5;
  /// Each motor's limit follows the torque-velocity relation (joint_strength.hpp): tau_max while the
  /// joint holds or gives way, less the faster it turns the way it pushes. false: tau_max always.
  bool torque_velocity = true;
  /// A limb that rests (a sub-tree of the skeleton whose joints' targets do not change, settled on
  /// them, touching nothing, no object attached, its hold within the motors' tau_max) is stepped as one
  /// rigid body with the bone it hangs on: the fingers of a hand that does not grasp, a seated driver's
  /// legs, the arm that does not act, the head when nothing looks. Their joints' constraint rows leave
  /// the solver until a target changes, a contact begins or the hold needs more than the limit
  /// (docs/physics.md, "Resting limbs"). false: every joint in the solver at every step.
  bool weld_resting_limbs = true;
  // Instability thresholds (checked after every step).
  double max_linear_speed_m_s = 50.0;
  double max_angular_speed_rad_s = 200.0;
  double max_joint_separation_m = 0.03;
};

/// What a joint applies to its child bone: force (N) and torque (N·m) about the joint centre.
struct JointWrench {
  Vec3 force_n = Vec3::Zero();
  Vec3 torque_nm = Vec3::Zero();
};

class HumanoidBody {
 public:
  HumanoidBody(const Skeleton& skeleton, const Configuration& configuration, PhysicsWorld& world,
               const HumanoidBodyOptions& options = {});
  ~HumanoidBody();
  HumanoidBody(const HumanoidBody&) = delete;
  HumanoidBody& operator=(const HumanoidBody&) = delete;

  const Skeleton& skeleton() const { return skeleton_; }
  PhysicsWorld& world() const { return world_; }
  /// Bodies made (50: every bone but the massless RootBone).
  int body_count() const;
  dBodyID body(int bone) const { return bones_[static_cast<std::size_t>(bone)].body; }  ///< nullptr for RootBone
  dGeomID geom(int bone) const { return bones_[static_cast<std::size_t>(bone)].geom; }
  int owner_id(int bone) const { return options_.owner_id_base + bone; }
  /// The ODE joint of a skeleton joint (hinge, universal or ball; nullptr for Pelvis_joint).
  dJointID ode_joint(int joint) const { return joints_[static_cast<std::size_t>(joint)].main; }
  double total_mass_kg() const;

  // --- levels (§1.5.1) ---
  SimulationLevel level() const { return level_; }
  /// Level 1: every body kinematic (follows set_configuration exactly, still collides), joints off.
  /// Level 2: dynamic bodies, joints and motors on.
  void set_level(SimulationLevel level);

  // --- configuration ---
  /// Moves every body to its forward-kinematics pose, zero velocities; the motors' target becomes
  /// this configuration; attached objects move along keeping their relative transforms.
  void set_configuration(const Configuration& configuration);
  /// The same with its forward kinematics already computed (pose = forward_kinematics(configuration)).
  void set_configuration(const Configuration& configuration, const BodyPose& pose);
  /// Planning's collision queries (level 1): moves only the bodies of `bones` to their `frames`
  /// (world bone frames, one per skeleton bone), zero velocities, and leaves every other body, the
  /// joints and the motors' target alone. False, with nothing moved, at level 2 or while an object
  /// is attached (then set_configuration must move it along).
  bool pose_bones(std::span<const int> bones, const std::vector<Pose3>& frames);
  /// Changes whenever any body is posed or stepped: a caller that posed only some bones knows the
  /// others are still where it left them while this is what it was after its own posing.
  std::uint64_t pose_stamp() const { return pose_stamp_; }
  /// The configuration the bodies are in: root transform (Pelvis frame · R_Pelvis_joint(q_p)^T) and
  /// every DoF angle (per-joint decomposition of the relative rotations, Eq. 4).
  void read_configuration(Configuration& out) const;
  Configuration configuration() const;
  /// World frame of a bone (origin at its joint), from its body.
  Pose3 bone_frame(int bone) const;

  // --- root ---
  void fix_root();
  void release_root();
  bool root_fixed() const { return root_joint_ != nullptr; }
  /// A driven root (level 2 walking, which has no balance controller): the Pelvis becomes a
  /// kinematic body that moves to the root pose given (as Configuration::root_position_m and
  /// root_orientation) over the next step. Its velocities are set so that the joints and contacts
  /// of the step see it move, and after the step it is placed exactly there; the rest of the body
  /// stays dynamic. Replaces a fixed root; the driven root carries what the legs do not.
  void drive_root(const Vec3& root_position_m, const Quat& root_orientation);
  bool root_driven() const { return root_driven_; }

  // --- torque limits (Eq. 1) ---
  double max_torque_nm(int joint) const { return max_torque_nm_[static_cast<std::size_t>(joint)]; }
  void set_max_torque_nm(int joint, double torque_nm);
  /// A limp joint's motors apply no torque (its stops still hold).
  void set_limp(int joint, bool limp);
  void set_all_limp(bool limp);
  /// How much of its motors' limit (this step's, after the torque-velocity factor) a joint used in
  /// the last step: the largest |torque along a motor axis| / its limit; >= 1 saturated.
  double motor_load_ratio(int joint) const;
  /// A DoF of the joint is held at its range-of-motion stop (its motors may push into it: a joint
  /// stopped by its range, not its strength).
  bool at_stop(int joint) const;

  // --- inverse dynamics (Eq. 29-33) ---
  /// The posture to reach at the end of the next step (C(t+1) from the interpolation). Stays the
  /// target until replaced, so a reached posture is held. Angles are clamped to the range of motion.
  void set_target(const Configuration& next);
  const Configuration& target() const { return target_; }
  /// Geodesic angle (rad) between the current and the target relative rotation of a joint.
  double joint_error_rad(int joint, const Configuration& goal) const;
  /// Largest joint_error_rad over the driven joints (all but Pelvis_joint, which the root carries).
  double max_joint_error_rad(const Configuration& goal, int* worst_joint = nullptr) const;

  // --- forward dynamics (Eq. 26-27) ---
  /// Adds a torque (N·m, in the joint frame = parent bone axes) that the joint applies to its child
  /// and, reacting, to its parent, for the next step. ODE solves Eq. 26-27 (I a = tau, m a = f).
  void add_joint_torque(int joint, const Vec3& torque_nm_joint_frame);
  /// Adds a torque about one DoF's current axis.
  void add_dof_torque(int joint, int dof, double torque_nm);

  // --- anti-gravity (Eq. 28) ---
  void set_anti_gravity(bool on) { options_.anti_gravity = on; }
  bool anti_gravity() const { return options_.anti_gravity; }

  // --- measured torques ---
  /// What the joint applied to its child in the last step (world axes, torque about the joint
  /// centre). Pelvis_joint: the fixed root's wrench on the Pelvis (zero with a free root).
  JointWrench measured_wrench(int joint) const;
  /// measured_wrench(joint).torque_nm in the joint frame (parent bone axes).
  Vec3 measured_torque_joint_frame_nm(int joint) const;

  // --- attachments (§5.2.2 AttachBoneToMoveable) ---
  /// Links the bone to the object. Ball (§5.2.2): a ball joint at `anchor_m` (world; default: the
  /// object's centre of mass): their relative translation at that point is kept, their relative
  /// orientation is free. Weld: the relative transform is kept (a load gripped in the hand).
  /// Level 1 moves attached objects rigidly with the bone.
  enum class AttachmentKind { Ball, Weld };
  void attach_bone_to(int bone, dBodyID object, std::optional<Vec3> anchor_m = std::nullopt, AttachmentKind kind = AttachmentKind::Ball);
  void detach_bone(int bone);
  void detach_all();
  bool is_attached(int bone) const;

  // --- resting limbs (docs/physics.md) ---
  /// The joint is welded now: its child rides rigidly on its parent's body. Its measured wrench is
  /// then what holds its distal part on the moving parent (Newton-Euler of the rigid sub-tree), and
  /// its angles stay as they were at the weld.
  bool joint_welded(int joint) const;
  int welded_joint_count() const;
  /// Every finger joint of this hand bone is welded (always false for a bone that is no hand).
  bool fingers_welded(int hand_bone) const;
  /// Constraint rows the avatar's enabled joints give ODE's solver in a step as things stand (ODE's
  /// per-joint counts: ball 3, universal 4, hinge 5, fixed 6, plus one per powered motor axis and per
  /// engaged stop); contacts come on top (3 rows each with friction).
  int solver_rows() const;

  // --- stepping ---
  /// Applies what a step needs (anti-gravity forces, motor targets of Eq. 30/33, stop angles).
  void before_step();
  /// Checks the state: NaN, exploding velocities or a joint torn apart -> PhysicsInstability.
  BodyStatus after_step();
  /// before_step, PhysicsWorld::step, after_step; refuses to step once unstable.
  BodyStatus step();
  BodyStatus status() const { return status_; }
  /// "physics_instability" once the status is PhysicsInstability.
  std::optional<std::string> failure() const;
  /// Human-readable cause of the instability (bone or joint and quantity).
  const std::string& instability_detail() const { return instability_detail_; }

 private:
  enum class Kind { Root, Hinge, Universal, Ball };
  struct BoneBody {
    dBodyID body = nullptr;
    dGeomID geom = nullptr;
  };
  struct JointBody {
    Kind kind = Kind::Root;
    int joint = -1;
    int parent_bone = -1;  // the body's bone (Pelvis for LowerTorso_joint)
    int child_bone = -1;
    dJointID main = nullptr;   // hinge, universal or ball
    dJointID drive = nullptr;  // 3 DoF: user AMotor on the parent's axes
    dJointID stops = nullptr;  // 3 DoF: user AMotor on the DoF axes
    std::array<dJointFeedback, 3> feedback{};
    Mat3 prefix = Mat3::Identity();  // DoF rotation = prefix * R_parent^T R_child (Pelvis fold)
    Vec3 anchor_in_parent_m = Vec3::Zero();  // joint centre in the parent bone's frame
    std::array<double, 3> angles{};  // last decomposition (3 DoF: branch continuity)
    std::array<int, 3> stop_latch{};  // per DoF: +1 / -1 while pressed against the upper / lower stop
    Vec3 lever_m = Vec3::Zero();     // child CoM -> joint centre (world) at the last before_step
    bool limp = false;
    bool welded = false;  // its child rides on its parent's body: disabled, its feedback filled by limb_weld.cpp
    std::array<double, 3> motor_fmax_nm{};  // per motor axis, as last set
  };
  struct Attachment {
    int bone = -1;
    dBodyID object = nullptr;
    dJointID joint = nullptr;
    Pose3 object_in_bone = Pose3::Identity();
    Vec3 anchor_in_bone_m = Vec3::Zero();  // a ball's anchor
  };

  void build_bodies(const Configuration& zero);
  void build_joints();
  void apply_configuration(const Configuration& configuration);  // frames_scratch_ holds its FK
  void exclude_pairs_touching_at_rest();
  void apply_motor_limits(JointBody& jb);
  void apply_torque_velocity(JointBody& jb);
  int motor_axes(const JointBody& jb, std::array<Vec3, 3>& axes) const;  // world; returns how many
  Mat3 body_rotation(int bone) const;
  Mat3 dof_rotation(const JointBody& jb) const;
  double clamped_joint_error_rad(const JointBody& jb, const Configuration& clamped_goal) const;  // current Eq. 4 rotation of the joint
  void update_ball_angles(JointBody& jb, const Mat3& dof_rotation);
  void set_stop_angle(JointBody& jb, int dof, double angle_rad, double rate_rad_s);
  void decompose_joint(const JointBody& jb, const Mat3& dof_rotation, std::array<double, 3>& io) const;
  void set_pose_from_frames(const std::vector<Pose3>& frames);
  void pose_body(std::size_t bone, const Pose3& frame);
  void place_attachments();
  void flag_instability(std::string detail);
  void set_geom_offset(std::size_t bone);  // the bone's geom on its own body at its shape pose

  void update_pelvis_root_offset();

  // Resting limbs (limb_weld.cpp): per bone the bone whose body carries it (its carrier).
  void init_welds();
  void update_welds();  // before_step: split what must move, weld what rests
  void wanted_from_resting();  // resting_ (per joint) -> wanted_ (per bone)
  void apply_carriers();       // carrier_ := wanted_, keeping the bones' poses and momentum
  void split_welds_at(std::span<const int> joints, std::span<const int> bones);  // those joints jointed, those bones on their own bodies
  void unweld_all();
  void carry_welded_bones();             // carried bodies follow their carriers; welded joints' held wrenches
  void split_touched_and_overloaded();   // after_step: a contact or a hold beyond the joint's strength
  void reanchor(const JointBody& jb);

  const Skeleton& skeleton_;
  PhysicsWorld& world_;
  HumanoidBodyOptions options_;
  SimulationLevel level_ = SimulationLevel::Dynamic;
  int pelvis_bone_ = -1;
  int pelvis_joint_ = -1;
  int lower_torso_joint_ = -1;
  std::vector<BoneBody> bones_;
  std::vector<Vec3> body_origin_in_bone_m_;  // the ODE body's origin (its centre of mass) in the bone frame
  std::vector<int> carrier_;          // per bone: itself while on its own body, else the bone whose body carries it
  std::vector<Pose3> in_carrier_;     // per carried bone: its frame in its carrier's bone frame
  std::vector<dMass> own_mass_;       // per bone: its body's mass as built (bone axes, about its CoM)
  std::vector<std::vector<int>> child_joints_;  // per bone: the joints that hang on it
  std::vector<int> still_steps_;      // per joint: steps in a row with its DoF targets unchanged
  std::vector<double> last_targets_rad_;  // per DoF: its target at the last check
  std::vector<int> untouched_steps_;  // per bone: steps since its geom's last contact
  std::vector<char> hold_off_;        // per joint: a torque was added to it for the coming step
  std::vector<char> resting_, marked_, attached_;  // scratch: per joint, per bone, per bone
  std::vector<int> wanted_;                         // scratch: per bone, the carrier to be
  std::vector<Pose3> frame_;                        // scratch per bone: its frame
  std::vector<Vec3> com_, velocity_, angular_, force_, torque_;  // scratch per bone
  std::vector<Vec3> velocity_before_, angular_before_;  // per carrier: its velocities before the step
  std::vector<Vec3> wrench_force_, wrench_torque_;      // scratch per welded joint: what it holds
  bool any_welded_ = false;
  std::vector<JointBody> joints_;  // one per skeleton joint, same index
  std::vector<double> max_torque_nm_;
  std::vector<double> pelvis_angles_rad_;  // q_p frozen in the root
  Vec3 pelvis_root_offset_m_ = Vec3::Zero();  // root point from the Pelvis CoM, Pelvis axes
  Configuration target_;
  dJointID root_joint_ = nullptr;
  bool root_driven_ = false;
  Vec3 driven_com_m_ = Vec3::Zero();  // the Pelvis's centre of mass and orientation after the step
  Quat driven_orientation_ = Quat::Identity();
  dJointFeedback root_feedback_{};
  std::vector<std::unique_ptr<Attachment>> attachments_;
  std::vector<Pose3> frames_scratch_;
  std::uint64_t pose_stamp_ = 0;
  BodyStatus status_ = BodyStatus::Ok;
  std::string instability_detail_;
};

}  // namespace veritas::sim
