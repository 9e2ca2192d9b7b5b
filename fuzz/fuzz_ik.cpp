// libFuzzer target: a robot (see fuzz_common.hpp), then a request, solved by LmSolver,
// JacobianSolver and ParallelSolver. Layout after the robot:
//   u8 mode: bits 0-1 target kind (0: FK of n decoded joint values, 1: 6 num x y z A B C,
//            2: 12 num, a raw 3 x 3 (row-major) + translation, 3: 4 num quaternion + 3 num xyz),
//            bit2 seed follows, bit3 the seed has a wrong size, bit4 6 num weights follow,
//            bit5 2 num tolerances follow, bit6 also a time-budgeted LM solve, bit7 position-only weights
//   [target numbers] [u8 size delta + seed numbers] [weights] [tolerances]
//   u64 random seed, u8 paper options (bits 0-1 attenuation, bit2 respect_limits, bit3 keep_unperturbed)
//
// What the library promises (src/ik_common.hpp, src/lm_solver.cpp, src/paper_solvers.cpp):
//  - solvers never throw, q has dof() entries and is finite whatever the request;
//  - a malformed request (seed size, non-finite target, tolerances <= 0 or non-finite, bad weights)
//    is invalid_input; a proper rotation and a finite target with sane fields is not;
//  - position/orientation errors are finite unless the status is invalid_input or non_finite;
//  - iterations never exceed request.max_iterations; converged means within the tolerances;
//  - LM keeps q within the limits; a target beyond the reach bound is unreachable (or non_finite);
//  - solvers keep no state between calls: a used workspace gives the same result as a fresh one;
//  - a time budget is kept.

#include <cstdint>

#include "fuzz_common.hpp"

using namespace dhik;

