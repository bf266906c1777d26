#pragma once
// One Open Dynamics Engine world for a run (seed §1.3, §3.2.4, §4): bodies, joints, a collision
// space and the contacts of each step, filtered by the collision parameters of §1.5.3 (groups and
// flags, response switches), and collision queries for the planner (avoidance switches) that work
// at level 1 as well, where the bodies are kinematic. Not thread-safe:
// Debian's ODE has no thread-safe collision, so one run owns one world in one thread (DESIGN.md).
#include "veritas/sim/collision_parameters.hpp"
#include "veritas/sim/math.hpp"

#include <ode/ode.h>

#include <deque>
#include <set>
#include <utility>
#include <span>
#include <vector>

namespace veritas::sim {

/// Two registered elements in collision, as seen by a query or by the last step.
struct CollisionPair {
  int owner_a = 0, owner_b = 0;  ///< owner_a < owner_b
  CollisionGroup group_a = CollisionGroup::Null, group_b = CollisionGroup::Null;
  int contacts = 0;        ///< contact points (joints made by the step; points found by a query)
  double depth_m = 0.0;    ///< deepest penetration
};

/// Which collisions a query reports.
enum class CollisionFilter {
  Groups,     ///< every pair the groups' flags let collide
  Avoidance,  ///< the pairs the planner must avoid (collision_avoided)
  Response,   ///< the pairs a level-2 step makes contact forces for (collision_responds)
};

struct ContactParameters {
  double friction = 1.0;       ///< Coulomb mu
  double soft_erp = 0.2;
  double soft_cfm = 1e-5;
  int max_contacts_per_pair = 8;
};

class PhysicsWorld {
 public:
  enum class Stepper { Quick, Exact };  ///< dWorldQuickStep (iterative) or dWorldStep (LCP)

  PhysicsWorld(const Vec3& gravity_m_s2, double time_step_s);
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  dWorldID world() const { return world_; }
  dSpaceID space() const { return space_; }
  /// A space of its own inside space() for an avatar's bones (made on first use): the scene is
  /// collided against it as one box first, and its bones against each other only when the avatar
  /// may collide with itself (collision.groups.avatar_self), so the broad phase does not sort the
  /// 50 bones among themselves at every step.
  dSpaceID avatar_space();
  double time_step_s() const { return time_step_s_; }
  double time_s() const { return time_s_; }

  /// Registers a geom with its collision group; `owner` tells elements apart for exclusions
  /// (an object or a bone index, in a namespace of the caller's choosing).
  void set_group(dGeomID geom, CollisionGroup group, int owner);
  /// The pair of owners never collides (e.g. MoveableCannotCollideWithMoveable, Table 9).
  void exclude_pair(int owner_a, int owner_b);

  CollisionParameters collision;
  ContactParameters contact;
  Stepper stepper = Stepper::Quick;
  /// 20 holds every accuracy test with 18..50 (docs/physics.md); the full avatar's step is about
  /// 40 us plus 4.5 us per iteration on the project's machine.
  int quick_step_iterations = 20;

  /// One world time-step (§1.5.2): collide, add contacts, integrate, clear the contacts.
  /// Returns false when ODE reports a failure (out of memory for the step).
  bool step();
  /// Number of contact joints made in the last step.
  int contacts_last_step() const { return contacts_last_step_; }
  /// The pairs that got contact joints in the last step. Contacts are made only where the response
  /// applies and at least one of the two bodies is dynamic: kinematic bodies (level 1) and static
  /// geoms exchange no forces, they only answer queries.
  const std::vector<CollisionPair>& contact_pairs_last_step() const { return step_pairs_; }

  /// The registered elements in collision now, whatever their bodies' state (kinematic or dynamic),
  /// filtered as asked; pairs of one owner, excluded pairs and bodies joined by a joint never count.
  std::vector<CollisionPair> collisions(CollisionFilter filter = CollisionFilter::Avoidance);
  /// As collisions(), only the pairs with at least one of these geoms (each tested against the
  /// space: dSpaceCollide2), for what a few moving bodies touch without the space's whole pass. A pair
  /// of two listed geoms is found from both sides: its contact points count twice.
  std::vector<CollisionPair> collisions_of(std::span<const dGeomID> geoms, CollisionFilter filter = CollisionFilter::Avoidance);

  /// ODE geoms of two registered elements touch (narrow phase only, no contact joints).
  static bool touching(dGeomID a, dGeomID b);

 private:
  struct GeomInfo { CollisionGroup group; int owner; dGeomID geom; };
  /// ODE's category and collide bits from the groups' flags, so that the broad phase drops the
  /// pairs that can never collide (a bone and its neighbours, the avatar with itself by default).
  void apply_collision_bits();
  static void near_callback(void* data, dGeomID a, dGeomID b);
  static void query_callback(void* data, dGeomID a, dGeomID b);
  void collide_pair(dGeomID a, dGeomID b);
  /// The two geoms' infos when they are registered, of different owners, not excluded and not
  /// joined; nullptr otherwise.
  bool candidate(dGeomID a, dGeomID b, const GeomInfo*& ia, const GeomInfo*& ib) const;

  dWorldID world_ = nullptr;
  dSpaceID space_ = nullptr;
  dSpaceID avatar_space_ = nullptr;
  dJointGroupID contacts_ = nullptr;
  double time_step_s_;
  double time_s_ = 0.0;
  int contacts_last_step_ = 0;
  std::vector<CollisionPair> step_pairs_;
  std::vector<CollisionPair>* query_out_ = nullptr;
  CollisionFilter query_filter_ = CollisionFilter::Avoidance;
  /// One entry per pair of owners (contacts summed, deepest kept).
  static std::vector<CollisionPair> merge_pairs(std::vector<CollisionPair> pairs);
  std::deque<GeomInfo> infos_;  // stable addresses for dGeomSetData
  std::set<std::pair<int, int>> excluded_;
  CollisionFlags bits_for_;  // the flags the geoms' bits were computed for
  bool bits_stale_ = true;
};

}  // namespace veritas::sim
