// Cartesian path following: each pose from the previous solution, too-large steps subdivided, and
// where the path cannot go on continuously, the waypoint, the reason and the joint named.
#include "dhik/path.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/LU>

#include "closed_form.hpp"
#include "ik_common.hpp"
#include "kinematics_detail.hpp"

namespace dhik {

const char* to_string(SecondaryGoal goal) noexcept {
  switch (goal) {
    case SecondaryGoal::near_start:
      return "near-start";
    case SecondaryGoal::mid_limits:
      return "mid-limits";
    case SecondaryGoal::manipulability:
      return "manipulability";
    case SecondaryGoal::arm_angle:
      return "arm-angle";
  }
  return "unknown";
}

std::optional<SecondaryGoal> secondary_goal(std::string_view name) noexcept {
  for (const SecondaryGoal g :
       {SecondaryGoal::near_start, SecondaryGoal::mid_limits, SecondaryGoal::manipulability, SecondaryGoal::arm_angle})
    if (name == to_string(g)) return g;
  return std::nullopt;
}

const char* to_string(PathStatus status) noexcept {
  switch (status) {
    case PathStatus::complete:
      return "complete";
    case PathStatus::discontinuous:
      return "discontinuous";
    case PathStatus::invalid_input:
      return "invalid_input";
  }
  return "unknown";
}

const char* to_string(PathIssue issue) noexcept {
  switch (issue) {
    case PathIssue::none:
      return "none";
    case PathIssue::unreachable:
      return "unreachable";
    case PathIssue::joint_limit:
      return "joint_limit";
    case PathIssue::singularity:
      return "singularity";
    case PathIssue::other_branch:
      return "other_branch";
    case PathIssue::step_too_large:
      return "step_too_large";
    case PathIssue::subdivision_limit:
      return "subdivision_limit";
  }
  return "unknown";
}

std::vector<Transform> line_poses(const Transform& from, const Transform& to, int steps) {
  std::vector<Transform> out;
  const int n = std::max(1, steps);
  out.reserve(static_cast<std::size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) out.push_back(interpolate(from, to, static_cast<double>(i) / n));
  return out;
}

namespace {

using detail::Clock;

/// The farthest from 0 a continuous joint's start may be (rad): the double spacing there is 1.2e-10.
constexpr double kFarthestContinuous = 1e6;

/// Everything one path solve shares.
class Tracker {
 public:
  /// arm_angle: SecondaryGoal::arm_angle's, the start's (solve_path checked that the arm has one
  /// and the task is full); NaN otherwise.
  Tracker(const Robot& robot, const PathOptions& options, IkWorkspace& ws, double arm_angle)
      : robot_(robot), options_(options), ws_(ws), solver_(lm_options(options)), arm_angle_(arm_angle) {
    request_.position_tolerance = options.position_tolerance;
    request_.orientation_tolerance = options.orientation_tolerance;
    request_.weights = options.weights;
    request_.time_budget_s = 0;  // iterations only: the same path on any machine
    request_.max_iterations = options.max_iterations_per_pose;
    detail::joint_bounds(robot, lower_, upper_);
    redundant_ = robot.dof() > static_cast<std::size_t>((options.weights.array() > 0.0).count());
    const detail::ClosedFormModel& model = detail::closed_form_model(robot);
    // The arm angle held: seven joints, seven constraints, and the closed form solves every pose.
    by_arm_angle_ = std::isfinite(arm_angle);
    if (by_arm_angle_) redundant_ = false;
    if (!redundant_ && detail::closed_form_applies(model, options.weights)) closed_form_ = &model;
  }

  /// The largest joint step from a to b relative to its joint's maximum, and that joint.
  [[nodiscard]] std::pair<double, int> step(const JointVector& a, const JointVector& b) const {
    double worst = 0.0;
    int joint = -1;
    for (Eigen::Index i = 0; i < a.size(); ++i) {
      const bool revolute = robot_.joints()[static_cast<std::size_t>(i)].type == JointType::revolute;
      const double limit = revolute ? options_.max_revolute_step : options_.max_prismatic_step;
      const double s = std::abs(b[i] - a[i]) / limit;
      if (s > worst) {
        worst = s;
        joint = static_cast<int>(i);
      }
    }
    return {worst, joint};
  }

