// Private to engines/bullet: the Bullet world behind makeBulletWorld(). Includes Bullet headers, so
// it may only be included by engines/bullet/*.cpp (compiled with BT_USE_DOUBLE_PRECISION).
#pragma once

#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <BulletCollision/CollisionDispatch/btConvexConvexAlgorithm.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>

#include <cmath>
#include <memory>
#include <vector>

#include "core/physics_world.h"
#include "core/robot_collision.h"
#include "engines/bullet/motor_block_solver.h"

#ifndef BT_USE_DOUBLE_PRECISION
#error "kpmp's Bullet backend needs Bullet's float64 build (pkg-config bullet-float64)"
#endif

namespace kpmp::bullet {

inline btVector3 toBt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Vec3 fromBt(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }
inline btQuaternion toBt(const Quat& q) { return btQuaternion(q.x(), q.y(), q.z(), q.w()); }
inline Quat fromBt(const btQuaternion& q) { return Quat(q.w(), q.x(), q.y(), q.z()); }
inline btTransform toBt(const Pose& p) { return btTransform(toBt(p.orientation), toBt(p.position)); }
inline Pose fromBt(const btTransform& t) { return Pose(fromBt(t.getOrigin()), fromBt(t.getRotation())); }

/// Collision margin of every convex shape (m). Bullet's default 0.04 m is larger than the objects;
/// box and cylinder shapes keep their full extents (the margin is taken from inside), but their
/// edges are rounded by it. At 1 mm two rounded rims met ~0.8 mm later than ODE's sharp ones:
/// a wrist that touched itself in ODE (lwr_link_5 on lwr_link_7, checked by sampling the two
/// cylinders) was 1 mm clear in Bullet, so Bullet plans failed in ODE at that edge every time.
constexpr double kCollisionMargin = 0.0001;
// m, rolling resistance of the round shapes (bullet_build.cpp, buildObjects).
constexpr double kRollingFriction = 0.001;

/// A manifold point counts as a reported contact when the surfaces meet or overlap (distance <= 0,
/// m), the meaning ODE's contacts have, or when the solver applied an impulse on it in the step
/// (a speculative point holding two bodies a hair apart is a touch too). Bullet also keeps speculative points with a gap, up to its
/// breaking threshold (~cm); those are not touches. Reporting points within even 0.5 mm made a
/// plan made in ODE fail in Bullet on grazing link pairs ODE never reports (lwr_link_5 against
/// lwr_link_7 at distance ~0).
constexpr double kContactReportDistance = 0.0;

/// One multibody link as built from a URDF link.
struct ArmLink {
  int modelLink = -1;    ///< index into RobotModel::links()
  int modelJoint = -1;   ///< joint to the parent, index into RobotModel::joints(); -1 for the base
  int btLink = -1;       ///< Bullet link index, -1 for the base
  BodyId body = -1;      ///< -1 for a pure frame kept only to carry children
  Pose comInLink;        ///< Bullet link frame (centre of mass, principal axes) in the URDF link frame
  int armIndex = -1;     ///< index into q / qd, or -1
  int fingerIndex = -1;  ///< index into fingers, or -1
};

/// A link collider that applies core's robot self-collision rule (core/robot_collision.h) on top
/// of Bullet's own parent/child filter, so Bullet meets the same self-contacts as every other
/// engine (Bullet alone lets e.g. a finger touch the link above the wrist, ODE does not).
class FilteredLinkCollider final : public btMultiBodyLinkCollider {
 public:
  /// `excluded`: the n x n matrix of robotSelfCollisionExclusions, owned by the world.
  FilteredLinkCollider(btMultiBody* body, int link, const std::vector<char>* excluded,
                       std::size_t bodyCount)
      : btMultiBodyLinkCollider(body, link), excluded_(excluded), n_(bodyCount) {}

  bool checkCollideWithOverride(const btCollisionObject* other) const override {
    const btMultiBodyLinkCollider* link = btMultiBodyLinkCollider::upcast(other);
    if (link && link->m_multiBody == m_multiBody) {
      const int a = getUserIndex(), b = link->getUserIndex();
      if (a >= 0 && b >= 0 && static_cast<std::size_t>(a) < n_ && static_cast<std::size_t>(b) < n_ &&
          (*excluded_)[static_cast<std::size_t>(a) * n_ + static_cast<std::size_t>(b)])
        return false;
    }
    return btMultiBodyLinkCollider::checkCollideWithOverride(other);
  }

 private:
  const std::vector<char>* excluded_;
  std::size_t n_;
};

/// GJK pairs (everything convex except box-box and sphere-sphere) with Bullet's multipoint
/// perturbation only between bodies that are not robot links. The perturbation builds a full
/// contact patch in one step, which keeps objects still after a restore (manifolds start empty),
/// but Bullet runs it on every pair whose bounding boxes overlap, in contact or not: on the arm's
/// many close, non-touching link pairs it was a quarter of a resting step.
class ObjectMultipointCreateFunc final : public btConvexConvexAlgorithm::CreateFunc {
 public:
  explicit ObjectMultipointCreateFunc(btConvexPenetrationDepthSolver* solver)
      : btConvexConvexAlgorithm::CreateFunc(solver) {}
  btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& info,
                                                 const btCollisionObjectWrapper* body0,
                                                 const btCollisionObjectWrapper* body1) override;
};