namespace {

bool is_failure_status(IkStatus s) { return s == IkStatus::invalid_input || s == IkStatus::non_finite; }

/// The parts of the validity contract that are unambiguous from the header's documentation.
bool obviously_invalid(const Robot& robot, const IkRequest& r) {
  if (!r.target.matrix().allFinite()) return true;
  if (!(r.position_tolerance > 0) || !(r.orientation_tolerance > 0)) return true;
  if (!std::isfinite(r.position_tolerance) || !std::isfinite(r.orientation_tolerance)) return true;
  if (!r.weights.allFinite() || (r.weights.array() < 0).any() || !(r.weights.maxCoeff() > 0)) return true;
  if (r.start.size() != 0 && static_cast<std::size_t>(r.start.size()) != robot.dof()) return true;
  if (r.start.size() != 0 && !r.start.allFinite()) return true;
  return false;
}

/// DHIK_FUZZ_VERBOSE=1: what was decoded and what each solver returned, to turn a finding into a report.
bool verbose() {
  static const bool v = std::getenv("DHIK_FUZZ_VERBOSE") != nullptr;
  return v;
}

void dump(const Robot& robot, const IkRequest& r) {
  if (!verbose()) return;
  std::fprintf(stderr, "robot: %zu joints, %s, reach_bound %.17g\n", robot.dof(), to_string(robot.convention()),
               robot.reach_bound());
  for (const Joint& j : robot.joints()) {
    std::fprintf(stderr, "  %s a=%.17g alpha=%.17g d=%.17g theta=%.17g", to_string(j.type), j.dh.a, j.dh.alpha, j.dh.d,
                 j.dh.theta);
    if (j.limits) std::fprintf(stderr, " limits=[%.17g, %.17g]", j.limits->lower, j.limits->upper);
    std::fprintf(stderr, "\n");
  }
  const auto& m = r.target.matrix();
  std::fprintf(stderr, "target:\n");
  for (int i = 0; i < 3; ++i) std::fprintf(stderr, "  %.17g %.17g %.17g %.17g\n", m(i, 0), m(i, 1), m(i, 2), m(i, 3));
  std::fprintf(stderr, "seed (%td):", r.start.size());
  for (Eigen::Index i = 0; i < r.start.size(); ++i) std::fprintf(stderr, " %.17g", r.start[i]);
  std::fprintf(stderr, "\nweights:");
  for (int i = 0; i < 6; ++i) std::fprintf(stderr, " %.17g", r.weights[i]);
  std::fprintf(stderr, "\ntolerances: %.17g %.17g, random_seed %llu\n", r.position_tolerance, r.orientation_tolerance,
               static_cast<unsigned long long>(r.random_seed));
}

void dump(const char* solver, const IkRequest& req, const IkResult& res) {
  if (!verbose()) return;
  std::fprintf(
      stderr,
      "%s (max_iterations %d, time_budget_s %g): %s, %d iterations, %d attempts, errors %.17g m %.17g rad, %.0f us, q:",
      solver, req.max_iterations, req.time_budget_s, to_string(res.status), res.iterations, res.attempts,
      res.position_error, res.orientation_error, res.time_us);
  for (Eigen::Index i = 0; i < res.q.size(); ++i) std::fprintf(stderr, " %.17g", res.q[i]);
  std::fprintf(stderr, "\n");
}

void check_result(const char* solver, const Robot& robot, const IkRequest& req, const IkResult& res,
                  bool proper_rotation) {
  dump(solver, req, res);
  DHIK_FUZZ_CHECK(res.q.size() == static_cast<Eigen::Index>(robot.dof()));
  DHIK_FUZZ_CHECK(res.q.allFinite());
  DHIK_FUZZ_CHECK(res.iterations >= 0 && res.iterations <= req.max_iterations);
  DHIK_FUZZ_CHECK(res.attempts >= 0);
  DHIK_FUZZ_CHECK(std::isfinite(res.time_us) && res.time_us >= 0);
  if (obviously_invalid(robot, req)) DHIK_FUZZ_CHECK(res.status == IkStatus::invalid_input);
  // Weights above 1e12 or a target beyond 1e9 m may be rejected as typing errors (either is fine).
  const bool sane_magnitudes = req.weights.maxCoeff() <= 1e12 && req.target.translation().cwiseAbs().maxCoeff() <= 1e9;
  if (proper_rotation && sane_magnitudes && !obviously_invalid(robot, req))
    DHIK_FUZZ_CHECK(res.status != IkStatus::invalid_input);
  bool huge_target = false;
#ifdef DHIK_FUZZ_MASK_KNOWN_BUGS
  // Known library bug (FUZZING.md, finding 4): with the far-off component masked by a zero weight,
  // a target at ~1e300 m is "unreachable" but position_error = |p - p_target| overflows to inf.
  huge_target = !(req.target.translation().cwiseAbs().maxCoeff() < 1e150);
#endif
  if (!is_failure_status(res.status)) {
    DHIK_FUZZ_CHECK(huge_target || (std::isfinite(res.position_error) && res.position_error >= 0));
    DHIK_FUZZ_CHECK(std::isfinite(res.orientation_error) && res.orientation_error >= 0);
  }
  if (res.status == IkStatus::converged && (req.weights.array() > 0).all()) {
    DHIK_FUZZ_CHECK(res.position_error <= req.position_tolerance * (1 + 1e-6) + 1e-12);
    DHIK_FUZZ_CHECK(res.orientation_error <= req.orientation_tolerance * (1 + 1e-6) + 1e-9);
  }
  DHIK_FUZZ_CHECK(res.within_limits == robot.within_limits(res.q, kWithinLimitsTolerance));  // the library's tolerance
}

bool same(const IkResult& a, const IkResult& b) {
  if (a.status != b.status || a.iterations != b.iterations || a.attempts != b.attempts) return false;
  if (a.q.size() != b.q.size()) return false;
  for (Eigen::Index i = 0; i < a.q.size(); ++i)
    if (!(a.q[i] == b.q[i]) && !(std::isnan(a.q[i]) && std::isnan(b.q[i]))) return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Reader in(data, size);
  const std::optional<Robot> robot_opt = fuzz::decode_robot(in);
  if (!robot_opt) return 0;
  const Robot& robot = *robot_opt;
  const std::size_t n = robot.dof();
  const std::uint8_t mode = in.u8();

  IkRequest req;
  bool proper_rotation = false;  // the target's rotation is a rotation to rounding (from Euler angles or FK)
  switch (mode & 3) {
    case 0: {
      const Eigen::VectorXd q = fuzz::decode_q(in, n);
      req.target = q.allFinite() ? fk(robot, q) : Transform::Identity();
      proper_rotation = true;
      break;
    }
    case 1:
      req.target = fuzz::decode_xyz_abc(in);
      proper_rotation = true;
      break;
    case 2: {
      Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m(r, c) = in.num();
      for (int r = 0; r < 3; ++r) m(r, 3) = in.num();
      req.target.matrix() = m;
      break;
    }
    default: {
      const double w = in.num(), x = in.num(), y = in.num(), z = in.num();
      req.target = Transform::Identity();
      req.target.linear() = rotation_from_quaternion(w, x, y, z);
      req.target.translation() = Eigen::Vector3d(in.num(), in.num(), in.num());
      break;
    }
  }
  // Euler angles or FK of finite but enormous numbers can still give a non-finite matrix.
  if (!req.target.matrix().allFinite()) proper_rotation = false;
  if (mode & 4) {
    Eigen::Index len = static_cast<Eigen::Index>(n);
    if (mode & 8) {
      const int delta = in.u8() % 3;  // n - 1, n + 1 or n + 5 entries (an empty seed means "default")
      len = delta == 0 ? len - 1 : (delta == 1 ? len + 1 : len + 5);
    }
    req.start.resize(len);
    for (Eigen::Index i = 0; i < len; ++i) req.start[i] = in.num();
  }
  if (mode & 128) req.weights << 1, 1, 1, 0, 0, 0;
  if (mode & 16)
    for (int i = 0; i < 6; ++i) req.weights[i] = in.num();
  if (mode & 32) {
    req.position_tolerance = in.num();
    req.orientation_tolerance = in.num();
  } else {
    req.position_tolerance = 1e-6;
    req.orientation_tolerance = 1e-6;
  }
  req.random_seed = in.u64();
  const std::uint8_t popts = in.u8();

#ifdef DHIK_FUZZ_MASK_KNOWN_BUGS
  // Known library bug (FUZZING.md, finding 1): with a weight so large that the first weighted error
  // squared overflows, every LM attempt ends at once as non_finite with 0 iterations, so neither the
  // iteration budget nor (with time_budget_s = 0) a deadline ever ends the solve. Masked here so that
  // the fuzzer goes on exploring; the solve is still run, under a time budget.
  const bool known_hang = req.weights.allFinite() && req.weights.maxCoeff() > 1e200;
#else
  const bool known_hang = false;
#endif

  dump(robot, req);
  // 1. LM, small iteration budget, no time limit: the iteration budget alone must end it.
  const LmSolver lm;
  req.max_iterations = 200;
  req.time_budget_s = known_hang ? 0.02 : 0.0;
  IkWorkspace fresh(robot);
  const IkResult r_lm = lm.solve(robot, req, fresh);
  check_result("lm", robot, req, r_lm, proper_rotation);
  if (r_lm.status != IkStatus::invalid_input) {
    DHIK_FUZZ_CHECK(r_lm.within_limits);  // LM keeps joint limits as box constraints
    // Beyond the reach bound on all three (weighted) position components: nothing can converge.
    if ((req.weights.head<3>().array() > 0).all() &&
        (req.target.translation() - robot.base().translation()).norm() > robot.reach_bound() + req.position_tolerance)
      DHIK_FUZZ_CHECK(r_lm.status == IkStatus::unreachable || r_lm.status == IkStatus::non_finite);
  }

  // 2. The paper's methods, on a workspace that LM has just used.
  PaperOptions po;
  po.attenuation = static_cast<Attenuation>((popts & 3) % 3);
  po.respect_limits = (popts & 4) != 0;
  IkRequest preq = req;
  preq.max_iterations = 50;
  preq.time_budget_s = 0.0;
  IkWorkspace ws(robot);
  const IkResult r_lm_used_before = lm.solve(robot, req, ws);  // dirties ws
  (void)r_lm_used_before;
  const IkResult r_jac = JacobianSolver(po).solve(robot, preq, ws);
  check_result("jacobian", robot, preq, r_jac, proper_rotation);
  if (po.respect_limits && r_jac.status != IkStatus::invalid_input) DHIK_FUZZ_CHECK(r_jac.within_limits);

  ParallelOptions pa;
  pa.paper = po;
  pa.threads = 1;
  pa.candidates = 4;
  pa.keep_unperturbed = (popts & 8) != 0;
  const IkResult r_par = ParallelSolver(pa).solve(robot, preq, ws);
  check_result("parallel", robot, preq, r_par, proper_rotation);
  if (po.respect_limits && r_par.status != IkStatus::invalid_input) DHIK_FUZZ_CHECK(r_par.within_limits);

  // 3. No state between calls: LM on the used workspace gives what it gave on a fresh one.
  // (Only without a time budget: with one, the number of attempts depends on the clock.)
  const IkResult r_lm2 = lm.solve(robot, req, ws);
  if (req.time_budget_s <= 0) DHIK_FUZZ_CHECK(same(r_lm, r_lm2));

  // 4. A time budget with a large iteration budget: the solve must stop near the deadline.
  if (mode & 64) {
    IkRequest treq = req;
    treq.max_iterations = 100000;
    treq.time_budget_s = 2e-3;
    const IkResult r_t = lm.solve(robot, treq, ws);
    check_result("lm-timed", robot, treq, r_t, proper_rotation);
    DHIK_FUZZ_CHECK(r_t.time_us <= 2e3 + 250e3);  // generous: sanitizers, a loaded machine
  }
  return 0;
}
