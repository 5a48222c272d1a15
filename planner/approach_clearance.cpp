#include "planner/approach_clearance.h"

#include <algorithm>
#include <cmath>

#include "core/body_table.h"
#include "planner/pose_sampler.h"

namespace kpmp {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

ApproachClearance::ApproachClearance(const SceneDescription& scene, const BodyTable& bodies, const GoalRegion& goal,
                                     std::vector<BodyId> uncertain)
    : scene_(&scene), goal_(&goal), target_(bodies.target()), uncertain_(std::move(uncertain)) {
  for (std::size_t i = 0; i < scene.objects.size(); ++i) objectBodies_.push_back(bodies.ofObject(static_cast<int>(i)));
}

bool ApproachClearance::open(const WorldState& state, const UncertaintyRegion& region, const Vec3& targetSigma) const {
  return fits(state, &region, targetSigma);
}

bool ApproachClearance::openPastFixed(const WorldState& state, const Vec3& targetSigma) const {
  return fits(state, nullptr, targetSigma);
}

// `region` null: the fixed objects and the table only.
bool ApproachClearance::fits(const WorldState& state, const UncertaintyRegion* region, const Vec3& targetSigma) const {
  std::vector<Box> obstacles;
  for (std::size_t i = 0; i < objectBodies_.size(); ++i) {
    const BodyId id = objectBodies_[i];
    if (id == target_) continue;
    if (!region && scene_->objects[i].role != BodyRole::Fixed) continue;
    Box b{state.bodies[static_cast<std::size_t>(id)].pose, scene_->objects[i].shape.localHalfExtents()};
    const auto u = std::find(uncertain_.begin(), uncertain_.end(), id);
    if (region && u != uncertain_.end()) {
      const Vec3& sigma = region->objects[static_cast<std::size_t>(u - uncertain_.begin())].sigma;
      // Grown in the object's own x and y: its bounding box then holds the disc of that radius
      // about its footprint's corners (and more).
      const double grow = kSigmas * std::max(sigma.x(), sigma.y());
      b.halfExtents += Vec3(grow, grow, 0.0);
    }
    obstacles.push_back(b);
  }
  obstacles.push_back(Box{scene_->table.pose, 0.5 * scene_->table.size});

  const Pose& target = state.bodies[static_cast<std::size_t>(target_)].pose;
  const Vec3 toTarget = target.position - scene_->robot.basePose.position;
  const double base = std::atan2(toTarget.y(), toTarget.x());
  const int headings = static_cast<int>(std::floor(0.5 * kPi / kHeadingStep + 1e-9));
  const std::vector<Box>& hand = goal_->handBoxes();
  auto fits = [&](const Pose& tcp) {
    for (const Box& h : hand) {
      const Box placed{tcp * h.pose, h.halfExtents};
      for (const Box& o : obstacles)
        if (placed.overlaps(o)) return false;
    }
    return true;
  };
  for (int i = -headings; i <= headings; ++i) {
    for (bool flip : {false, true}) {
      const Quat level = RegionBiasedPoseSampler::preGraspOrientation(base + i * kHeadingStep, flip);
      const Pose centre = goal_->centre(target, GoalRegion::pitchedDown(level, goal_->approachPitch()), targetSigma);
      const Vec3 approach = centre.rotation().col(2);
      bool clear = true;
      for (int r = 0; r <= kRetreatPoses && clear; ++r) {
        const double back = goal_->fingerLength() * r / kRetreatPoses;
        clear = fits(Pose(centre.position - back * approach, centre.orientation));
      }
      if (clear) return true;
    }
  }
  return false;
}

bool approachOpenPastFixed(const RunConfig& run) {
  const SceneDescription& scene = *run.scene;
  const BodyTable bodies(scene);
  const GoalRegion goal(run.scene, run.goal, run.planner.rotationWeight);
  const ApproachClearance clearance(scene, bodies, goal, {});
  const Vec3 sigma(scene.uncertainty.positionSigma, scene.uncertainty.positionSigma, scene.uncertainty.yawSigma);
  return clearance.openPastFixed(initialState(scene, bodies), sigma);
}

}  // namespace kpmp