/// Bullet's dynamics world, colliding once per step. A step reports the contacts of the state it
/// leaves, so BulletWorld::step runs a collision pass at the poses the step reached; the next step
/// would run the same pass at the same poses first thing, so it is solved with this one instead
/// (reuseCollisionOnce). Anything that empties the manifolds (setState, detectContacts) must
/// discardCollision: the next step then collides for itself.
class SteppedWorld final : public btMultiBodyDynamicsWorld {
 public:
  using btMultiBodyDynamicsWorld::btMultiBodyDynamicsWorld;
  void reuseCollisionOnce() { reuse_ = true; }
  void discardCollision() { reuse_ = false; }
  void performDiscreteCollisionDetection() override {
    if (reuse_) {
      reuse_ = false;
      return;
    }
    btMultiBodyDynamicsWorld::performDiscreteCollisionDetection();
  }

 private:
  bool reuse_ = false;
};

/// Everything Bullet owns for one world. Destruction order matters (world before its parts), so it
/// is spelled out in the destructor.
class BulletWorld final : public IPhysicsWorld {
 public:
  BulletWorld(SceneHandle scene, const PhysicsOptions& options);
  ~BulletWorld() override;
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  const char* engineName() const override { return "bullet"; }
  const SceneDescription& scene() const override { return *scene_; }
  const BodyTable& bodies() const override { return bodies_; }
  const PhysicsOptions& options() const override { return options_; }

  WorldState state() const override { return cache_; }
  void setState(const WorldState& state) override;
  void setJointVelocityCommand(const std::vector<double>& qdot) override;
  StepStatus step() override;
  const std::vector<Contact>& contacts() const override { return contacts_; }
  const std::vector<Contact>& detectContacts() override;
  Pose bodyPose(BodyId id) const override;
  Pose endEffectorPose() const override;
  std::unique_ptr<IPhysicsWorld> clone() const override;

 private:
  // bullet_build.cpp
  void buildWorld();
  void buildObjects();
  void buildArm();
  btCollisionShape* makeShape(const Shape& shape, const Pose& shapeInFrame);
  btCollisionShape* makePrimitive(const Shape& shape);

  // bullet_world.cpp
  void validateState(const WorldState& state) const;
  void restoreArm(const WorldState& state);
  void restoreObjects(const WorldState& state);
  void clearContactCaches();
  void applyCommand();
  void refreshCache();
  /// Which points contacts_ takes: Solved, the points a step was solved with (its impulses make a
  /// touch of a point with a gap); Detected, a collision pass's alone (a point's impulse is then
  /// the last step's, so only touching points count); Closing, a collision pass after the step,
  /// adding the touching points of pairs the solved points do not report.
  enum class ContactPass { Solved, Detected, Closing };
  void refreshContacts(ContactPass pass);
  bool blownUp() const;

  SceneHandle scene_;
  PhysicsOptions options_;
  BodyTable bodies_;

  std::unique_ptr<btDefaultCollisionConfiguration> collisionConfig_;
  std::unique_ptr<btGjkEpaPenetrationDepthSolver> penetrationSolver_;
  std::unique_ptr<ObjectMultipointCreateFunc> convexCreateFunc_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<SteppedWorld> world_;

  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btRigidBody>> rigidBodies_;  ///< table and objects, BodyTable order
  std::unique_ptr<btMultiBody> arm_;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders_;
  std::vector<char> selfExclusions_;  ///< robotSelfCollisionExclusions, read by the colliders
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints_;
  std::vector<btMultiBodyJointMotor*> armMotors_;     ///< per arm joint (q order)
  std::vector<btMultiBodyJointMotor*> fingerMotors_;  ///< per finger joint

  std::vector<ArmLink> armLinks_;        ///< [0] = base, then Bullet link order (parents first)
  std::vector<int> armJointLink_;        ///< q index -> Bullet link index
  std::vector<int> fingerJointLink_;     ///< finger index -> Bullet link index
  int eeArmLink_ = -1;                   ///< armLinks_ index the end-effector frame hangs from
  Pose eeInLink_;                        ///< end-effector frame in that link's URDF frame
  double fingerTarget_ = 0.0;            ///< m, finger joint value for the scene's opening

  std::vector<double> command_;          ///< rad/s per arm joint
  double time_ = 0.0;
  bool blownUp_ = false;
  WorldState cache_;                     ///< state() after the last step()/setState()
  std::vector<Contact> contacts_;

  // Scratch for forward kinematics and link velocities (sized numLinks + 1).
  btAlignedObjectArray<btQuaternion> worldToLocal_;
  btAlignedObjectArray<btVector3> localOrigin_;
  std::vector<btVector3> linkOmega_;
  std::vector<btVector3> linkVel_;
  std::vector<Twist> comTwist_;          ///< per BodyId: world twist of the centre of mass
  std::vector<Vec3> comPosition_;        ///< per BodyId: world centre of mass
  std::vector<Twist> preStepTwist_;      ///< comTwist_ as the last step() began
  std::vector<Vec3> preStepComPosition_; ///< comPosition_ as the last step() began
};

}  // namespace kpmp::bullet
