#include "veritas/sim/physics_world.hpp"

#include <algorithm>
#include <array>
#include <tuple>
#include <mutex>

namespace veritas::sim {

namespace {
void init_ode_once() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  // Each thread that touches ODE needs its data (cheap when already allocated).
  dAllocateODEDataForThread(dAllocateMaskAll);
}
}  // namespace

PhysicsWorld::PhysicsWorld(const Vec3& gravity_m_s2, double time_step_s) : time_step_s_(time_step_s) {
  init_ode_once();
  // QuickStep draws from ODE's one process-wide generator: reset it so that every run with the same
  // inputs follows the same trajectory.
  dRandSetSeed(0);
  world_ = dWorldCreate();
  // A little regularisation (joints and their motors take the world's CFM when they are made): at
  // ODE's double-precision default, 1e-10, the exact (Dantzig LCP) step can meet a vanishing pivot
  // with the gram-light finger bodies ("LCP internal error, s <= 0") and throw a finger.
  dWorldSetCFM(world_, 1e-9);
  dWorldSetGravity(world_, gravity_m_s2.x(), gravity_m_s2.y(), gravity_m_s2.z());
  space_ = dHashSpaceCreate(nullptr);
  contacts_ = dJointGroupCreate(0);
}

PhysicsWorld::~PhysicsWorld() {
  dJointGroupDestroy(contacts_);
  dSpaceDestroy(space_);  // destroys the geoms it holds (cleanup mode is on by default)
  dWorldDestroy(world_);  // and the bodies and joints
}

void PhysicsWorld::set_group(dGeomID geom, CollisionGroup group, int owner) {
  infos_.push_back({group, owner, geom});
  dGeomSetData(geom, &infos_.back());
  bits_stale_ = true;
}

void PhysicsWorld::apply_collision_bits() {
  if (!bits_stale_ && bits_for_ == collision.groups) return;
  constexpr int kGroups = 14;
  for (const GeomInfo& g : infos_) {
    unsigned long collide = 0;
    for (int h = 0; h < kGroups; ++h)
      if (groups_can_collide(g.group, static_cast<CollisionGroup>(h), collision.groups)) collide |= 1ul << h;
    dGeomSetCategoryBits(g.geom, 1ul << static_cast<int>(g.group));
    dGeomSetCollideBits(g.geom, collide);
  }
  bits_for_ = collision.groups;
  bits_stale_ = false;
}

void PhysicsWorld::exclude_pair(int owner_a, int owner_b) { excluded_.insert(std::minmax(owner_a, owner_b)); }

bool PhysicsWorld::touching(dGeomID a, dGeomID b) {
  dContactGeom c;
  return dCollide(a, b, 1, &c, sizeof(dContactGeom)) > 0;
}

dSpaceID PhysicsWorld::avatar_space() {
  if (avatar_space_ == nullptr) avatar_space_ = dSimpleSpaceCreate(space_);  // destroyed with space_
  return avatar_space_;
}

void PhysicsWorld::near_callback(void* data, dGeomID a, dGeomID b) {
  if (dGeomIsSpace(a) || dGeomIsSpace(b)) {  // the avatar's space: its bones against the other geom
    dSpaceCollide2(a, b, data, &PhysicsWorld::near_callback);
    return;
  }
  static_cast<PhysicsWorld*>(data)->collide_pair(a, b);
}

bool PhysicsWorld::candidate(dGeomID a, dGeomID b, const GeomInfo*& ia, const GeomInfo*& ib) const {
  ia = static_cast<const GeomInfo*>(dGeomGetData(a));
  ib = static_cast<const GeomInfo*>(dGeomGetData(b));
  if (ia == nullptr || ib == nullptr) return false;  // not registered: not part of the simulation
  if (ia->owner == ib->owner || excluded_.count(std::minmax(ia->owner, ib->owner))) return false;
  dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
  if (ba == nullptr && bb == nullptr) return false;  // two fixed geoms (§4.1: nothing would move)
  // Bones (or objects) joined by a joint touch at that joint by construction.
  if (ba != nullptr && bb != nullptr && dAreConnectedExcluding(ba, bb, dJointTypeContact)) return false;
  return true;
}

namespace {
bool dynamic_body(dBodyID b) { return b != nullptr && !dBodyIsKinematic(b); }

CollisionPair make_pair(int owner_a, CollisionGroup group_a, int owner_b, CollisionGroup group_b) {
  CollisionPair p;
  if (owner_b < owner_a) {
    std::swap(owner_a, owner_b);
    std::swap(group_a, group_b);
  }
  p.owner_a = owner_a;
  p.owner_b = owner_b;
  p.group_a = group_a;
  p.group_b = group_b;
  return p;
}
}  // namespace

