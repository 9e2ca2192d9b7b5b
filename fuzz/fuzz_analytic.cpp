// libFuzzer target: a random D-H table of one closed-form class (the class's defining parameters
// forced, everything else from the input, numbers as fuzz_common.hpp decodes them), a configuration,
// its FK as the target; then solve_all and AutoSolver. Layout:
//   u8 class % 5 (0 spherical wrist, 1 three parallel axes, 2 7-DoF spherical shoulder and wrist,
//                 3 planar, 4 SCARA)
//   u8 flags: bit0 modified convention, bit1 base follows, bit2 tool follows, bit3 revolute limits,
//             bit4 move one defining parameter 1e-9 off the class, bit5 a start follows,
//             bit6 also the numerical method, bit7 no 2-pi copies
//   u8 shape: spherical: bits 0-2 joints 1-3 prismatic, bit3 wrist twists of +-pi/2 (signs: bits
//             4-5), bit6 axes 2 and 3 parallel (twist 0, or pi with bit7); three parallel: bits 0-1 twists of pi, bit2
//             axes 5 and 6 meet, bit3 a joint held (bits 4-6: which, % 6); planar/SCARA: bit0
//             three revolute joints, bits 1-2 where the prismatic joint goes, bits 3-6 twists of
//             pi, bit7 joint 1 held; 7-DoF: bits 0-1 the held joint
//   [base: 6 num] [tool: 6 num]
//   per joint: num a, alpha, d, theta; then per joint: [num lower, upper] (prismatic joints always,
//             revolute with bit3)
//   n num: the configuration (clamped into the limits); [n num: the start]
//   [u8 snap: % 4 = 0 none; 1 the wrist centre onto axis 1 (spherical wrist and 7-DoF classes,
//             joint 1 revolute: joints 2 and 3, and on a 7-DoF arm 4, by Gauss-Newton); 2 joint
//             (snap >> 2) % n to a minimum of the Jacobian's smallest singular value; 3 the
//             wrist's axes 4 and 6 (7-DoF: 5 and 7, or with bit2 the shoulder's 1 and 3) as near
//             in line as the joint between them takes them. Then clamped into the limits again:
//             the singular configurations a random one never reaches (tests/singular_snaps.hpp).
//             Absent, as in every input made before it, 0.]
//
// What the library promises (include/dhik/analytic.hpp):
//  - nothing throws or crashes; every solution is finite and reproduces the target (by the tests'
//    independent reference FK) on the weighted components, and its within_limits mark is right;
//  - the solutions within the limits come first, each group sorted by distance from the start;
//  - an arm moved 1e-9 off its class is not recognised as in it;
//  - where the closed form ran and says the set is complete, the arm is of a sane size and the
//    configuration not near a singularity, the generating configuration is among the solutions;
//    near one, where no solution is flagged singular, too (within 1e-6, or 1e-4 where the
//    Jacobian's conditioning is below 1e-8: between a merged pair's two solutions); and with the
//    configuration inside its limits, a complete set holds a solution within them (converged);
//  - AutoSolver answers with finite q, within the tolerances when it says converged, and never
//    unreachable by the closed form's proof (no LM iteration) for this reachable target;
//  - a held joint (a class whose closed form holds none: the numerical method) stays at its
//    value in every solution and in AutoSolver's answer (a revolute one modulo 2 pi).
#include <cstdint>

#include "fuzz_common.hpp"
#include "singular_snaps.hpp"
#include "test_support.hpp"

using namespace dhik;

namespace {

constexpr double kPi = std::numbers::pi;

struct Row {
  bool prismatic = false;
  DhRow dh;
};

/// Reads the rows' numbers; the class's defining parameters are then forced.
std::vector<Row> read_rows(fuzz::Reader& in, const std::vector<bool>& prismatic) {
  std::vector<Row> rows(prismatic.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].prismatic = prismatic[i];
    rows[i].dh = {in.num(), in.num(), in.num(), in.num()};
  }
  return rows;
}

/// Joint j holds the value v (a revolute joint's copy of it, within rounding; a prismatic joint exactly).
bool held_at(const Robot& robot, int j, double value, double v) {
  if (robot.joints()[static_cast<std::size_t>(j)].type == JointType::prismatic) return value == v;
  return std::abs(std::remainder(value - v, 2 * kPi)) <= 1e-12 * (1 + std::abs(v));
}

