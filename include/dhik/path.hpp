#pragma once
/// Cartesian paths: a list of poses followed continuously, each solved from the previous solution,
/// steps too large subdivided, and where the path cannot be followed without a jump, the waypoint,
/// the reason and the joint named. Never a silent jump.

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dhik/analytic.hpp"
#include "dhik/ik.hpp"

namespace dhik {

/// What the redundant joints do while the task is tracked: each pose is solved from the previous
/// solution shifted in the null space of the task towards the goal, by at most half the previous
/// step, so that the steps stay of the path's own size.
enum class SecondaryGoal {
  near_start,      ///< the solution nearest the previous one, moved away from a limit closer than 5 % of its range
  mid_limits,      ///< drift towards the middle of the joint limits
  manipulability,  ///< drift up the manipulability sqrt(det(J J^T)), away from singularities
  /// 7-DoF arms with an arm angle (has_arm_angle; all six task components weighted): the start's
  /// arm angle held, every pose in closed form (its solution at that arm angle nearest the
  /// previous one). No null-space drift: a closed path brings the arm back to its start.
  arm_angle,
};
const char* to_string(SecondaryGoal goal) noexcept;
/// The goal to_string names ("near-start", "mid-limits", "manipulability", "arm-angle"), or none.
std::optional<SecondaryGoal> secondary_goal(std::string_view name) noexcept;

struct PathOptions {
  double max_revolute_step = 5.0 * 3.14159265358979323846 / 180.0;  ///< rad, per joint between points
  double max_prismatic_step = 5e-3;                                 ///< m
  /// A step above the maximum is split in two at the middle pose (position linear, orientation
  /// slerped), recursively, at most this deep (2^depth pieces).
  int max_subdivision_depth = 8;
  double position_tolerance = 1e-6;     ///< m
  double orientation_tolerance = 1e-6;  ///< rad
  Vector6 weights = Vector6::Ones();    ///< as IkRequest::weights
  int max_iterations_per_pose = 40;     ///< LM iterations from the previous solution
  SecondaryGoal secondary = SecondaryGoal::near_start;
  /// The null-space shift is this fraction of the goal's gradient (mid_limits: of the distance to the
  /// middle of the limits), capped at half the previous step.
  double secondary_gain = 0.5;
  /// Redundant arms with SecondaryGoal::near_start: where the nearest-solution rule has let a run of
  /// steps grow above twice the path's median step (the null-space motion drifting towards a
  /// singularity), the points around it are solved again so as to even the steps out (the least sum
  /// of squared steps, each point moving in its null space), and kept where the largest step is
  /// smaller. Off: every point is the solution nearest the previous one.
  bool smooth = true;
  /// Non-redundant arms with a closed form (analytic.hpp): label every point with its branch
  /// (PathPoint::branch, by branch_of: about one solve_all per waypoint) and count the changes.
  bool branch_labels = false;
  /// Implies branch_labels: a change of branch between two waypoints (which a continuous path makes
  /// only through a singularity, where the branches meet) stops the path there, as a singularity.
  bool keep_branch = false;
  /// Every point solved goes into PathResult::points, the subdivisions' too, in order: each point
  /// then steps at most the step allowed from the point before (PathPoint::max_step), which is what
  /// a controller executes. Off: one point per waypoint, whose step from the waypoint before may be
  /// larger where it was subdivided (PathPoint::subdivisions > 0).
  bool keep_subdivisions = false;
  /// The most subdivisions along the whole path (PathPoint::subdivisions, summed): a path that needs
  /// more stops at that waypoint with PathIssue::subdivision_limit. A fine step with a deep
  /// subdivision asks for up to 2^30 of them a waypoint: without a cap, hours of solving, and with
  /// keep_subdivisions more memory than the machine has (ur5 moving 0.5 rad at 1e-7 rad steps, depth
  /// 24: 13.9 million points, 15 GB). The waypoints themselves are not counted: they are the
  /// caller's.
  long long max_subdivisions = 1'000'000;
};

enum class PathStatus {
  complete,       ///< every waypoint reached with every joint step within the maximum
  discontinuous,  ///< followed up to PathResult::failed_index, where it cannot go on continuously
  invalid_input,  ///< the start or a pose is malformed (PathResult::message says which)
};
const char* to_string(PathStatus status) noexcept;

/// Why a path stopped.
enum class PathIssue {
  none,
  unreachable,   ///< the next pose is outside the workspace (a global search finds no solution)
  joint_limit,   ///< a joint would have to pass its limit (PathResult::joint)
  singularity,   ///< the joints would have to jump for a tiny motion of the tool (a wrist flip, say)
  other_branch,  ///< the next pose has solutions, but only on another branch or posture: a jump
  /// The step is larger than allowed and the subdivisions ran out (max_subdivision_depth): halving
  /// the tool's motion was not allowed (depth 0), or it kept shrinking the joints' step, so that a
  /// larger depth (or step limit) would follow the path. Where halving stopped shrinking it, the
  /// joints jump for a tiny motion of the tool: a singularity.
  step_too_large,
  /// The path needs more subdivisions than PathOptions::max_subdivisions allows.
  subdivision_limit,
};
const char* to_string(PathIssue issue) noexcept;

struct PathPoint {
  IkStatus status = IkStatus::invalid_input;
  JointVector q;
  double position_error = 0.0;     ///< m
  double orientation_error = 0.0;  ///< rad
  /// The waypoint this point reaches (fraction 1) or, with PathOptions::keep_subdivisions, lies
  /// before (0-based).
  int waypoint = -1;
  /// Where the point lies on the tool's motion from the previous waypoint (or the start) to this one:
  /// 1 at the waypoint, in (0, 1) at a subdivision (positions linear, orientations slerped).
  double fraction = 1.0;
  /// The largest joint step from the previous point (joint units: rad or m), and its joint (0-based):
  /// largest against the step the joint is allowed (PathOptions' max_revolute_step or
  /// max_prismatic_step), since rad and m do not compare.
  double max_step = 0.0;
  int max_step_joint = -1;
  int subdivisions = 0;  ///< intermediate poses solved between the previous waypoint and this one (0 at a subdivision)
  Branch branch;         ///< with PathOptions::branch_labels: q's branch (0s: none, or q singular)
};

struct PathResult {
  PathStatus status = PathStatus::invalid_input;
  /// One point per waypoint reached, in order: all of them when complete. With
  /// PathOptions::keep_subdivisions the subdivisions' points too, each before its waypoint.
  std::vector<PathPoint> points;
  int failed_index = -1;  ///< the first waypoint that could not be reached continuously
  PathIssue issue = PathIssue::none;
  int joint = -1;  ///< the joint (0-based) the issue is about, where there is one
  std::string message;
  /// With branch labels: how many times a label changed between labelled points (a singular point
  /// in between, labelled 0, does not hide a change across it).
  int branch_changes = 0;
  int iterations = 0;  ///< LM iterations over the whole path
  double time_us = 0.0;

  [[nodiscard]] bool ok() const noexcept { return status == PathStatus::complete; }
};

/// Follows `poses` (base_T_tool) from `start` (SI, one entry per joint): each pose is solved from the
/// previous solution. Allocates the result's points; the solver's buffers come from `ws`.
PathResult solve_path(const Robot& robot, std::span<const Transform> poses, const Eigen::VectorXd& start,
                      const PathOptions& options, IkWorkspace& ws);

/// `steps` + 1 poses on the straight line from `from` to `to` (both included): positions evenly
/// spaced, orientations slerped. A `steps` below 1 is taken as 1 (the two poses).
std::vector<Transform> line_poses(const Transform& from, const Transform& to, int steps);

}  // namespace dhik
