#include "engines/bullet/motor_block_solver.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>

#include <algorithm>
#include <limits>

namespace kpmp {

namespace {

int dofs(const btMultiBody* body) { return body->getNumDofs() + 6; }

}  // namespace

btScalar MotorBlockSolver::solveGroupCacheFriendlySetup(btCollisionObject** bodies, int numBodies,
                                                        btPersistentManifold** manifolds, int numManifolds,
                                                        btTypedConstraint** constraints, int numConstraints,
                                                        const btContactSolverInfo& info, btIDebugDraw* debugDrawer) {
  const btScalar result = btMultiBodyConstraintSolver::solveGroupCacheFriendlySetup(
      bodies, numBodies, manifolds, numManifolds, constraints, numConstraints, info, debugDrawer);
  // Order kept among the rows that stay (Bullet sweeps them alternately forwards and backwards).
  motors_.resizeNoInitialize(0);
  int kept = 0;
  for (int i = 0; i < m_multiBodyNonContactConstraints.size(); ++i) {
    const btMultiBodySolverConstraint& c = m_multiBodyNonContactConstraints[i];
    // A row Bullet disabled (diagonal below SIMD_EPSILON, jacDiagABInv 0) stays out of the block.
    const bool motor = c.m_orgConstraint && c.m_multiBodyA && c.m_jacDiagABInv > 0.0 &&
                       std::isfinite(c.m_jacDiagABInv) &&
                       c.m_orgConstraint->getConstraintType() == MULTIBODY_CONSTRAINT_1DOF_JOINT_MOTOR &&
                       (motors_.size() == 0 || (motors_[0].m_multiBodyA == c.m_multiBodyA &&
                                                motors_[0].m_multiBodyB == c.m_multiBodyB));
    if (motor) {
      motors_.push_back(c);
    } else {
      if (kept != i) m_multiBodyNonContactConstraints[kept] = c;
      ++kept;
    }
  }
  m_multiBodyNonContactConstraints.resizeNoInitialize(kept);
  exact_ = false;
  const auto n = static_cast<Eigen::Index>(motors_.size());
  if (n > 0) armDeltaV_.resize(static_cast<std::size_t>(dofs(motors_[0].m_multiBodyA)));
  a_.resize(n, n);
  // A_ij: the velocity change of row i per unit impulse of row j, over every pair of sides that
  // act on the same joint-space velocity vector.
  for (Eigen::Index i = 0; i < n; ++i) {
    const btMultiBodySolverConstraint& ci = motors_[static_cast<int>(i)];
    for (Eigen::Index j = 0; j < n; ++j) {
      const btMultiBodySolverConstraint& cj = motors_[static_cast<int>(j)];
      double sum = 0.0;
      const btMultiBody* bodiesI[2] = {ci.m_multiBodyA, ci.m_multiBodyB};
      const int jacI[2] = {ci.m_jacAindex, ci.m_jacBindex};
      const int velI[2] = {ci.m_deltaVelAindex, ci.m_deltaVelBindex};
      const btMultiBody* bodiesJ[2] = {cj.m_multiBodyA, cj.m_multiBodyB};
      const int jacJ[2] = {cj.m_jacAindex, cj.m_jacBindex};
      const int velJ[2] = {cj.m_deltaVelAindex, cj.m_deltaVelBindex};
      for (int s = 0; s < 2; ++s) {
        if (!bodiesI[s]) continue;
        for (int t = 0; t < 2; ++t) {
          if (!bodiesJ[t] || velJ[t] != velI[s]) continue;
          const int nd = dofs(bodiesI[s]);
          for (int k = 0; k < nd; ++k)
            sum += m_data.m_jacobians[jacI[s] + k] * m_data.m_deltaVelocitiesUnitImpulse[jacJ[t] + k];
        }
      }
      a_(i, j) = sum;
    }
    // The regularisation Gauss-Seidel converges to (the row's cfm in velocity units; Bullet gives
    // motor rows none today, so this adds 0).
    a_(i, i) += ci.m_cfm / ci.m_jacDiagABInv;
  }
  full_.compute(a_);
  r_.resize(n);
  delta_.resize(n);
  clamped_.assign(static_cast<std::size_t>(n), 0);
  return result;
}

btScalar MotorBlockSolver::solveSingleIteration(int iteration, btCollisionObject** bodies, int numBodies,
                                                btPersistentManifold** manifolds, int numManifolds,
                                                btTypedConstraint** constraints, int numConstraints,
                                                const btContactSolverInfo& info, btIDebugDraw* debugDrawer) {
  if (motors_.size() == 0)
    return btMultiBodyConstraintSolver::solveSingleIteration(iteration, bodies, numBodies, manifolds, numManifolds,
                                                             constraints, numConstraints, info, debugDrawer);
  const int at = motors_[0].m_deltaVelAindex;
  for (std::size_t k = 0; k < armDeltaV_.size(); ++k) armDeltaV_[k] = m_data.m_deltaVelocities[at + static_cast<int>(k)];
  btScalar residual = btMultiBodyConstraintSolver::solveSingleIteration(
      iteration, bodies, numBodies, manifolds, numManifolds, constraints, numConstraints, info, debugDrawer);
  bool moved = false;
  for (std::size_t k = 0; k < armDeltaV_.size() && !moved; ++k)
    moved = armDeltaV_[k] != m_data.m_deltaVelocities[at + static_cast<int>(k)];
  if (moved || !exact_) {
    btScalar squared = 0;
    exact_ = solveMotors(squared);
    // A singular block applied nothing: the motor rows get this sweep's Gauss-Seidel pass, as
    // before the block existed, rather than no impulse at all.
    if (!exact_ && !delta_.allFinite())
      for (int i = 0; i < motors_.size(); ++i) {
        const btScalar d = resolveSingleConstraintRowGeneric(motors_[i]);
        squared += d * d;
      }
    residual += squared;
  }
  return residual;
}

btScalar MotorBlockSolver::solveGroupCacheFriendlyFinish(btCollisionObject** bodies, int numBodies,
                                                         const btContactSolverInfo& info) {
  // Back with the others for the write-back of their impulses (and any joint feedback).
  for (int i = 0; i < motors_.size(); ++i) m_multiBodyNonContactConstraints.push_back(motors_[i]);
  motors_.resizeNoInitialize(0);
  return btMultiBodyConstraintSolver::solveGroupCacheFriendlyFinish(bodies, numBodies, info);
}

double MotorBlockSolver::rowVelocity(const btMultiBodySolverConstraint& c) const {
  double v = 0.0;
  if (c.m_multiBodyA)
    for (int k = 0; k < dofs(c.m_multiBodyA); ++k)
      v += m_data.m_jacobians[c.m_jacAindex + k] * m_data.m_deltaVelocities[c.m_deltaVelAindex + k];
  if (c.m_multiBodyB)
    for (int k = 0; k < dofs(c.m_multiBodyB); ++k)
      v += m_data.m_jacobians[c.m_jacBindex + k] * m_data.m_deltaVelocities[c.m_deltaVelBindex + k];
  return v;
}

void MotorBlockSolver::apply(btMultiBodySolverConstraint& c, double impulse) {
  c.m_appliedImpulse = c.m_appliedImpulse + impulse;
  // As btMultiBodyConstraintSolver::resolveSingleConstraintRowGeneric does (it updates both the
  // solver's joint-space deltas and the body's own, DIRECTLY_UPDATE_VELOCITY_DURING_SOLVER_ITERATIONS).
  if (c.m_multiBodyA) {
    applyDeltaVee(&m_data.m_deltaVelocitiesUnitImpulse[c.m_jacAindex], impulse, c.m_deltaVelAindex,
                  dofs(c.m_multiBodyA));
    c.m_multiBodyA->applyDeltaVeeMultiDof2(&m_data.m_deltaVelocitiesUnitImpulse[c.m_jacAindex], impulse);
  }
  if (c.m_multiBodyB) {
    applyDeltaVee(&m_data.m_deltaVelocitiesUnitImpulse[c.m_jacBindex], impulse, c.m_deltaVelBindex,
                  dofs(c.m_multiBodyB));
    c.m_multiBodyB->applyDeltaVeeMultiDof2(&m_data.m_deltaVelocitiesUnitImpulse[c.m_jacBindex], impulse);
  }
}

bool MotorBlockSolver::solveMotors(btScalar& squared) {
  const auto n = static_cast<std::size_t>(motors_.size());
  // r: what each row's equation still lacks, in velocity units, with the other rows held.
  for (std::size_t i = 0; i < n; ++i) {
    const btMultiBodySolverConstraint& c = motors_[static_cast<int>(i)];
    r_[static_cast<Eigen::Index>(i)] =
        (c.m_rhs - static_cast<double>(c.m_appliedImpulse) * c.m_cfm) / c.m_jacDiagABInv - rowVelocity(c);
  }
  // Mostly no motor is at its effort limit: one solve with the step's factorisation.
  if (full_.info() != Eigen::Success) {
    delta_.setConstant(std::numeric_limits<double>::quiet_NaN());
    return false;
  }
  delta_ = full_.solve(r_);
  bool inside = true;
  for (std::size_t i = 0; i < n && inside; ++i) {
    const btMultiBodySolverConstraint& c = motors_[static_cast<int>(i)];
    const double next = static_cast<double>(c.m_appliedImpulse) + delta_[static_cast<Eigen::Index>(i)];
    inside = next >= c.m_lowerLimit && next <= c.m_upperLimit;
  }
  const bool settled = inside || solveClamped();
  // A block that did not solve (a singular matrix) applies nothing.
  if (!delta_.allFinite()) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = delta_[static_cast<Eigen::Index>(i)];
    apply(motors_[static_cast<int>(i)], d);
    squared += d * d;
  }
  return settled;
}

