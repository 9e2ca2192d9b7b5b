#pragma once
// The library's own view of a Robot's precomputed per-joint constants; not part of the public API.

#include "dhik/robot.hpp"

namespace dhik::detail {

struct RobotAccess {
  using Precomputed = Robot::Precomputed;
  static const std::vector<Precomputed>& precomputed(const Robot& robot) noexcept { return robot.pre_; }
  static const std::shared_ptr<const ClosedFormModel>& closed_form(const Robot& robot) noexcept {
    return robot.closed_form_;
  }
};

}  // namespace dhik::detail
