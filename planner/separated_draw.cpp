#include "planner/separated_draw.h"

#include <algorithm>

namespace kpmp {

SeparatedDraw::SeparatedDraw(const UncertaintyModel& model, const BodyTable& bodies)
    : model_(&model), bodies_(&bodies), drawn_(bodies.size(), 0) {
  for (BodyId id : model.bodies()) drawn_[static_cast<std::size_t>(id)] = 1;
}

OverlapPairs SeparatedDraw::overlaps(IPhysicsWorld& world, const WorldState& s) const {
  world.setState(s);
  OverlapPairs out;
  for (const Contact& c : world.detectContacts()) {
    if (!(c.depth > kOverlapDepth)) continue;
    const BodyTable& bodies = *bodies_;
    if (bodies[c.a].role == BodyRole::Table || bodies[c.b].role == BodyRole::Table) continue;
    if (!drawn_[static_cast<std::size_t>(c.a)] && !drawn_[static_cast<std::size_t>(c.b)]) continue;
    const std::pair<BodyId, BodyId> pair(std::min(c.a, c.b), std::max(c.a, c.b));
    if (std::find(out.begin(), out.end(), pair) == out.end()) out.push_back(pair);
  }
  return out;
}

int SeparatedDraw::sample(IPhysicsWorld& world, const WorldState& mean, const UncertaintyRegion& region,
                          const OverlapPairs& meanOverlaps, Rng& rng, WorldState& out) const {
  model_->sampleState(mean, region, rng, out);
  auto overlapping = [&] {
    for (const auto& pair : overlaps(world, out))
      if (std::find(meanOverlaps.begin(), meanOverlaps.end(), pair) == meanOverlaps.end()) return true;
    return false;
  };
  int refused = 0;
  while (overlapping()) {
    if (refused + 1 >= kMaxDraws) return kMaxDraws;
    ++refused;
    model_->sampleState(mean, region, rng, out);
  }
  return refused;
}

}  // namespace kpmp
