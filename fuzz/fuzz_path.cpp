// libFuzzer target: solve_path on a robot (a built-in one, or one decoded as fuzz_common.hpp says)
// with fuzzed waypoints, start and options. Layout after the robot choice:
//   u8 robot: % 12 < 9 a built-in robot (dhik::io::builtin_robot_names()'s order), else a decoded one
//   [decoded robot]
//   u8 mode: bit0 the start is decoded (n num; else the middle of the limits), bit1 the waypoints are
//            FK of the start moved by decoded steps (else 6 num x y z A B C each), bit2 the options'
//            numbers follow, bit3 weights follow, bit4 a waypoint repeats the one before
//   u8 waypoints % 9 (0 to 8)
//   [start] [per waypoint: n num steps (scaled by 1e-2 and added to the previous q), or 6 num]
//   u8 flags: bits 0-1 secondary goal, bit2 smooth, bit3 branch_labels, bit4 keep_branch,
//             bit5 keep_subdivisions
//   u8 depth % 32 (31: refused), u8 max_subdivisions % 64, u8 max_iterations_per_pose % 40 + 1
//   [5 num: max_revolute_step, max_prismatic_step, position and orientation tolerances, secondary_gain]
//   [6 num weights]
//
// What the library promises (include/dhik/path.hpp):
//  - solve_path never throws for these inputs and never crashes;
//  - invalid_input has a message and no points; a malformed start or option is invalid_input;
//  - complete: every waypoint reached in order, a point each (keep_subdivisions: every point solved,
//    each stepping at most the step allowed from the point before), no failed_index;
//  - discontinuous: failed_index names a waypoint, the issue is not none, a message says why, and the
//    points are those of the waypoints before it;
//  - every point: n finite joint values within the limits, max_step and max_step_joint as set_step
//    defines them, errors finite (within the tolerances where every component is weighted as 1);
//  - the subdivisions summed never exceed max_subdivisions;
//  - the same input gives the same path (iterations only, no clock).

#include <cstdint>
#include <vector>

#include "fuzz_common.hpp"

using namespace dhik;

namespace {

/// DHIK_FUZZ_VERBOSE=1: what was decoded and what the path came to, to turn a finding into a report.
void dump(const Robot& robot, const std::vector<Transform>& poses, const Eigen::VectorXd& start, const PathOptions& o,
          const PathResult& p) {
  if (std::getenv("DHIK_FUZZ_VERBOSE") == nullptr) return;
  std::fprintf(stderr, "robot %s, %zu joints\nstart:", robot.name().c_str(), robot.dof());
  for (Eigen::Index i = 0; i < start.size(); ++i) std::fprintf(stderr, " %.17g", start[i]);
  std::fprintf(stderr, "\n");
  for (const Transform& t : poses) {
    const auto& m = t.matrix();
    std::fprintf(stderr, "pose:");
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) std::fprintf(stderr, " %.17g", m(r, c));
    std::fprintf(stderr, "\n");
  }
  std::fprintf(stderr,
               "options: steps %.17g %.17g, depth %d, subdivisions %lld, iterations %d, tolerances %.17g %.17g, "
               "goal %s, gain %g, smooth %d, labels %d, keep_branch %d, keep_subdivisions %d, weights",
               o.max_revolute_step, o.max_prismatic_step, o.max_subdivision_depth, o.max_subdivisions,
               o.max_iterations_per_pose, o.position_tolerance, o.orientation_tolerance, to_string(o.secondary),
               o.secondary_gain, o.smooth, o.branch_labels, o.keep_branch, o.keep_subdivisions);
  for (int i = 0; i < 6; ++i) std::fprintf(stderr, " %g", o.weights[i]);
  std::fprintf(stderr, "\nresult: %s, failed_index %d, issue %s, joint %d, iterations %d: %s\n", to_string(p.status),
               p.failed_index, to_string(p.issue), p.joint, p.iterations, p.message.c_str());
  for (const PathPoint& pt : p.points) {
    std::fprintf(stderr, "  waypoint %d fraction %g errors %.3g m %.3g rad, step %.3g (joint %d), %d subdivisions, q:",
                 pt.waypoint, pt.fraction, pt.position_error, pt.orientation_error, pt.max_step, pt.max_step_joint,
                 pt.subdivisions);
    for (Eigen::Index i = 0; i < pt.q.size(); ++i) std::fprintf(stderr, " %.17g", pt.q[i]);
    std::fprintf(stderr, "\n");
  }
}