bool MotorBlockSolver::solveClamped() {
  const auto n = static_cast<std::size_t>(motors_.size());
  // Box-constrained solve by active sets: the free rows are solved with the clamped ones held at
  // their bound; then the free row furthest out of its bounds is clamped, or else the clamped row
  // whose equation pulls it back inside is freed, one change at a time until neither exists.
  std::fill(clamped_.begin(), clamped_.end(), 0);
  delta_.setZero();
  bool settled = false;
  for (std::size_t pass = 0; pass < 4 * n + 4; ++pass) {
    std::vector<Eigen::Index> free;
    for (std::size_t i = 0; i < n; ++i)
      if (!clamped_[i]) free.push_back(static_cast<Eigen::Index>(i));
    const auto m = static_cast<Eigen::Index>(free.size());
    if (m > 0) {
      Eigen::MatrixXd k(m, m);
      Eigen::VectorXd rhs(m);
      for (Eigen::Index p = 0; p < m; ++p) {
        const Eigen::Index i = free[static_cast<std::size_t>(p)];
        rhs[p] = r_[i];
        for (std::size_t c = 0; c < n; ++c)
          if (clamped_[c]) rhs[p] -= a_(i, static_cast<Eigen::Index>(c)) * delta_[static_cast<Eigen::Index>(c)];
        for (Eigen::Index q = 0; q < m; ++q) k(p, q) = a_(i, free[static_cast<std::size_t>(q)]);
      }
      const Eigen::VectorXd x = k.ldlt().solve(rhs);
      for (Eigen::Index p = 0; p < m; ++p) delta_[free[static_cast<std::size_t>(p)]] = x[p];
    }
    // The free row furthest outside its bounds, if any.
    double worst = 0.0;
    std::size_t clampRow = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (clamped_[i]) continue;
      const btMultiBodySolverConstraint& c = motors_[static_cast<int>(i)];
      const double next = static_cast<double>(c.m_appliedImpulse) + delta_[static_cast<Eigen::Index>(i)];
      const double out = std::max(c.m_lowerLimit - next, next - c.m_upperLimit);
      if (out > worst) {
        worst = out;
        clampRow = i;
      }
    }
    if (clampRow < n) {
      const btMultiBodySolverConstraint& c = motors_[static_cast<int>(clampRow)];
      const double lambda = c.m_appliedImpulse;
      const double next = lambda + delta_[static_cast<Eigen::Index>(clampRow)];
      const bool below = next < c.m_lowerLimit;
      delta_[static_cast<Eigen::Index>(clampRow)] = (below ? c.m_lowerLimit : c.m_upperLimit) - lambda;
      // The bound is kept, not read back: lambda + (U - lambda) need not round to U.
      clamped_[clampRow] = below ? -1 : 1;
      continue;
    }
    // A clamped row whose remaining velocity error points back into its bounds is freed.
    const Eigen::VectorXd w = r_ - a_ * delta_;
    double pull = 0.0;
    std::size_t freeRow = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (!clamped_[i]) continue;
      const bool atUpper = clamped_[i] > 0;
      const double wrong = atUpper ? -w[static_cast<Eigen::Index>(i)] : w[static_cast<Eigen::Index>(i)];
      if (wrong > pull) {
        pull = wrong;
        freeRow = i;
      }
    }
    if (freeRow == n) {
      settled = true;
      break;
    }
    clamped_[freeRow] = 0;
  }
  // Should the passes run out (an active-set rule may cycle), no motor leaves its effort bounds.
  for (std::size_t i = 0; i < n; ++i) {
    const btMultiBodySolverConstraint& c = motors_[static_cast<int>(i)];
    const double lambda = c.m_appliedImpulse;
    const double next = std::min<double>(c.m_upperLimit, std::max<double>(c.m_lowerLimit, lambda + delta_[static_cast<Eigen::Index>(i)]));
    delta_[static_cast<Eigen::Index>(i)] = next - lambda;
  }
  return settled;
}

}  // namespace kpmp
