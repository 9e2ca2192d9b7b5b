#pragma once
// The library's own view of a Robot's precomputed per-joint constants; not part of the public API.

#include "dhik/robot.hpp"

namespace dhik::detail {

struct RobotAccess {
  using Precomputed = Robot::Precomputed;
  static const std::vector<Precomputed>& precomputed(const Robot& robot) noexcept { return robot.pre_; }
};

}  // namespace dhik::detail