/// The smallest singular value of the Jacobian's columns other than `held`, relative to the largest.
double conditioning(const Robot& robot, const Eigen::VectorXd& q, int held) {
  const test::SingularValues sv = test::jacobian_singular_values(robot, q, held);
  return sv.largest > 0 ? sv.smallest / sv.largest : 0.0;
}

/// The arm-angle problem's conditioning: the Jacobian with the arm angle's gradient as a seventh
/// row (central differences), smallest over largest singular value. Near-coincident shoulder axes,
/// say, make the arm angle a poor handle on joints 2 and 3 though joint 3 held is a good one.
double arm_angle_conditioning(const Robot& robot, const Eigen::VectorXd& q) {
  Jacobian jac;
  fk_jacobian(robot, q, jac);
  Eigen::MatrixXd a(7, jac.cols());
  a.topRows(6) = jac;
  constexpr double kStep = 1e-6;
  for (Eigen::Index c = 0; c < jac.cols(); ++c) {
    Eigen::VectorXd up = q, down = q;
    up[c] += kStep;
    down[c] -= kStep;
    a(6, c) = std::remainder(arm_angle(robot, up) - arm_angle(robot, down), 2 * kPi) / (2 * kStep);
  }
  if (!a.allFinite()) return 0.0;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd{a};
  const auto& sv = svd.singularValues();
  return sv[0] > 0 ? sv[sv.size() - 1] / sv[0] : 0.0;
}

double wrapped_distance(const Robot& robot, const Eigen::VectorXd& a, const JointVector& b) {
  double d = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    double x = a[i] - b[i];
    if (robot.joints()[static_cast<std::size_t>(i)].type == JointType::revolute) x = std::remainder(x, 2 * kPi);
    d = std::max(d, std::abs(x));
  }
  return d;
}

