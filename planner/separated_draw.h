// SeparatedDraw: draws from U_E in which no uncertain object interpenetrates a body anew.
//
// The true world has no interpenetrating bodies, so a draw (Alg. 2 line 3) that puts an
// uncertain object into another object, a fixed wall or the robot is not a world execution can
// meet: the solver would push the bodies apart at the first step, and the trial would be judged on
// an impulse no real start has. Such a draw is drawn again from the same stream. Overlaps the
// mean state has itself (objects authored a little into each other, a finger against the object
// it pushes) are not the draw's doing and are allowed.
//
// Execution's starts, the confidence trials, the root's particles and plan validation all draw
// this way, so planning estimates its confidence on the starts execution replays from.
#pragma once

#include <utility>
#include <vector>

#include "core/body_table.h"
#include "core/physics_world.h"
#include "planner/random.h"
#include "planner/uncertainty.h"

namespace kpmp {

/// Body pairs (lower id first) in contact deeper than SeparatedDraw::kOverlapDepth.
using OverlapPairs = std::vector<std::pair<BodyId, BodyId>>;

class SeparatedDraw {
 public:
  /// m of penetration that makes a contact an overlap (any: a draw touching a body anew).
  static constexpr double kOverlapDepth = 0.0;
  /// Draws in all before the last one is kept overlapping (a region much wider than the gaps).
  static constexpr int kMaxDraws = 100;

  SeparatedDraw() = default;
  SeparatedDraw(const UncertaintyModel& model, const BodyTable& bodies);

  /// The overlapping pairs of `s` that involve an uncertain object, the table left out (objects
  /// rest on it). Collision detection only: `world` is set to `s`, no step is taken (a deep
  /// overlap fed to a solver step can abort ODE's LCP).
  OverlapPairs overlaps(IPhysicsWorld& world, const WorldState& s) const;

  /// `out` = a draw of `region` around `mean` (UncertaintyModel::sampleState) with no overlap
  /// beyond `meanOverlaps` (overlaps(world, mean)). Returns the draws refused: 0 for the first
  /// draw, kMaxDraws when every draw overlapped (the last is kept).
  int sample(IPhysicsWorld& world, const WorldState& mean, const UncertaintyRegion& region,
             const OverlapPairs& meanOverlaps, Rng& rng, WorldState& out) const;

 private:
  const UncertaintyModel* model_ = nullptr;
  const BodyTable* bodies_ = nullptr;
  std::vector<char> drawn_;  ///< per BodyId: an uncertain object
};

}  // namespace kpmp
