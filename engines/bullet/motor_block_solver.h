// Bullet's multibody solver with the arm's joint motors solved as one block. Internal to
// engines/bullet (includes Bullet; compiled with BT_USE_DOUBLE_PRECISION).
//
// Why: Bullet solves every constraint row by projected Gauss-Seidel. The velocity motors of a
// serial arm are strongly coupled through its mass matrix (joint 1 turns the whole arm), and 50
// sweeps do not converge them: after a command change the arm lags the command for a few steps
// (joint 1 by 5e-3 rad after 10 steps from rest), where ODE's direct solver reaches it in one step.
// The lag differs between the engines, so plans made in Bullet missed by millimetres in ODE: a
// wrist 0.07 mm clear of self-collision in Bullet was 0.01 mm inside it in ODE. With 1000 sweeps
// Bullet matches ODE to 1e-5 rad, at 20 times the cost.
//
// What: after each Gauss-Seidel sweep, the motor rows (all of them, with the other rows' impulses
// held) are solved exactly: the dense n x n system J M^-1 J^T + CFM, n = the motors (9 for the arm
// and fingers), with each motor's impulse kept within its effort limit by clamping and solving the
// free rows again. That is block Gauss-Seidel with the motors as one block: in free space it ends
// where ODE does after one sweep, and contacts and limits still see the motors' impulses every
// sweep, as before.
//
// The motor rows are taken out of Bullet's sweeps (the block solves them exactly; a Gauss-Seidel
// pass over them first only costs time) and put back before Bullet writes the impulses back. A
// sweep in which no other row changed the arm's velocities leaves the block's solution exact, so
// the block is not solved again: in free motion the arm costs one solve per step, not 50.
#pragma once

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace kpmp {

class MotorBlockSolver final : public btMultiBodyConstraintSolver {
 protected:
  btScalar solveGroupCacheFriendlySetup(btCollisionObject** bodies, int numBodies, btPersistentManifold** manifolds,
                                        int numManifolds, btTypedConstraint** constraints, int numConstraints,
                                        const btContactSolverInfo& info, btIDebugDraw* debugDrawer) override;
  btScalar solveSingleIteration(int iteration, btCollisionObject** bodies, int numBodies,
                                btPersistentManifold** manifolds, int numManifolds, btTypedConstraint** constraints,
                                int numConstraints, const btContactSolverInfo& info,
                                btIDebugDraw* debugDrawer) override;
  btScalar solveGroupCacheFriendlyFinish(btCollisionObject** bodies, int numBodies,
                                         const btContactSolverInfo& info) override;

 private:
  /// Solves the motor block once, adding the squared impulse changes to `squared` (the sweep's
  /// residual, only read by Bullet when a residual threshold is set, which kpmp never does).
  /// False when the solution is not exact: a singular block (nothing applied) or an active set
  /// that did not settle (the clamped impulses applied).
  bool solveMotors(btScalar& squared);
  /// solveMotors' box-constrained case: some motor at its effort limit (writes delta_). False
  /// when the active-set passes ran out (delta_ then only clamped into the bounds).
  bool solveClamped();
  /// J_i . (accumulated joint-space velocity change) of motor row i.
  double rowVelocity(const btMultiBodySolverConstraint& c) const;
  void apply(btMultiBodySolverConstraint& c, double impulse);

  /// The motor rows, moved out of m_multiBodyNonContactConstraints for the sweeps.
  btAlignedObjectArray<btMultiBodySolverConstraint> motors_;
  bool exact_ = false;  ///< the block's solution still holds (nothing else moved the arm since)
  std::vector<double> armDeltaV_;  ///< the arm's joint-space velocity change before a sweep
  Eigen::MatrixXd a_;      ///< J M^-1 J^T + CFM over motors_ (fixed within a step)
  Eigen::LDLT<Eigen::MatrixXd> full_;  ///< of a_
  // Scratch, kept to avoid allocating every sweep.
  Eigen::VectorXd r_, delta_;
  std::vector<signed char> clamped_;  ///< solveClamped: 0 free, -1 / +1 held at the lower / upper bound
};

}  // namespace kpmp