  /// IK of `target` from `from` alone (one attempt's budget: no restarts elsewhere). Continuous
  /// joints come back unwrapped next to `from` (the solver wraps them to a half-turn), so that a
  /// path through +-180 deg does not jump by a turn.
  IkResult solve(const Transform& target, const JointVector& from) {
    request_.target = target;
    request_.start = from;
    if (by_arm_angle_) return solve_at_arm_angle(from);
    IkResult r = solver_.solve(robot_, request_, ws_);
    // Non-redundant tasks: where the solve took more than one iteration (slow convergence: near a
    // singular pose, where the tolerance pins q only loosely, q's error being the pose error over
    // the smallest singular value) and stopped above a hundredth of the tolerances, q is polished
    // towards that (at most ten more iterations), so that q is the configuration the pose defines;
    // nearer still, the closed form's solution is (below). Points solved in one iteration converged
    // fast, away from any singularity, and are left alone.
    if (r.ok() && !redundant_ && r.iterations > 1 &&
        (r.position_error > kPolish * options_.position_tolerance ||
         r.orientation_error > kPolish * options_.orientation_tolerance)) {
      request_.position_tolerance = kPolish * options_.position_tolerance;
      request_.orientation_tolerance = kPolish * options_.orientation_tolerance;
      request_.start = r.q;
      request_.max_iterations = 10;
      const IkResult p = solver_.solve(robot_, request_, ws_);
      iterations_ += p.iterations;
      // How far q may still be from the pose's own configuration: the error left, times what the
      // polish moved q per unit of error it removed (one over the weak singular value).
      const double before = r.position_error + r.orientation_error, after = p.position_error + p.orientation_error;
      const double moved = (p.q - r.q).cwiseAbs().maxCoeff();
      const double loose = before > after ? after * moved / (before - after) : INFINITY;
      // Only a polish within the path's own tolerances replaces q: a smaller sum of the two errors
      // may still hold one above its tolerance (stanford near its wrist singularity: 9.99e-7 m and
      // 3.2e-7 rad polished to 1.01e-6 m and 2.7e-7 rad, a kept point beyond the 1e-6 m asked for;
      // FUZZING.md, finding 34).
      const bool within =
          p.position_error <= options_.position_tolerance && p.orientation_error <= options_.orientation_tolerance;
      if (within && after < before) {
        r.q = p.q;
        r.position_error = p.position_error;
        r.orientation_error = p.orientation_error;
      }
      // Short of the polish's tolerance, or q still loose: the Jacobian is so near singular that
      // the damped steps barely move q along the weak direction. Where the arm has a closed form,
      // its solution nearest q (exact, whatever the conditioning) replaces q.
      if ((!p.ok() || !(loose <= kPinned)) && closed_form_) {
        JointVector exact;
        PoseError e;
        // Only its own neighbour: near a limit the exact neighbour may lie just beyond it, and the
        // nearest within the limits is then another branch (a wrist flip away).
        if (detail::closed_form_nearest(robot_, *closed_form_, request_, r.q, -1, NAN, exact, e) &&
            e.position + e.orientation < r.position_error + r.orientation_error && step(r.q, exact).first <= 0.1) {
          r.q = exact;
          r.position_error = e.position;
          r.orientation_error = e.orientation;
        }
      }
      request_.position_tolerance = options_.position_tolerance;
      request_.orientation_tolerance = options_.orientation_tolerance;
      request_.max_iterations = options_.max_iterations_per_pose;
    }
    for (Eigen::Index i = 0; i < r.q.size(); ++i)
      if (std::isinf(lower_[i])) r.q[i] = from[i] + wrap_angle(r.q[i] - from[i]);
    iterations_ += r.iterations;
    return r;
  }

  struct Failure {
    PathIssue issue = PathIssue::none;
    int joint = -1;
    std::string why;
  };

  /// A pose reached on the way to a waypoint (PathOptions::keep_subdivisions).
  struct Subdivision {
    double fraction;  ///< on the waypoint's step, in (0, 1)
    Transform pose;
    JointVector q;
  };
  /// The subdivisions reach() kept since the last clear, in order.
  [[nodiscard]] std::vector<Subdivision>& subdivisions() noexcept { return subdivisions_; }

  /// Moves from q (at pose `from`) to pose `to`: directly when the step is small, else through the
  /// middle pose, recursively. On success q is the solution at `to`. A `predicted` start (the
  /// previous step continued) is tried first: near a singularity, where two branches of solutions
  /// come close, it keeps the path on its own branch.
  ///
  /// `halved_from`: the step ratio of the converged solve one level up, whose halves this one solves
  /// (NaN: none); where the subdivisions run out, it tells a step that halving still shrinks (too
  /// large for the depth) from a jump that it does not (a singularity).
  ///
  /// `t0` and `t1`: where `from` and `to` lie on the waypoint's whole step (0 to 1). With
  /// keep_subdivisions, each pose reached short of the waypoint (t1 < 1) is kept in subdivisions().
  bool reach(const Transform& from, const Transform& to, JointVector& q, int depth, PathPoint& point, Failure& f,
             const JointVector* predicted = nullptr, double halved_from = NAN, double t0 = 0.0, double t1 = 1.0) {
    auto reached = [&](const JointVector& at) {
      q = at;
      if (options_.keep_subdivisions && t1 < 1.0) subdivisions_.push_back({t1, to, q});
      return true;
    };
    if (predicted) {
      const IkResult r = solve(to, *predicted);
      if (r.ok() && step(q, r.q).first <= 1.0) return reached(r.q);
    }
    const IkResult r = solve(to, q);
    const auto [ratio, joint] = step(q, r.q);
    if (r.ok() && ratio <= 1.0) return reached(r.q);
    if (redundant_ && !r.ok() && at_limit(r.q) >= 0) {  // redundant: step aside from the limit and retry
      const IkResult aside = solve(to, away_from_limits(q, 0.5 * max_step_of(at_limit(r.q))));
      if (aside.ok() && step(q, aside.q).first <= 1.0) return reached(aside.q);
    }
    if (depth < options_.max_subdivision_depth) {
      // Past the path's cap (PathOptions::max_subdivisions), it stops here.
      if (++subdivided_ > options_.max_subdivisions) {
        f.issue = PathIssue::subdivision_limit;
        f.joint = -1;
        f.why = fmt::format(
            "the path needs more than {} subdivisions (the subdivision limit; a larger step limit needs fewer)",
            options_.max_subdivisions);
        return false;
      }
      const Transform mid = interpolate(from, to, 0.5);
      const double tm = 0.5 * (t0 + t1);
      ++point.subdivisions;
      const double halved = r.ok() ? ratio : NAN;
      if (reach(from, mid, q, depth + 1, point, f, nullptr, halved, t0, tm) &&
          reach(mid, to, q, depth + 1, point, f, nullptr, halved, tm, t1))
        return true;
      // A pose with no solution at all is the reason a step towards it fails, and the failure is
      // told of it, not of a sub-step: near the workspace's edge the sub-steps jump (the edge is
      // singular), which read as a singularity (ur5 to a pose 100 m away: "joint 3 would jump by 8
      // times the largest step"), and a sub-step's own miss is not the pose's (iiwa7: "the closest
      // is 0.139 m away" for a pose 99 m away).
      if (depth == 0 && !r.ok()) {
        request_.target = to;
        request_.start = r.q;
        if (Failure whole = classify(r, ratio, joint, q); whole.issue == PathIssue::unreachable) f = std::move(whole);
      }
      return false;
    }
    f = classify(r, ratio, joint, q);
    // Which pose "the next pose" is, where it is a subdivision's, not the waypoint's own: a straight
    // line between two reachable waypoints may leave the workspace (puma560 near its folded shoulder).
    if (t1 < 1.0 && f.issue != PathIssue::singularity)
      f.why += fmt::format("; that pose lies {:.6g} of the way along the step to this waypoint (a subdivision)", t1);
    if (f.issue == PathIssue::singularity && r.ok()) too_large(depth, ratio, halved_from, f);
    return false;
  }

