#include "engines/ode/ode_world.h"

#include <ode/ode.h>

#include <algorithm>
#include <array>
#include <csetjmp>
#include <cstdarg>
#include <cstdlib>
#include <cstdio>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <string>

#include "engines/ode/ode_plan.h"

namespace kpmp {
namespace {

using ode_detail::Plan;

// ---- Process and thread initialisation -------------------------------------------------------

void quietMessage(int, const char*, va_list) {
  // dWorldStep's LCP prints "LCP internal error" notes for degenerate contact sets and recovers;
  // they are not failures (a real blow-up is reported through StepStatus), so keep stderr clean.
}

// An internal assertion of ODE (Debian builds it with them on), e.g. "d[i] != 0" in the LCP
// solver's LDLT update for a degenerate set of contacts between light bodies: ODE's default
// handler aborts the process. While a world steps or collides, the handler jumps back to it
// instead (a C++ exception cannot cross ODE's job dispatcher, which terminates on it); the step
// reports BlownUp, so the planner drops that propagation, and the world is rebuilt from its plan
// before its next state is set: the jump skipped ODE's bookkeeping of that step (its memory
// arena, its job records), which belong to the world and its threading instance.
thread_local std::jmp_buf* tOdeFaultJump = nullptr;

void odeFault(int errnum, const char* format, va_list args) {
  if (tOdeFaultJump) std::longjmp(*tOdeFaultJump, 1);
  // Outside a guarded call: as ODE's own handler does.
  std::fprintf(stderr, "ODE INTERNAL ERROR %d: ", errnum);
  std::vfprintf(stderr, format, args);
  std::fprintf(stderr, "\n");
  std::abort();
}

enum class OdeFault { None, InCollision, InStep };

/// Collides the space (`world` null) or steps the world (`space` null); where ODE failed an
/// internal check, if it did. No object with a destructor lives in this frame: the jump back into
/// it skips nothing of ours. `volatile`: a local changed between setjmp and longjmp is otherwise
/// indeterminate after it.
OdeFault guardedCollideOrStep(dSpaceID space, void* data, dNearCallback* callback, dWorldID world, double dt) {
  std::jmp_buf here;
  std::jmp_buf* const outer = tOdeFaultJump;
  volatile OdeFault phase = space ? OdeFault::InCollision : OdeFault::InStep;
  tOdeFaultJump = &here;
  if (setjmp(here) != 0) {
    tOdeFaultJump = outer;
    return phase;
  }
  if (space) dSpaceCollide(space, data, callback);
  if (world) dWorldStep(world, dt);
  tOdeFaultJump = outer;
  return OdeFault::None;
}

void ensureOdeForThisThread() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetMessageHandler(&quietMessage);
    dSetDebugHandler(&odeFault);
    dSetErrorHandler(&odeFault);
  });
  // ODE keeps per-thread collision data; each thread that touches a world allocates its own once.
  thread_local const bool allocated = dAllocateODEDataForThread(dAllocateMaskAll) != 0;
  if (!allocated) throw Error("ode: dAllocateODEDataForThread failed");
}

// ---- Small conversions -----------------------------------------------------------------------

Vec3 toVec3(const dReal* v) { return Vec3(v[0], v[1], v[2]); }

void toOde(const Quat& q, dQuaternion out) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

