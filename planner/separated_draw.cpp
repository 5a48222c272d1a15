#include "planner/separated_draw.h"

#include <algorithm>

#include "core/error.h"

namespace kpmp {

SeparatedDraw::SeparatedDraw(const UncertaintyModel& model, const BodyTable& bodies)
    : model_(&model), bodies_(&bodies), drawn_(bodies.size(), 0) {
  for (BodyId id : model.bodies()) drawn_[static_cast<std::size_t>(id)] = 1;
}

Overlaps SeparatedDraw::overlaps(IPhysicsWorld& world, const WorldState& s) const {
  world.setState(s);
  Overlaps out;
  const BodyTable& bodies = *bodies_;
  for (const Contact& c : world.detectContacts()) {
    if (!(c.depth > kOverlapDepth)) continue;
    if (bodies[c.a].role == BodyRole::Table || bodies[c.b].role == BodyRole::Table) continue;
    if (!drawn_[static_cast<std::size_t>(c.a)] && !drawn_[static_cast<std::size_t>(c.b)]) continue;
    const BodyId a = std::min(c.a, c.b), b = std::max(c.a, c.b);
    auto it = std::find_if(out.begin(), out.end(), [&](const Overlap& o) { return o.a == a && o.b == b; });
    if (it == out.end()) out.push_back({a, b, c.depth});
    else it->depth = std::max(it->depth, c.depth);
  }
  return out;
}

Overlaps SeparatedDraw::centreOverlaps(IPhysicsWorld& world, const WorldState& nominal,
                                       const UncertaintyRegion& region) const {
  WorldState centre = nominal;
  for (std::size_t i = 0; i < model_->bodies().size(); ++i)
    setPlanarPose(centre.bodies[static_cast<std::size_t>(model_->bodies()[i])].pose, region.objects[i].mean,
                  model_->headingAxis(i));
  try {
    return overlaps(world, centre);
  } catch (const Error&) {
    return {};  // planning goes on; the draws themselves are checked (separated)
  }
}

bool SeparatedDraw::separated(IPhysicsWorld& world, const WorldState& s, const Overlaps& allowed) const {
  Overlaps found;
  try {
    found = overlaps(world, s);
  } catch (const Error&) {
    return false;  // the engine could not check it: not a start to trust
  }
  for (const Overlap& o : found) {
    const auto it = std::find_if(allowed.begin(), allowed.end(),
                                 [&](const Overlap& m) { return m.a == o.a && m.b == o.b; });
    if (it == allowed.end() || o.depth > it->depth + kDepthSlack) return false;
  }
  return true;
}

int SeparatedDraw::sample(IPhysicsWorld& world, const WorldState& nominal, const UncertaintyRegion& region,
                          const Overlaps& allowed, Rng& rng, WorldState& out) const {
  model_->sampleState(nominal, region, rng, out);
  int refused = 0;
  while (!separated(world, out, allowed)) {
    if (refused + 1 >= kMaxDraws) return kMaxDraws;
    ++refused;
    model_->sampleState(nominal, region, rng, out);
  }
  return refused;
}

}  // namespace kpmp
