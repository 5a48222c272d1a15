// Building a Bullet world from a SceneDescription + RobotModel (see bullet_world.h for the model).
#include <Eigen/Eigenvalues>

#include <cmath>
#include <string>

#include "engines/bullet/bullet_world_impl.h"

namespace kpmp::bullet {
namespace {

/// Mass (kg) and inertia (kg m^2) given to a link that must exist in the multibody but has no
/// URDF inertial (a frame carrying children, or a collision-only link). Small against the arm.
constexpr double kMasslessLinkMass = 1e-3;
constexpr double kMasslessLinkInertia = 1e-7;

bool isIdentity(const Pose& p) {
  return p.position.squaredNorm() == 0.0 && p.orientation.vec().squaredNorm() == 0.0;
}

std::string jointName(const RobotModel& robot, int joint) {
  return joint >= 0 ? robot.joints()[static_cast<std::size_t>(joint)].name : std::string("(root)");
}

}  // namespace

btCollisionAlgorithm* ObjectMultipointCreateFunc::CreateCollisionAlgorithm(
    btCollisionAlgorithmConstructionInfo& info, const btCollisionObjectWrapper* body0,
    const btCollisionObjectWrapper* body1) {
  const bool robot = btMultiBodyLinkCollider::upcast(body0->getCollisionObject()) != nullptr ||
                     btMultiBodyLinkCollider::upcast(body1->getCollisionObject()) != nullptr;
  const int perturbations = robot ? 0 : 3;  // 3 directions until the manifold has 3 points
  void* memory = info.m_dispatcher1->allocateCollisionAlgorithm(sizeof(btConvexConvexAlgorithm));
  return new (memory) btConvexConvexAlgorithm(info.m_manifold, info, body0, body1, m_pdSolver,
                                              perturbations, perturbations);
}

btCollisionShape* BulletWorld::makePrimitive(const Shape& shape) {
  std::unique_ptr<btCollisionShape> made;
  switch (shape.type) {
    case ShapeType::Box:
      made = std::make_unique<btBoxShape>(toBt(0.5 * shape.size));
      break;
    case ShapeType::Cylinder:
      made = std::make_unique<btCylinderShapeZ>(
          btVector3(shape.radius, shape.radius, 0.5 * shape.length));
      break;
    case ShapeType::Sphere:
      made = std::make_unique<btSphereShape>(shape.radius);
      break;
    case ShapeType::Capsule:
      made = std::make_unique<btCapsuleShapeZ>(shape.radius, shape.length);
      break;
  }
  // Spheres and capsules are their margin (the radius); boxes and cylinders keep their full
  // extents when the margin shrinks, so the margin only rounds their edges (by kCollisionMargin).
  if (shape.type == ShapeType::Box || shape.type == ShapeType::Cylinder)
    made->setMargin(kCollisionMargin);
  shapes_.push_back(std::move(made));
  return shapes_.back().get();
}

btCollisionShape* BulletWorld::makeShape(const Shape& shape, const Pose& shapeInFrame) {
  btCollisionShape* primitive = makePrimitive(shape);
  if (isIdentity(shapeInFrame)) return primitive;
  // A shape off the body's centre of mass needs a compound with one child; one child per body
  // keeps one manifold per body pair, which the deterministic manifold sort relies on.
  auto compound = std::make_unique<btCompoundShape>(false, 1);
  compound->addChildShape(toBt(shapeInFrame), primitive);
  shapes_.push_back(std::move(compound));
  return shapes_.back().get();
}

void BulletWorld::buildWorld() {
  // Bullet preallocates pools for 4096 manifolds and algorithms (megabytes, most of a clone's
  // cost); a tabletop scene has tens of pairs, and a full pool falls back to the heap.
  btDefaultCollisionConstructionInfo poolSizes;
  poolSizes.m_defaultMaxPersistentManifoldPoolSize = 256;
  poolSizes.m_defaultMaxCollisionAlgorithmPoolSize = 256;
  collisionConfig_ = std::make_unique<btDefaultCollisionConfiguration>(poolSizes);
  dispatcher_ = std::make_unique<btCollisionDispatcher>(collisionConfig_.get());
  // GJK gives one point per step; perturbing it gives a full support polygon in the first step
  // after a restore (manifolds start empty), so a cylinder standing on the table does not rock
  // (chained restores every 10 steps for 10 s: 0.08 mm drift instead of 0.23 mm). Only for pairs
  // of non-robot bodies, see ObjectMultipointCreateFunc.
  penetrationSolver_ = std::make_unique<btGjkEpaPenetrationDepthSolver>();
  convexCreateFunc_ = std::make_unique<ObjectMultipointCreateFunc>(penetrationSolver_.get());
  const int convexTypes[] = {BOX_SHAPE_PROXYTYPE, CYLINDER_SHAPE_PROXYTYPE, SPHERE_SHAPE_PROXYTYPE,
                             CAPSULE_SHAPE_PROXYTYPE};
  btCollisionAlgorithmCreateFunc* gjk =
      collisionConfig_->getCollisionAlgorithmCreateFunc(CYLINDER_SHAPE_PROXYTYPE, CYLINDER_SHAPE_PROXYTYPE);
  for (int a : convexTypes)
    for (int b : convexTypes)
      if (collisionConfig_->getCollisionAlgorithmCreateFunc(a, b) == gjk)
        dispatcher_->registerCollisionCreateFunc(a, b, convexCreateFunc_.get());
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  // The arm's motors solved as one block each sweep (motor_block_solver.h: plain Gauss-Seidel
  // lags the command where ODE does not, and plans did not transfer).
  solver_ = std::make_unique<MotorBlockSolver>();
  world_ = std::make_unique<SteppedWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(),
                                          collisionConfig_.get());
  world_->setGravity(toBt(scene_->gravity));
  // Pairs processed, and manifolds handed to the solver, in proxy-id order instead of the
  // history-dependent order of the pair cache and the dispatcher's manifold array.
  world_->getDispatchInfo().m_deterministicOverlappingPairs = true;
  // Bounding boxes from the bodies' poses alone, not swept along the velocity they would move
  // with (kpmp uses no continuous collision detection): a step's own pass and the pass at the
  // end of the step before it (SteppedWorld) then see the same boxes at the same poses.
  world_->getDispatchInfo().m_useContinuous = false;
  btContactSolverInfo& solverInfo = world_->getSolverInfo();
  solverInfo.m_numIterations = options_.solverIterations;
  // Two friction rows per contact point (the dynamics world already defaults to it; stated so a
  // Bullet update cannot silently fall back to one row, which leaves motion across the slip
  // direction unresisted for a step).
  solverInfo.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
}

