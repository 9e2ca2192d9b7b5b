#pragma once
/// Every solution, in closed form where the geometry allows. The kinematic class is recognised from
/// the D-H table (any convention, base and tool included) when the robot is built; solve_all then
/// returns every solution of a class's closed form, or, for any other robot, the distinct solutions
/// that seeded restarts of the default solver find. AutoSolver answers one solution: the closed
/// form's nearest to the start within the limits, else LM's.

#include <cstdint>
#include <limits>
#include <string_view>
#include <vector>

#include "dhik/ik.hpp"

namespace dhik {

/// What the D-H table allows. Recognised with the tolerances of geometry.hpp (1e-10 rad, 1e-10 m on
/// the joint axes at q = 0): an arm 1e-9 away from a class is not in it and is solved numerically.
enum class KinematicClass : std::uint8_t {
  general,                   ///< none of the below: solved numerically
  spherical_wrist,           ///< 6 joints, the last three revolute with axes meeting in one point (Pieper's
                             ///< case: the first three any mix of revolute and prismatic, with any offsets)
  three_parallel,            ///< 6 revolute joints, axes 2, 3 and 4 parallel (the UR family)
  planar,                    ///< 2 or 3 revolute joints, all axes parallel
  scara,                     ///< 2 or 3 revolute joints with parallel axes and one prismatic joint along them
  spherical_shoulder_wrist,  ///< 7 revolute joints, axes 1-3 meeting in a point and 5-7 meeting in another
                             ///< (the iiwa): closed form for a fixed value of joint 1, 2 or 3, or for a
                             ///< fixed arm angle (see arm_angle)
};
const char* to_string(KinematicClass kind) noexcept;
/// One line for people: what the class is and how many solutions its closed form gives.
const char* describe(KinematicClass kind) noexcept;
/// The class of the robot, recognised when it was built (costs nothing).
KinematicClass classify(const Robot& robot) noexcept;
/// The joint (0-based) that solve_all and AutoSolver hold when a held value comes without a joint
/// (SolveAllOptions::locked_joint -1): joint 2, the third, on a spherical_shoulder_wrist arm; -1
/// (none: a value without a joint is refused) on every other class. The one place of that rule:
/// the CLI's --hold-value and Python's hold_value name it too.
constexpr int default_held_joint(KinematicClass kind) noexcept {
  return kind == KinematicClass::spherical_shoulder_wrist ? 2 : -1;
}
inline int default_held_joint(const Robot& robot) noexcept { return default_held_joint(classify(robot)); }

enum class SolveMethod : std::uint8_t {
  closed_form,  ///< the class's closed form: the set is complete
  numerical,    ///< seeded restarts of the default solver: the set is what was found
};
const char* to_string(SolveMethod method) noexcept;

/// Branch labels, where the geometry has them: +1 or -1, 0 where the class has no such branch.
/// They are signs of the configuration's geometry (base frame, joints 1-based):
///  - shoulder: +1 "right" when the wrist point lies on the positive side of axis 1 along
///    axis2 x axis1 (the arm reaches forward), -1 "left" (it reaches over the back);
///  - elbow: +1 "up" when the triangle (axis 2, axis 3, wrist point) turns positively about
///    axis 3 (for UR arms: the triangle of axes 2, 3, 4 about their common direction), -1 "down";
///  - wrist: +1 when det[axis 4, axis 5, axis 6] > 0 ("no flip"), -1 ("flip").
/// The wrist point is the wrist centre (spherical wrists) or the point where axes 5 and 6 come
/// closest (UR). Planar and SCARA arms have an elbow only. A 7-DoF arm with a joint held has its
/// held 6-joint chain's labels; at an arm angle (SolveAllOptions::arm_angle) the shoulder is as
/// above (axis 2 at the solution's joint 1), the elbow the sign of the arm's triangle (shoulder,
/// elbow, wrist point: see arm_angle) turning about axis 4, and the wrist det[axis 5, 6, 7].
struct Branch {
  std::int8_t shoulder = 0;
  std::int8_t elbow = 0;
  std::int8_t wrist = 0;
  friend bool operator==(const Branch&, const Branch&) = default;
};
/// "right"/"left", "up"/"down", "noflip"/"flip", "-" for 0.
const char* shoulder_name(int sign) noexcept;
const char* elbow_name(int sign) noexcept;
const char* wrist_name(int sign) noexcept;

struct IkSolution {
  JointVector q;                   ///< SI; revolute joints as placed by the limits (see IkSolutions)
  double position_error = 0.0;     ///< m, of the full pose
  double orientation_error = 0.0;  ///< rad, of the full pose
  double distance = 0.0;           ///< |q - start| (Euclidean, SI units)
  bool within_limits = false;      ///< every joint within its limits (to kWithinLimitsTolerance, 1e-10)
  /// A singular configuration: a stretched or folded elbow, a wrist with axes 4 and 6 in line, the
  /// wrist point on axis 1. Singular solutions found twice are listed once, and so are two
  /// branches' solutions within 1e-6 of each other (nearly the same root twice, as 1e-7 from a
  /// stretched elbow): that one is singular too. Near one, the closed form flags a wrist whose axes
  /// 4 and 6 lie within 1e-5 rad of parallel (spherical wrists and UR arms: |sin q5| < 1e-5 on an
  /// orthogonal wrist), a 7-DoF arm's shoulder or wrist at an arm angle whose outer axes do (|sin
  /// q2| or |sin q6| < 1e-5 on iiwa7), and a planar elbow (UR arms, planar and SCARA arms, an offset
  /// shoulder's arm) whose links lie within 1e-5 rad of in line, a puma-type elbow within 1e-5 of
  /// stretched or folded, and a shoulder near its singularity: a spherical wrist's centre within
  /// 1e-5 of the arm's size of axis 1 or, with an offset shoulder, of the plane of axes 1 and 2
  /// (joint 1's motion of it nearly in the plane joints 2 and 3 move it in), or of axis 2 or 3, or
  /// joints 2 and 3 moving it within 1e-5 rad of one line (a prismatic joint 3), a UR arm's joint 1
  /// roots within 1e-5 rad of merging, a wrist whose three axes lie within 1e-5 of coplanar (their
  /// determinant: for right-angle twists the same as axes 4 and 6 in line), and two distinct
  /// solutions within 2e-5 of each other (max over the joints: a near-double root that the tests
  /// above do not name, both flagged). In a set not known to be complete, and from
  /// the numerical method, a solution is also singular where the weighted task Jacobian (a held
  /// joint's column left out) has its smallest singular value below 1e-5 of its largest, and
  /// where no polish made it exact (within 1e-10 m and rad on the weighted components: a local
  /// minimum of the error above zero lies where the Jacobian loses rank), wherever there are at
  /// least as many free joints as weighted components.
  bool singular = false;
  /// Bit i: joint i (0-based) lies on a continuum of solutions (the wrist singularity frees axes 4
  /// and 6 together; the wrist point on axis 1 frees joint 1). This q is the member of the continuum
  /// with those joints at their start values.
  std::uint32_t free_joints = 0;
  Branch branch;
  /// Which geometrically distinct solution this is (0-based, in the order found); the 2-pi-shifted
  /// copies of one solution share it.
  int family = 0;
};

/// Every solution of one request, with fixed capacity: the storage is reserved at construction, so
/// solve_all allocates nothing.
class IkSolutions {
 public:
  /// UR arms' 8 solutions with +-360 deg limits make 512 copies, 768 where an angle is exactly 0.
  static constexpr std::size_t kDefaultCapacity = 1024;
  /// Room for `capacity` solutions (at least 1: a capacity of 0 is taken as 1).
  explicit IkSolutions(std::size_t capacity = kDefaultCapacity);
  /// A copy has the same capacity reserved (a plain vector copy would not), so that solving into it
  /// allocates nothing either.
  IkSolutions(const IkSolutions& other);
  IkSolutions& operator=(const IkSolutions& other);
  IkSolutions(IkSolutions&&) noexcept = default;
  IkSolutions& operator=(IkSolutions&&) noexcept = default;
  ~IkSolutions() = default;