  /// A step reached only by a jump where the subdivisions ran out (f: classify's singularity): too
  /// large for the depth where no halving was allowed (depth 0) or where the last halving still
  /// shrank the step (to at most kShrinking of the one before); else the singularity stands.
  void too_large(int depth, double ratio, double halved_from, Failure& f) const {
    constexpr double kShrinking = 0.75;  // a smooth motion's step halves with the tool's; a jump stays
    if (depth > 0 && !(ratio <= kShrinking * halved_from)) return;
    const int j = f.joint;
    f.issue = PathIssue::step_too_large;
    f.why = depth == 0 ? fmt::format(
                             "joint {} would move by {:.3g} times the largest step allowed ({}), and no "
                             "subdivision is allowed (a depth of 0)",
                             j + 1, ratio, joint_value(j, max_step_of(j)))
                       : fmt::format(
                             "joint {} would still move by {:.3g} times the largest step allowed ({}) with "
                             "the step halved as often as allowed ({} times), the last "
                             "halving shrinking it from {:.3g} times: the step is too large for the depth",
                             j + 1, ratio, joint_value(j, max_step_of(j)), depth, halved_from);
  }

  /// The closed form's solution at the held arm angle nearest `from` within the limits (request_
  /// set); without one, `from` with its errors and status unreachable (classify says why).
  IkResult solve_at_arm_angle(const JointVector& from) {
    IkResult r;
    PoseError e;
    JointVector q;
    r.attempts = 1;
    if (detail::closed_form_nearest(robot_, *closed_form_, request_, from, detail::kArmAngle, arm_angle_, q, e)) {
      r.status = IkStatus::converged;
      r.q = q;
      r.within_limits = true;
    } else {
      r.status = IkStatus::unreachable;
      r.q = from;
      e = pose_error(request_.target, detail::fk_unchecked(robot_, from));
    }
    r.position_error = e.position;
    r.orientation_error = e.orientation;
    return r;
  }

  /// The first joint of q on one of its limits, or -1.
  [[nodiscard]] int at_limit(const JointVector& q) const {
    for (Eigen::Index i = 0; i < q.size(); ++i) {
      const double tol = 1e-9 * std::max(1.0, std::abs(q[i]));
      if ((std::isfinite(lower_[i]) && q[i] <= lower_[i] + tol) ||
          (std::isfinite(upper_[i]) && q[i] >= upper_[i] - tol))
        return static_cast<int>(i);
    }
    return -1;
  }
  /// Joint `joint`'s value `si` (rad or m) in the robot's units, with the unit: "-360 deg".
  [[nodiscard]] std::string joint_value(int joint, double si) const {
    const Units& u = robot_.units();
    const bool revolute = robot_.joints()[static_cast<std::size_t>(joint)].type == JointType::revolute;
    return fmt::format("{:.6g} {}", si / (revolute ? u.angle_to_si() : u.length_to_si()),
                       revolute ? to_string(u.angle) : to_string(u.length));
  }
  /// A pose error (m, rad) in the robot's units: "10.5 mm and 0.00348 deg".
  [[nodiscard]] std::string pose_gap(double position, double orientation) const {
    const Units& u = robot_.units();
    return fmt::format("{:.3g} {} and {:.3g} {}", position / u.length_to_si(), to_string(u.length),
                       orientation / u.angle_to_si(), to_string(u.angle));
  }
  [[nodiscard]] double max_step_of(int joint) const {
    return robot_.joints()[static_cast<std::size_t>(joint)].type == JointType::revolute ? options_.max_revolute_step
                                                                                        : options_.max_prismatic_step;
  }

