// Per-engine tolerances of the conformance suite, in one table. Each engine's owner may tune only
// its own row, and must say in the comment what was measured. A row may be looser than the issue's
// requirements only where the issue leaves the number open (free-fall integration error, sag).
#pragma once

#include <string>

namespace kpmp::test {

struct EngineTolerances {
  /// m, |z - analytic| of a box after 0.2 s of free fall. Semi-implicit Euler lags the analytic
  /// parabola by g * dt * t / 2 = 4.9 mm at dt 0.005, t 0.2 s, so the bound sits just above that.
  double freeFallPosition = 0.0055;
  /// m/s, |vz + g t| after 0.2 s (constant acceleration: exact up to rounding).
  double freeFallVelocity = 1e-6;
  /// m, displacement of a resting object in 2 s (issue 3: < 1 mm).
  double restingDrift = 0.001;
  /// fraction, |qd - u| / |u| per joint after 0.1 s in free space (issue 3: 2 %).
  double trackingRelative = 0.02;
  /// rad, max |q - q0| of any arm joint after 1 s with zero command (gravity on).
  double sag = 1e-3;
  /// m, minimum advance of the pushed box along the push direction.
  double pushMinAdvance = 0.015;
  /// m, max sideways motion of the pushed box.
  double pushMaxLateral = 0.01;
  /// m, max displacement of the target behind the pushed box.
  double targetDisturbance = 0.001;
};

inline EngineTolerances tolerancesFor(const std::string& engine) {
  EngineTolerances t;
  if (engine == "ode") {
    // Measured (dt 0.005, RelWithDebInfo): free-fall z error 4.9 mm, v error < 1e-12; resting drift
    // < 0.01 mm in 2 s; tracking error < 0.1 %; sag 2.6e-8 rad in 1 s (dWorldStep solves the motor
    // rows exactly; only the 1e-9 joint CFM lets the arm give): measured 2.6e-8 rad.
    t.sag = 1e-5;
  } else if (engine == "bullet") {
    // Measured (dt 0.005, 50 solver iterations, RelWithDebInfo): free-fall z error 4.9 mm (the
    // semi-implicit Euler lag), v error < 1e-15; resting drift 1.2e-6 m in 2 s (3.7e-6 m in 10 s);
    // tracking error < 0.09 % after 0.1 s; sag 1e-8 rad in 1 s at the waiting pose (1e-7 in 10 s;
    // 3e-5 rad in 2 s with the DESIGN.md start joints, the worst pose tried): the velocity motors'
    // rows are solved iteratively with the contacts, so a small residual remains. Since the motors
    // are solved as one block (session 12, motor_block_solver.h) the sag at the waiting pose is 0
    // to the printed digits and a 1 s free motion of changing commands stays within 5.3e-7 rad of
    // ODE's joint path (1.6e-3 rad before); the bound is kept for the worse poses.
    t.sag = 1e-4;
  }
  return t;
}

}  // namespace kpmp::test
