#pragma once
#include <vector>

namespace dhik::io::detail {
struct EmbeddedRobot {
  const char* name;
  const char* yaml;
};
/// Generated at build time from robots/*.yaml (cmake/EmbedRobots.cmake).
const std::vector<EmbeddedRobot>& embedded_robots();
}  // namespace dhik::io::detail