bool finite3(const dReal* v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

double norm3(const dReal* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

Vec3 rotate(const dReal* R, const Vec3& v) {
  // ODE stores a 3x4 row-major matrix (the 4th column is padding).
  return Vec3(R[0] * v.x() + R[1] * v.y() + R[2] * v.z(),
              R[4] * v.x() + R[5] * v.y() + R[6] * v.z(),
              R[8] * v.x() + R[9] * v.y() + R[10] * v.z());
}

Error stateError(const std::string& key, const std::string& message) {
  Diagnostic d;
  d.key = key;
  d.message = message;
  return Error(d);
}

// ---- Contact parameters ----------------------------------------------------------------------
//
// Table contacts. The table is an ordinary box geom, so objects fall off its edges. A cylinder
// standing on it drifted sideways when the cylinder-box collider was limited to 4 contact points
// (up to 4.2 mm in 10 s at dt 0.01, 0.8 mm at 0.005, measured with five cylinders of radius 2-6 cm
// at several yaws): with 4 slots it returns a changing, asymmetric subset of the rim points and the
// error-reduction impulses push the cylinder tangentially. With room for 8 points the set stays
// symmetric and the horizontal drift is below 0.1 um in 10 s at dt 0.01 and 0.005, the same as an
// infinite plane (which was tried: the table top as a plane clipped to the table's rectangle; it
// gave no further gain, so the simpler box stays). A 0.1 mm surface layer (resting objects sink
// by about that much, once) and a soft CFM of 1e-6 keep resting contacts from jittering.
constexpr int kMaxContactsPerPair = 8;
constexpr double kContactErp = 0.2;
constexpr double kContactCfm = 1e-6;
constexpr double kSurfaceLayer = 0.0001;   // m of penetration left uncorrected (no jitter)
constexpr double kMaxCorrectingVel = 0.5;  // m/s, bounds the push-out velocity of deep contacts
constexpr double kFingerGain = 20.0;       // 1/s, finger P-controller on the slider motor speed
constexpr double kJointCfm = 1e-9;         // stiff joints (dWorldStep solves them exactly)

class OdeWorld final : public IPhysicsWorld {
 public:
  explicit OdeWorld(std::shared_ptr<const Plan> plan) : plan_(std::move(plan)) {
    ensureOdeForThisThread();
    try {
      build();
      setState(plan_->initial);
    } catch (...) {
      release();
      throw;
    }
  }

  ~OdeWorld() override { release(); }

  void release() {
    if (contactGroup_) dJointGroupDestroy(contactGroup_);
    // A fault inside dSpaceCollide jumped past its unlock: destroying the space, or a body with a
    // geom in it, fails ODE's "locked space" check (an abort), so both are left allocated, one
    // world's memory per such fault (a degenerate shape the scene check now refuses).
    if (space_ && !spaceLocked_) dSpaceDestroy(space_);  // cleanup mode destroys the geoms too
    if (world_ && !spaceLocked_) {
      dWorldSetStepThreadingImplementation(world_, nullptr, nullptr);
      dWorldDestroy(world_);
    }
    // After a fault the threading instance still holds the interrupted step's job records, and
    // freeing it fails ODE's check that none is left (an abort): it is left allocated, a few
    // hundred bytes per fault.
    if (threading_ && !faulted_) dThreadingFreeImplementation(threading_);
    contactGroup_ = nullptr;
    space_ = nullptr;
    spaceLocked_ = false;
    world_ = nullptr;
    threading_ = nullptr;
    // Handles into the destroyed world: build() fills them again.
    groupBody_.clear();
    geoms_.clear();
    arm_.clear();
    fingers_.clear();
  }

  OdeWorld(const OdeWorld&) = delete;
  OdeWorld& operator=(const OdeWorld&) = delete;

  const char* engineName() const override { return "ode"; }
  const SceneDescription& scene() const override { return *plan_->scene; }
  const BodyTable& bodies() const override { return plan_->bodies; }
  const PhysicsOptions& options() const override { return plan_->options; }

  WorldState state() const override;
  void setState(const WorldState& state) override;
  void setJointVelocityCommand(const std::vector<double>& qdot) override;
  StepStatus step() override;
  const std::vector<Contact>& contacts() const override { return contacts_; }
  const std::vector<Contact>& detectContacts() override;
  Pose bodyPose(BodyId id) const override;
  Pose endEffectorPose() const override { return bodyPose(plan_->eeOwner) * plan_->eeLocal; }
  std::unique_ptr<IPhysicsWorld> clone() const override;

 private:
  void build();
  dBodyID odeBodyOf(BodyId id) const {
    const int g = plan_->bodyMap[static_cast<std::size_t>(id)].group;
    return g < 0 ? nullptr : groupBody_[static_cast<std::size_t>(g)];
  }
  BodyState bodyState(BodyId id) const;
  void placeStaticGeoms(BodyId id);
  void checkJointsMatchBodies(const WorldState& s) const;
  static void nearCallback(void* data, dGeomID g1, dGeomID g2);
  void collide(dGeomID g1, dGeomID g2);
  void addContacts(int geomA, int geomB, const dContactGeom* points, int count);
  /// Collides the current poses: contacts_ and the contact joints of the next step. False (and
  /// the world blown up) where ODE failed an internal check.
  bool collideForStep();
  bool checkBlownUp() const;

  std::shared_ptr<const Plan> plan_;
  dWorldID world_ = nullptr;
  dSpaceID space_ = nullptr;
  dJointGroupID contactGroup_ = nullptr;
  dThreadingImplementationID threading_ = nullptr;
  std::vector<dBodyID> groupBody_;  ///< per plan group; null for static groups
  std::vector<dGeomID> geoms_;      ///< plan geom order
  std::vector<dJointID> arm_, fingers_;
  std::vector<Pose> staticPose_;  ///< per BodyId, poses of static bodies
  std::vector<double> command_;
  std::vector<Contact> contacts_;
  std::vector<Contact> startContacts_;  ///< a step's pass at its start poses (after setState)
  bool contactJointsCurrent_ = false;  ///< contactGroup_ holds the joints of the current poses
  double time_ = 0.0;
  bool blownUp_ = false;
  bool faulted_ = false;  ///< ODE failed an internal check: rebuild before the next setState
  bool spaceLocked_ = false;  ///< that check failed inside dSpaceCollide (see release())
  // The state last set, reported by state() until the next step(): ODE holds the centre of mass,
  // so converting back to link frames would differ from what was set in the last bits.
  WorldState restored_;
  bool hasRestored_ = false;
  // dJointGetHingeAngle wraps into (-pi, pi]; the arm's q is continuous (Bullet's, the URDF's
  // limits): the angle nearest the last reported one, which setState and each step() update.
  std::vector<double> qReference_;
  double armAngle(std::size_t i) const;
};

void OdeWorld::build() {
  const Plan& plan = *plan_;
  const SceneDescription& scene = *plan.scene;
  world_ = dWorldCreate();
  dWorldSetGravity(world_, scene.gravity.x(), scene.gravity.y(), scene.gravity.z());
  dWorldSetAutoDisableFlag(world_, 0);
  dWorldSetERP(world_, 0.2);
  dWorldSetCFM(world_, kJointCfm);
  dWorldSetContactSurfaceLayer(world_, kSurfaceLayer);
  dWorldSetContactMaxCorrectingVel(world_, kMaxCorrectingVel);
  // Each world has its own (single-threaded) threading implementation: without it, worlds stepped
  // on two threads at once share ODE's default one and crash.
  threading_ = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(world_, dThreadingImplementationGetFunctions(threading_),
                                       threading_);
  dWorldSetStepIslandsProcessingMaxThreadCount(world_, 1);
  space_ = dSimpleSpaceCreate(nullptr);
  dSpaceSetCleanup(space_, 1);
  contactGroup_ = dJointGroupCreate(0);

  // Bodies, created at the q = 0 configuration so that joint angles read 0 there.
  groupBody_.assign(plan.groups.size(), nullptr);
  for (std::size_t g = 0; g < plan.groups.size(); ++g) {
    const auto& spec = plan.groups[g];
    if (spec.isStatic) continue;
    dBodyID b = dBodyCreate(world_);
    dMass m;
    const Mat3& I = spec.inertia;
    dMassSetParameters(&m, spec.mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2),
                       I(1, 2));
    if (!dMassCheck(&m))
      throw Error("ode: invalid mass or inertia for body '" + plan.bodies[spec.primary].name + "'");
    dBodySetMass(b, &m);
    dBodySetPosition(b, spec.bodyPoseAtZero.position.x(), spec.bodyPoseAtZero.position.y(),
                     spec.bodyPoseAtZero.position.z());
    dQuaternion q;
    toOde(spec.bodyPoseAtZero.orientation, q);
    dBodySetQuaternion(b, q);
    dBodySetAutoDisableFlag(b, 0);
    dBodySetGyroscopicMode(b, 1);
    groupBody_[g] = b;
  }

  // Static poses: table and fixed objects from the scene, static robot links from forward
  // kinematics.
  staticPose_.assign(plan.bodies.size(), Pose());
  for (std::size_t id = 0; id < plan.bodies.size(); ++id)
    staticPose_[id] = plan.initial.bodies[id].pose;

  // Geoms, in plan order; the geom's data is its plan index.
  geoms_.reserve(plan.geoms.size());
  for (std::size_t i = 0; i < plan.geoms.size(); ++i) {
    const auto& spec = plan.geoms[i];
    dGeomID g = nullptr;
    const Shape& s = spec.shape;
    switch (s.type) {
      case ShapeType::Box:
        g = dCreateBox(nullptr, s.size.x(), s.size.y(), s.size.z());
        break;
      case ShapeType::Cylinder:
        g = dCreateCylinder(nullptr, s.radius, s.length);
        break;
      case ShapeType::Sphere:
        g = dCreateSphere(nullptr, s.radius);
        break;
      case ShapeType::Capsule:
        g = dCreateCapsule(nullptr, s.radius, s.length);
        break;
    }
    dGeomSetData(g, reinterpret_cast<void*>(static_cast<std::intptr_t>(i)));
    dBodyID body = odeBodyOf(spec.owner);
    if (body) {
      dGeomSetBody(g, body);
      const Pose offset = plan.bodyMap[static_cast<std::size_t>(spec.owner)].offset * spec.local;
      dGeomSetOffsetPosition(g, offset.position.x(), offset.position.y(), offset.position.z());
      dQuaternion q;
      toOde(offset.orientation, q);
      dGeomSetOffsetQuaternion(g, q);
    }
    geoms_.push_back(g);
    dSpaceAdd(space_, g);
  }
  for (std::size_t id = 0; id < plan.bodies.size(); ++id)
    if (!odeBodyOf(static_cast<BodyId>(id))) placeStaticGeoms(static_cast<BodyId>(id));

  // Joints: child first so positive angles/positions are the child's motion along the axis.
  auto attach = [&](dJointID j, const ode_detail::JointSpec& s) {
    dJointAttach(j, groupBody_[static_cast<std::size_t>(s.childGroup)],
                 groupBody_[static_cast<std::size_t>(s.parentGroup)]);
  };
  for (const auto& s : plan.arm) {
    dJointID j = dJointCreateHinge(world_, nullptr);
    attach(j, s);
    dJointSetHingeAnchor(j, s.anchor.x(), s.anchor.y(), s.anchor.z());
    dJointSetHingeAxis(j, s.axis.x(), s.axis.y(), s.axis.z());
    // ODE's stops only work inside (-pi, pi); wider ranges are left unlimited.
    if (s.limited && s.lower > -M_PI && s.upper < M_PI) {
      dJointSetHingeParam(j, dParamLoStop, s.lower);
      dJointSetHingeParam(j, dParamHiStop, s.upper);
    }
    dJointSetHingeParam(j, dParamFMax, s.effort);
    dJointSetHingeParam(j, dParamVel, 0.0);
    dJointSetHingeParam(j, dParamCFM, kJointCfm);
    arm_.push_back(j);
  }
  for (const auto& s : plan.fingers) {
    dJointID j = dJointCreateSlider(world_, nullptr);
    attach(j, s);
    dJointSetSliderAxis(j, s.axis.x(), s.axis.y(), s.axis.z());
    if (s.limited) {
      dJointSetSliderParam(j, dParamLoStop, s.lower);
      dJointSetSliderParam(j, dParamHiStop, s.upper);
    }
    dJointSetSliderParam(j, dParamFMax, s.effort);
    dJointSetSliderParam(j, dParamVel, 0.0);
    dJointSetSliderParam(j, dParamCFM, kJointCfm);
    fingers_.push_back(j);
  }
  command_.assign(plan.arm.size(), 0.0);
}

void OdeWorld::placeStaticGeoms(BodyId id) {
  const Pose& pose = staticPose_[static_cast<std::size_t>(id)];
  for (std::size_t i = 0; i < plan_->geoms.size(); ++i) {
    if (plan_->geoms[i].owner != id) continue;
    const Pose world = pose * plan_->geoms[i].local;
    dGeomSetPosition(geoms_[i], world.position.x(), world.position.y(), world.position.z());
    dQuaternion q;
    toOde(world.orientation, q);
    dGeomSetQuaternion(geoms_[i], q);
  }
}

BodyState OdeWorld::bodyState(BodyId id) const {
  BodyState s;
  dBodyID b = odeBodyOf(id);
  if (!b) {
    s.pose = staticPose_[static_cast<std::size_t>(id)];
    return s;
  }
  const auto& map = plan_->bodyMap[static_cast<std::size_t>(id)];
  const dReal* p = dBodyGetPosition(b);
  const dReal* q = dBodyGetQuaternion(b);
  const dReal* R = dBodyGetRotation(b);
  const Vec3 arm = rotate(R, map.offset.position);  // COM -> body frame origin, world axes
  s.pose.position = toVec3(p) + arm;
  const Quat qb(q[0], q[1], q[2], q[3]);
  // Primaries keep ODE's raw quaternion bits; rigidly attached links compose their offset.
  s.pose.orientation = map.primary ? qb : Quat(qb * map.offset.orientation);
  const Vec3 w = toVec3(dBodyGetAngularVel(b));
  s.twist.linear = toVec3(dBodyGetLinearVel(b)) + w.cross(arm);
  s.twist.angular = w;
  return s;
}

WorldState OdeWorld::state() const {
  if (hasRestored_) return restored_;
  WorldState s;
  s.time = time_;
  s.q.reserve(arm_.size());
  s.qd.reserve(arm_.size());
  for (dJointID j : arm_) {
    // step() has unwrapped the angles of this pose already (not after a blow-up: read them).
    const std::size_t i = s.q.size();
    s.q.push_back(!blownUp_ && i < qReference_.size() ? qReference_[i] : armAngle(i));
    s.qd.push_back(dJointGetHingeAngleRate(j));
  }
  for (dJointID j : fingers_) {
    s.fingers.push_back(dJointGetSliderPosition(j));
    s.fingersVel.push_back(dJointGetSliderPositionRate(j));
  }
  s.bodies.resize(plan_->bodies.size());
  for (std::size_t id = 0; id < s.bodies.size(); ++id)
    s.bodies[id] = bodyState(static_cast<BodyId>(id));
  return s;
}

void OdeWorld::setState(const WorldState& s) {
  ensureOdeForThisThread();
  if (faulted_) {
    release();  // keeps the faulted threading instance (see release())
    build();
    faulted_ = false;
  }
  const Plan& plan = *plan_;
  const std::size_t n = plan.bodies.size();
  if (s.bodies.size() != n)
    throw stateError("bodies", "state has " + std::to_string(s.bodies.size()) +
                                   " bodies, the world has " + std::to_string(n));
  if (s.q.size() != arm_.size() || s.qd.size() != arm_.size())
    throw stateError("q", "state has " + std::to_string(s.q.size()) + " joint positions and " +
                              std::to_string(s.qd.size()) + " velocities, the robot has " +
                              std::to_string(arm_.size()) + " joints");
  if (s.fingers.size() != fingers_.size() || s.fingersVel.size() != fingers_.size())
    throw stateError("fingers", "state has the wrong number of finger values");
  if (!s.allFinite()) throw stateError("", "state contains NaN or infinite values");
  for (std::size_t id = 0; id < n; ++id)
    if (std::abs(s.bodies[id].pose.orientation.squaredNorm() - 1.0) > 1e-6)
      throw stateError("bodies[" + std::to_string(id) + "].pose",
                       "orientation is not a unit quaternion");

  checkJointsMatchBodies(s);

  // Take every geom out of the space first: while a geom has no space, marking it moved flags it
  // dirty without moving it to the front of the space's list (which is what reorders the space).
  for (dGeomID g : geoms_) dSpaceRemove(space_, g);

  // Static scene bodies (table, fixed objects) take the state's poses; the robot's root is fixed
  // by the scene. Re-placing them also marks their geoms dirty, as the space expects of re-added
  // geoms.
  for (std::size_t id = 0; id < n; ++id) {
    if (plan.bodyMap[id].group >= 0) continue;
    staticPose_[id] = s.bodies[id].pose;
  }
  for (std::size_t id = 0; id < n; ++id)
    if (!odeBodyOf(static_cast<BodyId>(id))) placeStaticGeoms(static_cast<BodyId>(id));

  // Dynamic bodies, through their primary body.
  for (std::size_t id = 0; id < n; ++id) {
    const auto& map = plan.bodyMap[id];
    dBodyID b = odeBodyOf(static_cast<BodyId>(id));
    if (!b || !map.primary) continue;
    const BodyState& bs = s.bodies[id];
    dQuaternion q;
    toOde(bs.pose.orientation, q);
    dMatrix3 R;
    dRfromQ(R, q);
    const Vec3 arm = rotate(R, map.offset.position);
    const Vec3 com = bs.pose.position - arm;
    dBodySetPosition(b, com.x(), com.y(), com.z());
    dBodySetQuaternion(b, q);  // marks the geoms moved, but renormalises: overwrite below
    std::memcpy(const_cast<dReal*>(dBodyGetQuaternion(b)), q, sizeof(dQuaternion));
    std::memcpy(const_cast<dReal*>(dBodyGetRotation(b)), R, sizeof(dMatrix3));
    const Vec3 v = bs.twist.linear - bs.twist.angular.cross(arm);
    dBodySetLinearVel(b, v.x(), v.y(), v.z());
    dBodySetAngularVel(b, bs.twist.angular.x(), bs.twist.angular.y(), bs.twist.angular.z());
    dBodySetForce(b, 0, 0, 0);
    dBodySetTorque(b, 0, 0, 0);
    dBodyEnable(b);
  }

  // Every geom is dirty now; re-adding them in plan order gives the same space list every time.
  for (dGeomID g : geoms_) dSpaceAdd(space_, g);

  dJointGroupEmpty(contactGroup_);
  contactJointsCurrent_ = false;
  contacts_.clear();
  std::fill(command_.begin(), command_.end(), 0.0);
  time_ = s.time;
  blownUp_ = false;
  restored_ = s;
  hasRestored_ = true;
  qReference_ = s.q;
}

// The state's link poses are what setState() applies to the robot; its joint values must describe
// the same configuration (checked by forward kinematics before anything is changed, so a rejected
// state leaves the world untouched). The tolerance is loose on purpose: ODE's joints are
// constraints solved with error reduction, so the link poses of a state produced by step() sit
// off exact forward kinematics by the joint error (measured above 1e-4 m while the arm moves
// fast or pushes), and such states must restore. What it catches is a state whose q and link
// poses describe different configurations.
void OdeWorld::checkJointsMatchBodies(const WorldState& s) const {
  constexpr double kJointErrorTolerance = 2e-2;  // m and rad
  const Plan& plan = *plan_;
  const RobotModel& robot = *plan.scene->robotModel;
  // Forward kinematics takes one finger value for every finger, but an object can push one
  // finger back against its motor (a plan executed in the other engine, a gripper opened to its
  // limit): each link must match the kinematics of one of the state's finger values.
  // (A second forward kinematics only for a finger 0.1 mm or more off the first, far inside the
  // tolerance: setState runs once per propagation.)
  std::vector<std::vector<Pose>> fks;
  fks.push_back(robot.linkPoses(plan.scene->robot.basePose, s.q, s.fingers.empty() ? 0.0 : s.fingers.front()));
  for (std::size_t k = 1; k < s.fingers.size(); ++k)
    if (std::abs(s.fingers[k] - s.fingers.front()) > 1e-4) fks.push_back(robot.linkPoses(plan.scene->robot.basePose, s.q, s.fingers[k]));
  for (std::size_t l = 0; l < fks.front().size(); ++l) {
    const BodyId id = plan.bodies.ofLink(static_cast<int>(l));
    if (id < 0) continue;
    const Pose& p = s.bodies[static_cast<std::size_t>(id)].pose;
    double dp = 0.0;
    double dr = 0.0;
    for (std::size_t k = 0; k < fks.size(); ++k) {
      const double dpk = (p.position - fks[k][l].position).norm();
      const double drk = p.orientation.angularDistance(fks[k][l].orientation);
      if (k == 0 || std::max(dpk, drk) < std::max(dp, dr)) {
        dp = dpk;
        dr = drk;
      }
    }
    if (dp > kJointErrorTolerance || dr > kJointErrorTolerance)
      throw stateError("bodies[" + std::to_string(id) + "]",
                       "pose of link '" + plan.bodies[id].name +
                           "' disagrees with the state's joint positions (by " +
                           std::to_string(dp) + " m, " + std::to_string(dr) + " rad)");
  }
}

void OdeWorld::setJointVelocityCommand(const std::vector<double>& qdot) {
  if (qdot.size() != arm_.size())
    throw stateError("command", "joint velocity command has " + std::to_string(qdot.size()) +
                                    " values, the robot has " + std::to_string(arm_.size()) +
                                    " joints");
  for (std::size_t i = 0; i < qdot.size(); ++i)
    if (!std::isfinite(qdot[i]))
      throw stateError("command[" + std::to_string(i) + "]",
                       "joint velocity command is not finite");
  command_ = qdot;
}

void OdeWorld::nearCallback(void* data, dGeomID g1, dGeomID g2) {
  static_cast<OdeWorld*>(data)->collide(g1, g2);
}

void OdeWorld::collide(dGeomID g1, dGeomID g2) {
  int i1 = static_cast<int>(reinterpret_cast<std::intptr_t>(dGeomGetData(g1)));
  int i2 = static_cast<int>(reinterpret_cast<std::intptr_t>(dGeomGetData(g2)));
  const Plan& plan = *plan_;
  const BodyId a = plan.geoms[static_cast<std::size_t>(i1)].owner;
  const BodyId b = plan.geoms[static_cast<std::size_t>(i2)].owner;
  if (!plan.collides(a, b)) return;
  std::array<dContactGeom, kMaxContactsPerPair> points;
  const int found = dCollide(g1, g2, kMaxContactsPerPair, points.data(), sizeof(dContactGeom));
  addContacts(i1, i2, points.data(), found);
}

void OdeWorld::addContacts(int geomA, int geomB, const dContactGeom* points, int count) {
  if (count <= 0) return;
  const Plan& plan = *plan_;
  const auto& ga = plan.geoms[static_cast<std::size_t>(geomA)];
  const auto& gb = plan.geoms[static_cast<std::size_t>(geomB)];
  dBodyID ba = odeBodyOf(ga.owner);
  dBodyID bb = odeBodyOf(gb.owner);
  dContact c;
  std::memset(&c, 0, sizeof c);
  c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
  c.surface.mu = std::sqrt(ga.friction * gb.friction);  // the contract's pair coefficient
  c.surface.soft_erp = kContactErp;
  c.surface.soft_cfm = kContactCfm;
  const double bounce = ga.restitution * gb.restitution;
  if (bounce > 0.0) {
    c.surface.mode |= dContactBounce;
    c.surface.bounce = bounce;
    c.surface.bounce_vel = 0.05;
  }
  // Contacts are reported with a < b; ODE's normal points into geom A (from B to A).
  const bool swap = ga.owner > gb.owner;
  for (int k = 0; k < count; ++k) {
    c.geom = points[k];
    dJointID j = dJointCreateContact(world_, contactGroup_, &c);
    dJointAttach(j, ba, bb);
    Contact out;
    const Vec3 n = toVec3(points[k].normal);  // from B to A
    const Vec3 p = toVec3(points[k].pos);
    dVector3 va = {0, 0, 0, 0}, vb = {0, 0, 0, 0};
    if (ba) dBodyGetPointVel(ba, p.x(), p.y(), p.z(), va);
    if (bb) dBodyGetPointVel(bb, p.x(), p.y(), p.z(), vb);
    const Vec3 fromAtoB = -n;
    out.a = swap ? gb.owner : ga.owner;
    out.b = swap ? ga.owner : gb.owner;
    out.normal = swap ? n : fromAtoB;
    out.position = p;
    out.depth = std::max(0.0, static_cast<double>(points[k].depth));
    const Vec3 rel = swap ? Vec3(toVec3(va) - toVec3(vb)) : Vec3(toVec3(vb) - toVec3(va));
    out.normalVelocity = rel.dot(out.normal);
    contacts_.push_back(out);
  }
}

bool OdeWorld::checkBlownUp() const {
  const double limit = plan_->options.maxSpeed;
  for (dBodyID b : groupBody_) {
    if (!b) continue;
    const dReal* p = dBodyGetPosition(b);
    const dReal* q = dBodyGetQuaternion(b);
    const dReal* v = dBodyGetLinearVel(b);
    const dReal* w = dBodyGetAngularVel(b);
    if (!finite3(p) || !finite3(v) || !finite3(w) || !std::isfinite(q[0]) || !finite3(q + 1))
      return true;
    if (!(norm3(v) <= limit) || !(norm3(w) <= limit)) return true;
  }
  return false;
}

StepStatus OdeWorld::step() {
  ensureOdeForThisThread();
  // Once values are non-finite, ODE's colliders must not see them again: stay blown up until the
  // next setState().
  if (blownUp_) return StepStatus::BlownUp;
  hasRestored_ = false;
  for (std::size_t i = 0; i < arm_.size(); ++i)
    dJointSetHingeParam(arm_[i], dParamVel, command_[i]);
  const double gain = kFingerGain * plan_->options.motorGain;
  for (std::size_t i = 0; i < fingers_.size(); ++i) {
    const double limit = plan_->fingers[i].velocity > 0.0 ? plan_->fingers[i].velocity : 0.1;
    const double error = plan_->fingerTarget - dJointGetSliderPosition(fingers_[i]);
    dJointSetSliderParam(fingers_[i], dParamVel, std::clamp(gain * error, -limit, limit));
  }
  // The contact joints of the current poses: made by the last step's closing collision pass or
  // by detectContacts, else (after setState) by this one, whose contacts are then reported too
  // (below): no step reported them, and the step is solved with them.
  const bool fromStart = !contactJointsCurrent_;
  if (fromStart) {
    if (!collideForStep()) {
      time_ += plan_->options.timeStep;
      return StepStatus::BlownUp;
    }
    startContacts_.swap(contacts_);
  }
  contactJointsCurrent_ = false;
  if (guardedCollideOrStep(nullptr, nullptr, nullptr, world_, plan_->options.timeStep) != OdeFault::None) {
    faulted_ = blownUp_ = true;
    contacts_.clear();
    time_ += plan_->options.timeStep;
    return StepStatus::BlownUp;
  }
  dJointGroupEmpty(contactGroup_);
  time_ += plan_->options.timeStep;
  blownUp_ = checkBlownUp();
  if (blownUp_) {
    contacts_.clear();
    return StepStatus::BlownUp;
  }
  for (std::size_t i = 0; i < arm_.size() && i < qReference_.size(); ++i) qReference_[i] = armAngle(i);
  // Collide at the poses the step reached: what it reports are the contacts of the state it
  // leaves (as Bullet's step does), so a contact this step made is judged with this step. The
  // joints this pass makes are the ones the next step needs: a run of n steps from setState
  // collides n + 1 times. A fault here blows up a step whose dynamics were fine: its contacts
  // cannot be told, so it cannot be judged.
  if (!collideForStep()) return StepStatus::BlownUp;
  contactJointsCurrent_ = true;
  // The first step after setState also reports the start's contacts of the pairs it leaves
  // apart, as Bullet reports a point its solver pushed on: a drawn start touching the target is
  // judged even where one step separates the two.
  if (fromStart) {
    const std::size_t leaving = contacts_.size();
    for (const Contact& c : startContacts_) {
      bool reported = false;
      for (std::size_t i = 0; i < leaving && !reported; ++i) reported = contacts_[i].a == c.a && contacts_[i].b == c.b;
      if (!reported) contacts_.push_back(c);
    }
  }
  return StepStatus::Ok;
}

bool OdeWorld::collideForStep() {
  contacts_.clear();
  if (guardedCollideOrStep(space_, this, &OdeWorld::nearCallback, nullptr, 0.0) == OdeFault::None) return true;
  faulted_ = blownUp_ = spaceLocked_ = true;
  contacts_.clear();
  return false;
}

double OdeWorld::armAngle(std::size_t i) const {
  const double raw = dJointGetHingeAngle(arm_[i]);
  if (i >= qReference_.size()) return raw;
  // A step turns a joint far less than pi, so the turn count nearest the reference is the one.
  // Within (-pi, pi] the count is 0 and the angle is ODE's to the bit.
  constexpr double kTwoPi = 2.0 * M_PI;
  return raw + kTwoPi * std::round((qReference_[i] - raw) / kTwoPi);
}

const std::vector<Contact>& OdeWorld::detectContacts() {
  ensureOdeForThisThread();
  contacts_.clear();
  if (blownUp_) return contacts_;
  // The near callback records each contact and makes its joint: the joints of these poses, which
  // the next step uses as it would after its own pass (the group is emptied first, so no joint
  // of other poses survives).
  dJointGroupEmpty(contactGroup_);
  contactJointsCurrent_ = false;
  // An empty list would say "no contact": a caller checking a state must not trust it.
  if (!collideForStep()) throw Error("ode: collision detection failed in this state (ODE internal error)");
  contactJointsCurrent_ = true;
  return contacts_;
}

Pose OdeWorld::bodyPose(BodyId id) const {
  if (id < 0 || static_cast<std::size_t>(id) >= plan_->bodies.size())
    throw Error("ode: unknown body id " + std::to_string(id));
  if (hasRestored_) return restored_.bodies[static_cast<std::size_t>(id)].pose;
  return bodyState(id).pose;
}

std::unique_ptr<IPhysicsWorld> OdeWorld::clone() const {
  auto copy = std::make_unique<OdeWorld>(plan_);
  if (blownUp_) {
    // As Bullet's clone: a blown-up state is not restored (a non-finite one cannot be, and one
    // past max_speed would step on as if nothing happened); the clone reports it, and steps
    // blown up, until its next setState.
    copy->restored_ = state();
    copy->hasRestored_ = true;
    copy->time_ = time_;
    copy->blownUp_ = true;
    return copy;
  }
  copy->setState(state());
  copy->command_ = command_;
  return copy;
}

}  // namespace

std::unique_ptr<IPhysicsWorld> makeOdeWorld(SceneHandle scene, const PhysicsOptions& options) {
  return std::make_unique<OdeWorld>(ode_detail::makePlan(std::move(scene), options));
}

}  // namespace kpmp