  /// Sorted: the solutions within the limits first, then those outside; each group by distance from
  /// the start (IkRequest::start, or the middle of the limits when none is given).
  [[nodiscard]] const std::vector<IkSolution>& solutions() const noexcept { return solutions_; }
  [[nodiscard]] std::size_t size() const noexcept { return solutions_.size(); }
  [[nodiscard]] bool empty() const noexcept { return solutions_.empty(); }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  [[nodiscard]] const IkSolution& operator[](std::size_t i) const { return solutions_[i]; }
  [[nodiscard]] auto begin() const noexcept { return solutions_.begin(); }
  [[nodiscard]] auto end() const noexcept { return solutions_.end(); }
  /// The solution nearest the start within the limits, or nullptr.
  [[nodiscard]] const IkSolution* nearest() const noexcept;
  [[nodiscard]] bool ok() const noexcept { return status == IkStatus::converged; }
  [[nodiscard]] std::string_view message() const noexcept { return {message_.data()}; }

  /// converged: at least one solution within the limits. The closed form: unreachable when there is
  /// none (the set is complete); numerical: LM's status when it found none (iteration_limit,
  /// time_limit, unreachable, non_finite). invalid_input with input_error and message().
  IkStatus status = IkStatus::invalid_input;
  InputError input_error = InputError::none;
  SolveMethod method = SolveMethod::numerical;
  KinematicClass kinematic_class = KinematicClass::general;
  /// True when the set is known to be every solution: the closed form, with no candidate that came
  /// within 1e-6 of the target but could not be verified to 1e-10 (a target at the edge of the
  /// workspace), no singular candidate (a near-double root, a free joint) that failed its
  /// verification, no wrist whose two values merged as a near-double root though it is not in line
  /// (near the wrist singularity: its flipped wrist may be missing), no free joint whose value from
  /// the start leaves a joint outside the limits (another member of the continuum may fit) or leads
  /// to no solution at all (a UR arm's q6 at q5 = 0, which decides whether the elbow has one; q1
  /// with the wrist centre on axis 1, where a wrist without right-angle twists reaches only some
  /// orientations), no near-double root that led to no solution (its back-substitution may miss a
  /// tangency by more than its tolerance), no joint within 1e-6 of free (the wrist centre that
  /// near axis 2, or a UR-type arm's axis 6 that near parallel to its arm's axes with joint 1's
  /// root near-double, where the joint's value is known only roughly), and nothing dropped for
  /// want of capacity. False for the numerical method. A
  /// closed-form set that is not known complete for either reason is topped up by the numerical
  /// method's restarts (their solutions carry no branch labels, and attempts and iterations count),
  /// which on a 7-DoF arm hold its held joint; not at an arm angle, which they cannot hold.
  bool complete = false;
  /// The capacity was too small: the closed form had more distinct solutions than room (the best
  /// kept, in the sort's order: within the limits first, then nearest the start), or more 2-pi
  /// copies (the nearest kept), or the numerical method's restarts stopped because the set was full.
  bool truncated = false;
  /// Geometrically distinct solutions, before 2-pi copies: at most 8 for the 6-DoF classes, except
  /// near a singularity, where a continuum of configurations can come within 1e-10 of the target
  /// and more than one of them is verified and listed.
  int distinct = 0;
  int iterations = 0;  ///< numerical method: LM iterations over all attempts
  int attempts = 0;    ///< numerical method: attempts (starts) run
  double time_us = 0.0;