bool same(const PathResult& a, const PathResult& b) {
  if (a.status != b.status || a.failed_index != b.failed_index || a.issue != b.issue || a.joint != b.joint ||
      a.points.size() != b.points.size() || a.iterations != b.iterations || a.message != b.message)
    return false;
  for (std::size_t k = 0; k < a.points.size(); ++k)
    if (!(a.points[k].q.size() == b.points[k].q.size() && (a.points[k].q.array() == b.points[k].q.array()).all()))
      return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Reader in(data, size);
  const std::uint8_t choice = in.u8();
  std::optional<Robot> robot_opt;
  const std::vector<std::string> names = io::builtin_robot_names();
  if (choice % 12 < names.size())
    robot_opt = io::load_robot(names[choice % 12]);
  else
    robot_opt = fuzz::decode_robot(in);
  if (!robot_opt) return 0;
  const Robot& robot = *robot_opt;
  const auto n = static_cast<Eigen::Index>(robot.dof());
  const std::uint8_t mode = in.u8();
  const int count = in.u8() % 9;

  Eigen::VectorXd start = (mode & 1) ? fuzz::decode_q(in, robot.dof()) : robot.mid_configuration();
  std::vector<Transform> poses;
  Eigen::VectorXd q = start.allFinite() ? start : robot.mid_configuration();
  for (int k = 0; k < count; ++k) {
    if ((mode & 16) && !poses.empty() && (in.u8() & 1)) {
      poses.push_back(poses.back());
      continue;
    }
    if (mode & 2) {
      for (Eigen::Index i = 0; i < n; ++i) q[i] += 1e-2 * in.num();
      poses.push_back(q.allFinite() ? fk(robot, q) : fuzz::decode_xyz_abc(in));
    } else {
      poses.push_back(fuzz::decode_xyz_abc(in));
    }
  }

  PathOptions o;
  const std::uint8_t flags = in.u8();
  o.secondary = static_cast<SecondaryGoal>(flags & 3);
  o.smooth = (flags & 4) != 0;
  o.branch_labels = (flags & 8) != 0;
  o.keep_branch = (flags & 16) != 0;
  o.keep_subdivisions = (flags & 32) != 0;
  o.max_subdivision_depth = in.u8() % 32;
  o.max_subdivisions = in.u8() % 64;  // small: each input stays fast
  o.max_iterations_per_pose = in.u8() % 40 + 1;
  if (mode & 4) {
    o.max_revolute_step = in.num();
    o.max_prismatic_step = in.num();
    o.position_tolerance = in.num();
    o.orientation_tolerance = in.num();
    o.secondary_gain = in.num();
  }
  if (mode & 8)
    for (int i = 0; i < 6; ++i) o.weights[i] = in.num();

  IkWorkspace ws(robot);
  const PathResult p = solve_path(robot, poses, start, o, ws);
  dump(robot, poses, start, o, p);

  DHIK_FUZZ_CHECK(std::isfinite(p.time_us) && p.time_us >= 0);
  DHIK_FUZZ_CHECK(p.iterations >= 0);
  if (!start.allFinite() || start.size() != n || !(o.max_revolute_step > 0) || !(o.max_prismatic_step > 0) ||
      o.max_subdivision_depth > 30 || !(o.position_tolerance > 0) || !(o.orientation_tolerance > 0) ||
      !std::isfinite(o.secondary_gain) || o.secondary_gain < 0 || !o.weights.allFinite() ||
      (o.weights.array() < 0).any() || !(o.weights.maxCoeff() > 0))
    DHIK_FUZZ_CHECK(p.status == PathStatus::invalid_input);
  if (p.status == PathStatus::invalid_input) {
    DHIK_FUZZ_CHECK(!p.message.empty());
    DHIK_FUZZ_CHECK(p.points.empty());
    return 0;
  }
  DHIK_FUZZ_CHECK(robot.within_limits(start, 1e-9));

  if (p.status == PathStatus::complete) {
    DHIK_FUZZ_CHECK(p.failed_index == -1 && p.issue == PathIssue::none);
    if (!o.keep_subdivisions) DHIK_FUZZ_CHECK(p.points.size() == poses.size());
    DHIK_FUZZ_CHECK(p.points.size() >= poses.size());
  } else {
    DHIK_FUZZ_CHECK(p.status == PathStatus::discontinuous);
    DHIK_FUZZ_CHECK(p.failed_index >= 0 && static_cast<std::size_t>(p.failed_index) < poses.size());
    DHIK_FUZZ_CHECK(p.issue != PathIssue::none);
    DHIK_FUZZ_CHECK(!p.message.empty());
    DHIK_FUZZ_CHECK(p.joint >= -1 && p.joint < static_cast<int>(n));
    if (!o.keep_subdivisions) DHIK_FUZZ_CHECK(p.points.size() == static_cast<std::size_t>(p.failed_index));
  }

  const bool unit_weights = (o.weights.array() == 1.0).all();
  long long subdivisions = 0;
  int last_waypoint = -1;
  double last_fraction = 0;
  for (std::size_t k = 0; k < p.points.size(); ++k) {
    const PathPoint& pt = p.points[k];
    const Eigen::VectorXd previous = k == 0 ? start : Eigen::VectorXd(p.points[k - 1].q);
    DHIK_FUZZ_CHECK(pt.q.size() == n && pt.q.allFinite());
    DHIK_FUZZ_CHECK(robot.within_limits(pt.q, 1e-9));
    DHIK_FUZZ_CHECK(pt.status == IkStatus::converged);
    DHIK_FUZZ_CHECK(std::isfinite(pt.position_error) && std::isfinite(pt.orientation_error));
    if (unit_weights) {
      DHIK_FUZZ_CHECK(pt.position_error <= o.position_tolerance * (1 + 1e-6) + 1e-12);
      DHIK_FUZZ_CHECK(pt.orientation_error <= o.orientation_tolerance * (1 + 1e-6) + 1e-12);
    }
    // Waypoints in order, each one's subdivisions (keep_subdivisions) before it, fractions rising.
    DHIK_FUZZ_CHECK(pt.waypoint == last_waypoint + 1 && static_cast<std::size_t>(pt.waypoint) < poses.size());
    DHIK_FUZZ_CHECK(pt.fraction > last_fraction && pt.fraction <= 1);
    if (pt.fraction == 1.0) {
      last_waypoint = pt.waypoint;
      last_fraction = 0;
    } else {
      DHIK_FUZZ_CHECK(o.keep_subdivisions && pt.subdivisions == 0);
      last_fraction = pt.fraction;
    }
    DHIK_FUZZ_CHECK(pt.subdivisions >= 0);
    subdivisions += pt.subdivisions;
    // max_step: the step of the joint largest against its allowance.
    DHIK_FUZZ_CHECK(pt.max_step_joint >= -1 && pt.max_step_joint < static_cast<int>(n));
    auto allowed = [&](Eigen::Index i) {
      return robot.joints()[static_cast<std::size_t>(i)].type == JointType::revolute ? o.max_revolute_step
                                                                                     : o.max_prismatic_step;
    };
    double worst = 0;
    for (Eigen::Index i = 0; i < n; ++i) worst = std::max(worst, std::abs(pt.q[i] - previous[i]) / allowed(i));
    if (pt.max_step_joint >= 0) {
      const auto j = static_cast<Eigen::Index>(pt.max_step_joint);
      DHIK_FUZZ_CHECK(pt.max_step == std::abs(pt.q[j] - previous[j]));
      DHIK_FUZZ_CHECK(pt.max_step / allowed(j) == worst);
    }
    // Every point solved is a row: each steps within the allowance from the row before (a point
    // without subdivisions does too).
    if ((o.keep_subdivisions && p.ok()) || pt.subdivisions == 0) DHIK_FUZZ_CHECK(worst <= 1 + 1e-9);
  }
  DHIK_FUZZ_CHECK(subdivisions <= o.max_subdivisions);

  // The same input, the same path.
  IkWorkspace again(robot);
  DHIK_FUZZ_CHECK(same(p, solve_path(robot, poses, start, o, again)));
  return 0;
}