void BulletWorld::buildObjects() {
  const SceneDescription& scene = *scene_;
  rigidBodies_.resize(1 + scene.objects.size());

  auto add = [&](BodyId id, const Shape& shape, double mass, double friction,
                 double restitution) {
    btCollisionShape* collision = makeShape(shape, Pose());
    btVector3 inertia(0, 0, 0);
    if (mass > 0) {
      const Mat3 I = shape.inertia(mass);
      inertia = btVector3(I(0, 0), I(1, 1), I(2, 2));
    }
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, collision, inertia);
    // Bullet multiplies the coefficients of a pair: sqrt on each gives the geometric mean.
    info.m_friction = std::sqrt(friction);
    info.m_restitution = std::sqrt(restitution);
    // Bullet lets a round shape resting on its curved side roll off by itself (a lying cylinder
    // gains ~0.1 m in 5 s on a level table; ODE keeps it still): a little rolling resistance
    // (m, the lever of the normal force) stops it. Boxes never roll, and no contact of a round
    // shape on its flat face turns about a horizontal axis unless it tips.
    info.m_rollingFriction = shape.type == ShapeType::Box ? 0.0 : kRollingFriction;
    info.m_spinningFriction = 0.0;
    info.m_linearDamping = 0.0;
    info.m_angularDamping = 0.0;
    auto body = std::make_unique<btRigidBody>(info);
    body->setUserIndex(id);
    body->setActivationState(DISABLE_DEACTIVATION);
    world_->addRigidBody(body.get());
    rigidBodies_[static_cast<std::size_t>(id)] = std::move(body);
  };

  add(bodies_.table(), Shape::box(scene.table.size), 0.0, scene.table.friction, 0.0);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const ObjectDescription& object = scene.objects[i];
    const BodyId id = bodies_.ofObject(static_cast<int>(i));
    const bool isStatic = bodies_[id].isStatic;
    if (!isStatic && !(object.mass > 0.0))
      throw Error("bullet: object '" + object.name + "' is dynamic but has mass " +
                  std::to_string(object.mass) + " kg");
    add(id, object.shape, isStatic ? 0.0 : object.mass, object.friction, object.restitution);
  }
}

