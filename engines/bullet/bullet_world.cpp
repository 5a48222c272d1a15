// The Bullet backend: state, stepping and contacts (construction is in bullet_build.cpp).
//
// Restore policy (why every manifold is emptied in setState): a WorldState is engine-neutral, so
// it cannot carry Bullet's persistent contact points and their warm-start impulses. Keeping the
// manifolds of whatever ran before would make the next steps depend on that history; writing back
// points saved with a state would need an engine-private side channel keyed on the state and would
// still not cover states built elsewhere (perturbed by the planner, loaded from a file, or from
// another engine). Emptying them costs well under a microsecond and makes the steps after
// setState(s) a function of s alone; the multipoint perturbation (ObjectMultipointCreateFunc)
// rebuilds an object's full contact patch in the first step, so a restored resting scene stays at
// rest. The overlapping
// pair cache is kept: with m_deterministicOverlappingPairs pairs are processed, and non-empty
// manifolds reach the solver, in proxy-id order, so stale pairs (their manifolds are empty) change
// nothing.
#include "engines/bullet/bullet_world.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "engines/bullet/bullet_world_impl.h"

namespace kpmp {

std::unique_ptr<IPhysicsWorld> makeBulletWorld(SceneHandle scene, const PhysicsOptions& options) {
  return std::make_unique<bullet::BulletWorld>(std::move(scene), options);
}

namespace bullet {
namespace {

void checkOptions(const PhysicsOptions& o) {
  std::vector<Diagnostic> problems;
  auto bad = [&](const char* key, const std::string& message) {
    Diagnostic d;
    d.key = std::string("physics.") + key;
    d.message = message;
    problems.push_back(d);
  };
  if (!(o.timeStep > 0.0) || !std::isfinite(o.timeStep))
    bad("time_step", "must be a positive number of seconds, got " + std::to_string(o.timeStep));
  if (o.solverIterations < 1)
    bad("solver_iterations", "must be at least 1, got " + std::to_string(o.solverIterations));
  if (!(o.maxSpeed > 0.0))
    bad("max_speed", "must be positive, got " + std::to_string(o.maxSpeed));
  if (!(o.motorGain > 0.0) || !std::isfinite(o.motorGain))
    bad("motor_gain", "must be positive, got " + std::to_string(o.motorGain));
  if (!problems.empty()) throw Error(problems);
}

}  // namespace

BulletWorld::BulletWorld(SceneHandle scene, const PhysicsOptions& options)
    : scene_(scene ? std::move(scene) : throw Error("bullet: no scene given")),
      options_(options),
      bodies_(*scene_) {
  checkOptions(options_);
  if (!scene_->robotModel) throw Error("bullet: scene '" + scene_->name + "' has no robot model");
  buildWorld();
  buildObjects();
  buildArm();
  const std::size_t n = armLinks_.size();
  linkOmega_.resize(n);
  linkVel_.resize(n);
  worldToLocal_.resize(static_cast<int>(n));
  localOrigin_.resize(static_cast<int>(n));
  comTwist_.resize(bodies_.size());
  comPosition_.resize(bodies_.size());
  command_.assign(scene_->robotModel->dof(), 0.0);
  setState(initialState(*scene_, bodies_));
}

BulletWorld::~BulletWorld() {
  // The world unregisters its objects from the broadphase on destruction: it goes first, while
  // every object, the dispatcher and the broadphase are still alive.
  world_.reset();
}

void BulletWorld::validateState(const WorldState& s) const {
  const RobotModel& robot = *scene_->robotModel;
  std::vector<Diagnostic> problems;
  auto bad = [&](const std::string& key, const std::string& message) {
    Diagnostic d;
    d.key = key;
    d.message = message;
    problems.push_back(d);
  };
  auto size = [&](const char* key, std::size_t got, std::size_t want) {
    if (got != want)
      bad(key, "has " + std::to_string(got) + " entries, the world needs " + std::to_string(want));
  };
  size("q", s.q.size(), robot.dof());
  size("qd", s.qd.size(), robot.dof());
  size("fingers", s.fingers.size(), robot.fingerJoints().size());
  size("fingersVel", s.fingersVel.size(), robot.fingerJoints().size());
  size("bodies", s.bodies.size(), bodies_.size());
  if (!s.allFinite()) bad("state", "contains a non-finite number");
  for (std::size_t i = 0; i < s.bodies.size() && i < bodies_.size(); ++i) {
    const double norm = s.bodies[i].pose.orientation.norm();
    if (!(std::abs(norm - 1.0) < 1e-6))
      bad("bodies[" + std::to_string(i) + "].pose.orientation",
          "'" + bodies_[static_cast<BodyId>(i)].name + "' has a quaternion of norm " +
              std::to_string(norm) + ", not a unit quaternion");
  }
  if (!problems.empty()) throw Error(problems);
}

void BulletWorld::restoreArm(const WorldState& s) {
  for (const ArmLink& link : armLinks_) {
    if (link.btLink < 0) continue;
    double q = 0.0;
    double qd = 0.0;
    if (link.armIndex >= 0) {
      q = s.q[static_cast<std::size_t>(link.armIndex)];
      qd = s.qd[static_cast<std::size_t>(link.armIndex)];
    } else if (link.fingerIndex >= 0) {
      q = s.fingers[static_cast<std::size_t>(link.fingerIndex)];
      qd = s.fingersVel[static_cast<std::size_t>(link.fingerIndex)];
    } else {
      continue;  // fixed joint
    }
    arm_->setJointPos(link.btLink, q);
    arm_->setJointVel(link.btLink, qd);
    arm_->getLink(link.btLink).m_jointPos_interpolate[0] = q;
  }
  const btTransform base = toBt(scene_->robot.basePose * armLinks_[0].comInLink);
  arm_->setBaseWorldTransform(base);
  arm_->setInterpolateBaseWorldTransform(base);
  arm_->setBaseVel(btVector3(0, 0, 0));
  arm_->setBaseOmega(btVector3(0, 0, 0));
  arm_->clearForcesAndTorques();
  arm_->clearConstraintForces();
  // setJointPos refreshed each link's parent-relative cache; propagate it to the link colliders
  // (current and interpolated transforms), which is what collision detection reads.
  arm_->updateCollisionObjectWorldTransforms(worldToLocal_, localOrigin_);
  arm_->updateCollisionObjectInterpolationWorldTransforms(worldToLocal_, localOrigin_);
  for (const auto& collider : colliders_) {
    collider->setInterpolationWorldTransform(collider->getWorldTransform());
    collider->setInterpolationLinearVelocity(btVector3(0, 0, 0));
    collider->setInterpolationAngularVelocity(btVector3(0, 0, 0));
    collider->setHitFraction(1.0);
    world_->updateSingleAabb(collider.get());
  }
}

void BulletWorld::restoreObjects(const WorldState& s) {
  for (std::size_t id = 0; id < rigidBodies_.size(); ++id) {
    btRigidBody* body = rigidBodies_[id].get();
    const BodyState& b = s.bodies[id];
    const btTransform pose = toBt(b.pose);  // object frame = shape centre = centre of mass
    const bool isStatic = bodies_[static_cast<BodyId>(id)].isStatic;
    const btVector3 v = isStatic ? btVector3(0, 0, 0) : toBt(b.twist.linear);
    const btVector3 w = isStatic ? btVector3(0, 0, 0) : toBt(b.twist.angular);
    body->setLinearVelocity(v);
    body->setAngularVelocity(w);
    body->setCenterOfMassTransform(pose);  // also the interpolation transform and inertia
    body->setInterpolationWorldTransform(pose);
    body->setInterpolationLinearVelocity(v);
    body->setInterpolationAngularVelocity(w);
    body->clearForces();
    body->setHitFraction(1.0);
    body->setDeactivationTime(0.0);
    world_->updateSingleAabb(body);
  }
}

void BulletWorld::clearContactCaches() {
  world_->discardCollision();
  // Empties every persistent manifold (points, warm-start impulses, cached friction directions);
  // the manifold objects stay owned by their collision algorithms.
  for (int i = 0; i < dispatcher_->getNumManifolds(); ++i)
    dispatcher_->getManifoldByIndexInternal(i)->clearManifold();
  // Motor and limit rows remember their last impulse (read back only with articulated warm
  // starting, which is off; cleared anyway so no impulse of a previous run survives a restore).
  for (const auto& constraint : constraints_)
    for (int row = 0; row < constraint->getNumRows(); ++row) constraint->internalSetAppliedImpulse(row, 0.0);
  contacts_.clear();
}

void BulletWorld::setState(const WorldState& s) {
  validateState(s);
  blownUp_ = false;
  time_ = s.time;
  restoreArm(s);
  restoreObjects(s);
  clearContactCaches();
  std::fill(command_.begin(), command_.end(), 0.0);
  applyCommand();
  refreshCache();
  // Bullet keeps an object's orientation as a rotation matrix; converting the matrix back would
  // change the quaternion's last bits. Until the next step the world is exactly at s, so report
  // s's quaternions: setState(state()) is then a no-op on state() (robot links are recomputed
  // from q by the same forward kinematics that produced them, so they round-trip as well).
  for (std::size_t id = 0; id < rigidBodies_.size(); ++id)
    cache_.bodies[id].pose.orientation = s.bodies[id].pose.orientation;
}

void BulletWorld::setJointVelocityCommand(const std::vector<double>& qdot) {
  if (qdot.size() != command_.size())
    throw Error("bullet: joint velocity command has " + std::to_string(qdot.size()) +
                " entries, the arm has " + std::to_string(command_.size()) + " joints");
  for (std::size_t i = 0; i < qdot.size(); ++i)
    if (!std::isfinite(qdot[i]))
      throw Error("bullet: joint velocity command for joint " + std::to_string(i) + " is not finite");
  command_ = qdot;
  applyCommand();
}

void BulletWorld::applyCommand() {
  const double kd = std::min(1.0, options_.motorGain);
  for (std::size_t a = 0; a < armMotors_.size(); ++a) armMotors_[a]->setVelocityTarget(command_[a], kd);
}

StepStatus BulletWorld::step() {
  // A blown-up world stays blown up until setState: Bullet is not fed non-finite transforms.
  if (blownUp_) return StepStatus::BlownUp;
  // Contact normal velocities are the approach speeds the step had to resolve, so keep the
  // velocities the bodies entered the step with (after the solve they are ~0 for every contact).
  preStepTwist_ = comTwist_;
  preStepComPosition_ = comPosition_;
  world_->stepSimulation(options_.timeStep, /*maxSubSteps=*/0, options_.timeStep);
  time_ += options_.timeStep;
  refreshCache();
  if (blownUp()) {
    blownUp_ = true;
    contacts_.clear();
    return StepStatus::BlownUp;
  }
  // First the points the step was solved with, at the poses it reached (before a collision pass
  // can drop one the step pushed clear). Bullet found them at the poses the step started from,
  // so a pair the step brought together has none (box-box pairs have no speculative points):
  // collide again at the new poses and add the touching points of every pair not yet reported,
  // so what a step reports are the contacts of the state it leaves too. The next step is solved
  // with this pass instead of its own at the same poses (SteppedWorld): one pass per step.
  refreshContacts(ContactPass::Solved);
  world_->discardCollision();  // never skip this pass (the step has consumed any reuse already)
  world_->performDiscreteCollisionDetection();
  refreshContacts(ContactPass::Closing);
  world_->reuseCollisionOnce();
  return StepStatus::Ok;
}

const std::vector<Contact>& BulletWorld::detectContacts() {
  if (blownUp_) {
    contacts_.clear();
    return contacts_;
  }
  preStepTwist_ = comTwist_;
  preStepComPosition_ = comPosition_;
  world_->discardCollision();
  world_->performDiscreteCollisionDetection();
  refreshContacts(ContactPass::Detected);
  // The manifolds just filled must not warm-start the next step: empty them as setState does.
  std::vector<Contact> found = std::move(contacts_);
  clearContactCaches();
  contacts_ = std::move(found);
  return contacts_;
}

void BulletWorld::refreshCache() {
  WorldState& s = cache_;
  const RobotModel& robot = *scene_->robotModel;
  s.time = time_;
  s.q.resize(robot.dof());
  s.qd.resize(robot.dof());
  for (std::size_t a = 0; a < armJointLink_.size(); ++a) {
    s.q[a] = arm_->getJointPos(armJointLink_[a]);
    s.qd[a] = arm_->getJointVel(armJointLink_[a]);
  }
  s.fingers.resize(fingerJointLink_.size());
  s.fingersVel.resize(fingerJointLink_.size());
  for (std::size_t f = 0; f < fingerJointLink_.size(); ++f) {
    s.fingers[f] = arm_->getJointPos(fingerJointLink_[f]);
    s.fingersVel[f] = arm_->getJointVel(fingerJointLink_[f]);
  }
  s.bodies.resize(bodies_.size());

  for (std::size_t id = 0; id < rigidBodies_.size(); ++id) {
    const btRigidBody* body = rigidBodies_[id].get();
    BodyState& b = s.bodies[id];
    b.pose = fromBt(body->getCenterOfMassTransform());
    b.twist.linear = fromBt(body->getLinearVelocity());
    b.twist.angular = fromBt(body->getAngularVelocity());
    comTwist_[id] = b.twist;
    comPosition_[id] = b.pose.position;
  }

  // Link centre-of-mass frames (index k = Bullet link k - 1, 0 = base) and their velocities in
  // those frames; the state reports the URDF link frame and the twist of its origin.
  arm_->forwardKinematics(worldToLocal_, localOrigin_);
  arm_->compTreeLinkVelocities(linkOmega_.data(), linkVel_.data());
  for (std::size_t k = 0; k < armLinks_.size(); ++k) {
    const ArmLink& link = armLinks_[k];
    if (link.body < 0) continue;
    const int ki = static_cast<int>(k);
    const btQuaternion localToWorld = worldToLocal_[ki].inverse();
    const Pose com(fromBt(localOrigin_[ki]), fromBt(localToWorld).normalized());
    const Vec3 omega = fromBt(quatRotate(localToWorld, linkOmega_[k]));
    const Vec3 vCom = fromBt(quatRotate(localToWorld, linkVel_[k]));
    BodyState& b = s.bodies[static_cast<std::size_t>(link.body)];
    b.pose = com * link.comInLink.inverse();
    b.twist.angular = omega;
    b.twist.linear = vCom + omega.cross(b.pose.position - com.position);
    comTwist_[static_cast<std::size_t>(link.body)] = Twist{vCom, omega};
    comPosition_[static_cast<std::size_t>(link.body)] = com.position;
  }
}

bool BulletWorld::blownUp() const {
  if (!cache_.allFinite()) return true;
  const double limit = options_.maxSpeed;
  for (double v : cache_.qd)
    if (!(std::abs(v) <= limit)) return true;
  for (double v : cache_.fingersVel)
    if (!(std::abs(v) <= limit)) return true;
  for (std::size_t i = 0; i < cache_.bodies.size(); ++i) {
    if (bodies_[static_cast<BodyId>(i)].isStatic) continue;
    const Twist& t = cache_.bodies[i].twist;
    if (!(t.linear.norm() <= limit) || !(t.angular.norm() <= limit)) return true;
  }
  return false;
}

void BulletWorld::refreshContacts(ContactPass pass) {
  const bool solved = pass == ContactPass::Solved;
  const bool closing = pass == ContactPass::Closing;
  // The closing pass adds to the solved points, pair by pair.
  const std::size_t solvedCount = closing ? contacts_.size() : 0;
  if (!closing) contacts_.clear();
  auto reported = [&](BodyId a, BodyId b) {
    if (a > b) std::swap(a, b);
    for (std::size_t i = 0; i < solvedCount; ++i)
      if (contacts_[i].a == a && contacts_[i].b == b) return true;
    return false;
  };
  // A point the closing pass found is one the step did not resolve: the bodies approach it at
  // the velocities they leave the step with.
  const std::vector<Twist>& twist = closing ? comTwist_ : preStepTwist_;
  const std::vector<Vec3>& com = closing ? comPosition_ : preStepComPosition_;
  auto velocityAt = [&](BodyId id, const Vec3& p) -> Vec3 {
    const Twist& t = twist[static_cast<std::size_t>(id)];
    return t.linear + t.angular.cross(p - com[static_cast<std::size_t>(id)]);
  };
  for (int m = 0; m < dispatcher_->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher_->getManifoldByIndexInternal(m);
    const int n = manifold->getNumContacts();
    if (n == 0) continue;
    const btCollisionObject* objA = manifold->getBody0();
    const btCollisionObject* objB = manifold->getBody1();
    BodyId a = objA->getUserIndex();
    BodyId b = objB->getUserIndex();
    if (a < 0 || b < 0) continue;
    if (closing && reported(a, b)) continue;
    const btTransform& trA = objA->getWorldTransform();
    const btTransform& trB = objB->getWorldTransform();
    for (int i = 0; i < n; ++i) {
      const btManifoldPoint& pt = manifold->getContactPoint(i);
      // The point's distance at the bodies' current poses: the solved points were found where
      // the step began (what Bullet's refreshContactPoints would do, without touching the
      // manifold); the closing pass's and detectContacts' points are already at these poses.
      const btVector3 pA = trA * pt.m_localPointA;
      const btVector3 pB = trB * pt.m_localPointB;
      const double distance = (pA - pB).dot(pt.m_normalWorldOnB);
      // A point the solver pushed on this step is a touch even where it left a gap: Bullet's
      // speculative contact rows stop an approaching body at distance ~+1e-6 m, so a wrist
      // could lean on the table with hundreds of newtons and never be reported (ODE resolves
      // only penetration, and reported every such push as a hit).
      if (distance > kContactReportDistance && !(solved && pt.getAppliedImpulse() > 0.0)) continue;
      Contact c;
      c.a = a;
      c.b = b;
      c.position = fromBt(0.5 * (pA + pB));
      c.normal = -fromBt(pt.m_normalWorldOnB);  // Bullet's normal points from B to A
      if (c.a > c.b) {
        std::swap(c.a, c.b);
        c.normal = -c.normal;
      }
      c.depth = std::max(0.0, -distance);
      c.normalVelocity = (velocityAt(c.b, c.position) - velocityAt(c.a, c.position)).dot(c.normal);
      contacts_.push_back(c);
    }
  }
}

Pose BulletWorld::bodyPose(BodyId id) const {
  if (id < 0 || static_cast<std::size_t>(id) >= cache_.bodies.size())
    throw Error("bullet: no body with id " + std::to_string(id) + " (the world has " +
                std::to_string(cache_.bodies.size()) + ")");
  return cache_.bodies[static_cast<std::size_t>(id)].pose;
}

Pose BulletWorld::endEffectorPose() const {
  const ArmLink& link = armLinks_[static_cast<std::size_t>(eeArmLink_)];
  Pose linkPose;
  if (link.body >= 0) {
    linkPose = cache_.bodies[static_cast<std::size_t>(link.body)].pose;
  } else {
    const int k = eeArmLink_;
    const Pose com(fromBt(localOrigin_[k]), fromBt(worldToLocal_[k].inverse()).normalized());
    linkPose = com * link.comInLink.inverse();
  }
  return linkPose * eeInLink_;
}

std::unique_ptr<IPhysicsWorld> BulletWorld::clone() const {
  auto copy = std::make_unique<BulletWorld>(scene_, options_);
  if (blownUp_) {
    // Nothing finite to restore: the clone reports the same blown-up state.
    copy->cache_ = cache_;
    copy->time_ = time_;
    copy->blownUp_ = true;
    return copy;
  }
  copy->setState(cache_);
  copy->command_ = command_;
  copy->applyCommand();
  return copy;
}

}  // namespace bullet
}  // namespace kpmp
