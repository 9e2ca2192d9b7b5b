// libFuzzer target: the input is a URDF file for dhik::io::import_urdf, optionally after a first line
// "@M [BASE [TIP]]": M a digit 0..7 (bit 0: modified convention, bit 1: no snapping, bit 2: mm and
// degrees), BASE and TIP links ('-': the default). Without that line the whole input is the text, in
// mode 0 with the default links. dhik::Error is the one accepted failure, with a usable message;
// any other exception escapes and is a finding, as is a crash, a sanitizer report, a leak or a hang.
// A converted robot must have 1 to 32 joints with finite D-H rows and finite FK, a finite residual
// (below round-off without snapping: the converter refuses otherwise), and its robot file must read
// back to the same robot.

#include <algorithm>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"

using namespace dhik;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  int mode = 0;
  io::UrdfOptions options;
  if (text.size() >= 2 && text[0] == '@' && text[1] >= '0' && text[1] <= '7') {
    mode = text[1] - '0';
    const std::size_t eol = std::min(text.find('\n'), text.size());
    std::string base, tip;
    std::size_t pos = 2;
    for (std::string* word : {&base, &tip}) {
      while (pos < eol && text[pos] == ' ') ++pos;
      while (pos < eol && text[pos] != ' ') *word += text[pos++];
      if (*word == "-") word->clear();
    }
    options.base = base;
    options.tip = tip;
    text.erase(0, std::min(eol + 1, text.size()));
  }
  options.convention = (mode & 1) ? DhConvention::modified : DhConvention::standard;
  options.snap = !(mode & 2);
  if (mode & 4) options.units = Units{LengthUnit::mm, AngleUnit::deg};
  std::optional<io::UrdfImport> imp;
  try {
    imp = io::import_urdf(text, "fuzz.urdf", options);
  } catch (const Error& e) {
    DHIK_FUZZ_CHECK(!e.message().empty());
    DHIK_FUZZ_CHECK(std::string(e.what()).find(e.message()) != std::string::npos);
    return 0;
  }
  const Robot& robot = imp->robot;
  DHIK_FUZZ_CHECK(robot.dof() >= 1 && robot.dof() <= kMaxJoints);
  DHIK_FUZZ_CHECK(std::isfinite(imp->residual_position) && std::isfinite(imp->residual_orientation));
  DHIK_FUZZ_CHECK(imp->residual_position >= 0 && imp->residual_orientation >= 0);
  if (!options.snap) DHIK_FUZZ_CHECK(imp->snapped.empty());
  for (const Joint& j : robot.joints()) {
    DHIK_FUZZ_CHECK(!j.name.empty());
    DHIK_FUZZ_CHECK(std::isfinite(j.dh.a) && std::isfinite(j.dh.alpha) && std::isfinite(j.dh.d) &&
                    std::isfinite(j.dh.theta));
    if (j.type == JointType::prismatic) DHIK_FUZZ_CHECK(j.limits.has_value());
  }
  DHIK_FUZZ_CHECK(fuzz::finite(robot.base()) && fuzz::finite(robot.tool()));
  const Eigen::VectorXd mid = robot.mid_configuration();
  const Transform t = fk(robot, mid);
  DHIK_FUZZ_CHECK(fuzz::finite(t));
  DHIK_FUZZ_CHECK(fuzz::orthonormality_error(t) < 1e-6);

  // The robot file reads back to the same robot.
  const std::string yaml = io::robot_yaml(robot);
  std::optional<Robot> back;
  try {
    back = io::parse_robot_yaml(yaml, "written.yaml");
  } catch (const Error& e) {
    std::fprintf(stderr, "%s\n%s\n", e.what(), yaml.c_str());
    DHIK_FUZZ_CHECK(!"the written robot file does not read back");
  }
  DHIK_FUZZ_CHECK(back->dof() == robot.dof());
  for (std::size_t i = 0; i < robot.dof(); ++i) DHIK_FUZZ_CHECK(back->joint(i).name == robot.joint(i).name);
  const Transform tb = fk(*back, mid);
  DHIK_FUZZ_CHECK((tb.translation() - t.translation()).norm() <= 1e-9 * (1 + robot.reach_bound()));
  DHIK_FUZZ_CHECK(rotation_angle(tb.linear().transpose() * t.linear()) <= 1e-9);
  return 0;
}
