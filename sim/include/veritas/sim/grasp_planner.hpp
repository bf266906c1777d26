#pragma once
// The Grasp Module (seed §3.3.3): from a user-defined sphere at an object's point of interest (the
// PoI is its centre, the area of influence its radius), rays cast from the centre to points spread
// over the sphere meet the object's triangle mesh in candidate surface points. Each one is a target
// of the palm: the palm faces the surface, the arm's IK places it, unreachable targets are dropped.
// For each predefined hand configuration (hand_configuration.hpp) the fingers close joint by joint
// until each phalanx touches the surface, never inside it; configurations where a hand body
// penetrates the object are rejected. The rest are scored by the seed's three criteria (palm centre
// near the sphere's centre, an orientation enfolding the object, many finger contacts) and the best
// is returned, or a "no_grasp: ..." reason naming the object and the PoI.
//
// Deterministic: the sphere's points are a Fibonacci lattice, candidates are ordered by their score
// and index, and the one random choice (numerical IK restarts, if a chain uses them) draws from the
// Rng passed in. The planner is immutable after construction (one per thread: the IK solvers keep a
// scratch base frame).
#include "veritas/sim/collision_mesh.hpp"
#include "veritas/sim/configuration.hpp"
#include "veritas/sim/hand_configuration.hpp"
#include "veritas/sim/ik_manager.hpp"
#include "veritas/sim/rng.hpp"
#include "veritas/sim/skeleton.hpp"

#include <optional>
#include <string>
#include <vector>

namespace veritas::sim {

/// The object to grasp: its mesh in the world (collision_mesh.hpp) and the PoI, both named for the
/// failure reason.
struct GraspTarget {
  std::string object;
  std::string poi;
  const CollisionMesh* mesh = nullptr;  ///< must outlive plan()
  Vec3 poi_m = Vec3::Zero();            ///< the sphere of influence's centre (world)
};

struct GraspScoreWeights {
  double placement = 1.0;
  double orientation = 1.0;
  double contacts = 1.0;
};

struct GraspPlannerOptions {
  /// The area of influence; 0: one hand length (wrist to the middle finger's base), so that a PoI on
  /// a handle sees about a palm's width of it.
  double sphere_radius_m = 0.0;
  int ray_count = 64;              ///< points on the sphere (the seed's "density of the points")
  int roll_count = 8;              ///< turns of the hand about the palm normal tried per surface point
  double standoff_m = 0.003;       ///< gap left between the palm and the object when placing the palm
  double contact_tolerance_m = 0.002;      ///< a phalanx closer than this to the surface touches it
  double penetration_tolerance_m = 0.0005; ///< a hand body deeper than this in the object penetrates it
  double closing_step_rad = deg_to_rad(4.0);  ///< keeps a fingertip's step below a phalanx radius
  /// At most this many grasps are closed and scored per hand configuration: the reachable placements
  /// whose hand stays out of the object, the best by placement and orientation first (closing the
  /// fingers is the costly part of the search).
  int closed_candidates_per_configuration = 12;
  GraspScoreWeights weights;
  std::vector<HandConfiguration> configurations = default_hand_configurations();
};

/// A candidate surface point (the seed's Figure 36): where a ray from the sphere's centre first
/// meets the mesh, with the outward normal and the object's thickness behind it (along -normal).
struct SurfacePoint {
  Vec3 point_m = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  double thickness_m = 0.0;
};

/// Rays from `centre_m` to `ray_count` Fibonacci-lattice points of the sphere of `radius_m`; one
/// SurfacePoint per ray that meets the mesh within the sphere (the first hit along it).
std::vector<SurfacePoint> sphere_of_influence_points(const CollisionMesh& mesh, const Vec3& centre_m, double radius_m,
                                                     int ray_count);

struct FingerContact {
  std::string bone;              ///< e.g. "RightIndexFingerB"
  Vec3 point_m = Vec3::Zero();   ///< on the object's surface
  Vec3 normal = Vec3::UnitZ();   ///< the surface's outward normal there
  double clearance_m = 0.0;      ///< phalanx surface to object surface, in [-penetration, contact] tolerance
};

/// The seed's three criteria, each in [0, 1], and their weighted sum.
struct GraspScore {
  double palm_distance_m = 0.0;         ///< palm centre to the sphere's centre
  double placement = 0.0;               ///< 1 - palm_distance / (sphere radius + hand length), at least 0
  double palm_normal_alignment = 0.0;   ///< -(palm normal . surface normal), 1: the palm faces the surface
  /// |wrap axis . object's long axis| for power and hook grasps of an object with a long axis near
  /// the PoI (the direction the surface normals of the sphere's points are all perpendicular to: a
  /// handle's axis, a box's edge), else none.
  std::optional<double> wrap_axis_alignment;
  double orientation = 0.0;             ///< mean of the alignments, each mapped to [0, 1]
  int finger_contacts = 0;              ///< phalanges of the grasping fingers that touch
  double contacts = 0.0;                ///< finger_contacts / phalanges of the grasping fingers
  double total = 0.0;
};

struct Grasp {
  std::string configuration_name;
  GraspType type = GraspType::Power;
  /// The whole body with the arm placed and the fingers closed (all else as the start configuration).
  Configuration configuration;
  Pose3 palm_target = Pose3::Identity();  ///< the arm chain's goal: palm PoI with the hand's axes
  SurfacePoint surface_point;
  double roll_rad = 0.0;
  std::vector<FingerContact> contacts;
  GraspScore score;
};

/// Counts of what the search saw, for the failure reason and the benchmark.
struct GraspSearchStats {
  int surface_points = 0;
  int candidates = 0;      ///< surface points x rolls x configurations
  int unreachable = 0;     ///< IK did not reach the palm target
  int penetrating = 0;     ///< a hand or forearm body inside the object
  int closed = 0;          ///< fingers closed and scored
};

struct GraspPlan {
  std::optional<Grasp> grasp;
  std::string failure;  ///< "no_grasp: ..." when grasp is empty
  GraspSearchStats stats;
};

class GraspPlanner {
 public:
  /// `side`: Left or Right, the hand that grasps; its arm chain is `<side>_arm` of `ik` (the
  /// analytical shoulder-to-palm chain of default_ik_chains()). Throws std::invalid_argument when the
  /// skeleton lacks the hand's bones or `ik` the chain. Keeps references to both.
  GraspPlanner(const Skeleton& skeleton, const IkManager& ik, Side side = Side::Right);

