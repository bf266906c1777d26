#include "veritas/sim/physics_world.hpp"

#include <array>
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
  infos_.push_back({group, owner});
  dGeomSetData(geom, &infos_.back());
}

void PhysicsWorld::exclude_pair(int owner_a, int owner_b) { excluded_.insert(std::minmax(owner_a, owner_b)); }

bool PhysicsWorld::touching(dGeomID a, dGeomID b) {
  dContactGeom c;
  return dCollide(a, b, 1, &c, sizeof(dContactGeom)) > 0;
}

void PhysicsWorld::near_callback(void* data, dGeomID a, dGeomID b) { static_cast<PhysicsWorld*>(data)->collide_pair(a, b); }

void PhysicsWorld::collide_pair(dGeomID a, dGeomID b) {
  const auto* ia = static_cast<const GeomInfo*>(dGeomGetData(a));
  const auto* ib = static_cast<const GeomInfo*>(dGeomGetData(b));
  if (ia == nullptr || ib == nullptr) return;  // not registered: not part of the simulation
  if (!groups_can_collide(ia->group, ib->group, flags)) return;
  if (ia->owner == ib->owner || excluded_.count(std::minmax(ia->owner, ib->owner))) return;
  dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
  if (ba == nullptr && bb == nullptr) return;
  // Bones (or objects) joined by a joint touch at that joint by construction.
  if (ba != nullptr && bb != nullptr && dAreConnectedExcluding(ba, bb, dJointTypeContact)) return;
  std::array<dContact, 16> cs{};
  const int max = std::min<int>(contact.max_contacts_per_pair, static_cast<int>(cs.size()));
  const int n = dCollide(a, b, max, &cs[0].geom, sizeof(dContact));
  for (int i = 0; i < n; ++i) {
    dContact& c = cs[static_cast<std::size_t>(i)];
    c.surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
    c.surface.mu = contact.friction;
    c.surface.soft_erp = contact.soft_erp;
    c.surface.soft_cfm = contact.soft_cfm;
    dJointAttach(dJointCreateContact(world_, contacts_, &c), ba, bb);
    ++contacts_last_step_;
  }
}

bool PhysicsWorld::step() {
  contacts_last_step_ = 0;
  dSpaceCollide(space_, this, &PhysicsWorld::near_callback);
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
