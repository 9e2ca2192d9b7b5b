#pragma once
// What solve_all and AutoSolver share: whether a closed form applies, running it, and turning its
// candidates into verified, distinct solutions; the Newton polish; 2-pi copies within the limits.

#include <array>
#include <cmath>

#include "analytic_model.hpp"
#include "ik_common.hpp"

namespace dhik::detail {

/// Verified solutions are within these of the target (on the weighted components).
inline constexpr double kVerifyPosition = 1e-10;     ///< m
inline constexpr double kVerifyOrientation = 1e-10;  ///< rad
/// The closed form's answer is polished when it is further than these (a few hundred ulp of a
/// metre-sized arm): near a singularity 1e-12 of pose is 1e-9 or more of joint angle, and the
/// solution should be the one the target's digits define.
inline constexpr double kPolishPosition = 1e-14;
inline constexpr double kPolishOrientation = 1e-14;
/// A polish that stalls further than this from the target (relative to 1 + the reach for
/// positions; the 1e-12) but within kVerify* goes on with Newton's undamped steps, each
/// within kNewtonFinishReach (rad or m, per joint) of where the stalled polish left q.
inline constexpr double kPolishStalled = 1e-12;
inline constexpr double kNewtonFinishReach = 1e-3;
/// A solution polished with joint 3 held whose arm angle moved further than this (rad) from the
/// one asked for is polished again holding the arm angle (ArmAngleHold).
inline constexpr double kArmAngleRepolish = 1e-13;
/// Candidates further than this (relative to the reach for positions) are not polished but dropped.
inline constexpr double kPolishReach = 1e-4;
/// Two solutions closer than this (max over joints, revolute joints modulo 2 pi) are one.
inline constexpr double kSameSolution = 1e-6;
/// Two distinct solutions closer than this (as kSameSolution) come from a near-double root, and
/// both are flagged singular. The geometric tests' band: a stretched elbow's pair 1e-5 rad from it
/// lies 2e-5 apart.
inline constexpr double kNearPair = 2 * kNearSingularSine;
/// Two of the numerical method's answers that the polish could not make exact (within the request's
/// tolerance, not kVerify*: a target just beyond a branch's reach, near a stretched elbow) are one
/// when closer than this: LM stops anywhere along the near-singular direction there, a few 1e-3 rad
/// apart (ur5: six answers 0.005 rad apart in joint 3 listed as six solutions).
inline constexpr double kSameApproximate = 3e-2;

/// A verified, geometrically distinct solution (before its 2-pi copies).
/// Set in full when stored (not zeroed on construction: BaseSolutions is made per solve).
struct BaseSolution {
  JointVector q;
  double position_error, orientation_error;  ///< full pose
  bool singular;
  std::uint32_t free;
  Branch branch;
};

struct BaseSolutions {
  static constexpr int kCapacity = Candidates::kCapacity;
  std::array<BaseSolution, kCapacity> items;
  int count = 0;
  /// A candidate came within 1e-6 of the target but could not be verified to 1e-10: a solution
  /// may be missing (a target at the edge of the workspace).
  bool doubtful = false;
};

/// The closed form applies to the robot's class with these weights: every task component the class
/// controls is weighted (the 6- and 7-joint classes: all six).
bool closed_form_applies(const ClosedFormModel& model, const Vector6& weights) noexcept;

/// The arm angle a polish holds: a spherical_shoulder_wrist arm's (setup.ok) at psi.
struct ArmAngleHold {
  const PoeChain& chain;
  const ArmAngleSetup& setup;
  double psi;
};

/// Polishes q by damped Newton steps (on the weighted components) until it is within kPolish*, a
/// step no longer halves the error, or four steps have passed (then, stalled within kVerify* but
/// above kPolishStalled, by up to four undamped ones, keeping the best q), and verifies it: true
/// when within kVerify*. `errors` gets the full-pose errors; `near` is set when it failed but
/// came within 1e-6. The joints in `fixed` stay; with `hold`, the arm angle is a seventh equation
/// in place of joint 3 (its gradient by central differences; the verification is of the pose
/// alone). Holding joint 3 moves the arm angle wherever the correction has a part along the
/// self-motion: 5.5e-7 rad of it for a 1e-9 m correction near a shoulder singularity (q2 = 3e-4
/// on an arm with an 11 m upper arm). The hold costs 14 arm angles a step, so the closed form
/// polishes with joint 3 held first and holds the arm angle only where that moved it by more than
/// kArmAngleRepolish.
bool polish_and_verify(const Robot& robot, const IkRequest& request, JointVector& q, PoseError& errors, bool& near,
                       std::uint32_t fixed = 0, const ArmAngleHold* hold = nullptr) noexcept;

/// What polish_and_verify cannot do near a singular valley, done by Levenberg-Marquardt steps on
/// the weighted components (the joints in `fixed` held): LM's answer 1e-7 off where the task
/// Jacobian's conditioning is 1e-5, from which Newton's full step overshoots. The damping starts
/// at kRefineStartDamping of J J^T's largest diagonal, tenfold up on a step that does not lower
/// the error and tenfold down on one that does; it stops within kPolish*, after
/// kRefineIterations, or where no damping up to kRefineMaxDamping helps. True when q is then
/// within kVerify*; `errors` gets q's full-pose errors.
inline constexpr double kRefineStartDamping = 1e-6;
inline constexpr double kRefineMinDamping = 1e-14;
inline constexpr double kRefineMaxDamping = 1e4;
inline constexpr int kRefineIterations = 60;
bool refine_and_verify(const Robot& robot, const IkRequest& request, JointVector& q, PoseError& errors,
                       std::uint32_t fixed = 0) noexcept;

/// locked_joint's value that makes locked_value the arm angle (spherical_shoulder_wrist arms with
/// ArmAngleSetup::ok), not a joint's value.
inline constexpr int kArmAngle = -2;

/// The held redundancy of SolveAllOptions / AutoOptions, resolved for the robot:
///  - locked_joint, locked_value: the closed form's (on a 7-DoF arm the arm angle where it is
///    finite, kArmAngle, else the given joint or, at -1, joint 2; elsewhere the given joint, which
///    no other class's closed form holds, or -1; other classes ignore the arm angle);
///  - numerical_joint: the joint the numerical method holds (-1: none), at held_joint_value: the
///    given joint, else (-1) joint 2 of a 7-DoF arm given a finite value;
///  - valid: false where locked_joint is no joint of the robot (nor -1), or a finite value comes
///    without a joint on a robot with no default one (InputError::held_joint).
struct HeldRedundancy {
  int locked_joint = -1;
  double locked_value = 0;
  int numerical_joint = -1;
  bool valid = true;
};
inline HeldRedundancy held_redundancy(KinematicClass kind, std::size_t dof, int locked_joint, double locked_value,
                                      double arm_angle) noexcept {
  if (locked_joint < -1 || locked_joint >= static_cast<int>(dof)) return {-1, locked_value, -1, false};
  if (kind == KinematicClass::spherical_shoulder_wrist && std::isfinite(arm_angle))
    return {kArmAngle, arm_angle, -1, true};
  const int by_default = default_held_joint(kind);
  if (locked_joint >= 0) return {locked_joint, locked_value, locked_joint, true};
  if (by_default < 0) return {-1, locked_value, -1, !std::isfinite(locked_value)};
  return {by_default, locked_value, std::isfinite(locked_value) ? by_default : -1, true};
}

/// The closed form of the robot's class can hold what is held: nothing is, or the class is the
/// 7-DoF arm's (which may still refuse a joint: closed_form_solutions is false then).
inline bool closed_form_holds(KinematicClass kind, const HeldRedundancy& held) noexcept {
  return held.locked_joint < 0 || kind == KinematicClass::spherical_shoulder_wrist;
}

/// The message of an invalid held joint (HeldRedundancy::valid false), into `out` (size `size`).
void held_joint_message(std::size_t dof, int locked_joint, double locked_value, char* out, std::size_t size) noexcept;

/// held_redundancy of SolveAllOptions' or AutoOptions' held joint, value and arm angle; where it is
/// invalid, its message into `message` (size `size`).
template <class Options>
HeldRedundancy held_redundancy(const Robot& robot, KinematicClass kind, const Options& options, char* message,
                               std::size_t size) noexcept {
  const HeldRedundancy held =
      held_redundancy(kind, robot.dof(), options.locked_joint, options.locked_value, options.arm_angle);
  if (!held.valid) held_joint_message(robot.dof(), options.locked_joint, options.locked_value, message, size);
  return held;
}

/// What is wrong with the options SolveAllOptions and AutoOptions share (lm, locked_value,
/// arm_angle), named after `prefix` ("AutoOptions::") and `lm_prefix` ("AutoOptions::lm."), as
/// detail::validate_options: InputError::options, or none.
template <class Options>
InputError validate_redundancy_options(const Options& o, const char* prefix, const char* lm_prefix, char* message,
                                       std::size_t size) noexcept {
  if (const InputError e = validate_options(o.lm, message, size, lm_prefix); e != InputError::none) return e;
  if (const InputError e = validate_value_or_none(o.locked_value, message, size, prefix, "locked_value");
      e != InputError::none)
    return e;
  return validate_value_or_none(o.arm_angle, message, size, prefix, "arm_angle");
}

/// Runs the class's closed form: every verified, distinct solution of the request into out (q's
/// revolute joints in (-pi, pi], or at the locked value). `start` (one entry per joint) gives the
/// free joints' values and, for a 7-joint arm, the locked joint's value when locked_value is NaN.
/// False when the closed form cannot run (the lock is not allowed): use the numerical method.
bool closed_form_solutions(const Robot& robot, const ClosedFormModel& model, const IkRequest& request,
                           const JointVector& start, int locked_joint, double locked_value,
                           BaseSolutions& out) noexcept;

/// The closed form's solution nearest the start within the limits (its 2-pi copies placed nearest
/// the start) and within the request's tolerances, into q with its full-pose errors: candidates
/// are verified nearest first, so usually one FK runs. False when the closed form cannot run or
/// has no such solution.
bool closed_form_nearest(const Robot& robot, const ClosedFormModel& model, const IkRequest& request,
                         const JointVector& start, int locked_joint, double locked_value, JointVector& q,
                         PoseError& errors) noexcept;

/// Every joint of q has a copy within its limits (to kLimitTolerance).
bool copies_within(const Robot& robot, const JointVector& q) noexcept;

/// Revolute joints differ by less than `tolerance` modulo 2 pi, prismatic ones by less outright.
bool same_solution(const Robot& robot, const JointVector& a, const JointVector& b,
                   double tolerance = kSameSolution) noexcept;

/// Beyond this a start is no guide for a continuous joint's copy (limits stop at 1e3 rad too):
/// angles that large have lost their last digits.
inline constexpr double kFarStart = 1e3;

/// The value a 7-DoF arm's held joint takes: the given one, else (NaN) the start's; wrapped where
/// beyond kFarStart.
inline double held_joint_value(double locked_value, double start) noexcept {
  const double v = std::isfinite(locked_value) ? locked_value : start;
  return std::abs(v) > kFarStart ? wrap_angle(v) : v;
}

/// The copies of one joint's value within its limits: first + 2 pi k for k in [0, count).
struct JointCopies {
  double first = 0;
  int count = 1;
  int nearest = 0;  ///< the k nearest the start
  bool within = true;
};
inline JointCopies joint_copies(const Joint& joint, double value, double start) noexcept {
  constexpr double kTwoPi = 2 * std::numbers::pi, kInverse = 1 / kTwoPi;  // products, not divisions
  JointCopies c;
  c.first = value;
  if (joint.type == JointType::prismatic) {
    c.within = value >= joint.limits->lower - kLimitTolerance && value <= joint.limits->upper + kLimitTolerance;
    return c;
  }
  if (!joint.limits) {  // continuous: the copy nearest the start (a start beyond any limit's 1e3 rad: wrapped)
    if (std::abs(start) <= kFarStart) c.first = value + kTwoPi * round_nearest((start - value) * kInverse);
    return c;
  }
  const double lo = joint.limits->lower - kLimitTolerance, hi = joint.limits->upper + kLimitTolerance;
  // Within the limits and less than a turn from both: the one copy (kmin = kmax = 0 below), without
  // the roundings. The common case: limits within +-pi and a wrapped value.
  if (value >= lo && value <= hi && value - lo < kTwoPi && hi - value < kTwoPi) return c;
  const double kmin = -floor_fast((value - lo) * kInverse), kmax = floor_fast((hi - value) * kInverse);
  if (kmin > kmax) {  // none fits: the copy nearest the range
    c.within = false;
    c.first = value + kTwoPi * round_nearest((0.5 * (lo + hi) - value) * kInverse);
    return c;
  }
  c.first = value + kTwoPi * kmin;
  const double span = std::min(kmax - kmin, 1e6);  // limits are below 1e4 rad: far fewer
  c.count = static_cast<int>(span) + 1;
  c.nearest = static_cast<int>(std::clamp(round_nearest((start - c.first) * kInverse), 0.0, span));
  return c;
}

/// Joint i's copy of value v nearest the start s within its limits, into `placed`: false when none
/// fits (`placed` is then the copy nearest the limits' range; a NaN stays NaN). For any robot.
inline bool nearest_copy_general(const Joint& joint, double v, double s, double& placed) noexcept {
  placed = v;
  if (!std::isfinite(v)) return false;
  const JointCopies jc = joint_copies(joint, v, s);
  placed = jc.first + 2 * std::numbers::pi * jc.nearest;
  return jc.within;
}

/// The value LM holds joint j at (held_joint_value of locked_value and the start's), at its copy
/// nearest the start within the limits: a value given outside them (an iiwa's 300 deg for -60)
/// would leave every solution outside, and the polish, which keeps to the limits, unable to run.
inline double lm_held_value(const Robot& robot, int j, double locked_value, double start) noexcept {
  const double given = held_joint_value(locked_value, start);
  double value = given;
  nearest_copy_general(robot.joints()[static_cast<std::size_t>(j)], given, start, value);
  return value;
}

/// nearest_copy_general where the model holds the limits (robots of at most kMaxClosedFormJoints
/// joints): within limits less than a turn wide v is its one copy, elsewhere the copy nearest the
/// start is one rounding (a start beyond kFarStart is no guide), and joint_copies runs only where
/// that falls outside the limits.
inline bool nearest_copy(const Robot& robot, const ClosedFormModel& model, std::size_t i, double v, double s,
                         double& placed) noexcept {
  constexpr double kTwoPi = 2 * std::numbers::pi, kInverse = 1 / kTwoPi;
  const double lo = model.copy_lower[i], hi = model.copy_upper[i];
  const std::uint32_t bit = 1u << i;
  placed = v;
  if (model.prismatic & bit) return v >= lo && v <= hi;  // a NaN fails the comparisons
  if (model.narrow & bit) {
    if (v >= lo && v <= hi) return true;  // joint_copies' first case
  } else if (std::abs(s) <= kFarStart) {
    placed = v + kTwoPi * round_nearest((s - v) * kInverse);
    if (placed >= lo && placed <= hi) return true;
  }
  return nearest_copy_general(robot.joints()[i], v, s, placed);
}

/// A joint's squared distance from the start, capped so that an absurd start (1e200) gives no
/// infinity and no NaN: sums of up to 32 of them stay finite, and every order stays defined.
inline double distance_term(double value, double start) noexcept {
  const double d = value - start;
  return std::min(d * d, 1e300);
}

/// The start of a request: its start, or the middle of the limits.
void request_start(const Robot& robot, const IkRequest& request, JointVector& start) noexcept;

}  // namespace dhik::detail