  /// Searches the grasp; `start` gives every joint outside the arm and hand, and the arm's posture the
  /// analytical IK stays closest to. Throws std::invalid_argument for bad options (naming the field).
  GraspPlan plan(const Configuration& start, const GraspTarget& target, Rng& rng,
                 const GraspPlannerOptions& options = {}) const;

  /// The joints a grasp moves (skeleton joint indices, parents first): the arm chain's, then the
  /// fingers' (what a motion towards Grasp::configuration should drive).
  std::vector<int> grasp_joints() const;
  /// How many of grasp_joints() are finger joints (the last ones).
  std::size_t finger_joint_count() const { return 3 * fingers_.size(); }

  double hand_length_m() const { return hand_length_m_; }
  Side side() const { return side_; }

 private:
  struct Phalanx { int bone = -1; int joint = -1; };
  struct Finger { std::string name; std::vector<Phalanx> phalanges; };
  struct Candidate;

  double clearance(const CollisionMesh& mesh, const Pose3& bone_frame, int bone, double cull_m,
                   MeshDistance* closest) const;
  bool penetrates(const CollisionMesh& mesh, const Configuration& configuration, double tolerance_m) const;

  const Skeleton* skeleton_;
  const IkManager* ik_;
  Side side_;
  std::string prefix_;      ///< "Right" or "Left"
  std::string arm_chain_;   ///< "right_arm" or "left_arm"
  int hand_bone_ = -1, lower_arm_bone_ = -1, palm_poi_ = -1;
  std::vector<Finger> fingers_;
  double hand_length_m_ = 0.0;
  Vec3 palm_normal_hand_ = Vec3::UnitY();   ///< the palm PoI's look-at, hand frame
  Vec3 finger_dir_hand_ = -Vec3::UnitZ();   ///< the palm PoI's up, hand frame
  double finger_protrusion_m_ = 0.0;        ///< straight fingers out of the palm surface (>= 0)
};

}  // namespace veritas::sim