  /// Why the step from q (`from`, the last point reached) to the pose r was solved for cannot be
  /// made continuously.
  Failure classify(const IkResult& r, double ratio, int joint, const JointVector& from) {
    Failure f;
    if (r.ok()) {  // reached, but only by a jump: the joints move a lot for a tiny tool motion
      f.issue = PathIssue::singularity;
      f.joint = joint;
      f.why = fmt::format("joint {} would jump by {:.3g} times the largest step allowed for a tiny motion of the tool",
                          joint + 1, ratio);
      return f;
    }
    if (const int i = at_limit(r.q); i >= 0) {
      const auto k = static_cast<Eigen::Index>(i);
      f.issue = PathIssue::joint_limit;
      f.joint = i;
      // Where the joint was: a limit far from the last point reached was met by a jump (a ur10 said
      // "at its limit (360 deg)" with joint 3 at 339 deg, just before a wrist flip: audit).
      f.why = fmt::format(
          "joint {} is at its limit ({}) and the path would take it beyond (it is at {} at the last point reached)",
          i + 1, joint_value(i, std::abs(r.q[k] - lower_[k]) < std::abs(r.q[k] - upper_[k]) ? lower_[k] : upper_[k]),
          joint_value(i, from[k]));
      return f;
    }
    // Reachable at all? The closed form answers exactly where the arm has one (every solution
    // within the limits); else a global search (restarts anywhere) tells a pose outside the
    // workspace from one that only another branch or posture reaches.
    bool reachable = false, proven = false;  // proven: unreachable, by a complete closed form
    if (!redundant_ && dhik::classify(robot_) != KinematicClass::general) {
      SolveAllOptions exact;
      exact.periodic_copies = false;
      if (by_arm_angle_) exact.arm_angle = arm_angle_;
      const IkSolutions all = solve_all(robot_, request_, exact);
      reachable = all.nearest() != nullptr;
      proven = !reachable && all.method == SolveMethod::closed_form && all.complete;
      if (by_arm_angle_ && !reachable && !all.empty()) {
        // Solutions at the held arm angle, every one outside the limits: a limit, not the workspace's
        // edge. The joint: the first one the nearest of them takes beyond its limit.
        const JointVector& q = all[0].q;
        for (Eigen::Index i = 0; i < q.size(); ++i) {
          if (q[i] >= lower_[i] - detail::kLimitTolerance && q[i] <= upper_[i] + detail::kLimitTolerance) continue;
          f.issue = PathIssue::joint_limit;
          f.joint = static_cast<int>(i);
          f.why = fmt::format(
              "at the held arm angle every solution of the next pose lies outside the joint limits (the nearest "
              "takes joint {} to {}, beyond {})",
              i + 1, joint_value(static_cast<int>(i), q[i]),
              joint_value(static_cast<int>(i), q[i] < lower_[i] ? lower_[i] : upper_[i]));
          return f;
        }
      }
    }
    if (!reachable && !proven) {
      IkRequest global = request_;
      global.start = Eigen::VectorXd();
      global.max_iterations = 3000;
      reachable = LmSolver().solve(robot_, global).ok();
    }
    // Missed narrowly (within 100 times the tolerance) where the Jacobian is near-singular: a pose
    // known to be reachable cannot be tracked there to the tolerance in the iterations a pose has
    // (the small singular directions converge slowly); one not proven unreachable may also lie on
    // the workspace's edge, itself singular.
    const bool near_miss = r.position_error < 100 * options_.position_tolerance &&
                           r.orientation_error < 100 * options_.orientation_tolerance;
    const double ratio_sv = near_miss && !proven ? singular_value_ratio(r.q) : 1.0;
    if (near_miss && !proven && ratio_sv < kNearSingular) {
      f.issue = PathIssue::singularity;
      f.why = fmt::format(
          "the next pose is missed by {} near a singularity (the Jacobian's smallest singular value is {:.2g} of "
          "its largest): {}",
          pose_gap(r.position_error, r.orientation_error), ratio_sv,
          reachable ? "it is reachable, but cannot be tracked through the singularity to the tolerance"
                    : "the pose lies on the workspace's edge, or cannot be tracked through the singularity to "
                      "the tolerance");
      return f;
    }
    if (!reachable) {
      f.issue = PathIssue::unreachable;
      f.why = fmt::format("the next pose is outside the workspace{} (the closest is {} away)",
                          proven ? ": the closed form has no solution within the limits" : "",
                          pose_gap(r.position_error, r.orientation_error));
      return f;
    }
    f.issue = PathIssue::other_branch;
    f.why = fmt::format(
        "the next pose has solutions, but none continuously from here (the closest is {} away): the path leaves "
        "this branch's workspace",
        pose_gap(r.position_error, r.orientation_error));
    return f;
  }

  /// Redundant tasks: the start for the next pose, shifted from q in the (damped) null space of the
  /// task Jacobian towards the secondary goal, by at most `cap` per joint: the solve from there keeps
  /// the shift, since it moves the task. Cheaper than a second solve after each pose.
  JointVector shifted_start(const JointVector& q, double cap) { return shift(q, options_.secondary, cap); }

  /// Redundant tasks, a joint stuck on its limit: q moved in the null space away from the limits
  /// (every joint within 5 % of its range of one), by at most `cap`.
  JointVector away_from_limits(const JointVector& q, double cap) { return shift(q, std::nullopt, cap); }

 private:
  JointVector shift(const JointVector& q, std::optional<SecondaryGoal> goal, double cap) {
    const auto n = q.size();
    JointVector z(n);
    if (!goal) {
      for (Eigen::Index i = 0; i < n; ++i) {
        const double range = upper_[i] - lower_[i], margin = 0.05 * range;
        z[i] = 0.0;
        if (!std::isfinite(range)) continue;
        if (q[i] - lower_[i] < margin) z[i] = margin - (q[i] - lower_[i]);
        if (upper_[i] - q[i] < margin) z[i] = -(margin - (upper_[i] - q[i]));
      }
    } else {
      switch (*goal) {
        case SecondaryGoal::near_start:
        case SecondaryGoal::arm_angle:  // no null space left (the tracker is not redundant then)
          return q;
        case SecondaryGoal::mid_limits:
          for (Eigen::Index i = 0; i < n; ++i) {
            const double mid = 0.5 * (upper_[i] + lower_[i]);
            z[i] = std::isfinite(mid) ? mid - q[i] : 0.0;
          }
          break;
        case SecondaryGoal::manipulability: {  // the gradient of log det(J J^T), central differences
          const double h = 1e-6;
          JointVector qh = q;
          for (Eigen::Index i = 0; i < n; ++i) {
            qh[i] = q[i] + h;
            const double up = log_manipulability(qh);
            qh[i] = q[i] - h;
            const double down = log_manipulability(qh);
            qh[i] = q[i];
            z[i] = std::isfinite(up) && std::isfinite(down) ? (up - down) / (2 * h) : 0.0;
          }
          break;
        }
      }
    }
    const Jacobian& jw = weighted_jacobian(q);
    const Eigen::Matrix<double, 6, 6> a = jw * jw.transpose() + 1e-9 * Eigen::Matrix<double, 6, 6>::Identity();
    const Vector6 y = a.ldlt().solve(Vector6(jw * z));
    JointVector shifted(n);
    double largest = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      shifted[i] = options_.secondary_gain * (z[i] - jw.col(i).dot(y));
      largest = std::max(largest, std::abs(shifted[i]));
    }
    if (!std::isfinite(largest) || !(largest > 0)) return q;
    if (largest > cap || !goal) shifted *= cap / largest;
    shifted += q;
    detail::project(shifted, lower_, upper_);
    return shifted;
  }

