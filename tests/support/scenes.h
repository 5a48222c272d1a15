// Inline scenes, runs and hand-built K_m for planner tests (no YAML, no Prolog).
#pragma once

#include <memory>
#include <string>

#include "core/run_config.h"
#include "core/scene.h"
#include "knowledge/manipulation_knowledge.h"

namespace kpmp::test {

/// Absolute path of the shipped robot URDF.
std::string robotUrdfPath();

/// The shipped KUKA (start joints of scenario1, hand raised) on a 1.0 x 1.2 m table (top at
/// z = 0.40) with only a target cylinder (r 0.025, h 0.15) at (0.72, 0); gripper opening 0.10 m.
/// Uncertainty 0.01 m / 0.05 rad.
std::shared_ptr<SceneDescription> makeFreeScene();
/// makeFreeScene plus "blocker" (manipulatable box 0.06 x 0.12 x 0.10 at (0.57, 0)) and "wall"
/// (fixed box 0.12 x 0.04 x 0.20 at (0.72, 0.11)), as in configs/scenes/scenario1.yaml.
std::shared_ptr<SceneDescription> makeBlockedScene();
/// makeFreeScene plus fixed walls on either side of the target ("left_wall", "right_wall": boxes
/// 0.30 x 0.04 x 0.20 at (0.72, +-0.12)) and "front_box" (manipulatable box 0.06 x 0.16 x 0.10
/// at (0.60, 0)), which stands where the gripper body must be at every pre-grasp heading.
std::shared_ptr<SceneDescription> makeEnclosedScene();

/// A RunConfig over `scene`: engine "mock", dt 0.01 s, 1 thread, 200 iterations, durations
/// [5, 20] steps; other parameters at their defaults.
RunConfig makeRun(SceneHandle scene);

/// K_m built by hand: a world-axis-aligned target region of `targetRegionSize` centred on the
/// target; objects overlapping it (fixed ones excluded) are uncertain; every manipulatable object
/// gets one region around its side faces (lower 80 % of its height, 2 cm beyond the sides).
ManipulationKnowledge makeKnowledge(const SceneDescription& scene,
                                    const Vec3& targetRegionSize = Vec3(0.36, 0.36, 0.3));

}  // namespace kpmp::test