void BulletWorld::buildArm() {
  const SceneDescription& scene = *scene_;
  const RobotModel& robot = *scene.robotModel;
  const auto& links = robot.links();
  const auto& joints = robot.joints();
  const int root = robot.rootLink();

  // A link is in the multibody if it is a body or carries one further out (links are stored
  // parents first, so one backward pass sees every child before its parent).
  std::vector<char> keep(links.size(), 0);
  for (std::size_t i = links.size(); i-- > 0;) {
    if (!links[i].isFrame()) keep[i] = 1;
    if (keep[i] && links[i].parentJoint >= 0)
      keep[static_cast<std::size_t>(joints[static_cast<std::size_t>(links[i].parentJoint)].parentLink)] = 1;
  }
  keep[static_cast<std::size_t>(root)] = 1;

  std::vector<int> linkToArm(links.size(), -1);
  std::vector<double> mass;
  std::vector<btVector3> inertia;
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (!keep[i]) continue;
    ArmLink arm;
    arm.modelLink = static_cast<int>(i);
    arm.modelJoint = links[i].parentJoint;
    arm.btLink = static_cast<int>(armLinks_.size()) - 1;
    arm.body = bodies_.ofLink(static_cast<int>(i));
    double m = kMasslessLinkMass;
    btVector3 diag(kMasslessLinkInertia, kMasslessLinkInertia, kMasslessLinkInertia);
    if (links[i].inertial && links[i].inertial->mass > 0.0) {
      const Inertial& in = *links[i].inertial;
      m = in.mass;
      Quat axes = in.origin.orientation;
      const Mat3& I = in.inertia;
      Vec3 d = I.diagonal();
      if (I(0, 1) != 0.0 || I(0, 2) != 0.0 || I(1, 2) != 0.0) {
        // Bullet's link inertia is diagonal in the link frame: use the principal axes.
        Eigen::SelfAdjointEigenSolver<Mat3> eig(0.5 * (I + I.transpose()));
        Mat3 v = eig.eigenvectors();
        if (v.determinant() < 0) v.col(2) = -v.col(2);
        axes = axes * Quat(v);
        d = eig.eigenvalues();
      }
      arm.comInLink = Pose(in.origin.position, axes.normalized());
      diag = btVector3(d.x(), d.y(), d.z());
    }
    linkToArm[i] = static_cast<int>(armLinks_.size());
    armLinks_.push_back(arm);
    mass.push_back(m);
    inertia.push_back(diag);
  }

  const int numLinks = static_cast<int>(armLinks_.size()) - 1;
  arm_ = std::make_unique<btMultiBody>(numLinks, mass[0], inertia[0], /*fixedBase=*/true,
                                       /*canSleep=*/false);
  arm_->setBaseWorldTransform(toBt(scene.robot.basePose * armLinks_[0].comInLink));
  for (int k = 1; k <= numLinks; ++k) {
    ArmLink& arm = armLinks_[static_cast<std::size_t>(k)];
    const Joint& joint = joints[static_cast<std::size_t>(arm.modelJoint)];
    const ArmLink& parent = armLinks_[static_cast<std::size_t>(linkToArm[static_cast<std::size_t>(joint.parentLink)])];
    const Pose& cp = parent.comInLink;
    const Pose& cl = arm.comInLink;
    // Bullet link frames are the centres of mass: express the URDF joint in them.
    const Quat parentToChild = cp.orientation.conjugate() * joint.origin.orientation * cl.orientation;
    const btQuaternion rotParentToThis = toBt(parentToChild.conjugate().normalized());
    const btVector3 parentComToPivot = toBt(cp.orientation.conjugate() * (joint.origin.position - cp.position));
    const btVector3 pivotToCom = toBt(cl.orientation.conjugate() * cl.position);
    const btVector3 axis = toBt(cl.orientation.conjugate() * joint.axis.normalized());
    const int parentBt = parent.btLink;
    const std::size_t ku = static_cast<std::size_t>(k);
    switch (joint.type) {
      case JointType::Revolute:
      case JointType::Continuous:
        arm_->setupRevolute(arm.btLink, mass[ku], inertia[ku], parentBt, rotParentToThis, axis,
                            parentComToPivot, pivotToCom, /*disableParentCollision=*/true);
        break;
      case JointType::Prismatic:
        arm_->setupPrismatic(arm.btLink, mass[ku], inertia[ku], parentBt, rotParentToThis, axis,
                             parentComToPivot, pivotToCom, /*disableParentCollision=*/true);
        break;
      case JointType::Fixed:
        arm_->setupFixed(arm.btLink, mass[ku], inertia[ku], parentBt, rotParentToThis,
                         parentComToPivot, pivotToCom);
        break;
    }
  }
  arm_->finalizeMultiDof();
  arm_->setHasSelfCollision(true);
  arm_->setLinearDamping(0.0);
  arm_->setAngularDamping(0.0);
  arm_->setMaxCoordinateVelocity(BT_LARGE_FLOAT);  // runaway speeds are reported, not clamped
  world_->addMultiBody(arm_.get());

  // Link colliders, in BodyTable (= RobotModel link) order, so proxy ids follow BodyIds.
  selfExclusions_ = robotSelfCollisionExclusions(scene, bodies_);
  const double friction = std::sqrt(scene.robot.friction);
  for (ArmLink& arm : armLinks_) {
    const Link& link = links[static_cast<std::size_t>(arm.modelLink)];
    if (link.collisions.empty()) continue;
    btCollisionShape* shape = nullptr;
    if (link.collisions.size() == 1) {
      shape = makeShape(link.collisions[0].shape,
                        arm.comInLink.inverse() * link.collisions[0].origin);
    } else {
      auto compound = std::make_unique<btCompoundShape>(false, static_cast<int>(link.collisions.size()));
      for (const CollisionShape& c : link.collisions)
        compound->addChildShape(toBt(arm.comInLink.inverse() * c.origin), makePrimitive(c.shape));
      shapes_.push_back(std::move(compound));
      shape = shapes_.back().get();
    }
    auto collider = std::make_unique<FilteredLinkCollider>(arm_.get(), arm.btLink, &selfExclusions_,
                                                           bodies_.size());
    collider->setCollisionShape(shape);
    collider->setFriction(friction);
    collider->setRestitution(0.0);
    collider->setUserIndex(arm.body);
    collider->setActivationState(DISABLE_DEACTIVATION);
    const bool isBase = arm.btLink < 0;
    world_->addCollisionObject(
        collider.get(), isBase ? int(btBroadphaseProxy::StaticFilter) : int(btBroadphaseProxy::DefaultFilter),
        isBase ? int(btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter)
               : int(btBroadphaseProxy::AllFilter));
    if (isBase)
      arm_->setBaseCollider(collider.get());
    else
      arm_->getLink(arm.btLink).m_collider = collider.get();
    colliders_.push_back(std::move(collider));
  }

  // Motors: arm joints track velocities with at most the URDF effort; fingers hold the opening.
  const double dt = options_.timeStep;
  const double kd = std::min(1.0, options_.motorGain);
  auto addMotor = [&](int jointIndex, int& btLinkOut) -> btMultiBodyJointMotor* {
    const Joint& joint = joints[static_cast<std::size_t>(jointIndex)];
    const int armIndex = linkToArm[static_cast<std::size_t>(joint.childLink)];
    if (armIndex < 0)
      throw Error("bullet: joint '" + joint.name + "' moves the massless frame '" +
                  links[static_cast<std::size_t>(joint.childLink)].name +
                  "'; give the link an inertial");
    if (!(joint.limits.effort > 0.0))
      throw Error("bullet: joint '" + joint.name + "' has no positive effort limit");
    btLinkOut = armLinks_[static_cast<std::size_t>(armIndex)].btLink;
    auto motor = std::make_unique<btMultiBodyJointMotor>(arm_.get(), btLinkOut, 0.0,
                                                         joint.limits.effort * dt);
    motor->finalizeMultiDof();  // allocates its row now (setState clears its impulse)
    btMultiBodyJointMotor* raw = motor.get();
    world_->addMultiBodyConstraint(raw);
    constraints_.push_back(std::move(motor));
    if (joint.type != JointType::Continuous && std::isfinite(joint.limits.lower) &&
        std::isfinite(joint.limits.upper) && joint.limits.lower < joint.limits.upper) {
      auto limit = std::make_unique<btMultiBodyJointLimitConstraint>(
          arm_.get(), btLinkOut, joint.limits.lower, joint.limits.upper);
      limit->finalizeMultiDof();  // allocates its rows now (setState clears their impulses)
      world_->addMultiBodyConstraint(limit.get());
      constraints_.push_back(std::move(limit));
    }
    return raw;
  };

  armJointLink_.assign(robot.dof(), -1);
  for (std::size_t a = 0; a < robot.armJoints().size(); ++a) {
    btMultiBodyJointMotor* motor = addMotor(robot.armJoints()[a], armJointLink_[a]);
    motor->setVelocityTarget(0.0, kd);
    armMotors_.push_back(motor);
    armLinks_[static_cast<std::size_t>(armJointLink_[a] + 1)].armIndex = static_cast<int>(a);
  }
  if (!robot.fingerJoints().empty())
    fingerTarget_ = robot.fingerPositionForOpening(scene.robot.gripperOpening);
  fingerJointLink_.assign(robot.fingerJoints().size(), -1);
  for (std::size_t f = 0; f < robot.fingerJoints().size(); ++f) {
    const Joint& joint = joints[static_cast<std::size_t>(robot.fingerJoints()[f])];
    btMultiBodyJointMotor* motor = addMotor(robot.fingerJoints()[f], fingerJointLink_[f]);
    // Velocity target kp * (target - q) / dt: closes a fifth of the error per step, at most at
    // the URDF finger speed and force.
    motor->setPositionTarget(fingerTarget_, 0.2 * kd);
    motor->setVelocityTarget(0.0, 1.0);
    if (joint.limits.velocity > 0.0) motor->setRhsClamp(joint.limits.velocity);
    fingerMotors_.push_back(motor);
    armLinks_[static_cast<std::size_t>(fingerJointLink_[f] + 1)].fingerIndex = static_cast<int>(f);
  }

  // End effector: the scene's frame, hanging through fixed joints from a multibody link.
  int ee = robot.findLink(scene.robot.endEffector);
  if (ee < 0) throw Error("bullet: end effector '" + scene.robot.endEffector + "' is not a URDF link");
  eeInLink_ = Pose();
  while (linkToArm[static_cast<std::size_t>(ee)] < 0) {
    const int j = links[static_cast<std::size_t>(ee)].parentJoint;
    const Joint& joint = joints[static_cast<std::size_t>(j)];
    if (joint.type != JointType::Fixed)
      throw Error("bullet: end effector '" + scene.robot.endEffector + "' hangs from movable joint '" +
                  jointName(robot, j) + "' through a massless link");
    eeInLink_ = joint.origin * eeInLink_;
    ee = joint.parentLink;
  }
  eeArmLink_ = linkToArm[static_cast<std::size_t>(ee)];
}

}  // namespace kpmp::bullet