 public:
  /// The unit direction of the task's null space at q, where it has exactly one (a 7-joint arm on
  /// a full pose, away from singularities): false otherwise.
  bool null_direction(const JointVector& q, JointVector& direction) {
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(task_rows(q));
    if (lu.dimensionOfKernel() != 1) return false;
    direction = lu.kernel().col(0).normalized();
    return direction.allFinite();
  }
  /// The LM iterations so far, saturated at INT_MAX (millions of poses, each polished, can pass it).
  [[nodiscard]] int iterations() const noexcept {
    return static_cast<int>(std::min<long long>(iterations_, std::numeric_limits<int>::max()));
  }
  [[nodiscard]] bool redundant() const noexcept { return redundant_; }
  [[nodiscard]] const JointVector& lower() const noexcept { return lower_; }
  [[nodiscard]] const JointVector& upper() const noexcept { return upper_; }

 private:
  static LmOptions lm_options(const PathOptions& o) {
    LmOptions lm;
    lm.centring = 0.0;  // the smallest step from the previous solution
    // One attempt from the given start, never a restart elsewhere: no stall rule, and the request's
    // budget is one attempt's.
    lm.max_iterations_per_attempt = o.max_iterations_per_pose;
    lm.stall_iterations = std::numeric_limits<int>::max();
    lm.damping_bias = 1e-12;  // near a singularity the last digits need the small singular directions
    return lm;
  }

  /// Below this ratio of the Jacobian's smallest to largest singular value a near miss is put down
  /// to the singularity.
  static constexpr double kNearSingular = 1e-2;
  /// Non-redundant tasks: points are polished towards this fraction of the tolerances.
  static constexpr double kPolish = 1e-2;
  /// ... and where q is looser than this after the polish, arms with a closed form take its exact
  /// solution nearest q.
  static constexpr double kPinned = 1e-9;

  /// The task Jacobian at q, each row scaled by the square root of its weight (a masked row is 0),
  /// in the workspace's Jacobian.
  const Jacobian& weighted_jacobian(const JointVector& q) {
    Jacobian& jac = ws_.jacobian;
    detail::fk_jacobian_unchecked(robot_, q, jac);
    jac = options_.weights.cwiseSqrt().asDiagonal() * jac;
    return jac;
  }

  /// The weighted task Jacobian's rows that the task weights (a masked row is left out).
  Eigen::MatrixXd task_rows(const JointVector& q) {
    const Jacobian& jw = weighted_jacobian(q);
    Eigen::MatrixXd rows(6, jw.cols());
    Eigen::Index k = 0;
    for (int i = 0; i < 6; ++i)
      if (options_.weights[i] > 0) rows.row(k++) = jw.row(i);
    return rows.topRows(k);
  }

  /// The weighted task Jacobian's smallest singular value over its largest, at q (the task's rows
  /// only).
  double singular_value_ratio(const JointVector& q) const {
    return detail::task_singular_value_ratio(robot_, options_.weights, q);
  }

  double log_manipulability(const JointVector& q) {
    const Jacobian& jw = weighted_jacobian(q);
    // Only the weighted task rows count: a masked row is all zeros, and gets a 1 on the diagonal.
    Eigen::Matrix<double, 6, 6> a = jw * jw.transpose();
    for (int k = 0; k < 6; ++k)
      if (options_.weights[k] == 0.0) a(k, k) = 1.0;
    double logdet = 0.0;
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(a);
    for (int k = 0; k < 6; ++k) logdet += std::log(std::abs(ldlt.vectorD()[k]));
    return logdet;
  }

