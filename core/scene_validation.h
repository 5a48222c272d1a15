// Private to core/: the semantic scene checks shared by validateScene() (scenes built in memory)
// and loadScene() (which knows the line of every key and which keys already failed to parse).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/scene.h"

namespace kpmp::detail {

/// Geometric tolerances of the start-state checks (m): every object must rest on the table top
/// (the bottom of its bounding box within kRestTolerance of it; fixed objects too, so a scene is
/// a physically possible start) and objects may touch each other but not overlap by more than
/// kOverlapTolerance.
inline constexpr double kRestTolerance = 0.002;
inline constexpr double kOverlapTolerance = 0.001;

struct ValidationContext {
  std::string file;
  /// 1-based line/column of a key path (0 when unknown).
  std::function<std::pair<int, int>(const std::string& key)> locate;
  /// True when the key (or something below it) already failed to parse: checks that would use
  /// its defaulted value are skipped so one mistake gives one message.
  std::function<bool(const std::string& key)> broken;
  /// The URDF could not be loaded and that was already reported.
  bool robotAlreadyReported = false;
};

std::vector<Diagnostic> validateScene(const SceneDescription& scene,
                                      const ValidationContext& context);

}  // namespace kpmp::detail
