// libFuzzer target: the input is a robot file (YAML text) for dhik::io::parse_robot_yaml.
// dhik::Error is the one accepted failure; any other exception escapes and is a finding, as is a
// crash, a sanitizer report, a leak or a hang. A robot that parses must have finite FK at q = 0 and
// at the middle of its limits, with an orthonormal rotation.

#include <cstdint>
#include <string>

#include "fuzz_common.hpp"

using namespace dhik;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<Robot> robot;
  try {
    robot = io::parse_robot_yaml(text, "fuzz.yaml");
  } catch (const Error& e) {
    // The message must be usable: non-empty, and what() carries it whole (echoed NUL bytes are
    // written as \0, so the C string is not cut short: FUZZING.md finding 5).
    DHIK_FUZZ_CHECK(!e.message().empty());
    DHIK_FUZZ_CHECK(std::string(e.what()).find(e.message()) != std::string::npos);
    return 0;
  }
  DHIK_FUZZ_CHECK(robot->dof() >= 1 && robot->dof() <= kMaxJoints);
  DHIK_FUZZ_CHECK(std::isfinite(robot->reach_bound()));
  for (const Joint& j : robot->joints()) {
    DHIK_FUZZ_CHECK(!j.name.empty());
    DHIK_FUZZ_CHECK(std::isfinite(j.dh.a) && std::isfinite(j.dh.alpha) && std::isfinite(j.dh.d) &&
                    std::isfinite(j.dh.theta));
    if (j.type == JointType::prismatic) DHIK_FUZZ_CHECK(j.limits.has_value());
    if (j.limits) DHIK_FUZZ_CHECK(j.limits->lower <= j.limits->upper);
  }
  DHIK_FUZZ_CHECK(fuzz::finite(robot->base()) && fuzz::finite(robot->tool()));

  Workspace ws(*robot);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot->dof()));
  const Eigen::VectorXd mid = robot->mid_configuration();
  DHIK_FUZZ_CHECK(mid.allFinite());
  DHIK_FUZZ_CHECK(robot->within_limits(mid, 1e-9));
  for (const Eigen::VectorXd* q : {&zero, &mid}) {
    const Transform t = fk(*robot, *q);
    DHIK_FUZZ_CHECK(fuzz::finite(t));
    DHIK_FUZZ_CHECK(fuzz::orthonormality_error(t) < 1e-6);
    // Every point of the chain lies within the reach bound of the base (up to rounding).
    if (robot->within_limits(*q)) {
      const double dist = (t.translation() - robot->base().translation()).norm();
      DHIK_FUZZ_CHECK(dist <= robot->reach_bound() * (1 + 1e-9) + 1e-9);
    }
  }
  return 0;
}