  const Robot& robot_;
  const PathOptions& options_;
  IkWorkspace& ws_;
  const LmSolver solver_;
  IkRequest request_;
  JointVector lower_, upper_;
  bool redundant_ = false;
  const detail::ClosedFormModel* closed_form_ = nullptr;  ///< non-redundant arms with a class
  double arm_angle_;                                      ///< SecondaryGoal::arm_angle: the one held, else NaN
  bool by_arm_angle_ = false;                             ///< arm_angle_ is finite
  long long iterations_ = 0;
  long long subdivided_ = 0;  ///< reach()'s subdivisions, against PathOptions::max_subdivisions
  std::vector<Subdivision> subdivisions_;
};

/// A length for the step between two poses: the distance plus the rotation angle times 0.1 m.
double pose_distance(const Transform& a, const Transform& b) {
  const PoseError e = pose_error(a, b);
  return e.position + 0.1 * e.orientation;
}

/// p's largest step from `previous`: the joint's whose step is the largest part of the step allowed
/// it (options' revolute or prismatic one): rad and m are not compared (stanford: a 4.5 deg step
/// was named over a 5.1 mm one).
void set_step(const Robot& robot, const PathOptions& options, const JointVector& previous, PathPoint& p) {
  p.max_step = 0.0;
  p.max_step_joint = -1;
  double largest = -1;
  for (Eigen::Index i = 0; i < p.q.size(); ++i) {
    const double s = std::abs(p.q[i] - previous[i]);
    const double allowed = robot.joints()[static_cast<std::size_t>(i)].type == JointType::revolute
                               ? options.max_revolute_step
                               : options.max_prismatic_step;
    if (s / allowed > largest) {
      largest = s / allowed;
      p.max_step = s;
      p.max_step_joint = static_cast<int>(i);
    }
  }
}

/// The point q at pose `target`, after `previous`.
PathPoint point_from(const Robot& robot, const PathOptions& options, const Transform& target, const JointVector& q,
                     const JointVector& previous, int subdivisions) {
  PathPoint p;
  p.q = q;
  p.subdivisions = subdivisions;
  const PoseError e = pose_error(target, detail::fk_unchecked(robot, q));
  p.position_error = e.position;
  p.orientation_error = e.orientation;
  p.status = IkStatus::converged;
  set_step(robot, options, previous, p);
  return p;
}

/// Redundant tasks: the nearest-solution rule lets the null-space motion drift, and where the drift
/// takes the arm near a singularity that the path itself does not need, a run of steps grows well
/// above the path's own size (a lurch, though within the step limit). Each run of steps above twice
/// the median step is smoothed over a window around it (the run's width on either side, then 2, 4,
/// 8 and 16 times that, up to the whole path): Newton's method on the window's sum of squared
/// steps, each point moving along its one null-space direction (so the Hessian is tridiagonal) and
/// put back on its pose, the ends fixed (first guess: the joint-space chord between them), or where
/// the window reaches the path's end, the last point free. Kept where the window's largest step is
/// smaller. Cheap: most paths have no such run, and a window costs a few solves per point.
void smooth_runs(const Robot& robot, const PathOptions& options, Tracker& tracker, std::span<const Transform> poses,
                 const JointVector& start, PathResult& result) {
  constexpr int kNewtonIterations = 4;
  auto& points = result.points;
  const auto n = static_cast<int>(points.size());
  if (n < 3) return;
  auto q_at = [&](int k) -> const JointVector& { return k < 0 ? start : points[static_cast<std::size_t>(k)].q; };
  std::vector<double> steps(static_cast<std::size_t>(n));
  auto measure = [&] {
    for (int k = 0; k < n; ++k) steps[static_cast<std::size_t>(k)] = tracker.step(q_at(k - 1), q_at(k)).first;
  };
  measure();
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
  const double threshold = 2.0 * sorted[static_cast<std::size_t>(n / 2)];
  if (!(threshold > 0)) return;
  std::vector<JointVector> w;  // the window: w[0] = q_a ... w[b - a] = q_b
  for (int i = 0; i < n;) {
    if (steps[static_cast<std::size_t>(i)] <= threshold) {
      ++i;
      continue;
    }
    int j = i;
    while (j + 1 < n && steps[static_cast<std::size_t>(j + 1)] > threshold) ++j;
    const int width = j - i + 1;
    int last_a = n, last_b = n;
    for (int widen = 1; widen <= 16; widen *= 2) {
      const int a = std::max(-1, i - 1 - widen * width), b = std::min(n - 1, j + widen * width);
      if (a == last_a && b == last_b) break;  // the whole path already
      last_a = a;
      last_b = b;
      const bool free_end = b == n - 1;
      const int m = b - a;  // steps in the window
      if (m < 2) break;
      double before = 0.0;
      for (int k = a + 1; k <= b; ++k) before = std::max(before, steps[static_cast<std::size_t>(k)]);
      w.assign(static_cast<std::size_t>(m + 1), JointVector());
      for (int k = 0; k <= m; ++k) w[static_cast<std::size_t>(k)] = q_at(a + k);
      auto resolve = [&](int k, const JointVector& seed) {
        const IkResult r = tracker.solve(poses[static_cast<std::size_t>(a + k)], seed);
        if (r.ok()) w[static_cast<std::size_t>(k)] = r.q;
      };
      if (!free_end) {  // a first guess on the chord from q_a to q_b
        const JointVector qa = w.front(), qb = w.back();
        for (int k = 1; k < m; ++k) resolve(k, JointVector(qa + (static_cast<double>(k) / m) * (qb - qa)));
      }
      // Newton's method on the steps' sum of squares, each point moved along its null-space direction
      // (one coordinate per point: the Hessian is tridiagonal), then put back on its pose.
      const int first = 1, last = free_end ? m : m - 1;  // the points that move
      std::vector<JointVector> dir(static_cast<std::size_t>(m + 1));
      std::vector<double> g(static_cast<std::size_t>(m + 1)), diag(g.size()), off(g.size()), eps(g.size());
      bool usable = true;
      for (int iteration = 0; iteration < kNewtonIterations && usable; ++iteration) {
        for (int k = first; k <= last && usable; ++k) {
          const auto kk = static_cast<std::size_t>(k);
          usable = tracker.null_direction(w[kk], dir[kk]);
          if (usable && k > first && dir[kk].dot(dir[kk - 1]) < 0) dir[kk] = -dir[kk];
        }
        if (!usable) break;
        for (int k = first; k <= last; ++k) {
          const auto kk = static_cast<std::size_t>(k);
          const bool end = k == m;
          g[kk] = dir[kk].dot(end ? JointVector(w[kk] - w[kk - 1]) : JointVector(2.0 * w[kk] - w[kk - 1] - w[kk + 1]));
          diag[kk] = end ? 1.0 : 2.0;
          off[kk] = k < last ? -dir[kk].dot(dir[kk + 1]) : 0.0;  // between k and k + 1
        }
        // Thomas algorithm on H eps = -g.
        for (int k = first + 1; k <= last; ++k) {
          const auto kk = static_cast<std::size_t>(k);
          const double f = off[kk - 1] / diag[kk - 1];
          diag[kk] -= f * off[kk - 1];
          g[kk] -= f * g[kk - 1];
        }
        for (int k = last; k >= first; --k) {
          const auto kk = static_cast<std::size_t>(k);
          eps[kk] = (-g[kk] - (k < last ? off[kk] * eps[kk + 1] : 0.0)) / diag[kk];
        }
        for (int k = first; k <= last; ++k) {
          const auto kk = static_cast<std::size_t>(k);
          resolve(k, JointVector(w[kk] + eps[kk] * dir[kk]));
        }
      }
      double after = 0.0;
      for (int k = 1; k <= m; ++k)
        after = std::max(after, tracker.step(w[static_cast<std::size_t>(k - 1)], w[static_cast<std::size_t>(k)]).first);
      if (!(after < before) || after > 1.0) continue;
      for (int k = 1; k <= m; ++k) {
        PathPoint& p = points[static_cast<std::size_t>(a + k)];
        const int waypoint = p.waypoint;
        p = point_from(robot, options, poses[static_cast<std::size_t>(a + k)], w[static_cast<std::size_t>(k)],
                       w[static_cast<std::size_t>(k - 1)], p.subdivisions);
        p.waypoint = waypoint;
      }
      measure();
      if (after <= threshold) break;
    }
    i = j + 1;
  }
}

}  // namespace

