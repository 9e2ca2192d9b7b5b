#pragma once
// The closed-form layer's model of a robot: its joints as screws (product of exponentials: each
// axis as a unit direction and a point in the base frame at q = 0, and the home pose M = fk(0)),
// the kinematic class, and the constants each class's solver needs. Made once, when the robot is
// built (RobotBuilder::build calls analyse), and shared read-only by every thread.
//
// With the joints as screws, fk(q) = e^(S1 q1) ... e^(Sn qn) M for any D-H convention, base and tool,
// so the solvers work on lines and points (Paden-Kahan subproblems, Pieper's elimination) and never
// on D-H parameters, and nothing assumes alpha = +-90 deg.

#include <array>
#include <cstdint>
#include <memory>

#include "analytic_math.hpp"
#include "dhik/analytic.hpp"

namespace dhik::detail {

/// The most joints a closed-form class has.
inline constexpr int kMaxClosedFormJoints = 7;
/// Joint limits are met within this (the closed forms' solutions and their copies).
inline constexpr double kLimitTolerance = kWithinLimitsTolerance;

struct PoeJoint {
  Eigen::Vector3d h = Eigen::Vector3d::UnitZ();  ///< unit direction at q = 0, base frame
  Eigen::Vector3d o = Eigen::Vector3d::Zero();   ///< a point on the axis, m
  bool revolute = true;
  double lower = -INFINITY, upper = INFINITY;  ///< limits (+-inf: continuous)
};

struct PoeChain {
  int n = 0;
  std::array<PoeJoint, kMaxClosedFormJoints> joints{};
  Transform home = Transform::Identity();  ///< fk at q = 0
};

/// The three joints that place a point (the wrist centre), any mix of revolute and prismatic.
struct PositionerSetup {
  std::array<bool, 3> rev{};
  std::array<Eigen::Vector3d, 3> h, o;
  Eigen::Vector3d w0 = Eigen::Vector3d::Zero();  ///< the point at q = 0
  /// The positioner's size, m: the furthest axis point from w0, or a prismatic joint's travel.
  double length = 1;
  /// Joints 1 and 2 revolute about parallel axes (within kAxisAngleTolerance): the shoulder's
  /// near-singular test is then the shoulder label's own product (position_labels; set with the
  /// labels only on a held chain, locked_spherical).
  bool parallel12 = false;
  // An orthonormal pair normal to joint 0's axis (v0 = h0 x u0).
  Eigen::Vector3d u0 = Eigen::Vector3d::Zero(), v0 = Eigen::Vector3d::Zero();
  // Joint 1 revolute: a basis (ea, eb = h1 x ea) of the plane normal to axis 1; the two invariant
  // equations of joint 0 read mu_i . U = sigma_i for U, the rotated normal part of the point.
  Eigen::Vector3d ea = Eigen::Vector3d::Zero(), eb = Eigen::Vector3d::Zero();
  std::array<std::array<double, 2>, 2> mu{};
  std::array<double, 2> mh{};  ///< the equations' vectors along axis 1
  double det = 0;
  double mu_size = 0;  ///< |mu| (Frobenius): the equations' rounding scales with it
  enum class Rank : std::uint8_t { two, two_ill, one } rank = Rank::two;
  /// Joint 1's two equations ill-conditioned (Rank::two_ill), or read as rank one though they are
  /// not to the rounding: a root may be lost to the rounding (solve_spherical).
  bool ill = false;
  int dominant = 0;    ///< rank one (or ill): the row with the larger vector
  double kappa = 0.0;  ///< rank one: mu_other = kappa mu_dominant
  /// Rank one: how far joint 2's equation may be off for it: |mu_other - kappa mu_dominant| (what
  /// the reading drops) times the largest |U|. A nearly rank-one system (axes 1 and 2 a micrometre
  /// apart at 25 m) otherwise moves a tangent root off the circle: no root at all.
  double rank_slack = 0.0;
  /// Every revolute joint-2 root carries the spread its rounding gives it (Positioner::root_spread):
  /// set where the wrist's SP4 coefficients are below kSmallWristSp4, which makes that SP4 see
  /// the position's smallest errors.
  bool root_spreads = false;
  double o10 = 0.0;  ///< |o1 - o0|^2
  // Joint 1 prismatic.
  double hh = 0.0;        ///< h0 . h1 (joint 0 revolute)
  bool linear = false;    ///< |h0 . h1| large enough to solve for t1 from the height equation
  double k0 = 0, k1 = 0;  ///< joint 0 prismatic: h1's components along (u0, v0)
  // Joint 2: revolute, the point turns on a circle: centre + cos t a + sin t b.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double t_centre = 0.0, t_half = 1.0;  ///< joint 2 prismatic: its range, for sampling
  /// Where the elbow label's triangle starts: axis 1's point nearest axis 2.
  Eigen::Vector3d elbow_base = Eigen::Vector3d::Zero();
  // Axes 1 and 2 parallel where joint 2's equation would be a quartic (rank two: an offset
  // shoulder, as in KUKA's and ABB's arms). Joints 1 and 2 leave the point's component along h1
  // alone, so joint 0 comes first, from one cos-sin equation: A cos t0 + B sin t0 = C with
  // A = p01 . v, B = q01 . v and C = g01 - hh01 (h0 . v), for v = wt - o0. Then joints 1 and 2 are
  // a planar 2R arm in (ea, eb). root_joint is the joint the roots fix: 0 here, else 2.
  bool shoulder_first = false;
  int root_joint = 2;
  Eigen::Vector3d p01 = Eigen::Vector3d::Zero(), q01 = Eigen::Vector3d::Zero();  ///< h1 - hh01 h0, h0 x h1
  double hh01 = 0, g01 = 0;                                                      ///< h0 . h1, h1 . (w0 - o0)
  std::array<double, 2> arm_a{}, arm_b{}, arm_c{};  ///< axes 1's and 2's points and w0 in (ea, eb)
  double sign2 = 1;                                 ///< h2 . h1's sign
};

/// R(h, t) v = k + cos t c + sin t s for a fixed axis h and vector v, each part in 2-D coordinates
/// of a plane (turn_in_plane): the constant part of an SP1 in that plane.
struct PlaneTurn {
  std::array<double, 2> k{}, c{}, s{};
  /// R(h, t) v in the plane's coordinates, from cos t and sin t.
  std::array<double, 2> at(double cos_t, double sin_t) const {
    return {k[0] + cos_t * c[0] + sin_t * s[0], k[1] + cos_t * c[1] + sin_t * s[1]};
  }
};

/// A spherical wrist: joints 3, 4, 5 revolute with axes through one point.
struct SphericalSetup {
  PositionerSetup pos;
  Eigen::Vector3d h3, h4, h5;
  Eigen::Vector3d x5;  ///< a unit vector normal to h5
  // The wrist's subproblems with their constant parts worked out (prepare_wrist):
  //  - q4 (SP4): h3 . R(h4, q4) h5 = d reads sp4_a cos + sp4_b sin = d - sp4_c;
  //  - R(h4, q4) h5 (r45) and R(h4, q4) h3 (r43), each in 2-D coordinates of the plane normal to
  //    the axis the next subproblem turns about (h3's plane: basis e3a, h3 x e3a; h5's plane: x5,
  //    h5 x x5);
  //  - the wrist label h3 . (h4 x R(h4, q4) h5) = cos flip_c + sin flip_s.
  double sp4_a = 0, sp4_b = 0, sp4_c = 0;
  /// The SP4's tolerance on |d - sp4_c| / |(sp4_a, sp4_b)| - 1: kBackTolerance, plus d's rounding
  /// (16 ulps of a unit vector's dot product) over |(sp4_a, sp4_b)|, which a wrist of twists near
  /// 0 makes small (twists of 1e-6 and 3e-6: no root for q4 from the rounding alone, and an empty
  /// set called complete).
  double sp4_tolerance = 0;
  Eigen::Vector3d e3a = Eigen::Vector3d::UnitX(), e3b = Eigen::Vector3d::UnitY();
  Eigen::Vector3d e5b = Eigen::Vector3d::UnitY();  ///< h5 x x5
  PlaneTurn r45, r43;
  double flip_c = 0, flip_s = 0;
  // Axis 4 normal to axes 3 and 5 (every D-H wrist with twists of +-90 deg): the wrist's second
  // solution is the first one flipped, (q3 + pi, -q4 - 2 beta, q5 + pi), where R(h4, beta) takes h3
  // to h5 at home; then it costs no subproblem and no atan2.
  bool orthogonal = false;
  double two_beta = 0;
};

/// The UR family: joints 1, 2, 3 parallel.
struct ParallelSetup {
  Eigen::Vector3d h, ea, eb;     ///< the common direction (axis 1's) and a basis normal to it
  std::array<double, 3> sign{};  ///< h_k . h for k = 1, 2, 3
  Eigen::Vector3d o4, o5;        ///< the closest points of axes 4 and 5
  std::array<std::array<double, 2>, 2> mu{};
  std::array<double, 2> b0{};
  double det = 0;
  double mu_size = 0;  ///< |mu| (Frobenius)
  /// As PositionerSetup::ill, for joint 0's two equations.
  bool ill = false;
  PositionerSetup::Rank rank = PositionerSetup::Rank::two;
  int dominant = 0;
  double kappa = 0;
  /// Rank one: how far joint 0's equation may be off for it, |mu_other - kappa mu_dominant| (what
  /// the reading drops, against the unit vector of joint 4's cosine and sine).
  double rank_slack = 0;
  double delta1 = 0;                       ///< h . (o4 - o0)
  std::array<double, 2> a2{}, b2{}, c2{};  ///< axes 1, 2 and the point of axis 3, in (ea, eb)
  // Joint 5's SP1 with its constant part worked out (prepare_parallel): R(h4, q4) h in 2-D
  // coordinates of the plane normal to h5 (basis x5, h5 x x5); the wrist label h . (h4 x R(h4, q4)
  // h5) = cos flip_c + sin flip_s.
  Eigen::Vector3d x5 = Eigen::Vector3d::UnitX(), y5 = Eigen::Vector3d::UnitY();
  PlaneTurn r4h;
  double flip_c = 0, flip_s = 0;
  double normal_h0 = 0;  ///< 1 - (h0 . h)^2: the squared sine between axis 0 and the common direction
};

/// Planar and SCARA arms.
struct PlanarSetup {
  Eigen::Vector3d h, ea, eb;
  std::array<int, 3> rev{-1, -1, -1};
  int revolute_count = 0;
  int prismatic = -1;
  std::array<double, kMaxClosedFormJoints> sign{};  ///< h_i . h
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< the point the first two revolute joints place
  std::array<double, 2> a2{}, b2{};                 ///< their axes in (ea, eb)
};

/// Three revolute axes through one point (a spherical shoulder or wrist) that turn a frame:
/// R(a, t0) R(b, t1) R(c, t2) = R, solved as subproblem 4 for t1 (a . R(b, t1) c = a . R c), then
/// subproblem 1 for t0 and for t2 (three_axes).
struct ThreeAxesSetup {
  Eigen::Vector3d a = Eigen::Vector3d::UnitZ(), b = Eigen::Vector3d::UnitY(), c = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d xc = Eigen::Vector3d::UnitX();  ///< a unit vector normal to c
  double sp_a = 0, sp_b = 0, sp_off = 0;          ///< a . R(b, t) c = sp_a cos t + sp_b sin t + sp_off
  /// b normal to a and c (every D-H shoulder and wrist with twists of +-90 deg): the second
  /// solution is the first flipped, (t0 + pi, 2 beta - t1, t2 + pi), where R(b, beta) takes c to a.
  bool flips = false;
  double two_beta = 0;
  double cos_beta = 1, sin_beta = 0;
};

/// spherical_shoulder_wrist arms at a given arm angle (solve_arm_angle). The shoulder point s
/// (axes 1-3 meet there), the elbow point e0 (axis 4's point nearest s) and the wrist point w0
/// (axes 5-7 meet there) make the arm's triangle; its shape depends on joint 4 alone. The arm
/// angle turns the triangle about the shoulder-wrist line: 0 where the elbow lies in the plane of
/// that line and axis 1, on axis 1's side, positive about s -> w by the right-hand rule.
struct ArmAngleSetup {
  bool ok = false;  ///< the triangle has sides: s off axis 4, w0 off axis 4
  Eigen::Vector3d s = Eigen::Vector3d::Zero(), e0 = Eigen::Vector3d::Zero(), w0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d x = Eigen::Vector3d::Zero();    ///< w0 - e0
  Eigen::Vector3d h4 = Eigen::Vector3d::UnitZ();  ///< joint 4's axis
  /// Joint 4: |w - s|^2 = q4_a cos q4 + q4_b sin q4 + q4_c.
  double q4_a = 0, q4_b = 0, q4_c = 0;
  /// The reference plane's direction (axis 1), and the one used where the shoulder-wrist line lies
  /// along it (axis 2 at q = 0).
  Eigen::Vector3d ref = Eigen::Vector3d::UnitZ(), ref2 = Eigen::Vector3d::UnitX();
  ThreeAxesSetup shoulder, wrist;  ///< joints 1-3 and 5-7
};

struct ClosedFormModel {
  KinematicClass kind = KinematicClass::general;
  PoeChain chain;
  /// Each D-H row's offsets: cos and sin of theta, and d, for fk_cos_sin.
  std::array<double, kMaxClosedFormJoints> cos_theta{}, sin_theta{}, d{};
  /// Each joint's limits widened by kLimitTolerance (+-inf for a continuous joint), and the
  /// prismatic joints (bit i): what a search for the nearest solution tests its copies against.
  std::array<double, kMaxClosedFormJoints> copy_lower{}, copy_upper{};
  std::uint32_t prismatic = 0;
  std::uint32_t narrow = 0;  ///< revolute joints whose widened limits span less than a turn
  std::uint32_t wide = 0;    ///< revolute joints with limits a turn or more wide: those with 2-pi copies
  SphericalSetup spherical;
  ParallelSetup parallel;
  PlanarSetup planar;
  std::uint32_t lockable = 0;  ///< spherical_shoulder_wrist: the joints that may be held fixed
  /// spherical_shoulder_wrist with joint 2 lockable: the held chain's setup at kLockTemplate, which
  /// locked_spherical turns to any other value of joint 2 (set where lock_template_ok).
  SphericalSetup lock_template;
  bool lock_template_ok = false;
  double lock_template_c = 1, lock_template_s = 0;  ///< cos and sin of kLockTemplate
  ArmAngleSetup arm;  ///< spherical_shoulder_wrist: the arm angle's constants (where arm.ok)
};

/// The value of joint 2 that ClosedFormModel::lock_template is prepared at.
inline constexpr double kLockTemplate = 0.7;

/// Recognises the class and prepares its constants. Never throws on a valid robot.
std::shared_ptr<const ClosedFormModel> analyse(const Robot& robot);

/// The model made when the robot was built.
const ClosedFormModel& closed_form_model(const Robot& robot) noexcept;

/// The constants of a spherical-wrist solve of a 6-joint chain; false when the chain is not one
/// (or its positioner is degenerate).
bool prepare_spherical(const PoeChain& chain, SphericalSetup& setup);

/// The setup of `chain`, the model's chain with joint 2 held at (c, s) (lock_joint's), from the
/// model's lock template: what prepare_spherical gives, without its checks and with most of its
/// work done once. Joint 2's axis passes through the shoulder point, so turning it moves the
/// positioner's third joint and the wrist rigidly about that axis: the constants that do not
/// depend on the frame stay, the vectors and points turn. False where there is no template (the
/// caller runs prepare_spherical). Without `labels` the elbow label's base point is left as the
/// template's (only the branch labels read it).
bool locked_spherical(const ClosedFormModel& model, const PoeChain& chain, double c, double s, bool labels,
                      SphericalSetup& setup);

/// The arm angle's constants of a spherical_shoulder_wrist chain; false (setup.ok false) where the
/// arm's triangle has no sides.
bool prepare_arm_angle(const PoeChain& chain, ArmAngleSetup& setup);

/// The arm angle of configuration q (the chain's 7 values), in (-pi, pi]; NaN where it is not
/// defined (the elbow on the shoulder-wrist line, or the wrist at the shoulder).
double arm_angle_of(const PoeChain& chain, const ArmAngleSetup& setup, const double* q);

/// `chain` (7 joints) with joint `locked` held at (cos, sin) or t: a 6-joint chain.
PoeChain lock_joint(const PoeChain& chain, int locked, double value);
/// The same with a revolute joint's (cos, sin) already known.
PoeChain lock_joint(const PoeChain& chain, int locked, double value, double c, double s);

// ---------------------------------------------------------------------------------------------
// The solvers' output: candidates, polished and verified by the caller.

/// Left uninitialised until a solver stores it (the solvers' hot path: no 5 KB of zeroing).
struct Candidate {
  std::array<double, kMaxClosedFormJoints> q;  ///< in the chain's joint order
  /// cos and sin of the revolute joints' values (prismatic: 1, 0), for the verifying FK
  std::array<double, kMaxClosedFormJoints> c, s;
  std::uint32_t free;    ///< bit i: joint i free
  std::uint32_t preset;  ///< bit i: joint i free and set from the start (the polish keeps it there)
  bool singular;
  Branch branch;
};

struct Candidates {
  static constexpr int kCapacity = 32;
  std::array<Candidate, kCapacity> items;
  int count = 0;
  bool labels = true;  ///< compute the branch labels (AutoSolver does without)
  /// A solution may be missing: a wrist's two values of its middle joint merged as a near-double
  /// root and were solved as one though the wrist is not in line (near the wrist singularity: the
  /// flipped wrist, 180 deg away, is a distinct solution), or a free joint's value, taken from the
  /// start, decides whether the rest has a solution (a UR arm's last joint at q5 = 0).
  bool incomplete = false;
  /// The next item; none (and the set incomplete) when all kCapacity are taken.
  Candidate* add() {
    if (count < kCapacity) return &items[static_cast<std::size_t>(count++)];
    incomplete = true;
    return nullptr;
  }
};

/// A joint's value, with the (cos, sin) pair of a revolute one.
struct JointValue {
  double c = 1, s = 0, t = 0;
};

/// Tolerance on |C| / sqrt(A^2 + B^2) - 1 in a cos-sin equation whose inputs come from a root that
/// may be a near-double one (a back-substitution), or from a target at the edge of the workspace:
/// the answer is taken as the double root a little beyond; the polish and the verification judge it.
inline constexpr double kBackTolerance = 1e-6;
/// The same tolerance for a three-parallel arm's elbow, whose planar arm's target comes through a
/// family's joints 0, 4 and 5: where those axes are nearly parallel to one another (twists of 0.017
/// and 2.5e-4 rad), the family is known to about 1e-5 of the reach, and a target at a stretched
/// elbow missed its tangency by 2.2e-5: no elbow root, no candidate, and an empty set called
/// complete for a reachable target (FUZZING.md, finding 35). The double root a little beyond goes
/// to the polish and the verification, flagged near-double, as at kBackTolerance; one that fails
/// leaves the set not known to be complete (a failed singular candidate).
inline constexpr double kElbowTangentTolerance = 1e-3;
/// The most a rank-one reading's slack may move a revolute joint 2's root (rad) in its spread.
inline constexpr double kMaxRankOneTurn = 1e-3;
/// A wrist whose SP4 coefficients' size is below this (its axes nearly parallel: twists of 1e-6
/// and 0.0087 rad give 8.7e-9) has the positioner's roots carry their rounding's spread.
inline constexpr double kSmallWristSp4 = 1e-3;

/// The angle of a revolute joint's value, once.
inline void set_angle(JointValue& v) { v.t = angle_of(v.c, v.s); }

/// A revolute joint's value from its angle.
inline JointValue from_angle(double angle) {
  JointValue v;
  sincos(angle, v.s, v.c);
  v.t = angle;
  return v;
}

/// A branch label: the sign of v (+1, -1, 0 for 0 or NaN).
inline std::int8_t sign_label(double v) { return static_cast<std::int8_t>(v > 0 ? 1 : v < 0 ? -1 : 0); }

/// A revolute joint's value turned by half a turn, its angle kept in (-pi, pi].
inline JointValue flip_half_turn(const JointValue& v) {
  return {-v.c, -v.s, v.t > 0 ? v.t - std::numbers::pi : v.t + std::numbers::pi};
}

/// The first three joints of a spherical-wrist arm (revolute ones with their angles set).
struct PositionSolution {
  std::array<JointValue, 3> j;
  std::uint32_t free = 0;
  bool singular = false;
  /// A joint nearly free, whose value is known only roughly: solutions may be missing (the set is
  /// what was found).
  bool doubt = false;
  /// How far joint 2's root may have moved the point that joints 1 and 0 then place (m): a
  /// prismatic joint 2's from the rounding of its equation, a revolute one's from the rank-one
  /// reading's slack (PositionerSetup::rank_slack). The back-substitution's tolerance.
  double spread = 0;
  /// How far the position's joints may have turned the wrist's axes from where they belong
  /// (rad), from spread: the wrist's SP4 allows it.
  double turn_spread = 0;
};

struct PositionSolutions {
  /// A quartic's four roots, each with at most three back-substitutions (an ill-conditioned rank).
  static constexpr int kCapacity = 16;
  union {  // left uninitialised, not kCapacity default values per solve: [0, count) are set
    std::array<PositionSolution, kCapacity> items;
  };
  int count = 0;
  bool dropped = false;  ///< more than kCapacity: a solution may be missing
  PositionSolutions() noexcept {}
};

/// Joint 2's values for one target (the positioner's roots), before joints 1 and 0: j[2] set (a
/// revolute joint's angle included), with its free and singular flags.
struct PositionRoots {
  static constexpr int kCapacity = 4;
  union {  // left uninitialised: [0, count) are set
    std::array<PositionSolution, kCapacity> items;
  };
  int count = 0;
  PositionRoots() noexcept {}
};

/// The positioner's equations' constants for one wrist-centre target wt.
struct PositionerTarget {
  Eigen::Vector3d wt;
  double wqa, wqb, wq2;  ///< wt - o0 along u0 and v0, and its squared length
  double k1, k2;         ///< joint 1 revolute: joint 0's invariants' target sides
  double w_scale;        ///< the size of what wt was computed from: the scale of its rounding
  double zeta, rho;      ///< joint 1 prismatic, joint 0 revolute: wt's height along h0 and squared distance
};

/// A spherical-wrist solve of one target in stages, so that a search for the nearest solution can
/// go on only with the nearest partial solutions: the target's constants, joint 2's roots, each
/// root's positions (joints 0 and 1: the wrist-centre solutions), each position's wrist start
/// (joint 4's values), then its candidates.
struct SphericalStage {
  Rigid tm;  ///< T_target M^-1
  Eigen::Vector3d wt, th5, tx5;
  Eigen::Vector3d tx5b;  ///< tm.r (h5 x x5): with tx5, h5's plane turned by the target
  PositionerTarget pt;
};
void spherical_stage(const PoeChain& chain, const SphericalSetup& setup, const Transform& target,
                     SphericalStage& stage);
void spherical_roots(const SphericalSetup& setup, const SphericalStage& stage, const double* preferred,
                     PositionRoots& out);
/// Appends the positions of one of spherical_roots' roots (joints 0 and 1 set) to out.
void spherical_back(const PoeChain& chain, const SphericalSetup& setup, const SphericalStage& stage,
                    const PositionSolution& root, const double* preferred, PositionSolutions& out);
/// The (at most two) roots of one a cos t + b sin t = c (solve_cos_sin's), kept between stages:
/// AngleRoots' fields without its zeroing, left uninitialised until take() sets them.
struct TwoRoots {
  int count;
  std::array<double, 2> c, s;
  std::array<bool, 2> near_double;
  void take(const AngleRoots& r) noexcept {
    count = std::min(r.count, 2);
    for (int i = 0; i < count; ++i) {
      const auto k = static_cast<std::size_t>(i);
      c[k] = r.c[k];
      s[k] = r.s[k];
      near_double[k] = r.near_double[k];
    }
  }
};

/// One position's wrist before its subproblems: joint 4's values (SP4's roots) and their angles.
/// Left uninitialised until spherical_wrist_start sets it.
struct WristStart {
  Eigen::Vector3d rd_h5;  ///< R03^T Tr h5
  TwoRoots r4;
  std::array<double, 2> t4;
  bool flips;  ///< the second solution is the first flipped (SphericalSetup::orthogonal)
};
void spherical_wrist_start(const PoeChain& chain, const SphericalSetup& setup, const SphericalStage& stage,
                           const PositionSolution& pos, WristStart& out);
/// The wrist's candidates for one position, from its start.
void spherical_wrist_finish(const PoeChain& chain, const SphericalSetup& setup, const SphericalStage& stage,
                            const PositionSolution& pos, const WristStart& start, const double* preferred,
                            Candidates& out);
void spherical_wrists(const PoeChain& chain, const SphericalSetup& setup, const SphericalStage& stage,
                      const PositionSolution& pos, const double* preferred, Candidates& out);

/// The three-parallel solve in stages, likewise: joint 0's roots, the families (joints 0, 4, 5),
/// then each family's candidates.
struct ParallelStage {
  Rigid tm;
  Eigen::Vector3d p6;
  std::array<std::array<double, 3>, 2> al;
  AngleRoots r0;
  std::array<double, 4> q0;  ///< joint 0's angle at each root (AngleRoots holds four)
  std::uint32_t free0 = 0;
  Eigen::Vector3d tx5, ty5;  ///< h5's plane turned by the target: tm.r x5, tm.r y5
};
void parallel_stage(const PoeChain& chain, const ParallelSetup& s, const Transform& target, const double* preferred,
                    ParallelStage& stage);
/// Joints 0, 4 and 5 of one candidate family (j: their values in that order).
struct ParallelWrist {
  std::array<JointValue, 3> j;
  std::uint32_t free;
  bool singular;
  bool incomplete;   ///< Candidates::incomplete: joint 4's roots merged, or joint 5 free
  bool double_root;  ///< joint 0's or joint 4's root near-double (known to about the root of the rounding)
  std::int8_t shoulder, wrist;
};
struct ParallelWrists {
  /// Four roots of joint 0, up to three values of joint 4 each: with an ill-conditioned rank both
  /// readings are tried (adj(mu) sigma and SP4's two). Eight, the generic count, dropped the last
  /// root's families there: fuzz/reproducers/analytic_ur_ill_rank_families.bin.
  static constexpr int kCapacity = 12;
  union {  // left uninitialised: [0, count) are set
    std::array<ParallelWrist, kCapacity> items;
  };
  int count = 0;
  ParallelWrists() noexcept {}
};
void parallel_wrists(const PoeChain& chain, const ParallelSetup& s, const ParallelStage& stage, const double* preferred,
                     bool labels, ParallelWrists& out);
/// A planar 2R arm's start (its links and target in 2-D) and its elbow's values (cos, sin).
/// Left uninitialised until set.
struct PlanarStart {
  double ux, uy, vx, vy, ex, ey;
  double near_line2;  ///< (kNearSingularSine |u| |v|)^2: below it, the links are near in line
  TwoRoots rb;
};
/// One family's planar arm (joints 1-3) before its last steps: joint 2's values and their angles.
struct ElbowStart {
  PlanarStart planar;
  std::array<double, 2> t2;
};
void parallel_elbow(const PoeChain& chain, const ParallelSetup& s, const ParallelStage& stage,
                    const ParallelWrist& wrist, ElbowStart& out);
/// Joints 1-3 for one family, from its elbow's start: its candidates.
void parallel_finish(const PoeChain& chain, const ParallelSetup& s, const ParallelStage& stage,
                     const ParallelWrist& wrist, const ElbowStart& elbow, const double* preferred, Candidates& out);

/// Appends a candidate of `chain` from its joints' values v (chain order; revolute joints' angles
/// set: set_angle), with its flags and labels; nothing when out is full.
void store(const PoeChain& chain, const JointValue* v, std::uint32_t free, std::uint32_t preset, bool singular,
           Branch branch, Candidates& out);

/// Each solver: every candidate solution of target (base_T_tool) into out, free joints set from
/// `preferred` (chain order).
void solve_spherical(const PoeChain& chain, const SphericalSetup& setup, const Transform& target,
                     const double* preferred, Candidates& out);
void solve_parallel(const PoeChain& chain, const ParallelSetup& setup, const Transform& target, const double* preferred,
                    Candidates& out);
void solve_planar(const PoeChain& chain, const PlanarSetup& setup, const Transform& target, const double* preferred,
                  Candidates& out);
/// A spherical_shoulder_wrist arm at arm angle psi (rad): joint 4 from the shoulder-wrist distance
/// (two roots), the shoulder's rotation from the triangle placed at psi, joints 1-3 and 5-7 from
/// three_axes (two each): up to 8 candidates. Each holds joint 3 in the polish (preset bit 2), so
/// that the polish does not move the arm angle.
void solve_arm_angle(const PoeChain& chain, const ArmAngleSetup& setup, const Transform& target, double psi,
                     const double* preferred, Candidates& out);

}  // namespace dhik::detail
