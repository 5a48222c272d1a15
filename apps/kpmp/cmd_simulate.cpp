// kpmp simulate RUN.yaml [--engine E] [--seconds T] [--control "j1=0.3,j2=-0.2"]
//
// Runs the run file's scene forward under a constant joint-velocity command and prints, per
// object, how far it moved and whether it is still on the table, plus the final state hash and
// the mean step time: a quick check for a scene author that objects rest and a push does what
// they expect.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "apps/kpmp/commands.h"
#include "apps/kpmp/option_checks.h"
#include "core/decimal.h"
#include "core/error.h"
#include "core/run_config.h"
#include "engines/builtin.h"

namespace kpmp::cli {
namespace {

Error controlError(const std::string& message) {
  Diagnostic d;
  d.file = "--control";
  d.key = "control";
  d.message = message;
  return Error(d);
}

/// "j1=0.3,lwr_joint_4=-0.2": joints by 1-based index (jN) or by URDF name; rad/s; unnamed
/// joints get 0. Throws Error on any malformed item, unknown joint, duplicate or non-finite value.
std::vector<double> parseControl(const std::string& spec, const RobotModel& robot) {
  std::vector<double> u(robot.dof(), 0.0);
  std::vector<bool> seen(robot.dof(), false);
  if (spec.empty()) return u;
  std::size_t start = 0;
  while (start <= spec.size()) {
    const std::size_t comma = std::min(spec.find(',', start), spec.size());
    // "j1=0.1, j2=0.2" as typed: spaces around an item, its name or its value are not part of them.
    auto trimmed = [](std::string t) {
      const auto b = t.find_first_not_of(" \t");
      const auto e = t.find_last_not_of(" \t");
      return b == std::string::npos ? std::string() : t.substr(b, e - b + 1);
    };
    std::string item = trimmed(spec.substr(start, comma - start));
    start = comma + 1;
    if (const std::size_t at = item.find('='); at != std::string::npos)
      item = trimmed(item.substr(0, at)) + "=" + trimmed(item.substr(at + 1));
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw controlError("expected NAME=VALUE, got '" + item + "' (e.g. \"j1=0.3,j2=-0.2\")");
    const std::string name = item.substr(0, eq);
    const std::string value = item.substr(eq + 1);
    int index = -1;
    for (std::size_t i = 0; i < robot.dof(); ++i)
      if (robot.joints()[static_cast<std::size_t>(robot.armJoints()[i])].name == name)
        index = static_cast<int>(i);
    // jK counts from j1 as written: "j01" or "j+1" is not a name this accepts.
    if (index < 0 && name.size() > 1 && name[0] == 'j' && name[1] != '0' &&
        name.find_first_not_of("0123456789", 1) == std::string::npos) {
      const long n = std::strtol(name.c_str() + 1, nullptr, 10);
      if (n >= 1 && n <= static_cast<long>(robot.dof())) index = static_cast<int>(n - 1);
    }
    if (index < 0) {
      std::string names;
      for (int j : robot.armJoints())
        names += " " + robot.joints()[static_cast<std::size_t>(j)].name;
      throw controlError("unknown arm joint '" + name + "'; use j1..j" +
                         std::to_string(robot.dof()) + " or one of:" + names);
    }
    const auto parsed = parseDecimal(value);
    if (!parsed) throw controlError("value of '" + name + "' is not a finite decimal number: '" + value + "'");
    const double v = *parsed;
    if (seen[static_cast<std::size_t>(index)])
      throw controlError("joint '" + name + "' given twice");
    // Beyond the URDF limit the motors cannot follow it, and a huge value blows the step up.
    const double limit = robot.joints()[static_cast<std::size_t>(robot.armJoints()[static_cast<std::size_t>(index)])].limits.velocity;
    if (limit > 0.0 && std::abs(v) > limit)
      throw controlError("value of '" + name + "' (" + value + " rad/s) exceeds the joint's URDF velocity limit " +
                         std::to_string(limit) + " rad/s");
    seen[static_cast<std::size_t>(index)] = true;
    u[static_cast<std::size_t>(index)] = v;
    if (comma == spec.size()) break;
  }
  return u;
}

struct SimulateOptions {
  std::string runFile;
  std::string engine;
  double seconds = 2.0;
  std::string control;
};

int simulate(const SimulateOptions& o) {
  if (!o.engine.empty()) requireEngine(o.engine);
  const RunConfig run = loadRun(o.runFile);
  const std::string engine = o.engine.empty() ? run.engine : o.engine;
  const SceneDescription& scene = *run.scene;
  const std::vector<double> u = parseControl(o.control, *scene.robotModel);
  if (!(std::isfinite(o.seconds) && o.seconds > 0.0))
    throw controlError("--seconds must be positive");

  auto world = makeWorld(engine, run.scene, run.physics);
  const WorldState s0 = world->state();
  world->setJointVelocityCommand(u);
  const double dt = world->options().timeStep;
  const long steps = std::max(1L, std::lround(o.seconds / dt));

  long done = 0;
  bool blownUp = false;
  const auto t0 = std::chrono::steady_clock::now();
  for (; done < steps; ++done) {
    if (world->step() == StepStatus::BlownUp) {
      blownUp = true;
      ++done;
      break;
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  const double usPerStep =
      std::chrono::duration<double, std::micro>(t1 - t0).count() / static_cast<double>(done);
  const WorldState s1 = world->state();

  std::printf("scene %s, engine %s, %ld steps of %g s (%g s)\n", scene.name.c_str(), engine.c_str(),
              done, dt, static_cast<double>(done) * dt);
  std::printf("control [rad/s]:");
  for (double v : u) std::printf(" %g", v);
  std::printf("\n\n%-20s %-14s %12s %10s\n", "object", "role", "moved [mm]", "on table");
  const Pose tableInv = scene.table.pose.inverse();
  const Vec3 half = 0.5 * scene.table.size;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const auto& object = scene.objects[i];
    const BodyId id = world->bodies().ofObject(static_cast<int>(i));
    const Pose& p0 = s0.bodies[static_cast<std::size_t>(id)].pose;
    const Pose& p1 = s1.bodies[static_cast<std::size_t>(id)].pose;
    const double moved = (p1.position - p0.position).norm();
    // On the table: centre above the table top's rectangle and not lower than it started by more
    // than the validity checker's fall height.
    const Vec3 local = tableInv * p1.position;
    const bool onTable = std::abs(local.x()) <= half.x() && std::abs(local.y()) <= half.y() &&
                         p1.position.z() >= p0.position.z() - run.validity.fallHeight;
    std::printf("%-20s %-14s %12.3f %10s\n", object.name.c_str(), toString(object.role),
                1000.0 * moved, onTable ? "yes" : "NO");
  }
  std::printf("\nfinal state hash: %s\n", hashToString(s1.hash()).c_str());
  std::printf("step time: %.1f us/step (mean over %ld steps)\n", usPerStep, done);
  if (blownUp) {
    std::printf("simulation BLEW UP at t = %g s (non-finite values or a speed beyond %g)\n",
                s1.time, world->options().maxSpeed);
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

CommandRunner addSimulateCommand(CLI::App& app) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand(
      "simulate",
      "Run a scene forward under a constant joint-velocity command and report object motion");
  sub->add_option("run", options->runFile, "run file (configs/runs/*.yaml)")->required();
  sub->add_option("--engine", options->engine,
                  "physics engine, overriding the run file's (ode, bullet)")
      ->check(nonEmptyEngine());
  sub->add_option("--seconds", options->seconds, "simulated time in s (default 2, at most 3600)")
      ->check(positiveFinite(3600));
  sub->add_option(
      "--control", options->control,
      "joint velocities in rad/s, e.g. \"j1=0.3,j2=-0.2\" (jN = N-th arm joint, or URDF joint "
      "names); unnamed joints 0");
  return [options] { return simulate(*options); };
}

}  // namespace kpmp::cli