PathResult solve_path(const Robot& robot, std::span<const Transform> poses, const Eigen::VectorXd& start,
                      const PathOptions& options, IkWorkspace& ws) {
  const auto t0 = Clock::now();
  PathResult result;
  auto invalid = [&](std::string why) {
    result.status = PathStatus::invalid_input;
    result.message = std::move(why);
    result.time_us = detail::elapsed_us(t0);
    return result;
  };
  if (!ws.fits(robot)) return invalid("the workspace was made for another robot");
  if (static_cast<std::size_t>(start.size()) != robot.dof())
    return invalid(fmt::format("start has {} entries, the robot has {} joints", start.size(), robot.dof()));
  if (!start.allFinite()) return invalid("start holds a NaN or an infinity");
  if (!robot.within_limits(start, 1e-9)) {
    const Units& u = robot.units();
    for (std::size_t i = 0; i < robot.dof(); ++i) {
      const Joint& j = robot.joints()[i];
      const double v = start[static_cast<Eigen::Index>(i)];
      if (!j.limits || (v >= j.limits->lower - 1e-9 && v <= j.limits->upper + 1e-9)) continue;
      const double unit = u.joint_to_si(j.type);
      const char* name = j.type == JointType::revolute ? to_string(u.angle) : to_string(u.length);
      return invalid(fmt::format("start: joint {} at {:.6g} {} lies outside its limits [{:.6g}, {:.6g}] {}", i + 1,
                                 v / unit, name, j.limits->lower / unit, j.limits->upper / unit, name));
    }
    return invalid("start lies outside the joint limits");
  }
  // A continuous joint is followed next to its previous value (the solver's answer unwrapped by
  // whole turns): beyond kFarthestContinuous a step no longer fits in the angle's resolution (a start
  // at 3e296 rad kept every point there, up to 0.0016 m off its pose: fuzz_path).
  for (std::size_t i = 0; i < robot.dof(); ++i) {
    const Joint& j = robot.joints()[i];
    const double v = start[static_cast<Eigen::Index>(i)];
    if (j.type != JointType::revolute || j.limits || std::abs(v) <= kFarthestContinuous) continue;
    const double unit = robot.units().joint_to_si(j.type);
    return invalid(
        fmt::format("start: continuous joint {} at {:.6g} {} lies beyond +-{:g} rad, where a path's steps are "
                    "below the angle's resolution",
                    i + 1, v / unit, to_string(robot.units().angle), kFarthestContinuous));
  }
  if (!(options.max_revolute_step > 0) || !(options.max_prismatic_step > 0) || options.max_subdivision_depth < 0 ||
      options.max_subdivision_depth > 30)
    return invalid("the step limits must be > 0 and the subdivision depth in [0, 30]");
  // As IkRequest takes them (validate_request): a path's options were used unchecked, and weights
  // all 0 left the task no rows (a crash in the SVD that classifies a failure).
  if (!detail::valid_tolerances(options.position_tolerance, options.orientation_tolerance))
    return invalid(fmt::format("tolerances must be finite and > 0 (position {:g} m, orientation {:g} rad)",
                               options.position_tolerance, options.orientation_tolerance));
  if (!detail::valid_weights(options.weights))
    return invalid("weights must be finite, in [0, 1e12], and at least one > 0");
  if (options.max_subdivisions < 0)
    return invalid(fmt::format("max_subdivisions must be >= 0, got {}", options.max_subdivisions));
  if (options.max_iterations_per_pose < 1)
    return invalid(fmt::format("max_iterations_per_pose must be >= 1, got {}", options.max_iterations_per_pose));
  if (!secondary_goal(to_string(options.secondary)))
    return invalid(fmt::format("secondary is no SecondaryGoal ({})", static_cast<int>(options.secondary)));
  if (!std::isfinite(options.secondary_gain) || options.secondary_gain < 0)
    return invalid(fmt::format("secondary_gain must be finite and >= 0, got {:g}", options.secondary_gain));
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const auto& m = poses[k].matrix();
    const double orth = (poses[k].linear().transpose() * poses[k].linear() - Eigen::Matrix3d::Identity()).norm();
    if (!m.allFinite() || !(orth < 1e-6) || !(poses[k].linear().determinant() > 0))
      return invalid(fmt::format("pose {} is not a finite rigid transform", k));
    if (poses[k].translation().cwiseAbs().maxCoeff() > kFarthestTarget)  // as IkRequest's target
      return invalid(fmt::format("pose {} is more than 1e9 m away", k));
  }

  double held_arm_angle = std::numeric_limits<double>::quiet_NaN();
  if (options.secondary == SecondaryGoal::arm_angle) {
    if (!has_arm_angle(robot))
      return invalid(
          fmt::format("the secondary goal arm-angle needs a 7-joint arm with a spherical shoulder and "
                      "wrist; {} is of class {}",
                      robot.name(), to_string(classify(robot))));
    if (!(options.weights.array() > 0.0).all())
      return invalid("the secondary goal arm-angle needs all six task components weighted");
    held_arm_angle = arm_angle(robot, start);
    if (!std::isfinite(held_arm_angle))
      return invalid("the start's arm angle is not defined (its elbow is stretched or folded)");
  }
  Tracker tracker(robot, options, ws, held_arm_angle);
  result.points.reserve(poses.size());
  // Branch labels: the last known sign of each label (0 until one is known).
  const bool labels = (options.branch_labels || options.keep_branch) && !tracker.redundant() &&
                      classify(robot) != KinematicClass::general;
  Branch known;
  auto merge = [&](const Branch& b, Branch& into) {
    bool changed = false;
    const std::int8_t from[3] = {b.shoulder, b.elbow, b.wrist};
    std::int8_t* const to[3] = {&into.shoulder, &into.elbow, &into.wrist};
    for (int i = 0; i < 3; ++i) {
      if (from[i] == 0) continue;
      changed |= *to[i] != 0 && *to[i] != from[i];
      *to[i] = from[i];
    }
    return changed;
  };
  if (labels) merge(branch_of(robot, start), known);
  JointVector q = start, before = start, predicted;
  Transform from = detail::fk_unchecked(robot, q), before_pose = from;
  std::vector<PathPoint> kept;  // keep_subdivisions: the subdivisions' points, in order
  result.status = PathStatus::complete;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const JointVector previous = q;
    PathPoint point;
    Tracker::Failure failure;
    // Non-redundant tasks: the previous joint step, continued in proportion to the tool's next step
    // (a secant predictor), keeps the branch near singularities. Redundant ones take the solution
    // nearest the previous one instead: a predictor would carry the null-space motion along.
    bool predict = !tracker.redundant() && k > 0 && (previous - before).cwiseAbs().maxCoeff() > 0;
    if (predict) {
      const double last = pose_distance(before_pose, from), next = pose_distance(from, poses[k]);
      predicted = previous + (previous - before) * std::clamp(last > 0 ? next / last : 0.0, 0.0, 1.5);
      detail::project(predicted, tracker.lower(), tracker.upper());
    }
    // Redundant tasks: the start shifted in the null space towards the secondary goal.
    const double last_step = (previous - before).cwiseAbs().maxCoeff();
    if (tracker.redundant() && options.secondary != SecondaryGoal::near_start && k > 0 && last_step > 0) {
      predicted = tracker.shifted_start(previous, 0.5 * last_step);
      predict = true;
    }
    tracker.subdivisions().clear();
    if (!tracker.reach(from, poses[k], q, 0, point, failure, predict ? &predicted : nullptr)) {
      result.status = PathStatus::discontinuous;
      result.failed_index = static_cast<int>(k);
      result.issue = failure.issue;
      result.joint = failure.joint;
      result.message = fmt::format("waypoint {}: {}", k, failure.why);
      break;
    }
    point = point_from(robot, options, poses[k], q, previous, point.subdivisions);
    point.waypoint = static_cast<int>(k);
    if (labels) {
      point.branch = branch_of(robot, q);
      const Branch was = known;
      if (merge(point.branch, known)) {
        ++result.branch_changes;
        if (options.keep_branch) {
          result.status = PathStatus::discontinuous;
          result.failed_index = static_cast<int>(k);
          result.issue = PathIssue::singularity;
          result.message = fmt::format(
              "waypoint {}: the branch changes ({} -> {}): the path passes through a singularity, where the "
              "branches meet",
              k, to_string(was), to_string(point.branch));
          q = previous;
          break;
        }
      }
    }
    result.points.push_back(point);
    for (Tracker::Subdivision& sub : tracker.subdivisions()) {
      kept.push_back(point_from(robot, options, sub.pose, sub.q, previous, 0));
      kept.back().waypoint = static_cast<int>(k);
      kept.back().fraction = sub.fraction;
    }
    before = previous;
    before_pose = from;
    from = poses[k];
  }
  if (options.smooth && tracker.redundant() && options.secondary == SecondaryGoal::near_start && result.ok()) {
    std::vector<JointVector> unsmoothed;
    if (!kept.empty())
      for (const PathPoint& p : result.points) unsmoothed.push_back(p.q);
    smooth_runs(robot, options, tracker, poses, start, result);
    // A point that smoothing moved, or whose previous point it moved, steps within the limit from
    // the point before (smoothing keeps nothing else): its subdivisions, solved from the points as
    // they were, are dropped.
    if (!kept.empty()) {
      auto moved = [&](int k) {
        return k >= 0 && unsmoothed[static_cast<std::size_t>(k)] != result.points[static_cast<std::size_t>(k)].q;
      };
      std::erase_if(kept, [&](const PathPoint& p) { return moved(p.waypoint) || moved(p.waypoint - 1); });
    }
  }
  if (!kept.empty()) {  // the subdivisions before their waypoints, each step from the point before
    std::vector<PathPoint> all;
    all.reserve(result.points.size() + kept.size());
    auto next = kept.begin();
    for (PathPoint& p : result.points) {
      for (; next != kept.end() && next->waypoint == p.waypoint; ++next) all.push_back(std::move(*next));
      all.push_back(std::move(p));
    }
    const JointVector first = start;
    for (std::size_t i = 0; i < all.size(); ++i) {
      PathPoint& p = all[i];
      set_step(robot, options, i == 0 ? first : all[i - 1].q, p);
      if (labels && p.fraction < 1.0) p.branch = branch_of(robot, p.q);
    }
    result.points = std::move(all);
  }
  result.iterations = tracker.iterations();
  result.time_us = detail::elapsed_us(t0);
  return result;
}

}  // namespace dhik