void PhysicsWorld::collide_pair(dGeomID a, dGeomID b) {
  const GeomInfo* ia = nullptr;
  const GeomInfo* ib = nullptr;
  if (!candidate(a, b, ia, ib) || !collision_responds(ia->group, ib->group, collision)) return;
  dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
  // Kinematic bodies (level 1) have infinite mass: between them and static geoms a contact moves
  // nothing, so none is made (the pair still answers collisions()).
  if (!dynamic_body(ba) && !dynamic_body(bb)) return;
  std::array<dContact, 16> cs{};
  const int max = std::min<int>(contact.max_contacts_per_pair, static_cast<int>(cs.size()));
  const int n = dCollide(a, b, max, &cs[0].geom, sizeof(dContact));
  if (n <= 0) return;
  CollisionPair pair = make_pair(ia->owner, ia->group, ib->owner, ib->group);
  pair.contacts = n;
  for (int i = 0; i < n; ++i) {
    dContact& c = cs[static_cast<std::size_t>(i)];
    pair.depth_m = std::max(pair.depth_m, static_cast<double>(c.geom.depth));
    c.surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
    c.surface.mu = contact.friction;
    c.surface.soft_erp = contact.soft_erp;
    c.surface.soft_cfm = contact.soft_cfm;
    dJointAttach(dJointCreateContact(world_, contacts_, &c), ba, bb);
    ++contacts_last_step_;
  }
  step_pairs_.push_back(pair);
}

void PhysicsWorld::query_callback(void* data, dGeomID a, dGeomID b) {
  auto& self = *static_cast<PhysicsWorld*>(data);
  if (dGeomIsSpace(a) || dGeomIsSpace(b)) {
    // A bone asked about (collisions_of) meets its own avatar's space: without avatar_self none of
    // those pairs can collide (groups_can_collide), so the 50 bones are not visited.
    const dGeomID other = dGeomIsSpace(a) ? b : a;
    const bool own_avatar = (a == reinterpret_cast<dGeomID>(self.avatar_space_) || b == reinterpret_cast<dGeomID>(self.avatar_space_)) &&
                            !dGeomIsSpace(other) && dGeomGetSpace(other) == self.avatar_space_;
    if (!own_avatar || self.collision.groups.avatar_self) dSpaceCollide2(a, b, data, &PhysicsWorld::query_callback);
    return;
  }
  const GeomInfo* ia = nullptr;
  const GeomInfo* ib = nullptr;
  if (!self.candidate(a, b, ia, ib)) return;
  bool wanted = false;
  switch (self.query_filter_) {
    case CollisionFilter::Groups: wanted = groups_can_collide(ia->group, ib->group, self.collision.groups); break;
    case CollisionFilter::Avoidance: wanted = collision_avoided(ia->group, ib->group, self.collision); break;
    case CollisionFilter::Response: wanted = collision_responds(ia->group, ib->group, self.collision); break;
  }
  if (!wanted) return;
  std::array<dContactGeom, 8> cs{};
  const int n = dCollide(a, b, static_cast<int>(cs.size()), cs.data(), sizeof(dContactGeom));
  if (n <= 0) return;
  CollisionPair pair = make_pair(ia->owner, ia->group, ib->owner, ib->group);
  pair.contacts = n;
  for (int i = 0; i < n; ++i) pair.depth_m = std::max(pair.depth_m, static_cast<double>(cs[static_cast<std::size_t>(i)].depth));
  self.query_out_->push_back(pair);
}

std::vector<CollisionPair> PhysicsWorld::collisions(CollisionFilter filter) {
  std::vector<CollisionPair> out;
  query_out_ = &out;
  query_filter_ = filter;
  apply_collision_bits();
  dSpaceCollide(space_, this, &PhysicsWorld::query_callback);
  if (avatar_space_ != nullptr && collision.groups.avatar_self) dSpaceCollide(avatar_space_, this, &PhysicsWorld::query_callback);
  query_out_ = nullptr;
  return merge_pairs(std::move(out));
}

std::vector<CollisionPair> PhysicsWorld::collisions_of(std::span<const dGeomID> geoms, CollisionFilter filter) {
  std::vector<CollisionPair> out;
  query_out_ = &out;
  query_filter_ = filter;
  apply_collision_bits();
  for (dGeomID g : geoms) dSpaceCollide2(g, reinterpret_cast<dGeomID>(space_), this, &PhysicsWorld::query_callback);
  query_out_ = nullptr;
  return merge_pairs(std::move(out));
}

std::vector<CollisionPair> PhysicsWorld::merge_pairs(std::vector<CollisionPair> out) {
  // One entry per pair of owners (an owner may have several geoms).
  std::sort(out.begin(), out.end(), [](const CollisionPair& x, const CollisionPair& y) {
    return std::tie(x.owner_a, x.owner_b) < std::tie(y.owner_a, y.owner_b);
  });
  std::vector<CollisionPair> merged;
  for (const CollisionPair& p : out) {
    if (!merged.empty() && merged.back().owner_a == p.owner_a && merged.back().owner_b == p.owner_b) {
      merged.back().contacts += p.contacts;
      merged.back().depth_m = std::max(merged.back().depth_m, p.depth_m);
    } else {
      merged.push_back(p);
    }
  }
  return merged;
}

bool PhysicsWorld::step() {
  contacts_last_step_ = 0;
  step_pairs_.clear();
  apply_collision_bits();
  dSpaceCollide(space_, this, &PhysicsWorld::near_callback);
  if (avatar_space_ != nullptr && collision.groups.avatar_self) dSpaceCollide(avatar_space_, this, &PhysicsWorld::near_callback);
  int ok = 1;
  if (stepper == Stepper::Quick) {
    dWorldSetQuickStepNumIterations(world_, quick_step_iterations);
    ok = dWorldQuickStep(world_, time_step_s_);
  } else {
    ok = dWorldStep(world_, time_step_s_);
  }
  dJointGroupEmpty(contacts_);
  time_s_ += time_step_s_;
  return ok != 0;
}

}  // namespace veritas::sim
