// SeparatedDraw: draws from U_E in which no uncertain object interpenetrates a body anew.
//
// The true world has no interpenetrating bodies, so a draw (Alg. 2 line 3) that puts an
// uncertain object into another object, a fixed wall or the robot is not a world execution can
// meet: the solver would push the bodies apart at the first step, and the trial would be judged on
// an impulse no real start has. Such a draw is drawn again from the same stream. Overlaps the
// region's centre has itself (objects authored a little into each other, a finger against the
// object it pushes) are not the draw's doing: a draw may deepen one by kDepthSlack at most.
//
// Execution's starts, the confidence trials, the root's particles and plan validation all draw
// this way, so planning estimates its confidence on the starts execution replays from.
#pragma once

#include <vector>

#include "core/body_table.h"
#include "core/physics_world.h"
#include "planner/random.h"
#include "planner/uncertainty.h"

namespace kpmp {

/// A body pair (a < b) in contact deeper than SeparatedDraw::kOverlapDepth, at its deepest point.
struct Overlap {
  BodyId a = -1;
  BodyId b = -1;
  double depth = 0.0;  ///< m
};
using Overlaps = std::vector<Overlap>;

class SeparatedDraw {
 public:
  /// m of penetration that makes a contact an overlap (any: a draw touching a body anew).
  static constexpr double kOverlapDepth = 0.0;
  /// m a draw may deepen an overlap its centre has. Why not any depth: after a push the finger
  /// sits in the object by a fraction of a millimetre in ODE and just short of it in Bullet; a
  /// pair-only allowance let ODE's draws put the object centimetres into the finger.
  static constexpr double kDepthSlack = 0.001;
  /// Draws in all before the last one is kept overlapping (a region much wider than the gaps).
  static constexpr int kMaxDraws = 100;

  SeparatedDraw() = default;
  SeparatedDraw(const UncertaintyModel& model, const BodyTable& bodies);

  /// The overlaps of `s` that involve an uncertain object, the table left out (objects rest on
  /// it). Collision detection only: `world` is set to `s`, no step is taken (a deep overlap fed
  /// to a solver step can abort ODE's LCP). Throws Error when the engine's collision pass fails.
  Overlaps overlaps(IPhysicsWorld& world, const WorldState& s) const;

  /// The overlaps of the state the draws are centred on: `nominal` with each uncertain object at
  /// its mean in `region` (below the root, Alg. 3's mean of the trials, not the node's own pose).
  /// None when the engine cannot check the centre: nothing is allowed then, so each draw is
  /// checked on its own (and the trial fed a state the engine refuses ends as engine_error).
  Overlaps centreOverlaps(IPhysicsWorld& world, const WorldState& nominal, const UncertaintyRegion& region) const;

  /// `out` = a draw of `region` around `nominal` (UncertaintyModel::sampleState) with no overlap
  /// beyond `allowed` (centreOverlaps(world, nominal, region)) deepened by more than kDepthSlack.
  /// A draw the engine cannot check counts as overlapping. Returns the draws refused: 0 for the
  /// first draw, kMaxDraws when every draw was refused (the last is kept).
  int sample(IPhysicsWorld& world, const WorldState& nominal, const UncertaintyRegion& region,
             const Overlaps& allowed, Rng& rng, WorldState& out) const;

 private:
  bool separated(IPhysicsWorld& world, const WorldState& s, const Overlaps& allowed) const;

  const UncertaintyModel* model_ = nullptr;
  const BodyTable* bodies_ = nullptr;
  std::vector<char> drawn_;  ///< per BodyId: an uncertain object
};

}  // namespace kpmp