/// DHIK_FUZZ_VERBOSE=1: the table, the configuration and every solution, to turn a finding into a report.
void dump(const Robot& robot, const Eigen::VectorXd& q, const Eigen::VectorXd& start, const IkSolutions& sols,
          int held) {
  if (!std::getenv("DHIK_FUZZ_VERBOSE")) return;
  std::fprintf(stderr, "robot: %s, %s, reach_bound %.17g\n", to_string(robot.convention()),
               to_string(robot.kinematic_class()), robot.reach_bound());
  for (const Joint& j : robot.joints()) {
    std::fprintf(stderr, "  %s a=%.17g alpha=%.17g d=%.17g theta=%.17g", to_string(j.type), j.dh.a, j.dh.alpha, j.dh.d,
                 j.dh.theta);
    if (j.limits) std::fprintf(stderr, " limits=[%.17g, %.17g]", j.limits->lower, j.limits->upper);
    std::fprintf(stderr, "\n");
  }
  const auto print = [](const char* what, const Transform& t) {
    std::fprintf(stderr, "%s:\n", what);
    for (int i = 0; i < 3; ++i) std::fprintf(stderr, "  %.17g %.17g %.17g %.17g\n", t(i, 0), t(i, 1), t(i, 2), t(i, 3));
  };
  print("base", robot.base());
  print("tool", robot.tool());
  std::fprintf(stderr, "q:");
  for (Eigen::Index i = 0; i < q.size(); ++i) std::fprintf(stderr, " %.17g", q[i]);
  std::fprintf(stderr, "\nstart:");
  for (Eigen::Index i = 0; i < start.size(); ++i) std::fprintf(stderr, " %.17g", start[i]);
  if (held >= 0) std::fprintf(stderr, "\nheld: joint %d (0-based) at %.17g", held, q[held]);
  std::fprintf(stderr, "\n%s, %zu solutions (%d distinct), complete %d\n", to_string(sols.method), sols.size(),
               sols.distinct, sols.complete);
  const Transform target = fk(robot, q);
  for (const IkSolution& s : sols) {
    Transform reached;
    reached.matrix() = test::reference_fk(robot, Eigen::VectorXd(s.q));
    const PoseError e = pose_error(target, reached);
    std::fprintf(stderr, "  %.3g m %.3g rad (reported %.3g %.3g), distance %.17g, within %d:", e.position,
                 e.orientation, s.position_error, s.orientation_error, s.distance, s.within_limits);
    for (Eigen::Index i = 0; i < s.q.size(); ++i) std::fprintf(stderr, " %.17g", s.q[i]);
    std::fprintf(stderr, "\n");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Reader in(data, size);
  const int kind = in.u8() % 5;
  const std::uint8_t flags = in.u8(), shape = in.u8();
  const bool modified = flags & 1;
  const KinematicClass expected[5] = {KinematicClass::spherical_wrist, KinematicClass::three_parallel,
                                      KinematicClass::spherical_shoulder_wrist, KinematicClass::planar,
                                      KinematicClass::scara};
  RobotBuilder b;
  b.convention(modified && kind != 2 ? DhConvention::modified : DhConvention::standard);
  if (flags & 2) b.base(fuzz::decode_xyz_abc(in));
  if (flags & 4) b.tool(fuzz::decode_xyz_abc(in));

  // The table, with the class forced: zeros where axes must meet, 0 or pi where they must be parallel.
  std::vector<Row> rows;
  double* defining = nullptr;  // one forced parameter, for bit4's move off the class
  bool generic = true;         // moving it 1e-9 takes the arm 1e-9 off the class
  int held = -1;
  if (kind == 0) {
    rows = read_rows(in, {bool(shape & 1), bool(shape & 2), bool(shape & 4), false, false, false});
    // Axes 4, 5, 6 meet: standard D-H rows 4 and 5 (0-based 3, 4) have a = 0 and row 5 d = 0;
    // modified rows 5 and 6 have a = 0 and row 5 d = 0.
    const std::size_t r = modified ? 4 : 3;
    rows[r].dh.a = 0;
    rows[r + 1].dh.a = 0;
    rows[4].dh.d = 0;
    if (shape & 8) {  // the usual orthogonal wrist: its second solution is the first one flipped
      rows[r].dh.alpha = (shape & 16) ? -kPi / 2 : kPi / 2;
      rows[r + 1].dh.alpha = (shape & 32) ? -kPi / 2 : kPi / 2;
    }
    if (shape & 64) rows[modified ? 2 : 1].dh.alpha = (shape & 128) ? kPi : 0.0;  // an industrial arm's shoulder
    defining = &rows[4].dh.d;
    // Moving d5 off takes the wrist axes apart only where their twists are generic.
    generic = std::abs(std::sin(rows[r].dh.alpha)) > 0.1 && std::abs(std::sin(rows[r + 1].dh.alpha)) > 0.1;
  } else if (kind == 1) {
    rows = read_rows(in, std::vector<bool>(6, false));
    const std::size_t r = modified ? 2 : 1;  // the twists between axes 2, 3 and 4
    rows[r].dh.alpha = (shape & 1) ? kPi : 0.0;
    rows[r + 1].dh.alpha = (shape & 2) ? kPi : 0.0;
    if (shape & 4) rows[modified ? 5 : 4].dh.a = 0;
    defining = &rows[r].dh.alpha;
    if (shape & 8) held = ((shape >> 4) & 7) % 6;
  } else if (kind == 2) {
    rows = read_rows(in, std::vector<bool>(7, false));  // standard D-H only
    rows[0].dh.a = rows[1].dh.a = 0;
    rows[1].dh.d = 0;
    rows[4].dh.a = rows[5].dh.a = 0;
    rows[5].dh.d = 0;
    defining = &rows[5].dh.d;
    generic = std::abs(std::sin(rows[4].dh.alpha)) > 0.1 && std::abs(std::sin(rows[5].dh.alpha)) > 0.1;
    held = (shape & 3) % 3;
  } else {
    const int revolute = (shape & 1) ? 3 : 2;
    std::vector<bool> types(static_cast<std::size_t>(revolute), false);
    if (kind == 4) types.insert(types.begin() + ((shape >> 1) & 3) % (revolute + 1), true);
    rows = read_rows(in, types);
    for (std::size_t i = 0; i < rows.size(); ++i) rows[i].dh.alpha = ((shape >> (3 + i)) & 1) ? kPi : 0.0;
    defining = &rows[modified ? 1 : 0].dh.alpha;  // the twist between axes 1 and 2
    if (shape & 128) held = 0;
  }
  const bool off_class = flags & 16;
  if (off_class) *defining += 1e-9;
  for (const Row& r : rows) {
    std::optional<JointLimits> limits;
    if (r.prismatic || (flags & 8)) {
      double lo = in.num(), hi = in.num();
      if (lo > hi) std::swap(lo, hi);
      limits = JointLimits{lo, hi};
    }
    Joint j;
    j.type = r.prismatic ? JointType::prismatic : JointType::revolute;
    j.dh = r.dh;
    j.limits = limits;
    b.add_joint(j);
  }
  std::optional<Robot> built;
  try {
    built = b.build();
  } catch (const Error&) {
    return 0;  // the builder refused a number: fuzz_robot_file's business
  }
  const Robot& robot = *built;
  const auto n = static_cast<Eigen::Index>(robot.dof());
  const KinematicClass kc = robot.kinematic_class();
  if (off_class && generic) DHIK_FUZZ_CHECK(kc != expected[kind]);

  // The configuration, within the limits (moved to a singular one where the input asks); its FK,
  // the target.
  Eigen::VectorXd q = fuzz::decode_q(in, robot.dof());
  const auto into_limits = [&] {
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& lim = robot.joints()[static_cast<std::size_t>(i)].limits;
      if (!std::isfinite(q[i])) q[i] = 0;
      if (lim)
        q[i] = std::clamp(q[i], lim->lower, lim->upper);
      else
        q[i] = std::remainder(q[i], 2 * kPi);
    }
  };
  into_limits();
  IkRequest req;
  if (!fuzz::finite(fk(robot, q))) return 0;
  req.time_budget_s = 0;
  req.max_iterations = 2000;
  if (flags & 32) {
    req.start = fuzz::decode_q(in, robot.dof());
    if (!req.start.allFinite()) req.start.resize(0);
  }
  const std::uint8_t snap = in.u8();
  if (snap % 4 == 1 && (kc == KinematicClass::spherical_wrist || kc == KinematicClass::spherical_shoulder_wrist) &&
      robot.joints()[0].type == JointType::revolute) {
    if (n == 7)
      test::snap_wrist_centre_onto_axis_0(robot, {1, 2, 3}, q);
    else
      test::snap_wrist_centre_onto_axis_0(robot, {1, 2}, q);
  } else if (snap % 4 == 2) {
    test::snap_smallest_singular_value(robot, (snap >> 2) % n, q, held);
  } else if (snap % 4 == 3 && n >= 6) {
    test::snap_axes_in_line(robot, n == 7 ? ((snap & 4) ? 1 : 5) : 4, q);
  }
  into_limits();
  req.target = fk(robot, q);
  if (!fuzz::finite(req.target)) return 0;
  SolveAllOptions options;
  options.periodic_copies = !(flags & 128);
  options.max_attempts = 4;
  if (held >= 0) {
    options.locked_joint = held;
    options.locked_value = q[held];
  }
  IkWorkspace ws(robot);
  IkSolutions sols(256);
  solve_all(robot, req, ws, sols, options);
  dump(robot, q, req.start, sols, held);

  // Every solution reproduces the target, by the tests' reference FK.
  const double scale = 1 + robot.reach_bound();
  DHIK_FUZZ_CHECK(sols.status != IkStatus::invalid_input);
  DHIK_FUZZ_CHECK(sols.size() <= sols.capacity());
  // A closed-form set not known complete is topped up by LM's restarts: their solutions meet the
  // numerical method's tolerance.
  const double tolerance = sols.method == SolveMethod::closed_form && sols.complete ? 1e-9 : 2e-6;
  for (std::size_t i = 0; i < sols.size(); ++i) {
    const IkSolution& s = sols[i];
    DHIK_FUZZ_CHECK(s.q.size() == n && s.q.allFinite());
    Transform reached;
    reached.matrix() = test::reference_fk(robot, Eigen::VectorXd(s.q));
    const PoseError e = pose_error(req.target, reached);
    DHIK_FUZZ_CHECK(e.position <= tolerance * scale);
    DHIK_FUZZ_CHECK(e.orientation <= tolerance);
    DHIK_FUZZ_CHECK(s.within_limits == robot.within_limits(s.q, 1e-10));  // the library's tolerance
    if (i > 0 && sols[i - 1].within_limits == s.within_limits) DHIK_FUZZ_CHECK(sols[i - 1].distance <= s.distance);
    if (i > 0) DHIK_FUZZ_CHECK(sols[i - 1].within_limits || !s.within_limits);
    if (held >= 0) DHIK_FUZZ_CHECK(held_at(robot, held, s.q[held], q[held]));
  }
  // The configuration inside its limits by 1e-6, on an arm of a sane size: a complete set holds a
  // solution within them, and AutoSolver finds one.
  bool inside = robot.reach_bound() <= 100 && robot.reach_bound() >= 1e-2;
  for (Eigen::Index i = 0; i < n; ++i)
    if (const auto& lim = robot.joints()[static_cast<std::size_t>(i)].limits)
      inside = inside && q[i] >= lim->lower + 1e-6 && q[i] <= lim->upper - 1e-6;
  // The generating configuration is among them, and there are at most 8, where that can be asked
  // of a closed form: an arm of a sane size and a configuration away from singularities (near one,
  // a continuum of configurations lies within 1e-10 of the target, and more than one is verified).
  if (sols.method == SolveMethod::closed_form && sols.complete && robot.reach_bound() <= 100 &&
      robot.reach_bound() >= 1e-2) {
    const double cond = conditioning(robot, q, held);
    if (std::getenv("DHIK_FUZZ_VERBOSE")) std::fprintf(stderr, "conditioning at q: %.3g\n", cond);
    double best = INFINITY;
    bool flagged = false;
    for (const IkSolution& s : sols) {
      best = std::min(best, wrapped_distance(robot, q, s.q));
      flagged = flagged || s.singular;
    }
    if (cond > 1e-6) {
      DHIK_FUZZ_CHECK(best <= std::max(1e-9, 1e-13 / cond));
      bool all_regular = true;
      for (const IkSolution& s : sols)
        all_regular = all_regular && conditioning(robot, Eigen::VectorXd(s.q), held) > 1e-6;
      if (all_regular) DHIK_FUZZ_CHECK(sols.distinct <= 8);
    } else if (!flagged) {
      // Near a singularity with no solution flagged: the set is what the flags say it is, regular,
      // so it holds the generating configuration (at the singularity itself, between the two
      // solutions of a merged pair, each known to about the square root of the rounding). A
      // solution polished to 1e-13 of the reach is known to 1e-13 / cond, as above.
      DHIK_FUZZ_CHECK(best <= std::max(cond < 1e-8 ? 1e-4 : 1e-6, 1e-13 / cond));
    }
    if (inside) DHIK_FUZZ_CHECK(sols.status == IkStatus::converged);
  }

  // AutoSolver: finite, and within the tolerances when converged.
  AutoOptions ao;
  ao.locked_joint = options.locked_joint;
  ao.locked_value = options.locked_value;
  const IkResult r = AutoSolver(ao).solve(robot, req, ws);
  DHIK_FUZZ_CHECK(r.q.size() == n && r.q.allFinite());
  if (r.ok() && held >= 0) DHIK_FUZZ_CHECK(held_at(robot, held, r.q[held], q[held]));
  // Unreachable with no LM iteration is the closed form's proof (a complete set with none within
  // the limits); this target comes from a configuration within them.
  if (inside) DHIK_FUZZ_CHECK(!(r.status == IkStatus::unreachable && r.iterations == 0));
  if (r.ok()) {
    DHIK_FUZZ_CHECK(r.position_error <= req.position_tolerance * (1 + 1e-6) + 1e-12);
    DHIK_FUZZ_CHECK(r.orientation_error <= req.orientation_tolerance * (1 + 1e-6) + 1e-9);
    DHIK_FUZZ_CHECK(r.within_limits);
  }

  // A 7-DoF arm at the generating configuration's arm angle: every solution reproduces the target
  // and holds the arm angle; where the set is complete and the configuration well conditioned, the
  // generating configuration is among them. AutoSolver's closed-form answer holds it too.
  if (kind == 2 && has_arm_angle(robot)) {
    const double psi = arm_angle(robot, q);
    if (std::isfinite(psi)) {
      SolveAllOptions at = options;
      at.arm_angle = psi;
      IkSolutions set(256);
      solve_all(robot, req, ws, set, at);
      DHIK_FUZZ_CHECK(set.status != IkStatus::invalid_input);
      for (const IkSolution& s : set) {
        DHIK_FUZZ_CHECK(s.q.size() == n && s.q.allFinite());
        Transform reached;
        reached.matrix() = test::reference_fk(robot, Eigen::VectorXd(s.q));
        const PoseError e = pose_error(req.target, reached);
        if (set.method == SolveMethod::closed_form) {
          DHIK_FUZZ_CHECK(e.position <= 1e-9 * scale && e.orientation <= 1e-9);
          // Only where the arm angle is a good handle: with every axis 8e-4 rad from its neighbour's
          // (a 6 mm arm), the arm-angle problem's conditioning was 3e-14, and a solution within
          // 3e-14 of the target and not singular by its class's tests lay 1e-7 off the arm angle.
          // The conditioning (14 arm angles and an SVD) only for a solution off the arm angle.
          const Eigen::VectorXd qs = s.q;
          const double a = arm_angle(robot, qs);
          if (std::getenv("DHIK_FUZZ_VERBOSE")) {
            std::fprintf(
                stderr,
                "at the arm angle %.17g: off it by %.3g, singular %d, within %d, arm-angle conditioning %.3g:", psi,
                std::remainder(a - psi, 2 * kPi), s.singular, s.within_limits, arm_angle_conditioning(robot, qs));
            for (Eigen::Index i = 0; i < n; ++i) std::fprintf(stderr, " %.17g", qs[i]);
            std::fprintf(stderr, "\n");
          }
          if (!s.singular && std::isfinite(a) && !(std::abs(std::remainder(a - psi, 2 * kPi)) <= 1e-7))
            DHIK_FUZZ_CHECK(!(arm_angle_conditioning(robot, qs) > 1e-6));
        }
      }
      if (set.method == SolveMethod::closed_form && set.complete && robot.reach_bound() <= 100 &&
          robot.reach_bound() >= 1e-2) {
        const double cond = arm_angle_conditioning(robot, q);
        if (cond > 1e-6) {
          double best = INFINITY;
          for (const IkSolution& s : set) best = std::min(best, wrapped_distance(robot, q, s.q));
          // A floor of 1e-8: the CI run of 2026-12-24 (the 7-DoF seeds decoding right at last) met a
          // generating configuration recovered to 2.0e-9, its solution 5e-15 from the target, with
          // joints 5 to 7 at 0 (a root known to about the square root of the rounding); ae655c6's
          // library gives the same 2.0e-9.
          DHIK_FUZZ_CHECK(best <= std::max(1e-8, 1e-12 / cond));
        }
      }
      AutoOptions aa;
      aa.arm_angle = psi;
      const IkResult ra = AutoSolver(aa).solve(robot, req, ws);
      DHIK_FUZZ_CHECK(ra.q.size() == n && ra.q.allFinite());
      if (ra.ok() && ra.iterations == 0) {
        // As for solve_all's solutions, where the arm angle is a good handle: at a stretched elbow
        // (q4 = 0, q6 = 0 on a near-iiwa arm) every arm angle gives the pose, and the answer, 5e-15
        // from the target, lay 6e-6 off the generating one's.
        const Eigen::VectorXd qa = ra.q;
        const double a = arm_angle(robot, qa);
        const bool off = std::isfinite(a) && !(std::abs(std::remainder(a - psi, 2 * kPi)) <= 1e-6);
        const bool verbose = std::getenv("DHIK_FUZZ_VERBOSE") != nullptr;
        // The conditioning only where it decides (an answer off the arm angle) or is printed.
        const double cond = std::isfinite(a) && (off || verbose) ? arm_angle_conditioning(robot, qa) : 0.0;
        if (verbose)
          std::fprintf(stderr, "auto at the arm angle: off it by %.3g, arm-angle conditioning %.3g\n",
                       std::remainder(a - psi, 2 * kPi), cond);
        if (off) DHIK_FUZZ_CHECK(!(cond > 1e-6));
      }
    }
  }

  // The numerical method on the same request: finite, within its tolerance.
  if (flags & 64) {
    SolveAllOptions numerical = options;
    numerical.closed_form = false;
    IkSolutions found(64);
    solve_all(robot, req, ws, found, numerical);
    DHIK_FUZZ_CHECK(found.method == SolveMethod::numerical && !found.complete);
    for (const IkSolution& s : found) {
      DHIK_FUZZ_CHECK(s.q.allFinite() && s.within_limits);
      if (held >= 0) DHIK_FUZZ_CHECK(held_at(robot, held, s.q[held], q[held]));
    }
  }
  return 0;
}