 private:
  friend struct SolutionsAccess;
  /// The sort's key: the distance's bits (non-negative doubles order as their bits do), with the
  /// top bit set outside the limits; then the index.
  struct Key {
    std::uint64_t order;
    std::uint32_t index;
  };
  std::vector<IkSolution> solutions_;
  std::vector<Key> order_;  ///< the sort's scratch
  std::size_t capacity_;
  std::array<char, 160> message_{};
};

struct SolveAllOptions {
  /// A revolute joint's 2-pi-shifted copies that fit inside its limits count as distinct solutions
  /// (UR arms with +-360 deg limits: 2^6 copies of each). false: one copy of each, nearest the start.
  bool periodic_copies = true;
  /// false: the numerical method even where a closed form exists (for comparisons).
  bool closed_form = true;
  /// Numerical method: at most this many LM attempts (within the request's iteration and time budget).
  int max_attempts = 50;
  LmOptions lm;  ///< numerical method: LM's options (serial: threads are not used)
  /// A joint (0-based) held fixed, and its value (NaN: the start's value, else the middle of its
  /// limits; a revolute joint's value is taken as given, its copies are the set's).
  ///  - spherical_shoulder_wrist arms: the closed form holds joint 0, 1 or 2 (-1: joint 2) and the
  ///    set is complete for that value. The numerical method holds a joint given here, and at -1
  ///    joint 2 where locked_value is finite (closed_form false, or a joint the closed form cannot
  ///    hold: any joint of the arm), so that the two sets compare.
  ///  - Any other robot: -1 holds nothing (locked_value must then be NaN); a joint given here is
  ///    held by the numerical method (no other class's closed form holds one), whose set is what
  ///    its restarts found with that joint at the value. A 6-joint arm with all six pose
  ///    components weighted rarely has a solution with a joint held: the set is then empty.
  /// A joint the robot lacks (or a finite value without a joint, where -1 holds nothing) is
  /// refused: invalid_input, InputError::held_joint. An infinite locked_value or arm_angle, a
  /// max_attempts below 1 or lm out of range (see LmOptions): InputError::options.
  int locked_joint = -1;
  double locked_value = std::numeric_limits<double>::quiet_NaN();
  /// spherical_shoulder_wrist: when finite, the arm angle (rad, see arm_angle) is held instead of a
  /// joint. The set is complete for that arm angle (IkSolutions::complete). On an arm without one
  /// (has_arm_angle false) the numerical method runs, which does not hold it: `method` says so.
  double arm_angle = std::numeric_limits<double>::quiet_NaN();
};

/// Every solution of the request: the closed form of the robot's class where it applies (all six
/// task components weighted for the 6- and 7-joint classes; for planar and SCARA arms at least the
/// components they control) and holding what SolveAllOptions holds, else the numerical method (a
/// held joint on a robot whose closed form holds none, say). The closed form verifies every solution by
/// FK (within 1e-10 m and 1e-10 rad on the weighted components, after a Newton polish where the
/// closed form left more than 1e-12) and drops any that fails. Never throws; allocates nothing when
/// `ws` was made for this robot and has solved before.
void solve_all(const Robot& robot, const IkRequest& request, IkWorkspace& ws, IkSolutions& out,
               const SolveAllOptions& options = {});
/// Convenience: makes the workspace and the set (allocates).
IkSolutions solve_all(const Robot& robot, const IkRequest& request, const SolveAllOptions& options = {});

/// The branch labels of the configuration q: those of the closed-form solution of q's own pose that
/// is q itself (the closed form's set as solve_all has it, without the 2-pi copies and without the
/// restarts that top up a set not known complete near a singularity, which carry no labels).
/// Branch{} (all 0) where the robot has no closed form, where q has a free joint (at a singularity,
/// where the branches meet) or where no solution matches q within 1e-6; a solution flagged singular
/// only for lying near a singularity keeps its labels. Throws dhik::Error when q has the wrong
/// length. No allocation.
Branch branch_of(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q);
/// branch_of(robot, q): `ws` and `scratch` are no longer used (this overload is kept for the
/// callers that pass them).
Branch branch_of(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q, IkWorkspace& ws, IkSolutions& scratch);
/// The arm angle of a 7-DoF arm with a spherical shoulder and wrist (kinematic class
/// spherical_shoulder_wrist, as the iiwa): the shoulder point s (where axes 1-3 meet), the elbow
/// point e (axis 4's point nearest s) and the wrist point w (where axes 5-7 meet) make the arm's
/// triangle, whose shape joint 4 alone sets. The arm angle is the angle of the triangle's plane
/// about the line s -> w (right-hand rule), 0 where the elbow lies in the reference plane (that
/// line and axis 1) on axis 1's side. Where the line runs along axis 1 the reference plane is
/// undefined and axis 2's direction at q = 0 stands in for axis 1 (the solutions there are flagged
/// singular). The convention of Kreutz-Delgado, Long and Seraji (1992), with axis 1 as the fixed
/// direction. In (-pi, pi]; NaN where q is not finite or the elbow lies on the line (a stretched or
/// folded elbow). Throws dhik::Error when the robot has no arm angle or q has the wrong length.
double arm_angle(const Robot& robot, const Eigen::Ref<const Eigen::VectorXd>& q);
/// The robot has an arm angle (class spherical_shoulder_wrist, with the elbow off the shoulder's
/// and the wrist's points' lines along axis 4).
bool has_arm_angle(const Robot& robot) noexcept;

/// "right/up/noflip": the three labels, "-" for a 0.
std::string to_string(const Branch& branch);

struct AutoOptions {
  LmOptions lm;  ///< the fallback's options
  /// As SolveAllOptions: -1 holds nothing, except on a spherical_shoulder_wrist arm, whose closed
  /// form holds joint 2 at the start's value (LM, where it takes over, then holds nothing; with a
  /// finite locked_value it holds joint 2 at that value). A joint given here stays held where LM
  /// takes over, and on robots whose closed form holds none LM answers at once: LM runs with that
  /// joint fixed at the value's copy nearest the start within its limits (a converged answer has it
  /// there; none within the limits: `unreachable`). Invalid: InputError::held_joint; an infinite
  /// locked_value or arm_angle, or lm out of range: InputError::options. Every refusal's q is LM's:
  /// the start where it is usable, else the middle of the limits.
  int locked_joint = -1;
  double locked_value = std::numeric_limits<double>::quiet_NaN();
  /// spherical_shoulder_wrist arms: as SolveAllOptions. LM cannot hold it: where the closed form
  /// (every solution at that arm angle) has none within the limits, the result is `unreachable`
  /// with q the start, iterations 0. (With a weight masked the closed form does not apply, and LM
  /// answers without it.)
  double arm_angle = std::numeric_limits<double>::quiet_NaN();
};

/// The closed form where the robot's class and the request's weights allow it, returning the
/// solution nearest the start within the limits (iterations 0, attempts 1); else, or when the
/// closed form has no solution within the limits or cannot hold the held joint, LmSolver with the
/// options' lm (holding a held joint, and not run for a given arm angle: see AutoOptions).
class AutoSolver final : public Solver {
 public:
  explicit AutoSolver(AutoOptions options = {});
  [[nodiscard]] std::string_view name() const noexcept override { return "auto"; }
  using Solver::solve;
  IkResult solve(const Robot& robot, const IkRequest& request, IkWorkspace& ws) const override;
  [[nodiscard]] const AutoOptions& options() const noexcept { return options_; }

 private:
  AutoOptions options_;
  LmSolver lm_;
  bool options_valid_ = true;  ///< options_ passed the checks (made once, at construction)
};

}  // namespace dhik
