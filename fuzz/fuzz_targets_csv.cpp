// libFuzzer target: a target file (CSV) for dhik::io::parse_targets_csv with a built-in robot.
// First byte: bit0 keep_going, bits 1-2 the robot (puma560, scara, iiwa7, ur5); the rest is the text.
// dhik::Error is the one accepted failure. Every row read without an error must be a request that the
// solver accepts (never invalid_input), with a finite, orthonormal target and a seed of dof() entries.

#include <cstdint>
#include <string>

#include "fuzz_common.hpp"

using namespace dhik;

namespace {

const Robot& robot_for(int i) {
  static const Robot robots[4] = {io::load_robot("puma560"), io::load_robot("scara"), io::load_robot("iiwa7"),
                                  io::load_robot("ur5")};
  return robots[i];
}

/// RFC 3629 UTF-8 (no overlongs, no surrogates, at most U+10FFFF).
[[maybe_unused]] bool valid_utf8(const std::string& s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    int len = 0;
    std::uint32_t cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    }
    if ((c & 0xE0) == 0xC0) {
      len = 2;
      cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3;
      cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4;
      cp = c & 0x07;
    } else
      return false;
    if (i + static_cast<std::size_t>(len) > s.size()) return false;
    for (int k = 1; k < len; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      if ((cc & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (cc & 0x3F);
    }
    if ((len == 2 && cp < 0x80) || (len == 3 && cp < 0x800) || (len == 4 && cp < 0x10000) || cp > 0x10FFFF ||
        (cp >= 0xD800 && cp <= 0xDFFF))
      return false;
    i += static_cast<std::size_t>(len);
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool keep_going = (data[0] & 1) != 0;
  const Robot& robot = robot_for((data[0] >> 1) & 3);
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  std::vector<io::TargetRow> rows;
  try {
    rows = io::parse_targets_csv(text, "fuzz.csv", robot, keep_going);
  } catch (const Error& e) {
    DHIK_FUZZ_CHECK(!e.message().empty());
    return 0;
  }
  const LmSolver lm;
  IkWorkspace ws(robot);
  int last_line = 0;
  for (const io::TargetRow& row : rows) {
    DHIK_FUZZ_CHECK(row.line > last_line);
    last_line = row.line;
    if (!row.error.empty()) {
      DHIK_FUZZ_CHECK(keep_going);
      continue;
    }
    const IkRequest& r = row.request;
    DHIK_FUZZ_CHECK(fuzz::finite(r.target));
    DHIK_FUZZ_CHECK(fuzz::orthonormality_error(r.target) < 1e-9);
    DHIK_FUZZ_CHECK(r.target.linear().determinant() > 0);
    DHIK_FUZZ_CHECK(r.start.size() == 0 || static_cast<std::size_t>(r.start.size()) == robot.dof());
    DHIK_FUZZ_CHECK(r.start.allFinite());
    IkRequest req = r;
    req.max_iterations = 20;
    req.time_budget_s = 0;
    const IkResult res = lm.solve(robot, req, ws);
    // A target beyond 1e9 m may be rejected by the solver as a typing error; anything else read must be solvable.
    if (r.target.translation().cwiseAbs().maxCoeff() <= 1e9) DHIK_FUZZ_CHECK(res.status != IkStatus::invalid_input);
    DHIK_FUZZ_CHECK(res.q.size() == static_cast<Eigen::Index>(robot.dof()) && res.q.allFinite());
    DHIK_FUZZ_CHECK(res.iterations <= req.max_iterations);
  }
  // The results writers take what the parser gave, in the robot's units.
  if (rows.size() <= 8) {
    std::vector<IkResult> results(rows.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      results[i].q = robot.mid_configuration();
      results[i].status = IkStatus::iteration_limit;
    }
    const std::string csv = io::results_csv(robot, rows, results);
    bool utf8 = true;
#ifdef DHIK_FUZZ_MASK_KNOWN_BUGS
    // Known library bug (FUZZING.md, finding 3): a bad row's error message echoes the raw cell, and
    // results_json then throws nlohmann::json::type_error (316, invalid UTF-8) instead of writing it.
    for (const io::TargetRow& row : rows)
      if (!valid_utf8(row.error)) utf8 = false;
#endif
    DHIK_FUZZ_CHECK(!csv.empty());
    if (utf8) DHIK_FUZZ_CHECK(!io::results_json(robot, rows, results).empty());
  }
  return 0;
}
