// Robot.ik, Robot.ik_batch, Robot.ik_all and Robot.path: arguments checked and converted while
// holding the GIL, then the solve runs without it; results as IkResult / BatchResult / IkSolutions /
// PathResult with numpy arrays. Also Robot.line and Robot.branch_of.
#include <fmt/format.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <optional>
#include <span>
#include <string_view>

#include "args.hpp"
#include "arrays.hpp"
#include "bindings.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace dhik::python {
namespace {

// ---------------------------------------------------------------------------------------------
// The enums' last values: their names' tuples and the ranges pickles are read back in follow them.
constexpr int kLastIkStatus = static_cast<int>(IkStatus::invalid_input);
constexpr int kLastInputError = static_cast<int>(InputError::options);
constexpr int kLastPathIssue = static_cast<int>(PathIssue::subdivision_limit);

// ---------------------------------------------------------------------------------------------
// Solver choice and options: the CLI's --solver and its options, checked here with Python's errors
// (the solvers check them too, answering invalid_input, InputError::options).

enum class Kind { lm, automatic, jacobian, parallel };

struct SolverSpec {
  Kind kind = Kind::lm;
  LmOptions lm;              ///< lm's, and auto's fallback
  ParallelOptions parallel;  ///< .paper is Algorithm 1's options too
  int locked_joint = -1;     ///< auto: AutoOptions' (0-based; -1: the class's default)
  double locked_value = std::numeric_limits<double>::quiet_NaN();
  double arm_angle = std::numeric_limits<double>::quiet_NaN();  ///< likewise
  bool holds_joint = false;                                     ///< hold_joint or hold_value given
};

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::automatic:
      return "auto";
    case Kind::jacobian:
      return "jacobian";
    case Kind::parallel:
      return "parallel";
    case Kind::lm:
      break;
  }
  return "lm";
}

constexpr const char* kSolverNames = "'lm', 'auto', 'jacobian' or 'parallel'";

Kind parse_kind(std::string_view name) {
  if (name == "lm") return Kind::lm;
  if (name == "auto") return Kind::automatic;
  if (name == "jacobian") return Kind::jacobian;
  if (name == "parallel") return Kind::parallel;
  throw py::value_error(fmt::format("solver must be {}, got '{}'", kSolverNames, name));
}

/// The paper's methods (their own budgets and start); lm and auto are the library's.
bool is_paper(Kind k) { return k == Kind::jacobian || k == Kind::parallel; }

double real_option(const py::handle& v, const char* name, double lo, double hi, bool lo_open = false) {
  const double x = number_arg(v, name);
  if (!(lo_open ? x > lo : x >= lo) || !(x <= hi))
    throw py::value_error(fmt::format("{} must be in {}{:g}, {:g}], got {:g}", name, lo_open ? "(" : "[", lo, hi, x));
  return x;
}

bool bool_option(const py::handle& v, const char* name) {
  if (!py::isinstance<py::bool_>(v) && !py::isinstance<py::int_>(v))
    throw py::type_error(fmt::format("{} must be True or False", name));
  return v.cast<bool>();
}

constexpr const char* kLmOptions =
    "threads, race_after_us, deterministic, centring, max_iterations_per_attempt, stall_iterations, progress_ratio, "
    "damping_initial, damping_min, damping_decrease, damping_increase, damping_bias";
constexpr const char* kPaperOptions =
    "attenuation, paper_tol, fd_step, alpha_min, decay, stall_iterations, respect_limits";
constexpr const char* kParallelOptions = "candidates, sigma, threads, keep_unperturbed";
constexpr const char* kAutoOptions = "hold_joint, hold_value, arm_angle";

bool set_lm_option(LmOptions& o, std::string_view k, const py::handle& v) {
  if (k == "threads")
    o.threads = int_option(v, "threads", 1, 256);
  else if (k == "race_after_us")
    o.race_after_us = real_option(v, "race_after_us", 0, 1e9);
  else if (k == "deterministic")
    o.deterministic = bool_option(v, "deterministic");
  else if (k == "centring")
    o.centring = real_option(v, "centring", 0, 1e6);
  else if (k == "max_iterations_per_attempt")
    o.max_iterations_per_attempt = int_option(v, "max_iterations_per_attempt", 1, 1000000000);
  else if (k == "stall_iterations")
    o.stall_iterations = int_option(v, "stall_iterations", 1, 1000000000);
  else if (k == "progress_ratio")
    o.progress_ratio = real_option(v, "progress_ratio", 0, 1, true);
  else if (k == "damping_initial")
    o.damping_initial = real_option(v, "damping_initial", 0, 1e12, true);
  else if (k == "damping_min")
    o.damping_min = real_option(v, "damping_min", 0, 1e12, true);
  else if (k == "damping_decrease")
    o.damping_decrease = real_option(v, "damping_decrease", 0, 1, true);
  else if (k == "damping_increase")
    o.damping_increase = real_option(v, "damping_increase", 1, 1e12);
  else if (k == "damping_bias")
    o.damping_bias = real_option(v, "damping_bias", 0, 1e12);
  else
    return false;
  return true;
}

/// The held joint: 1-based in Python, 0-based in the library (checked against the robot by
/// check_redundancy).
int hold_joint_arg(const py::handle& v) { return int_option(v, "hold_joint", 1, static_cast<int>(kMaxJoints)) - 1; }

/// The held joint's value (rad): a finite number.
double hold_value_arg(const py::handle& v) {
  const double x = number_arg(v, "hold_value");
  if (!std::isfinite(x)) throw py::value_error(fmt::format("hold_value must be finite, got {:g}", x));
  return x;
}

/// The arm angle (rad): a finite number.
double arm_angle_arg(const py::handle& v) {
  const double x = number_arg(v, "arm_angle");
  if (!std::isfinite(x)) throw py::value_error(fmt::format("arm_angle must be finite, got {:g}", x));
  return x;
}

bool set_auto_option(SolverSpec& spec, std::string_view k, const py::handle& v) {
  if (k == "arm_angle")
    spec.arm_angle = arm_angle_arg(v);
  else if (k == "hold_joint")
    spec.locked_joint = hold_joint_arg(v);
  else if (k == "hold_value")
    spec.locked_value = hold_value_arg(v);
  else
    return set_lm_option(spec.lm, k, v);
  if (k != "arm_angle") spec.holds_joint = true;
  return true;
}

bool set_paper_option(PaperOptions& o, std::string_view k, const py::handle& v) {
  if (k == "attenuation") {
    const auto s = py::isinstance<py::str>(v) ? v.cast<std::string>() : std::string();
    if (s == "constant")
      o.attenuation = Attenuation::constant;
    else if (s == "exponential")
      o.attenuation = Attenuation::exponential;
    else if (s == "error_ratio")
      o.attenuation = Attenuation::error_ratio;
    else
      throw py::value_error(fmt::format("attenuation must be 'constant', 'exponential' or 'error_ratio', got {}",
                                        py::repr(v).cast<std::string>()));
  } else if (k == "paper_tol") {
    o.pose_vector_tolerance = real_option(v, "paper_tol", 0, 1e6);
  } else if (k == "fd_step") {
    o.fd_step = real_option(v, "fd_step", 0, 1e3, true);
  } else if (k == "alpha_min") {
    o.alpha_min = real_option(v, "alpha_min", 0, 1, true);
  } else if (k == "decay") {
    o.decay = real_option(v, "decay", 0, 1, true);
  } else if (k == "stall_iterations") {
    o.stall_iterations = int_option(v, "stall_iterations", 1, 1000000000);
  } else if (k == "respect_limits") {
    o.respect_limits = bool_option(v, "respect_limits");
  } else {
    return false;
  }
  return true;
}

bool set_parallel_option(ParallelOptions& o, std::string_view k, const py::handle& v) {
  if (k == "candidates")
    o.candidates = int_option(v, "candidates", 1, 1024);
  else if (k == "sigma")
    o.sigma = real_option(v, "sigma", 0, 10);
  else if (k == "threads")
    o.threads = int_option(v, "threads", 1, 256);
  else if (k == "keep_unperturbed")
    o.keep_unperturbed = bool_option(v, "keep_unperturbed");
  else
    return set_paper_option(o.paper, k, v);
  return true;
}

/// The solver `name` with `options` (a dict of the keyword arguments left over, or null).
SolverSpec parse_solver(std::string_view name, const py::handle& options, const char* function) {
  SolverSpec spec;
  spec.kind = parse_kind(name);
  if (!options) return spec;
  for (const auto& [key, value] : py::reinterpret_borrow<py::dict>(options)) {
    const auto k = key.cast<std::string>();
    bool known = false;
    switch (spec.kind) {
      case Kind::lm:
        known = set_lm_option(spec.lm, k, value);
        break;
      case Kind::automatic:
        known = set_auto_option(spec, k, value);
        break;
      case Kind::jacobian:
        known = set_paper_option(spec.parallel.paper, k, value);
        break;
      case Kind::parallel:
        known = set_parallel_option(spec.parallel, k, value);
        break;
    }
    if (!known) {
      const char* extra = spec.kind == Kind::parallel    ? kParallelOptions
                          : spec.kind == Kind::automatic ? kAutoOptions
                                                         : "";
      throw py::type_error(fmt::format("{}() got an unexpected keyword argument '{}' (solver '{}' takes: {}{}{})",
                                       function, k, kind_name(spec.kind),
                                       is_paper(spec.kind) ? kPaperOptions : kLmOptions, *extra ? ", " : "", extra));
    }
  }
  return spec;
}

/// The redundancy options given against the robot (ik_all's and auto's check): an arm angle only on
/// an arm with one and not with a held joint; a held joint (locked_joint 0-based, -1: hold_joint not
/// given) one of the robot's, and hold_value without hold_joint only where the class holds a joint
/// by default (a 7-DoF arm with a spherical shoulder and wrist: joint 3).
void check_redundancy(const Robot& robot, int locked_joint, bool holds_joint, bool arm_angle) {
  if (arm_angle) {
    if (holds_joint)
      throw py::value_error("arm_angle holds the redundancy instead of a joint: give it or hold_joint/hold_value");
    require_arm_angle(robot);
  }
  if (!holds_joint) return;
  const int n = static_cast<int>(robot.dof());
  if (locked_joint >= n)
    throw py::value_error(
        fmt::format("robot '{}' has {} joints: hold_joint is 1 to {}, got {}", robot.name(), n, n, locked_joint + 1));
  if (locked_joint < 0 && default_held_joint(robot) < 0)
    throw py::value_error(fmt::format(
        "robot '{}' holds no joint by default (kinematic_class '{}'): give hold_joint with hold_value "
        "(only a 7-joint arm with a spherical shoulder and wrist holds joint {} unless told)",
        robot.name(), to_string(classify(robot)), default_held_joint(KinematicClass::spherical_shoulder_wrist) + 1));
}

/// auto's redundancy options against the robot, as ik_all checks them.
void check_auto_spec(const Robot& robot, const SolverSpec& spec) {
  if (spec.kind == Kind::automatic)
    check_redundancy(robot, spec.locked_joint, spec.holds_joint, !std::isnan(spec.arm_angle));
}

/// Calls f(solver) with the solver the spec describes, made on the stack (no allocation).
template <class F>
decltype(auto) with_solver(const SolverSpec& spec, F&& f) {
  switch (spec.kind) {
    case Kind::jacobian:
      return f(JacobianSolver(spec.parallel.paper));
    case Kind::parallel:
      return f(ParallelSolver(spec.parallel));
    case Kind::automatic:
      return f(AutoSolver(AutoOptions{spec.lm, spec.locked_joint, spec.locked_value, spec.arm_angle}));
    case Kind::lm:
      break;
  }
  return f(LmSolver(spec.lm));
}

// ---------------------------------------------------------------------------------------------
// The request fields every solve shares.

struct Common {
  double tol = 1e-6, angle_tol = 1e-6;
  py::handle budget_ms, max_iterations, weights;  ///< null or None: the defaults
  std::uint64_t seed = 0;
};

bool given(const py::handle& h) { return h && !h.is_none(); }

IkRequest base_request(const Common& c, Kind kind) {
  IkRequest req;
  req.position_tolerance = c.tol;
  req.orientation_tolerance = c.angle_tol;
  const bool paper = is_paper(kind);
  // As the CLI: 5 ms for lm and auto, 2 s for the paper's methods; 0: no time limit.
  req.time_budget_s = !given(c.budget_ms) ? (paper ? 2.0 : 5e-3) : number_arg(c.budget_ms, "budget_ms") * 1e-3;
  if (!given(c.max_iterations)) {
    req.max_iterations = paper ? 20000 : 100000;
  } else {  // a negative count is the solver's to refuse (invalid_input)
    req.max_iterations =
        static_cast<int>(std::clamp<long long>(integer_arg(c.max_iterations, "max_iterations"),
                                               std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
  }
  if (given(c.weights)) {
    const Doubles w(c.weights, "weights");
    if (w.ndim() != 1 || w.shape(0) != 6) w.shape_error("(6,) (vx vy vz wx wy wz)");
    for (int i = 0; i < 6; ++i) req.weights[i] = w(i);
  }
  req.random_seed = c.seed;
  return req;
}

// ---------------------------------------------------------------------------------------------
// Targets: a 4 x 4, or a position and a quaternion (w, x, y, z).

/// A target that is no rigid transform, though finite: the solve is skipped and the result says why.
struct TargetProblem {
  bool bad = false;
  double value = 0;  ///< the quaternion's norm, or the bottom row's largest deviation
  bool quaternion = false;
};

constexpr double kQuaternionNormTolerance = 1e-3;  // as the CLI's target files

/// From x y z qw qx qy qz. A quaternion whose norm is within 1e-3 of 1 is normalised; another
/// finite one is a problem; NaN and infinities go to the solver, which answers target_not_finite.
void pose_from_xyz_quaternion(const double* v, Transform& t, TargetProblem& problem) {
  const double norm = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
  t.setIdentity();
  t.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  if (std::isfinite(norm) && std::abs(norm - 1.0) > kQuaternionNormTolerance) {
    problem = {true, norm, true};
    t.linear() = Eigen::Matrix3d::Constant(NAN);
  } else {
    t.linear() = rotation_from_quaternion(v[3], v[4], v[5], v[6]);
  }
}

/// From a 4 x 4 read by get(r, c). The bottom row must be 0 0 0 1 (within 1e-9).
template <class Get>
void pose_from_matrix(Get get, Transform& t, TargetProblem& problem) {
  t.setIdentity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) t.matrix()(r, c) = get(r, c);
  double deviation = std::abs(get(3, 3) - 1.0);
  for (int c = 0; c < 3; ++c) deviation = std::max(deviation, std::abs(get(3, c)));
  if (std::isnan(deviation) || std::isinf(deviation)) {
    t.matrix()(0, 3) = NAN;  // the solver answers target_not_finite
  } else if (deviation > 1e-9) {
    problem = {true, deviation, false};
    t.linear() = Eigen::Matrix3d::Constant(NAN);
  }
}

/// Why a target was no rigid transform.
std::string problem_message(const TargetProblem& p) {
  return p.quaternion ? fmt::format(
                            "the target's quaternion (w, x, y, z) has norm {:.6g}; it must be within {:g} "
                            "of 1",
                            p.value, kQuaternionNormTolerance)
                      : fmt::format("the target's bottom row is not 0 0 0 1 (off by {:.3g})", p.value);
}

/// After the solve: the reason for a target that was no rigid transform.
void report_problem(const TargetProblem& p, IkResult& r) {
  if (!p.bad) return;
  r.set_invalid(InputError::target_not_rotation, problem_message(p));
  r.position_error = r.orientation_error = NAN;
}

/// One target: a (4, 4) array-like, or a pair (position (3,), quaternion (w, x, y, z) (4,)).
Transform single_target(const py::handle& target, TargetProblem& problem) {
  Transform t;
  if ((py::isinstance<py::tuple>(target) || py::isinstance<py::list>(target)) && py::len(target) == 2) {
    const auto seq = py::reinterpret_borrow<py::sequence>(target);
    const Doubles p(seq[0], "target position"), q(seq[1], "target quaternion");
    if (p.ndim() != 1 || p.shape(0) != 3) p.shape_error("(3,)");
    if (q.ndim() != 1 || q.shape(0) != 4) q.shape_error("(4,) (w, x, y, z)");
    const double v[7] = {p(0), p(1), p(2), q(0), q(1), q(2), q(3)};
    pose_from_xyz_quaternion(v, t, problem);
    return t;
  }
  const Doubles m(target, "target");
  if (m.ndim() != 2 || m.shape(0) != 4 || m.shape(1) != 4)
    m.shape_error("(4, 4), or a pair (position (3,), quaternion w, x, y, z (4,))");
  pose_from_matrix([&](int r, int c) { return m(r, c); }, t, problem);
  return t;
}

/// Many targets: (N, 4, 4) poses, or (N, 7) rows of x y z qw qx qy qz. Read without the GIL.
class PoseArray {
 public:
  PoseArray(const py::handle& object, const char* what) : a_(object, what) {
    matrices_ = a_.ndim() == 3 && a_.shape(1) == 4 && a_.shape(2) == 4;
    if (!matrices_ && !(a_.ndim() == 2 && a_.shape(1) == 7)) a_.shape_error("(N, 4, 4) or (N, 7) (x y z qw qx qy qz)");
  }
  [[nodiscard]] py::ssize_t size() const { return a_.shape(0); }
  /// Target i, with the reason where it is no rigid transform.
  void read(py::ssize_t i, Transform& t, TargetProblem& problem) const {
    if (matrices_) {
      pose_from_matrix([&](int r, int c) { return a_(i, r, c); }, t, problem);
      return;
    }
    double v[7];
    for (int c = 0; c < 7; ++c) v[c] = a_(i, c);
    pose_from_xyz_quaternion(v, t, problem);
  }

 private:
  Doubles a_;
  bool matrices_ = false;
};

/// The starts of a batch: None, one (n,) for every target, or one per target (N, n).
class StartArray {
 public:
  StartArray(const py::object& object, py::ssize_t count, const Robot& robot)
      : n_(static_cast<py::ssize_t>(robot.dof())) {
    if (object.is_none()) return;
    a_.emplace(object, "q0");
    per_target_ = a_->ndim() == 2 && a_->shape(0) == count && a_->shape(1) == n_;
    if (!per_target_ && !(a_->ndim() == 1 && a_->shape(0) == n_))
      a_->shape_error(fmt::format("({},) or ({}, {}) for {} and {} targets", n_, count, n_, robot.name(), count));
  }
  [[nodiscard]] bool given() const { return a_.has_value(); }
  /// Target i's start into `start` (sized already).
  void read(py::ssize_t i, Eigen::VectorXd& start) const {
    for (py::ssize_t j = 0; j < n_; ++j) start[j] = per_target_ ? (*a_)(i, j) : (*a_)(j);
  }

 private:
  std::optional<Doubles> a_;
  py::ssize_t n_;
  bool per_target_ = false;
};

/// A batch's requests, built a chunk at a time from its targets and starts (without the GIL).
struct RequestChunk {
  std::vector<IkRequest> requests;
  std::vector<TargetProblem> problems;
  RequestChunk(std::size_t size, const IkRequest& base, const StartArray& q0, py::ssize_t dof)
      : requests(size, base), problems(size) {
    if (q0.given())
      for (IkRequest& r : requests) r.start.resize(dof);
  }
  /// Target i into request k, seeded batch_random_seed(seed, first + i). Any thread, without the GIL
  /// (the arrays are only read).
  void fill(const PoseArray& targets, const StartArray& q0, std::uint64_t seed, std::uint64_t first, std::size_t i,
            std::size_t k) noexcept {
    IkRequest& req = requests[k];
    problems[k] = {};
    targets.read(static_cast<py::ssize_t>(i), req.target, problems[k]);
    if (q0.given()) q0.read(static_cast<py::ssize_t>(i), req.start);
    req.random_seed = batch_random_seed(seed, first + i);
  }
};

/// The robot's BatchSolver, or one of the call's own (in `own`) while another thread uses it.
BatchSolver& batch_runner(PyRobot& self, int threads, std::unique_lock<std::mutex>& lock,
                          std::unique_ptr<BatchSolver>& own) {
  lock = std::unique_lock(self.batch_mutex, std::try_to_lock);
  auto make = [&] { return std::make_unique<BatchSolver>(self.robot, BatchOptions{threads, {}}); };
  return lock.owns_lock() ? self.batch.get(threads, make) : *(own = make());
}

// ---------------------------------------------------------------------------------------------
// Results

struct PyIkResult {
  IkResult r;
  bool traced = false;
};

py::array_t<double> vector_array(const JointVector& v) { return py::array_t<double>(v.size(), v.data()); }

py::object trace_dict(const PyIkResult& self) {
  if (!self.traced) return py::none();
  const auto n = static_cast<py::ssize_t>(self.r.trace.size());
  py::array_t<std::int32_t> it(n);
  py::array_t<double> pe(n), oe(n), alpha(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const TraceRow& row = self.r.trace[static_cast<std::size_t>(i)];
    it.mutable_data()[i] = row.iteration;
    pe.mutable_data()[i] = row.position_error;
    oe.mutable_data()[i] = row.orientation_error;
    alpha.mutable_data()[i] = row.alpha;
  }
  py::dict d;
  d["iteration"] = it;
  d["position_error"] = pe;
  d["orientation_error"] = oe;
  d["alpha"] = alpha;
  return d;
}

std::string result_repr(const PyIkResult& self) {
  const IkResult& r = self.r;
  std::string q;
  for (Eigen::Index i = 0; i < r.q.size(); ++i) q += fmt::format("{}{:.6g}", i ? ", " : "", r.q[i]);
  std::string s = fmt::format(
      "IkResult(status='{}', q=[{}], iterations={}, attempts={}, position_error={:.3g}, orientation_error={:.3g}, "
      "time_us={:.1f}, within_limits={}",
      to_string(r.status), q, r.iterations, r.attempts, r.position_error, r.orientation_error, r.time_us,
      r.within_limits ? "True" : "False");
  if (r.status == IkStatus::invalid_input)
    s += fmt::format(", input_error='{}', message={}", to_string(r.input_error),
                     py::repr(py::str(std::string(r.message()))).cast<std::string>());
  return s + ")";
}

/// A C-ordered array (an unpickled one is made so too).
template <class T>
using Array = py::array_t<T, py::array::c_style | py::array::forcecast>;

/// What ik_batch returns: one entry per target, numpy arrays.
struct BatchResult {
  Array<double> q;
  Array<std::uint8_t> status;
  Array<bool> ok;
  Array<std::int32_t> iterations, attempts;
  Array<double> position_error, orientation_error, time_us;
  Array<bool> within_limits;
  Array<std::uint8_t> input_error;

  BatchResult(py::ssize_t count, py::ssize_t dof)
      : q({count, dof}),
        status(count),
        ok(count),
        iterations(count),
        attempts(count),
        position_error(count),
        orientation_error(count),
        time_us(count),
        within_limits(count),
        input_error(count) {}
  BatchResult() = default;

  /// The raw pointers the solving threads write through (taken with the GIL held).
  struct Out {
    double *q, *pe, *oe, *time;
    std::uint8_t *status, *input;
    bool *ok, *within;
    std::int32_t *iterations, *attempts;
    Eigen::Index dof;
    void write(std::size_t i, const IkResult& r) const {
      for (Eigen::Index j = 0; j < dof; ++j)
        q[static_cast<Eigen::Index>(i) * dof + j] = r.q.size() == dof ? r.q[j] : NAN;
      status[i] = static_cast<std::uint8_t>(r.status);
      input[i] = static_cast<std::uint8_t>(r.input_error);
      ok[i] = r.ok();
      within[i] = r.within_limits;
      iterations[i] = r.iterations;
      attempts[i] = r.attempts;
      pe[i] = r.position_error;
      oe[i] = r.orientation_error;
      time[i] = r.time_us;
    }
  };
  Out out(Eigen::Index dof) {
    return {q.mutable_data(),
            position_error.mutable_data(),
            orientation_error.mutable_data(),
            time_us.mutable_data(),
            status.mutable_data(),
            input_error.mutable_data(),
            ok.mutable_data(),
            within_limits.mutable_data(),
            iterations.mutable_data(),
            attempts.mutable_data(),
            dof};
  }
  py::tuple state() const {
    return py::make_tuple(q, status, ok, iterations, attempts, position_error, orientation_error, time_us,
                          within_limits, input_error);
  }
  static BatchResult from_state(const py::tuple& t) {
    if (t.size() != 10) throw py::value_error("not the state of a pickled dhik.BatchResult");
    BatchResult b;
    b.q = t[0].cast<Array<double>>();
    b.status = t[1].cast<Array<std::uint8_t>>();
    b.ok = t[2].cast<Array<bool>>();
    b.iterations = t[3].cast<Array<std::int32_t>>();
    b.attempts = t[4].cast<Array<std::int32_t>>();
    b.position_error = t[5].cast<Array<double>>();
    b.orientation_error = t[6].cast<Array<double>>();
    b.time_us = t[7].cast<Array<double>>();
    b.within_limits = t[8].cast<Array<bool>>();
    b.input_error = t[9].cast<Array<std::uint8_t>>();
    return b;
  }
};

// ---------------------------------------------------------------------------------------------
// The solves

struct IkArgs {
  py::handle target, q0;  ///< q0 null or None: the solver's default start
  Common common;
  std::string_view solver = "auto";
  bool record_trace = false;
  py::handle options;  ///< the other keyword arguments (a dict), or null
};

PyIkResult ik(PyRobot& self, const IkArgs& a) {
  const Robot& robot = self.robot;
  const SolverSpec spec = parse_solver(a.solver, a.options, "ik");
  check_auto_spec(robot, spec);
  IkRequest req = base_request(a.common, spec.kind);
  TargetProblem problem;
  req.target = single_target(a.target, problem);
  if (given(a.q0)) {
    const Doubles q(a.q0, "q0");
    const auto n = static_cast<py::ssize_t>(robot.dof());
    if (q.ndim() != 1 || q.shape(0) != n) q.shape_error(fmt::format("({},) for {}", n, robot.name()));
    req.start.resize(n);
    for (py::ssize_t j = 0; j < n; ++j) req.start[j] = q(j);
  }
  req.record_trace = a.record_trace;
  PyIkResult out;
  out.traced = a.record_trace;
  {
    py::gil_scoped_release release;
    std::unique_lock lock(self.single_mutex, std::try_to_lock);
    std::optional<IkWorkspace> own;  // another thread is using the robot's
    IkWorkspace& ws = lock.owns_lock() ? self.single.get(0, [&] { return std::make_unique<IkWorkspace>(robot); })
                                       : own.emplace(robot);
    out.r = with_solver(spec, [&](const Solver& s) { return s.solve(robot, req, ws); });
  }
  report_problem(problem, out.r);
  return out;
}

// Robot.ik is a METH_FASTCALL | METH_KEYWORDS method parsed here: pybind11's generic argument
// handling (a dictionary lookup per declared keyword, a kwargs dict per call) alone cost more than
// the 1.5 us the whole binding may add to a solve (BENCHMARKS.md, "Python").
constexpr std::array<const char*, 10> kIkNames = {"target",         "q0",      "tol",  "angle_tol", "budget_ms",
                                                  "max_iterations", "weights", "seed", "solver",    "record_trace"};
std::array<PyObject*, 10> ik_names{};  // interned by bind_solve, kept for the process's life

int ik_slot(PyObject* name) {
  for (std::size_t i = 0; i < kIkNames.size(); ++i)
    if (name == ik_names[i]) return static_cast<int>(i);  // the usual case: both interned
  for (std::size_t i = 0; i < kIkNames.size(); ++i)
    if (PyUnicode_Compare(name, ik_names[i]) == 0) return static_cast<int>(i);
  return -1;
}

double float_arg(const py::handle& v, const char* name) {
  return PyFloat_CheckExact(v.ptr()) ? PyFloat_AS_DOUBLE(v.ptr()) : number_arg(v, name);
}

PyObject* ik_fastcall(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) noexcept {
  return guarded([&]() -> PyObject* {
    if (nargs > 2)
      throw py::type_error(fmt::format("ik() takes at most 2 positional arguments (target, q0), {} were given", nargs));
    std::array<PyObject*, kIkNames.size()> value{};  // borrowed
    for (Py_ssize_t i = 0; i < nargs; ++i) value[static_cast<std::size_t>(i)] = args[i];
    py::object options;
    const Py_ssize_t keywords = kwnames ? PyTuple_GET_SIZE(kwnames) : 0;
    for (Py_ssize_t k = 0; k < keywords; ++k) {
      PyObject* name = PyTuple_GET_ITEM(kwnames, k);
      const int slot = ik_slot(name);
      if (slot < 0) {
        if (!options) options = py::dict();
        PyDict_SetItem(options.ptr(), name, args[nargs + k]);
        continue;
      }
      if (value[static_cast<std::size_t>(slot)])
        throw py::type_error(
            fmt::format("ik() got multiple values for argument '{}'", kIkNames[static_cast<std::size_t>(slot)]));
      value[static_cast<std::size_t>(slot)] = args[nargs + k];
    }
    if (!value[0]) throw py::type_error("ik() missing 1 required argument: 'target'");
    IkArgs a;
    a.target = value[0];
    a.q0 = value[1];
    if (value[2]) a.common.tol = float_arg(value[2], "tol");
    if (value[3]) a.common.angle_tol = float_arg(value[3], "angle_tol");
    a.common.budget_ms = value[4];
    a.common.max_iterations = value[5];
    a.common.weights = value[6];
    if (value[7]) a.common.seed = seed_arg(value[7], "seed");
    if (value[8]) {
      if (!PyUnicode_Check(value[8])) throw py::type_error(fmt::format("solver must be a str: {}", kSolverNames));
      Py_ssize_t size = 0;
      const char* text = PyUnicode_AsUTF8AndSize(value[8], &size);
      if (!text) throw py::error_already_set();
      a.solver = std::string_view(text, static_cast<std::size_t>(size));
    }
    if (value[9]) {
      const int truth = PyObject_IsTrue(value[9]);
      if (truth < 0) throw py::error_already_set();
      a.record_trace = truth != 0;
    }
    a.options = options;
    return py::cast(ik(py::cast<PyRobot&>(py::handle(self)), a)).release().ptr();
  });
}

/// hold_value or arm_angle of ik_all_batch (and of ik_batch with auto): None, a number for every target, or one per
/// target (N,) (then read here, each finite, and the number given to all_options is a stand-in).
std::optional<std::vector<double>> per_target(py::object& value, const char* name, py::ssize_t count) {
  if (!given(value)) return std::nullopt;
  const Doubles d(value, name);
  if (d.ndim() == 0) return std::nullopt;
  if (d.ndim() != 1 || d.shape(0) != count)
    d.shape_error(fmt::format("a number, or ({},) for {} targets", count, count));
  std::vector<double> v(static_cast<std::size_t>(count));
  for (py::ssize_t i = 0; i < count; ++i) {
    v[static_cast<std::size_t>(i)] = d(i);
    if (!std::isfinite(d(i))) throw py::value_error(fmt::format("{}[{}] must be finite, got {:g}", name, i, d(i)));
  }
  value = py::float_(0.0);
  return v;
}

// Requests built and solved this many at a time, so that a batch of millions holds no more than
// its input and output arrays; each chunk runs on all the batch's threads.
constexpr std::size_t kChunk = 8192;

BatchResult ik_batch(PyRobot& self, const py::object& targets_obj, const py::object& q0_obj,
                     const py::object& threads_obj, const py::object& seed_obj, const py::object& first_index_obj,
                     double tol, double angle_tol, const py::object& budget_ms, const py::object& max_iterations,
                     const py::object& weights, std::string_view solver, const py::kwargs& options) {
  const std::uint64_t seed = seed_arg(seed_obj, "seed"), first_index = seed_arg(first_index_obj, "first_index");
  const Robot& robot = self.robot;
  const auto n = static_cast<py::ssize_t>(robot.dof());
  const PoseArray targets(targets_obj, "targets");
  const py::ssize_t count = targets.size();
  // auto: hold_value and arm_angle may give each target its own (N,), as in ik_all_batch.
  py::dict solver_options(options);  // a copy: the per-target arrays become stand-ins
  std::optional<std::vector<double>> hold_values, arm_angles;
  auto take_per_target = [&](const char* name, std::optional<std::vector<double>>& values) {
    if (!solver_options.contains(name) || py::isinstance<py::str>(solver_options[name]))
      return;  // a str: a number's error
    py::object value = solver_options[name];
    values = per_target(value, name, count);
    solver_options[name] = value;
  };
  if (solver == "auto") {
    take_per_target("hold_value", hold_values);
    take_per_target("arm_angle", arm_angles);
  }
  SolverSpec spec = parse_solver(solver, solver_options, "ik_batch");
  check_auto_spec(robot, spec);
  spec.lm.threads = 1;  // the batch's threads are spread across the targets
  spec.parallel.threads = 1;
  const int threads = int_option(threads_obj, "threads", 0, 256);
  const IkRequest base = base_request({tol, angle_tol, budget_ms, max_iterations, weights, seed}, spec.kind);
  const StartArray q0(q0_obj, count, robot);
  const AutoOptions auto_options{spec.lm, spec.locked_joint, spec.locked_value, spec.arm_angle};

  BatchResult result(count, n);
  const BatchResult::Out out = result.out(n);
  const std::size_t chunk = std::min<std::size_t>(kChunk, static_cast<std::size_t>(count));
  {
    py::gil_scoped_release release;
    RequestChunk in(chunk, base, q0, n);
    std::vector<IkResult> results(chunk);
    std::unique_lock<std::mutex> lock;
    std::unique_ptr<BatchSolver> own;
    BatchSolver& runner = batch_runner(self, threads, lock, own);
    with_solver(spec, [&](const Solver& s) {
      for (std::size_t begin = 0; begin < static_cast<std::size_t>(count); begin += chunk) {
        const std::size_t len = std::min(chunk, static_cast<std::size_t>(count) - begin);
        // Each thread reads its targets, solves them and writes their results: nothing runs on one alone.
        auto solve = [&](std::size_t k, IkWorkspace& ws) noexcept {
          in.fill(targets, q0, seed, first_index, begin + k, k);
          if (hold_values || arm_angles) {  // auto with this target's own redundancy
            AutoOptions o = auto_options;
            if (hold_values) o.locked_value = (*hold_values)[begin + k];
            if (arm_angles) o.arm_angle = (*arm_angles)[begin + k];
            results[k] = AutoSolver(o).solve(robot, in.requests[k], ws);
          } else {
            results[k] = s.solve(robot, in.requests[k], ws);
          }
          if (!in.problems[k].bad) out.write(begin + k, results[k]);
        };
        runner.for_each(len, solve);
        for (std::size_t k = 0; k < len; ++k)  // the rare target that is no rigid transform: its message here
          if (in.problems[k].bad) {
            report_problem(in.problems[k], results[k]);
            out.write(begin + k, results[k]);
          }
        py::gil_scoped_acquire gil;  // Ctrl-C between chunks
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      }
    });
  }
  return result;
}

// ---------------------------------------------------------------------------------------------
// Every solution: Robot.ik_all and IkSolutions

/// Where solutions go as rows of per-solution columns (IkSolutions' and AllBatchResult's arrays).
struct SolutionRowsOut {
  double *q, *position_error, *orientation_error, *distance;
  bool *within_limits, *singular;
  std::int8_t* branch;  ///< 3 a row: shoulder, elbow, wrist
  std::int32_t* family;
  std::uint32_t* free_joints;
  std::size_t dof;

  /// The solutions of `set` as rows [at, at + set.size()). Any thread, without the GIL.
  void write(std::size_t at, const IkSolutions& set) const noexcept {
    for (const IkSolution& x : set) {
      std::copy_n(x.q.data(), dof, q + at * dof);
      within_limits[at] = x.within_limits;
      position_error[at] = x.position_error;
      orientation_error[at] = x.orientation_error;
      distance[at] = x.distance;
      singular[at] = x.singular;
      branch[3 * at] = x.branch.shoulder;
      branch[3 * at + 1] = x.branch.elbow;
      branch[3 * at + 2] = x.branch.wrist;
      family[at] = x.family;
      free_joints[at] = x.free_joints;
      ++at;
    }
  }
};

/// What ik_all returns: the set's scalars, and numpy arrays with one entry (row) per solution.
struct PySolutions {
  Array<double> q;  ///< (k, n)
  Array<bool> within_limits;
  Array<double> position_error, orientation_error, distance;
  Array<bool> singular;
  Array<std::int8_t> branch;  ///< (k, 3): shoulder, elbow, wrist
  Array<std::int32_t> family;
  Array<std::uint32_t> free_joints;
  IkStatus status = IkStatus::invalid_input;
  InputError input_error = InputError::none;
  std::string message;
  SolveMethod method = SolveMethod::numerical;
  KinematicClass kinematic_class = KinematicClass::general;
  bool complete = false, truncated = false;
  int distinct = 0, iterations = 0, attempts = 0;
  double time_us = 0;

  PySolutions(py::ssize_t count, py::ssize_t dof)
      : q({count, dof}),
        within_limits(count),
        position_error(count),
        orientation_error(count),
        distance(count),
        singular(count),
        branch({count, py::ssize_t{3}}),
        family(count),
        free_joints(count) {}

  /// A copy of the library's set (with the GIL held).
  PySolutions(const IkSolutions& s, py::ssize_t dof) : PySolutions(static_cast<py::ssize_t>(s.size()), dof) {
    SolutionRowsOut{q.mutable_data(),
                    position_error.mutable_data(),
                    orientation_error.mutable_data(),
                    distance.mutable_data(),
                    within_limits.mutable_data(),
                    singular.mutable_data(),
                    branch.mutable_data(),
                    family.mutable_data(),
                    free_joints.mutable_data(),
                    static_cast<std::size_t>(dof)}
        .write(0, s);
    status = s.status;
    input_error = s.input_error;
    message = std::string(s.message());
    method = s.method;
    kinematic_class = s.kinematic_class;
    complete = s.complete;
    truncated = s.truncated;
    distinct = s.distinct;
    iterations = s.iterations;
    attempts = s.attempts;
    time_us = s.time_us;
  }

  [[nodiscard]] py::ssize_t size() const { return within_limits.size(); }
  [[nodiscard]] bool ok() const { return status == IkStatus::converged; }
  /// The index of the solution nearest the start within the limits (the first: they come first), or None.
  [[nodiscard]] py::object nearest() const {
    return size() > 0 && within_limits.data()[0] ? py::object(py::int_(0)) : py::none();
  }

  [[nodiscard]] std::string repr() const {
    py::ssize_t within = 0;
    for (py::ssize_t i = 0; i < size(); ++i) within += within_limits.data()[i] ? 1 : 0;
    std::string s = fmt::format(
        "IkSolutions(status='{}', {} solutions ({} distinct, {} within the limits), method='{}', "
        "kinematic_class='{}', complete={}, truncated={}, time_us={:.1f}",
        to_string(status), size(), distinct, within, to_string(method), to_string(kinematic_class),
        complete ? "True" : "False", truncated ? "True" : "False", time_us);
    if (size() > 0) {
      const py::ssize_t n = q.shape(1);
      std::string first;
      for (py::ssize_t j = 0; j < n; ++j) first += fmt::format("{}{:.6g}", j ? ", " : "", q.data()[j]);
      s += fmt::format(", q[0]=[{}]", first);
    }
    if (status == IkStatus::invalid_input)
      s += fmt::format(", input_error='{}', message={}", to_string(input_error),
                       py::repr(py::str(message)).cast<std::string>());
    return s + ")";
  }

  // Pickling, version 1 of the state.
  [[nodiscard]] py::tuple state() const {
    return py::make_tuple(1, q, within_limits, position_error, orientation_error, distance, singular, branch, family,
                          free_joints,
                          py::make_tuple(static_cast<int>(status), static_cast<int>(input_error), message,
                                         static_cast<int>(method), static_cast<int>(kinematic_class), complete,
                                         truncated, distinct, iterations, attempts, time_us));
  }
  static PySolutions from_state(const py::tuple& t) {
    if (t.size() != 11 || t[0].cast<int>() != 1 || py::len(t[10]) != 11)
      throw py::value_error("not the state of a pickled dhik.IkSolutions");
    PySolutions s(0, 0);
    s.q = t[1].cast<Array<double>>();
    s.within_limits = t[2].cast<Array<bool>>();
    s.position_error = t[3].cast<Array<double>>();
    s.orientation_error = t[4].cast<Array<double>>();
    s.distance = t[5].cast<Array<double>>();
    s.singular = t[6].cast<Array<bool>>();
    s.branch = t[7].cast<Array<std::int8_t>>();
    s.family = t[8].cast<Array<std::int32_t>>();
    s.free_joints = t[9].cast<Array<std::uint32_t>>();
    const py::ssize_t k = s.within_limits.size();
    if (s.q.ndim() != 2 || s.q.shape(0) != k || s.branch.ndim() != 2 || s.branch.shape(0) != k ||
        s.branch.shape(1) != 3)
      throw py::value_error("not the state of a pickled dhik.IkSolutions");
    const auto v = t[10].cast<py::tuple>();
    s.status = static_cast<IkStatus>(std::clamp(v[0].cast<int>(), 0, kLastIkStatus));
    s.input_error = static_cast<InputError>(std::clamp(v[1].cast<int>(), 0, kLastInputError));
    s.message = v[2].cast<std::string>();
    s.method = v[3].cast<int>() == 0 ? SolveMethod::closed_form : SolveMethod::numerical;
    s.kinematic_class = static_cast<KinematicClass>(std::clamp(v[4].cast<int>(), 0, 5));
    s.complete = v[5].cast<bool>();
    s.truncated = v[6].cast<bool>();
    s.distinct = v[7].cast<int>();
    s.iterations = v[8].cast<int>();
    s.attempts = v[9].cast<int>();
    s.time_us = v[10].cast<double>();
    return s;
  }
};

/// ik_all's options (and ik_all_batch's, with hold_value and arm_angle numbers there).
SolveAllOptions all_options(const Robot& robot, bool copies, const py::handle& hold_joint, const py::handle& hold_value,
                            const py::handle& arm_angle, const py::handle& max_attempts) {
  SolveAllOptions options;
  options.periodic_copies = copies;
  options.max_attempts = int_option(max_attempts, "max_attempts", 1, 1000000);
  if (given(hold_joint)) options.locked_joint = hold_joint_arg(hold_joint);
  if (given(hold_value)) options.locked_value = hold_value_arg(hold_value);
  check_redundancy(robot, options.locked_joint, given(hold_joint) || given(hold_value), given(arm_angle));
  if (given(arm_angle)) options.arm_angle = arm_angle_arg(arm_angle);
  return options;
}

PySolutions ik_all(PyRobot& self, const py::object& target, const py::object& q0, double tol, double angle_tol,
                   bool copies, const py::object& hold_joint, const py::object& hold_value, const py::object& arm_angle,
                   const py::object& max_attempts, const py::object& budget_ms, const py::object& max_iterations,
                   const py::object& seed) {
  const Robot& robot = self.robot;
  const auto n = static_cast<py::ssize_t>(robot.dof());
  const SolveAllOptions options = all_options(robot, copies, hold_joint, hold_value, arm_angle, max_attempts);
  IkRequest req = base_request({tol, angle_tol, budget_ms, max_iterations, {}, seed_arg(seed, "seed")}, Kind::lm);
  TargetProblem problem;
  req.target = single_target(target, problem);
  if (given(q0)) {
    const Doubles q(q0, "q0");
    if (q.ndim() != 1 || q.shape(0) != n) q.shape_error(fmt::format("({},) for {}", n, robot.name()));
    req.start.resize(n);
    for (py::ssize_t j = 0; j < n; ++j) req.start[j] = q(j);
  }
  std::optional<PySolutions> out;
  {
    py::gil_scoped_release release;
    std::unique_lock lock(self.all_mutex, std::try_to_lock);
    std::optional<AllSolve> own;  // another thread is using the robot's
    AllSolve& all =
        lock.owns_lock() ? self.all.get(0, [&] { return std::make_unique<AllSolve>(robot); }) : own.emplace(robot);
    solve_all(robot, req, all.ws, all.solutions, options);
    py::gil_scoped_acquire gil;  // the copy into numpy arrays, while the set is still ours
    out.emplace(all.solutions, n);
  }
  if (problem.bad) {
    out->status = IkStatus::invalid_input;
    out->input_error = InputError::target_not_rotation;
    out->message = problem_message(problem);
  }
  return std::move(*out);
}

/// What ik_all_batch returns: every target's solutions as the rows of flat arrays (target i's are
/// rows offsets[i] to offsets[i + 1], in ik_all's order), and one entry per target.
struct AllBatchResult {
  static constexpr int kVersion = 1;  ///< of the pickled state
  // One row per solution (M in all).
  Array<std::int64_t> target;  ///< (M,): the row's target
  Array<double> q;             ///< (M, n)
  Array<bool> within_limits;
  Array<double> position_error, orientation_error, distance;
  Array<bool> singular;
  Array<std::int8_t> branch;  ///< (M, 3)
  Array<std::int32_t> family;
  Array<std::uint32_t> free_joints;
  // One entry per target (N).
  Array<std::int64_t> offsets;  ///< (N + 1,)
  Array<std::uint8_t> status, input_error, method;
  Array<bool> ok, complete, truncated;
  Array<std::int32_t> distinct, iterations, attempts;
  Array<double> time_us;

  [[nodiscard]] py::ssize_t targets() const { return status.size(); }
  [[nodiscard]] py::tuple state() const {
    return py::make_tuple(kVersion, target, q, within_limits, position_error, orientation_error, distance, singular,
                          branch, family, free_joints, offsets, status, input_error, method, ok, complete, truncated,
                          distinct, iterations, attempts, time_us);
  }
  static AllBatchResult from_state(const py::tuple& t) {
    if (t.size() != 22 || t[0].cast<int>() != kVersion)
      throw py::value_error("not the state of a pickled dhik.AllBatchResult");
    AllBatchResult b;
    std::size_t k = 1;
    auto next = [&]<class T>(Array<T>& a) { a = t[k++].cast<Array<T>>(); };
    next(b.target), next(b.q), next(b.within_limits), next(b.position_error), next(b.orientation_error);
    next(b.distance), next(b.singular), next(b.branch), next(b.family), next(b.free_joints), next(b.offsets);
    next(b.status), next(b.input_error), next(b.method), next(b.ok), next(b.complete), next(b.truncated);
    next(b.distinct), next(b.iterations), next(b.attempts), next(b.time_us);
    const py::ssize_t m = b.target.size(), n = b.status.size();
    if (b.q.ndim() != 2 || b.q.shape(0) != m || b.branch.ndim() != 2 || b.branch.shape(0) != m ||
        b.branch.shape(1) != 3 || b.offsets.size() != n + 1)
      throw py::value_error("not the state of a pickled dhik.AllBatchResult");
    return b;
  }
};

/// Room for n values of a number type, not zero-filled, released with std::free. Blocks of 2 MB
/// and more are 2 MB-aligned and offered to the kernel as transparent huge pages: their first
/// touches then fault once per 2 MB rather than per 4 KB page (a UR arm's rows with copies are
/// 85 MB for 2,000 targets, and a page fault cost about 5 us on the VMs measured).
template <class T>
T* allocate_rows(std::size_t n) {
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  const std::size_t bytes = std::max<std::size_t>(n * sizeof(T), 1);
  void* p = nullptr;
  if (bytes >= kHuge) {
    const std::size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
    p = std::aligned_alloc(kHuge, rounded);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (p) madvise(p, rounded, MADV_HUGEPAGE);  // advice only: refused, the pages stay small
#endif
  } else {
    p = std::malloc(bytes);
  }
  if (!p) throw std::bad_alloc();
  return static_cast<T*>(p);
}

/// A column of ik_all_batch's rows: room made on one thread, the rows written on any, handed to
/// numpy without a copy (the array owns the buffer). Grown without zero-filling, to the projected
/// total where that is more: room never written is address space only, while each growth copies
/// the rows so far into pages touched for the first time (ur5's 460 rows a target with copies).
template <class T>
struct Column {
  struct Free {
    void operator()(T* p) const noexcept { std::free(p); }
  };
  std::unique_ptr<T[], Free> data;
  std::size_t capacity = 0;

  /// Room for `size` values (`projected`, if more), the first `used` kept.
  void grow(std::size_t size, std::size_t used, std::size_t projected = 0) {
    if (size <= capacity) return;
    const std::size_t c = projected >= size ? projected : std::max(size, 2 * capacity);
    std::unique_ptr<T[], Free> fresh(allocate_rows<T>(c));
    std::copy_n(data.get(), used, fresh.get());
    data = std::move(fresh);
    capacity = c;
  }
  /// As a numpy array, shape (rows, width) or (rows,).
  Array<T> take(py::ssize_t rows, py::ssize_t width = 0) {
    std::vector<py::ssize_t> shape{rows};
    if (width > 0) shape.push_back(width);
    if (!data) return Array<T>(shape);  // no rows were ever made room for
    T* owned = data.release();
    const py::capsule free_when_done(owned, [](void* p) { std::free(p); });
    return Array<T>(shape, owned, free_when_done);
  }
};

/// ik_all_batch's rows, one per solution.
struct AllRows {
  Column<std::int64_t> target;
  Column<double> q, position_error, orientation_error, distance;
  Column<bool> within_limits, singular;
  Column<std::int8_t> branch;
  Column<std::int32_t> family;
  Column<std::uint32_t> free_joints;
  std::size_t size = 0;  ///< rows so far
  std::size_t dof = 0;

  /// Room for `rows` rows in all (`projected`, if more), the `size` so far kept.
  void grow(std::size_t rows, std::size_t projected = 0) {
    const std::size_t p = projected;
    target.grow(rows, size, p), q.grow(rows * dof, size * dof, p * dof), position_error.grow(rows, size, p);
    orientation_error.grow(rows, size, p), distance.grow(rows, size, p), within_limits.grow(rows, size, p);
    singular.grow(rows, size, p), branch.grow(3 * rows, 3 * size, 3 * p), family.grow(rows, size, p);
    free_joints.grow(rows, size, p);
  }
  /// Target i's set as rows [at, at + set.size()), room made. Any thread.
  void write(std::size_t at, std::int64_t i, const IkSolutions& set) const noexcept {
    std::fill_n(target.data.get() + at, set.size(), i);
    SolutionRowsOut{q.data.get(),
                    position_error.data.get(),
                    orientation_error.data.get(),
                    distance.data.get(),
                    within_limits.data.get(),
                    singular.data.get(),
                    branch.data.get(),
                    family.data.get(),
                    free_joints.data.get(),
                    dof}
        .write(at, set);
  }
};

// Sets of every solution are solved this many at a time: with copies, each set takes about 300 KB
// (IkSolutions' default capacity, for UR arms' 512 copies); without, the distinct solutions only.
constexpr std::size_t kAllChunk = 64, kDistinctChunk = 512;

AllBatchResult ik_all_batch(PyRobot& self, const py::object& targets_obj, const py::object& q0_obj,
                            const py::object& threads_obj, double tol, double angle_tol, bool copies,
                            const py::object& hold_joint, py::object hold_value, py::object arm_angle,
                            const py::object& max_attempts, const py::object& budget_ms,
                            const py::object& max_iterations, const py::object& seed_obj,
                            const py::object& first_index_obj) {
  const Robot& robot = self.robot;
  const auto n = static_cast<py::ssize_t>(robot.dof());
  const int threads = int_option(threads_obj, "threads", 0, 256);
  const std::uint64_t seed = seed_arg(seed_obj, "seed"), first_index = seed_arg(first_index_obj, "first_index");
  const PoseArray targets(targets_obj, "targets");
  const py::ssize_t count = targets.size();
  const StartArray q0(q0_obj, count, robot);
  const std::optional<std::vector<double>> hold_values = per_target(hold_value, "hold_value", count);
  const std::optional<std::vector<double>> arm_angles = per_target(arm_angle, "arm_angle", count);
  const SolveAllOptions base_options = all_options(robot, copies, hold_joint, hold_value, arm_angle, max_attempts);
  const IkRequest base = base_request({tol, angle_tol, budget_ms, max_iterations, {}, seed}, Kind::lm);

  AllBatchResult result;
  result.offsets = Array<std::int64_t>(count + 1);
  result.status = Array<std::uint8_t>(count);
  result.input_error = Array<std::uint8_t>(count);
  result.method = Array<std::uint8_t>(count);
  result.ok = Array<bool>(count);
  result.complete = Array<bool>(count);
  result.truncated = Array<bool>(count);
  result.distinct = Array<std::int32_t>(count);
  result.iterations = Array<std::int32_t>(count);
  result.attempts = Array<std::int32_t>(count);
  result.time_us = Array<double>(count);
  struct {
    std::int64_t* offsets;
    std::uint8_t *status, *input_error, *method;
    bool *ok, *complete, *truncated;
    std::int32_t *distinct, *iterations, *attempts;
    double* time_us;
  } out{result.offsets.mutable_data(),   result.status.mutable_data(),   result.input_error.mutable_data(),
        result.method.mutable_data(),    result.ok.mutable_data(),       result.complete.mutable_data(),
        result.truncated.mutable_data(), result.distinct.mutable_data(), result.iterations.mutable_data(),
        result.attempts.mutable_data(),  result.time_us.mutable_data()};
  out.offsets[0] = 0;
  AllRows rows;
  {
    py::gil_scoped_release release;
    const std::size_t chunk =
        std::min<std::size_t>(copies ? kAllChunk : kDistinctChunk, static_cast<std::size_t>(count));
    // Without copies: at most the closed form's candidates, or one solution per lm attempt.
    const std::size_t capacity = copies ? IkSolutions::kDefaultCapacity
                                        : std::clamp<std::size_t>(static_cast<std::size_t>(base_options.max_attempts),
                                                                  32, IkSolutions::kDefaultCapacity);
    RequestChunk in(chunk, base, q0, n);
    std::vector<SolveAllOptions> options(hold_values || arm_angles ? chunk : 0, base_options);
    std::vector<std::size_t> first_row(chunk);
    rows.dof = static_cast<std::size_t>(n);
    if (!copies) rows.grow(8 * static_cast<std::size_t>(count));  // 8: the 6-DoF classes' generic count
    std::unique_lock<std::mutex> lock;
    std::unique_ptr<BatchSolver> own;
    BatchSolver& runner = batch_runner(self, threads, lock, own);
    auto make_sets = [&] { return std::make_unique<std::vector<IkSolutions>>(kDistinctChunk, IkSolutions(capacity)); };
    std::unique_ptr<std::vector<IkSolutions>> own_sets;
    std::vector<IkSolutions>& sets =
        !copies && lock.owns_lock()
            ? self.distinct_sets.get(static_cast<int>(capacity), make_sets)
            : *(own_sets = std::make_unique<std::vector<IkSolutions>>(chunk, IkSolutions(capacity)));
    for (std::size_t begin = 0; begin < static_cast<std::size_t>(count); begin += chunk) {
      const std::size_t len = std::min(chunk, static_cast<std::size_t>(count) - begin);
      // Each thread reads its targets and solves them; then, once the rows have room, writes them.
      auto solve = [&](std::size_t k, IkWorkspace& ws) noexcept {
        const std::size_t i = begin + k;
        in.fill(targets, q0, seed, first_index, i, k);
        SolveAllOptions* own_options = options.empty() ? nullptr : &options[k];
        if (own_options && hold_values) own_options->locked_value = (*hold_values)[i];
        if (own_options && arm_angles) own_options->arm_angle = (*arm_angles)[i];
        solve_all(robot, in.requests[k], ws, sets[k], own_options ? *own_options : base_options);
      };
      runner.for_each(len, solve);
      std::size_t total = rows.size;
      for (std::size_t k = 0; k < len; ++k) {
        first_row[k] = total;
        if (!in.problems[k].bad) total += sets[k].size();
        out.offsets[begin + k + 1] = static_cast<std::int64_t>(total);
      }
      // The rows so far kept, and room for the rest at this many rows a target and an eighth more:
      // growing by doubling instead copied the rows into pages touched for the first time at each
      // step (ur5's 460 rows a target with copies: 85 MB).
      const std::size_t done = begin + len, left = static_cast<std::size_t>(count) - done;
      rows.grow(total, total + (total / done + 1) * left + total / 8);
      rows.size = total;
      auto write = [&](std::size_t k, IkWorkspace&) noexcept {
        const std::size_t i = begin + k;
        const IkSolutions& set = sets[k];
        const bool bad = in.problems[k].bad;
        if (!bad) rows.write(first_row[k], static_cast<std::int64_t>(i), set);
        out.status[i] = static_cast<std::uint8_t>(bad ? IkStatus::invalid_input : set.status);
        out.input_error[i] = static_cast<std::uint8_t>(bad ? InputError::target_not_rotation : set.input_error);
        out.method[i] = static_cast<std::uint8_t>(set.method);
        out.ok[i] = !bad && set.ok();
        out.complete[i] = !bad && set.complete;
        out.truncated[i] = set.truncated;
        out.distinct[i] = bad ? 0 : set.distinct;
        out.iterations[i] = set.iterations;
        out.attempts[i] = set.attempts;
        out.time_us[i] = set.time_us;
      };
      runner.for_each(len, write);
      py::gil_scoped_acquire gil;  // Ctrl-C between chunks
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
  }
  const auto m = static_cast<py::ssize_t>(rows.size);
  result.target = rows.target.take(m);
  result.q = rows.q.take(m, n);
  result.within_limits = rows.within_limits.take(m);
  result.position_error = rows.position_error.take(m);
  result.orientation_error = rows.orientation_error.take(m);
  result.distance = rows.distance.take(m);
  result.singular = rows.singular.take(m);
  result.branch = rows.branch.take(m, 3);
  result.family = rows.family.take(m);
  result.free_joints = rows.free_joints.take(m);
  return result;
}

// ---------------------------------------------------------------------------------------------
// Paths: Robot.path and PathResult, Robot.line, Robot.branch_of

constexpr const char* kSecondaryNames = "'near_start', 'mid_limits', 'manipulability' or 'arm_angle'";

/// The library's names (dhik::secondary_goal), spelt with underscores as Python's keywords are.
SecondaryGoal parse_secondary(const py::handle& v) {
  std::string s = py::isinstance<py::str>(v) ? v.cast<std::string>() : std::string();
  if (s.find('-') == std::string::npos) {  // the library's own spelling ("near-start") is not Python's
    std::replace(s.begin(), s.end(), '_', '-');
    if (const std::optional<SecondaryGoal> g = secondary_goal(s)) return *g;
  }
  throw py::value_error(fmt::format("secondary must be {}, got {}", kSecondaryNames, py::repr(v).cast<std::string>()));
}

/// A pose that must be a rigid transform (Robot.line's ends): ValueError naming `what` otherwise.
Transform rigid_pose(const py::handle& pose, const char* what) {
  TargetProblem problem;
  const Transform t = single_target(pose, problem);
  if (problem.bad) {
    std::string why = problem_message(problem);
    const std::string_view prefix = "the target's ";
    if (why.starts_with(prefix)) why.erase(0, prefix.size());
    throw py::value_error(fmt::format("{}: its {}", what, why));
  }
  const double orth = (t.linear().transpose() * t.linear() - Eigen::Matrix3d::Identity()).norm();
  if (!t.matrix().allFinite()) throw py::value_error(fmt::format("{} holds a NaN or an infinity", what));
  if (!(orth < 1e-6) || !(t.linear().determinant() > 0))
    throw py::value_error(fmt::format("{}: its rotation is not orthonormal with det +1", what));
  return t;
}

/// What Robot.path returns: the path's scalars, and numpy arrays with one entry (row) per point reached.
struct PyPath {
  Array<double> q;  ///< (k, n)
  Array<double> position_error, orientation_error, max_step, fraction;
  Array<std::int32_t> max_step_joint, subdivisions, waypoint;
  Array<std::int8_t> branch;         ///< (k, 3): shoulder, elbow, wrist
  Array<std::uint8_t> point_status;  ///< indices into STATUS_NAMES
  PathStatus status = PathStatus::invalid_input;
  int failed_index = -1;
  PathIssue issue = PathIssue::none;
  int joint = -1;
  std::string message;
  int branch_changes = 0, iterations = 0;
  double time_us = 0;

  PyPath(py::ssize_t count, py::ssize_t dof)
      : q({count, dof}),
        position_error(count),
        orientation_error(count),
        max_step(count),
        fraction(count),
        max_step_joint(count),
        subdivisions(count),
        waypoint(count),
        branch({count, py::ssize_t{3}}),
        point_status(count) {}

  /// A copy of the library's result (with the GIL held).
  PyPath(const PathResult& p, py::ssize_t dof) : PyPath(static_cast<py::ssize_t>(p.points.size()), dof) {
    double* qo = q.mutable_data();
    std::int8_t* bo = branch.mutable_data();
    for (std::size_t i = 0; i < p.points.size(); ++i) {
      const PathPoint& x = p.points[i];
      const auto row = static_cast<py::ssize_t>(i);
      for (py::ssize_t j = 0; j < dof; ++j) qo[row * dof + j] = x.q.size() == dof ? x.q[j] : NAN;
      position_error.mutable_data()[i] = x.position_error;
      orientation_error.mutable_data()[i] = x.orientation_error;
      max_step.mutable_data()[i] = x.max_step;
      max_step_joint.mutable_data()[i] = x.max_step_joint;
      subdivisions.mutable_data()[i] = x.subdivisions;
      waypoint.mutable_data()[i] = x.waypoint;
      fraction.mutable_data()[i] = x.fraction;
      bo[3 * i] = x.branch.shoulder;
      bo[3 * i + 1] = x.branch.elbow;
      bo[3 * i + 2] = x.branch.wrist;
      point_status.mutable_data()[i] = static_cast<std::uint8_t>(x.status);
    }
    status = p.status;
    failed_index = p.failed_index;
    issue = p.issue;
    joint = p.joint;
    message = p.message;
    branch_changes = p.branch_changes;
    iterations = p.iterations;
    time_us = p.time_us;
  }

  [[nodiscard]] py::ssize_t size() const { return position_error.size(); }
  [[nodiscard]] bool ok() const { return status == PathStatus::complete; }
  [[nodiscard]] static py::object index_or_none(int i) { return i >= 0 ? py::object(py::int_(i)) : py::none(); }

  [[nodiscard]] std::string repr() const {
    std::string s = fmt::format("PathResult(status='{}', {} points", to_string(status), size());
    if (status == PathStatus::discontinuous) {
      s += fmt::format(", failed_index={}, issue='{}'", failed_index, to_string(issue));
      if (joint >= 0) s += fmt::format(", joint={}", joint);
    }
    s += fmt::format(", branch_changes={}, iterations={}, time_us={:.1f}", branch_changes, iterations, time_us);
    if (!message.empty()) s += fmt::format(", message={}", py::repr(py::str(message)).cast<std::string>());
    return s + ")";
  }

  // Pickling, version 2 of the state (1, before waypoint and fraction, had one point per waypoint).
  [[nodiscard]] py::tuple state() const {
    return py::make_tuple(2, q, position_error, orientation_error, max_step, max_step_joint, subdivisions, branch,
                          point_status,
                          py::make_tuple(static_cast<int>(status), failed_index, static_cast<int>(issue), joint,
                                         message, branch_changes, iterations, time_us),
                          waypoint, fraction);
  }
  static PyPath from_state(const py::tuple& t) {
    const int version = t.size() > 0 ? t[0].cast<int>() : 0;
    if (!((version == 1 && t.size() == 10) || (version == 2 && t.size() == 12)) || py::len(t[9]) != 8)
      throw py::value_error("not the state of a pickled dhik.PathResult");
    PyPath p(0, 0);
    p.q = t[1].cast<Array<double>>();
    p.position_error = t[2].cast<Array<double>>();
    p.orientation_error = t[3].cast<Array<double>>();
    p.max_step = t[4].cast<Array<double>>();
    p.max_step_joint = t[5].cast<Array<std::int32_t>>();
    p.subdivisions = t[6].cast<Array<std::int32_t>>();
    p.branch = t[7].cast<Array<std::int8_t>>();
    p.point_status = t[8].cast<Array<std::uint8_t>>();
    const py::ssize_t k = p.position_error.size();
    if (version == 2) {
      p.waypoint = t[10].cast<Array<std::int32_t>>();
      p.fraction = t[11].cast<Array<double>>();
    } else {  // one point per waypoint
      p.waypoint = Array<std::int32_t>(k);
      p.fraction = Array<double>(k);
      for (py::ssize_t i = 0; i < k; ++i) {
        p.waypoint.mutable_data()[i] = static_cast<std::int32_t>(i);
        p.fraction.mutable_data()[i] = 1.0;
      }
    }
    const bool shapes = p.waypoint.size() == k && p.fraction.size() == k && p.q.ndim() == 2 && p.q.shape(0) == k &&
                        p.branch.ndim() == 2 && p.branch.shape(0) == k && p.branch.shape(1) == 3 &&
                        p.orientation_error.size() == k && p.max_step.size() == k && p.max_step_joint.size() == k &&
                        p.subdivisions.size() == k && p.point_status.size() == k;
    if (!shapes) throw py::value_error("not the state of a pickled dhik.PathResult");
    const auto v = t[9].cast<py::tuple>();
    p.status = static_cast<PathStatus>(std::clamp(v[0].cast<int>(), 0, 2));
    p.failed_index = v[1].cast<int>();
    p.issue = static_cast<PathIssue>(std::clamp(v[2].cast<int>(), 0, kLastPathIssue));
    p.joint = v[3].cast<int>();
    p.message = v[4].cast<std::string>();
    p.branch_changes = v[5].cast<int>();
    p.iterations = v[6].cast<int>();
    p.time_us = v[7].cast<double>();
    return p;
  }
};

PyPath path(PyRobot& self, const py::object& poses_obj, const py::object& start_obj, const py::object& max_joint_step,
            const py::object& max_prismatic_step, const py::object& max_depth, const py::object& tol,
            const py::object& angle_tol, const py::object& weights, const py::object& secondary,
            const py::object& branch_labels, const py::object& keep_branch, const py::object& smooth,
            const py::object& keep_subdivisions, const py::object& max_subdivisions) {
  const Robot& robot = self.robot;
  const auto n = static_cast<py::ssize_t>(robot.dof());
  PathOptions o;
  if (given(max_joint_step)) o.max_revolute_step = real_option(max_joint_step, "max_joint_step", 0, 1e6, true);
  if (given(max_prismatic_step))
    o.max_prismatic_step = real_option(max_prismatic_step, "max_prismatic_step", 0, 1e6, true);
  o.max_subdivision_depth = int_option(max_depth, "max_depth", 0, 30);
  o.position_tolerance = real_option(tol, "tol", 0, 1e6, true);
  o.orientation_tolerance = real_option(angle_tol, "angle_tol", 0, 1e6, true);
  if (given(weights)) {
    const Doubles w(weights, "weights");
    if (w.ndim() != 1 || w.shape(0) != 6) w.shape_error("(6,) (vx vy vz wx wy wz)");
    for (int i = 0; i < 6; ++i) {
      o.weights[i] = w(i);
      if (!(o.weights[i] >= 0) || !std::isfinite(o.weights[i]))
        throw py::value_error(fmt::format("weights must be finite and >= 0, got {:g} at {}", o.weights[i], i));
    }
    if (!(o.weights.array() > 0).any()) throw py::value_error("weights must select some component (all are 0)");
  }
  o.secondary = parse_secondary(secondary);
  o.branch_labels = bool_option(branch_labels, "branch_labels");
  o.keep_branch = bool_option(keep_branch, "keep_branch");
  o.smooth = bool_option(smooth, "smooth");
  o.keep_subdivisions = bool_option(keep_subdivisions, "keep_subdivisions");
  o.max_subdivisions = int_option(max_subdivisions, "max_subdivisions", 0, 1000000000);

  const PoseArray poses(poses_obj, "poses");
  const Doubles start(start_obj, "start");
  // A 1-D start of the wrong length is solve_path's to refuse (invalid_input), as are its values.
  if (start.ndim() != 1) start.shape_error(fmt::format("({},) for {}", n, robot.name()));

  std::optional<PyPath> out;
  {
    py::gil_scoped_release release;
    const py::ssize_t count = poses.size();
    std::vector<Transform> targets(static_cast<std::size_t>(count));
    for (py::ssize_t i = 0; i < count; ++i) {
      TargetProblem problem;  // a non-rigid pose comes out non-finite: solve_path names it
      poses.read(i, targets[static_cast<std::size_t>(i)], problem);
    }
    Eigen::VectorXd q0(start.shape(0));
    for (py::ssize_t j = 0; j < start.shape(0); ++j) q0[j] = start(j);
    std::unique_lock lock(self.single_mutex, std::try_to_lock);
    std::optional<IkWorkspace> own;  // another thread is using the robot's
    IkWorkspace& ws = lock.owns_lock() ? self.single.get(0, [&] { return std::make_unique<IkWorkspace>(robot); })
                                       : own.emplace(robot);
    const PathResult result = solve_path(robot, targets, q0, o, ws);
    py::gil_scoped_acquire gil;
    out.emplace(result, n);
  }
  return std::move(*out);
}

py::array_t<double> line(const PyRobot& /*self*/, const py::object& start_pose, const py::object& end_pose,
                         const py::object& steps_obj) {
  const int steps = int_option(steps_obj, "steps", 1, 10000000);
  const Transform from = rigid_pose(start_pose, "start_pose"), to = rigid_pose(end_pose, "end_pose");
  py::array_t<double> out({static_cast<py::ssize_t>(steps) + 1, py::ssize_t{4}, py::ssize_t{4}});
  double* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    const std::vector<Transform> poses = line_poses(from, to, steps);
    for (std::size_t k = 0; k < poses.size(); ++k) write_pose(poses[k], o + 16 * k);
  }
  return out;
}

py::tuple branch_of_q(PyRobot& self, const py::object& q_obj) {
  const Robot& robot = self.robot;
  const auto n = static_cast<py::ssize_t>(robot.dof());
  const Doubles q(q_obj, "q");
  if (q.ndim() != 1 || q.shape(0) != n) q.shape_error(fmt::format("({},) for {}", n, robot.name()));
  Eigen::VectorXd v(n);
  for (py::ssize_t j = 0; j < n; ++j) v[j] = q(j);
  Branch b;
  {
    py::gil_scoped_release release;
    b = branch_of(robot, v);  // no shared state: any thread at once
  }
  return py::make_tuple(static_cast<int>(b.shoulder), static_cast<int>(b.elbow), static_cast<int>(b.wrist));
}

// ---------------------------------------------------------------------------------------------
// Docstrings

constexpr const char* kIkDoc =
    R"doc(ik($self, target, q0=None, *, tol=1e-06, angle_tol=1e-06, budget_ms=None, max_iterations=None, weights=None, seed=0, solver='auto', record_trace=False, **solver_options)
--

Inverse kinematics: joint values that put the tool at `target`.

target: a pose, (4, 4) base_T_tool (metres), or a pair (position (3,), quaternion (4,) as
    w, x, y, z). A quaternion within 1e-3 of unit norm is normalised; another one, a rotation
    that is not orthonormal or a bottom row other than 0 0 0 1 gives status 'invalid_input'.
q0: the start, (n,) (rad, m). None: the middle of the limits (lm, auto), q = 0 (the paper's
    methods).
tol, angle_tol: the position (m) and orientation (rad) tolerances; both must be met.
budget_ms: wall-clock budget; None: 5 ms for lm and auto, 2000 ms for the paper's methods; 0 (or
    less): no time limit (iterations only: the same result on every machine).
max_iterations: over all attempts; None: 100000 (lm, auto), 20000 (the paper's methods).
weights: (6,) weights of the error's vx vy vz wx wy wz; 0 masks a component
    (position only: [1, 1, 1, 0, 0, 0]).
seed: the random seed of the restarts (and of the parallel method's noise): the same seed, the
    same result.
solver: 'auto' (default, as the command line's: the closed form's solution nearest q0 within
    the limits where the robot's kinematic_class has one and all six weights are set, else lm:
    see Robot.ik_all), 'lm' (damped least squares with restarts), 'jacobian' (the paper's
    Algorithm 1) or 'parallel' (Algorithm 2). A closed-form answer has 0 iterations and an
    empty trace.
record_trace: keep the error after every iteration in result.trace.
**solver_options:
    lm: threads (racing restarts, default 1), race_after_us, deterministic, centring,
        max_iterations_per_attempt, stall_iterations, progress_ratio, damping_initial,
        damping_min, damping_decrease, damping_increase, damping_bias.
    auto: lm's (for its fallback); hold_joint (1-based), a joint held fixed, and hold_value
        (rad or m; default: its value in q0, else the middle of its limits). A 7-DoF arm with a
        spherical shoulder and wrist (kinematic_class 'spherical_shoulder_wrist') holds joint 1,
        2 or 3 in closed form (default 3, also without hold_joint); any other joint, and any
        joint of another robot, is held by lm (a 6-joint arm rarely reaches a full pose so).
        Or arm_angle (rad, see Robot.arm_angle) held instead of a joint. Given ones stay held:
        where the closed form has no solution within the limits, the fallback lm holds a given
        joint or hold_value, and at a given arm_angle (which lm cannot hold) the status is
        'unreachable' with q = q0 (no solution within the limits has it). ValueError for a
        joint the robot lacks, for hold_value without hold_joint on a robot of another class,
        and for arm_angle on a robot without one.
    jacobian and parallel: attenuation ('constant', 'exponential', 'error_ratio'), paper_tol (the
        paper's eps_r on the pose vector in the robot's units; 0 = tol/angle_tol), fd_step,
        alpha_min, decay, stall_iterations, respect_limits.
    parallel also: candidates (m, default 16), sigma (default 0.01), threads (default 16),
        keep_unperturbed.

Returns an IkResult: .q, .status ('converged', 'iteration_limit', 'time_limit', 'unreachable',
'non_finite', 'invalid_input'), .ok, .iterations, .attempts, .position_error (m),
.orientation_error (rad), .time_us, .within_limits, .input_error and .message (why the input was
invalid), .trace.

Never raises for the numbers in the request (NaN, inf, a non-rotation): the result says
'invalid_input' and why. Raises ValueError for a wrong shape, TypeError for an unknown solver
option. The GIL is released while it solves.)doc";

constexpr const char* kIkBatchDoc = R"doc(Solves many targets on several threads, with the GIL released.

targets: (N, 4, 4) poses, or (N, 7) rows of x y z qw qx qy qz (metres).
q0: None, one start (n,) for every target, or one per target (N, n).
threads: worker threads, the caller's included; 0: every core.
seed, first_index: target i's random seed is dhik.batch_random_seed(seed, first_index + i), so
    the results are bit-identical whatever the thread count and however a large job is cut into
    shards (give each shard the global index of its first target).
tol, angle_tol, budget_ms, max_iterations, weights, solver, **solver_options: as Robot.ik
    (a budget applies to each target; time limits are the one thing that varies from run to run).
    With solver='auto', hold_value and arm_angle also take one value per target, (N,), as in
    Robot.ik_all_batch: a dataset can sweep a 7-DoF arm's arm angle, one solution a target.

Returns a BatchResult of numpy arrays, one entry per target: q (N, n), status (N,) uint8 codes
(names in dhik.STATUS_NAMES), ok (N,) bool, iterations, attempts (N,) int32, position_error (m),
orientation_error (rad), time_us (N,) float64, within_limits (N,) bool, input_error (N,) uint8
(names in dhik.INPUT_ERROR_NAMES).

The requests are built in chunks, so a batch of millions holds no more than these arrays.
Ctrl-C stops it between chunks (KeyboardInterrupt).)doc";

constexpr const char* kIkAllDoc =
    R"doc(Every solution for `target`: in closed form where the robot's kinematic_class has one, else
the distinct solutions that seeded restarts of the lm solver find.

target: as Robot.ik: a (4, 4) pose, or a pair (position (3,), quaternion (4,) as w, x, y, z).
q0: the start, (n,): the solutions are sorted by their distance from it (and the numerical
    method starts there). None: the middle of the limits.
tol, angle_tol: the numerical method's tolerances (m, rad); the closed form verifies every
    solution to 1e-10 m and 1e-10 rad regardless.
copies: a revolute joint's 2-pi-shifted copies that fit inside its limits count as solutions
    (UR arms with +-360 deg limits: 2^6 copies of each of 8). False: one copy of each, the one
    nearest q0.
hold_joint, hold_value: a joint held fixed (1-based) and its value (rad or m; None: its value
    in q0, else the middle of its limits). kinematic_class 'spherical_shoulder_wrist' (7 joints):
    joint 1, 2 or 3 (None: 3) in closed form, the set complete for that value. Any other joint,
    and a joint of any other robot (hold_joint needed there), by the numerical method's restarts
    with the joint at the value (complete False). ValueError for a joint the robot lacks.
arm_angle: kinematic_class 'spherical_shoulder_wrist': the arm angle (rad, see Robot.arm_angle)
    held instead of a joint; the set is complete for it. Not with hold_joint or hold_value;
    ValueError on a robot without an arm angle.
max_attempts: the numerical method's most lm attempts (within max_iterations and budget_ms).
budget_ms, max_iterations, seed: the numerical method's, as Robot.ik (None: 5 ms, 100000).

Returns an IkSolutions: numpy arrays with one entry per solution, the solutions within the limits
first, each group sorted by distance from q0: q (k, n), within_limits, position_error (m),
orientation_error (rad), distance, singular, branch (k, 3) int8 (shoulder, elbow, wrist signs,
0 = none), family (k,) (which geometrically distinct solution; its 2-pi copies share it),
free_joints; and status ('converged': some solution within the limits; 'unreachable': none, the
closed form's set being complete; 'invalid_input' with input_error and message), ok, method
('closed_form' or 'numerical'), kinematic_class, complete (the set is known to be every
solution), truncated, distinct, iterations, attempts, time_us. nearest() is the index of the
solution nearest q0 within the limits, or None.

Never raises for the numbers in the request (NaN, inf, a non-rotation): status 'invalid_input'
says why. Raises ValueError for a wrong shape or an out-of-range hold_joint or max_attempts. The
GIL is released while it solves.)doc";

constexpr const char* kIkAllBatchDoc =
    R"doc(Every solution of many targets (as Robot.ik_all for each), on several threads with the GIL
released: the dataset generator's call.

targets: (N, 4, 4) poses, or (N, 7) rows of x y z qw qx qy qz (metres).
q0: None, one start (n,) for every target, or one per target (N, n).
threads: worker threads, the caller's included; 0: every core.
copies, hold_joint, max_attempts, tol, angle_tol, budget_ms, max_iterations: as Robot.ik_all.
hold_value, arm_angle: as Robot.ik_all, a number for every target or one per target (N,) (a 7-DoF
    arm's redundancy swept across a dataset); each finite (ValueError naming the entry).
seed, first_index: target i's random seed (the numerical method's) is
    dhik.batch_random_seed(seed, first_index + i), as in Robot.ik_batch.

Returns an AllBatchResult. One row per solution (M in all), target by target, each target's rows
in Robot.ik_all's order (within the limits first, each group by distance from its start): target
(M,) int64 (the row's target), q (M, n), within_limits, position_error (m), orientation_error
(rad), distance, singular, branch (M, 3) int8, family, free_joints. One entry per target (N):
offsets (N + 1,) int64 (target i's rows are offsets[i]:offsets[i + 1]), status (uint8 codes, names
in dhik.STATUS_NAMES), ok, input_error (names in dhik.INPUT_ERROR_NAMES), method (0 'closed_form',
1 'numerical', dhik.METHOD_NAMES), complete, truncated, distinct, iterations, attempts, time_us.
r.solutions(i) gives target i's rows as a dict of arrays.

The sets are solved 64 at a time with copies and 512 at a time without; UR arms with copies=True
give about 460 rows a target (their +-360 deg limits), copies=False 8 for a generic target of the
6-DoF classes. A row of a 6-joint arm takes 93 bytes: 2 million UR targets with copies=True make
about 920 million rows, some 86 GB, where copies=False makes at most 16 million (1.5 GB). Never
raises for the numbers in a target (status 'invalid_input' says why); raises
ValueError for a wrong shape. Ctrl-C stops it between chunks.)doc";

constexpr const char* kIkSolutionsDoc = R"doc(The result of Robot.ik_all: every solution of one target. SI units.

One entry (row) per solution, the solutions within the limits first, each group by distance from
the start: q (k, n) float64; within_limits (k,) bool; position_error (m), orientation_error
(rad), distance (|q - q0|) (k,) float64; singular (k,) bool: a singular configuration (the
closed form's flags: a free joint, a near-double root, a wrist's axes 4 and 6 or a planar elbow's
links within 1e-5 rad of in line, an elbow within 1e-5 of stretched or folded, a shoulder within 1e-5
of its singularity (the wrist centre near axis 1, or near the plane of axes 1 and 2 with an offset
shoulder; a UR arm's joint 1 roots near merging); and where the set is not known to be complete or the method is
numerical, a task Jacobian whose smallest singular value is below 1e-5 of its largest); branch (k, 3) int8:
the shoulder (+1 right, -1 left), elbow (+1 up, -1 down) and wrist (+1 no flip, -1 flip) signs, 0
where the class has no such branch (and for the numerical method); family (k,) int32: which geometrically
distinct solution (0-based), shared by its 2-pi copies; free_joints (k,) uint32: bit i set where
joint i (0-based) lies on a continuum of solutions (a singularity).

len(s) is k; bool(s) is s.ok (some solution within the limits); s.nearest() the index of the solution nearest the start within the limits, or None;
s.q[s.nearest()] is what Robot.ik(solver='auto') answers where the closed form applies.)doc";

constexpr const char* kPathDoc =
    R"doc(Follows `poses` continuously from `start`: each pose is solved from the previous solution (lm,
iterations only: the same path on every machine), a step larger than the maximum is split at the
middle pose (position linear, orientation slerped), recursively; where the path cannot be followed
without a jump, it stops there and says why. Never a silent jump.

poses: the waypoints, (N, 4, 4) base_T_tool (metres) or (N, 7) rows of x y z qw qx qy qz, as
    ik_batch's targets. The start's own pose is not one of them: point i is waypoint i.
start: the configuration the path starts from, (n,) (rad, m), within the limits (a continuous joint
    within +-1e6 rad: a path steps next to the start, and steps beyond lie below the resolution).
max_joint_step: the largest step of a revolute joint between points, rad; None: 5 deg.
max_prismatic_step: the same for a prismatic joint, m; None: 5e-3.
max_depth: a step is split at most this deep (2**max_depth pieces), in [0, 30].
tol, angle_tol: the position (m) and orientation (rad) tolerances of every point.
weights: (6,) weights of the error's vx vy vz wx wy wz, as Robot.ik's; 0 masks a component.
secondary: what the redundant joints do (7-DoF arms, or a masked task): 'near_start' (the solution
    nearest the previous one, kept off the limits), 'mid_limits' (drift towards the middle of the
    limits), 'manipulability' (drift away from singularities) or 'arm_angle' (7-DoF arms with
    Robot.has_arm_angle: the start's arm angle held, every pose in closed form; a closed path
    brings the arm back to its start).
branch_labels: non-redundant arms with a closed form: label every point with its branch (shoulder,
    elbow, wrist, as Robot.branch_of) and count the changes (about one ik_all per waypoint).
keep_branch: implies branch_labels; a change of branch (which a continuous path makes only
    through a singularity) stops the path there, as issue 'singularity'.
smooth: redundant arms with 'near_start': where a run of steps has grown above twice the path's
    median step (the null-space motion drifting towards a singularity), the points around it are
    solved again with the steps evened out, and kept where the largest step is smaller. False:
    every point is the solution nearest the previous one.
keep_subdivisions: every point solved is a row, the subdivisions' too, each before its waypoint:
    every row then steps at most max_joint_step from the row before, which a controller can
    execute. False: one row per waypoint, whose step from the waypoint before is larger where
    subdivisions > 0.
max_subdivisions: the most subdivisions along the whole path (subdivisions summed), in [0, 1e9]; a
    path that needs more stops with issue 'subdivision_limit' (a fine step with a deep subdivision
    can ask for 2**30 a waypoint: hours, and with keep_subdivisions more memory than the machine
    has).

Returns a PathResult: status ('complete', 'discontinuous' or 'invalid_input'), ok, one row per
waypoint reached (and per subdivision with keep_subdivisions): q (k, n), waypoint (its index) and
fraction (1 at the waypoint, in (0, 1) on the way to it), position_error, orientation_error,
max_step (the largest joint step from the previous row) and max_step_joint (0-based),
subdivisions, branch (k, 3) int8,
point_status (dhik.STATUS_NAMES codes); where it stopped: failed_index, issue ('unreachable',
'joint_limit', 'singularity', 'other_branch', 'step_too_large': the subdivisions ran out,
'subdivision_limit': more than max_subdivisions), joint
(0-based, or None) and message; branch_changes,
iterations, time_us.

A start of the wrong length or outside the limits, NaN, a pose that is no rigid transform: status
'invalid_input' and message. Raises ValueError for a wrong shape or an out-of-range option. The
GIL is released while it solves.)doc";

constexpr const char* kPathResultDoc = R"doc(The result of Robot.path. SI units.

status: 'complete' (every waypoint reached, every joint step within the maximum), 'discontinuous'
(followed up to failed_index, where it cannot go on without a jump) or 'invalid_input' (message
says what was wrong); ok is status == 'complete', and bool(p) too.

One entry (row) per waypoint reached, in order (all of them when complete; len(p) is k), and with
keep_subdivisions one per subdivision too, before its waypoint: q (k, n) float64; waypoint (k,)
int32: the waypoint the row reaches or lies before; fraction (k,) float64: where the row lies on the
tool's motion from the previous waypoint (or the start) to that one, 1 at the waypoint;
position_error (m), orientation_error (rad) (k,) float64; max_step (k,) float64: the
largest joint step from the previous point (rad or m; largest against each joint's allowed step,
max_joint_step or max_prismatic_step), max_step_joint (k,) int32 its joint
(0-based, -1 none); subdivisions (k,) int32: intermediate poses solved before the waypoint; branch
(k, 3) int8: with branch_labels, the shoulder (+1 right, -1 left), elbow (+1 up, -1 down) and wrist
(+1 no flip, -1 flip) signs (0: none, or a singular point); point_status (k,) uint8: indices into
dhik.STATUS_NAMES.

failed_index: the first waypoint that could not be reached continuously, or None; issue: why
('none', 'unreachable', 'joint_limit', 'singularity', 'other_branch', 'step_too_large',
'subdivision_limit'); joint: the joint (0-based)
it is about, or None; message; branch_changes; iterations (lm, over the whole path); time_us.)doc";

constexpr const char* kLineDoc =
    R"doc(steps + 1 poses on the straight line from start_pose to end_pose (both included): positions
evenly spaced, orientations slerped; (steps + 1, 4, 4) float64, for Robot.path.

start_pose, end_pose: as Robot.ik's target: (4, 4), or a pair (position (3,), quaternion (4,) as
    w, x, y, z). steps: >= 1. Raises ValueError for a wrong shape, steps < 1, or a pose that is no
finite rigid transform.)doc";

constexpr const char* kBranchOfDoc =
    R"doc(The branch labels of configuration q, (n,): a tuple (shoulder, elbow, wrist) of +1 / -1, as
Robot.ik_all's branch gives the solution q (shoulder +1 right, -1 left; elbow +1 up, -1 down;
wrist +1 no flip, -1 flip). 0 where the kinematic class has no such branch, where the robot has no
closed form, where q has a free joint (at a singularity, where the branches meet) or where no
closed-form solution of q's own pose matches q; a solution flagged singular only for lying near a
singularity keeps its labels. Raises ValueError when q is not (n,).)doc";

}  // namespace

void bind_solve(py::module_& m, RobotClass& robot) {
  py::tuple status_names(kLastIkStatus + 1), input_error_names(kLastInputError + 1);
  for (int i = 0; i <= kLastIkStatus; ++i)
    status_names[static_cast<std::size_t>(i)] = to_string(static_cast<IkStatus>(i));
  for (int i = 0; i <= kLastInputError; ++i)
    input_error_names[static_cast<std::size_t>(i)] = to_string(static_cast<InputError>(i));
  m.attr("STATUS_NAMES") = status_names;
  m.attr("INPUT_ERROR_NAMES") = input_error_names;
  m.attr("METHOD_NAMES") = py::make_tuple(to_string(SolveMethod::closed_form), to_string(SolveMethod::numerical));
  m.def(
      "batch_random_seed", [](std::uint64_t seed, std::uint64_t index) { return batch_random_seed(seed, index); },
      py::arg("seed"), py::arg("index"),
      "The random seed ik_batch gives the target with global index `index` (first_index + i) in a batch seeded with "
      "`seed`: robot.ik(targets[i], seed=dhik.batch_random_seed(seed, i)) solves it as ik_batch does.");

  auto ik_result =
      py::class_<PyIkResult>(m, "IkResult", "The result of Robot.ik. SI units: q in rad and m, errors in m and rad.")
          .def_property_readonly(
              "q", [](const PyIkResult& self) { return vector_array(self.r.q); },
              "The solution, (n,), or the closest configuration found (a new array on every access).")
          .def_property_readonly(
              "status", [](const PyIkResult& self) { return to_string(self.r.status); },
              "'converged', 'iteration_limit', 'time_limit', 'unreachable', 'non_finite' or 'invalid_input', as the "
              "CLI prints it.")
          .def_property_readonly(
              "status_code", [](const PyIkResult& self) { return static_cast<int>(self.r.status); },
              "The status as an index into dhik.STATUS_NAMES (as BatchResult.status).")
          .def_property_readonly(
              "ok", [](const PyIkResult& self) { return self.r.ok(); }, "status == 'converged'.")
          .def_property_readonly(
              "iterations", [](const PyIkResult& self) { return self.r.iterations; }, "Iterations over all attempts.")
          .def_property_readonly(
              "attempts", [](const PyIkResult& self) { return self.r.attempts; }, "Starts tried (1 + restarts).")
          .def_property_readonly(
              "position_error", [](const PyIkResult& self) { return self.r.position_error; },
              "|p(q) - p_target|, m, on the full pose.")
          .def_property_readonly(
              "orientation_error", [](const PyIkResult& self) { return self.r.orientation_error; },
              "The rotation angle of R_target^T R(q), rad.")
          .def_property_readonly(
              "time_us", [](const PyIkResult& self) { return self.r.time_us; },
              "Wall time of the solve inside dhik, microseconds.")
          .def_property_readonly(
              "within_limits", [](const PyIkResult& self) { return self.r.within_limits; },
              "q lies within the joint limits, to 1e-10 (rad or m): robot.within_limits(q, 1e-10) agrees (the "
              "paper's methods may leave them).")
          .def_property_readonly(
              "input_error", [](const PyIkResult& self) { return to_string(self.r.input_error); },
              "With status 'invalid_input': which part of the request was wrong (dhik.INPUT_ERROR_NAMES); else 'none'.")
          .def_property_readonly(
              "message", [](const PyIkResult& self) { return std::string(self.r.message()); },
              "With status 'invalid_input': what was wrong; else ''.")
          .def_property_readonly("trace", &trace_dict,
                                 "With record_trace=True: a dict of (iterations,) arrays 'iteration', 'position_error' "
                                 "(m), 'orientation_error' (rad), 'alpha' (attenuation, or LM's damping); else None.")
          .def("__bool__", [](const PyIkResult& self) { return self.r.ok(); })
          .def("__repr__", &result_repr);
  bind_state(
      m, ik_result, "IkResult", "Robot.ik returns one",
      [](const PyIkResult& self) {
        const IkResult& r = self.r;
        py::list trace;
        for (const TraceRow& row : r.trace)
          trace.append(py::make_tuple(row.iteration, row.position_error, row.orientation_error, row.alpha));
        return py::make_tuple(static_cast<int>(r.status), vector_array(r.q), r.iterations, r.attempts, r.position_error,
                              r.orientation_error, r.time_us, r.within_limits, static_cast<int>(r.input_error),
                              std::string(r.message()), self.traced, trace);
      },
      [](const py::tuple& t) {
        if (t.size() != 12) throw py::value_error("not the state of a pickled dhik.IkResult");
        PyIkResult out;
        IkResult& r = out.r;
        const Doubles q(t[1], "q");
        if (q.ndim() != 1 || q.shape(0) > static_cast<py::ssize_t>(kMaxJoints)) q.shape_error("(n,)");
        r.q.resize(q.shape(0));
        for (py::ssize_t j = 0; j < q.shape(0); ++j) r.q[j] = q(j);
        r.iterations = t[2].cast<int>();
        r.attempts = t[3].cast<int>();
        r.position_error = t[4].cast<double>();
        r.orientation_error = t[5].cast<double>();
        r.time_us = t[6].cast<double>();
        r.within_limits = t[7].cast<bool>();
        const int input = std::clamp(t[8].cast<int>(), 0, kLastInputError);
        if (input != 0) r.set_invalid(static_cast<InputError>(input), t[9].cast<std::string>());
        r.status = static_cast<IkStatus>(std::clamp(t[0].cast<int>(), 0, kLastIkStatus));
        out.traced = t[10].cast<bool>();
        for (const py::handle row : t[11].cast<py::list>()) {
          const auto v = row.cast<py::tuple>();
          r.trace.push_back({v[0].cast<int>(), v[1].cast<double>(), v[2].cast<double>(), v[3].cast<double>()});
        }
        return out;
      });

  auto batch_result =
      py::class_<BatchResult>(m, "BatchResult", R"doc(The result of Robot.ik_batch: numpy arrays, one entry per target.

q (N, n) float64; status (N,) uint8, names in dhik.STATUS_NAMES (0 = 'converged'); ok (N,) bool;
iterations, attempts (N,) int32; position_error (m), orientation_error (rad), time_us (N,)
float64; within_limits (N,) bool (to 1e-10, as robot.within_limits(q, 1e-10)); input_error (N,) uint8, names in dhik.INPUT_ERROR_NAMES.)doc")
          .def_readonly("q", &BatchResult::q, "(N, n): the solutions, or the closest configurations found.")
          .def_readonly("status", &BatchResult::status, "(N,) uint8: indices into dhik.STATUS_NAMES.")
          .def_readonly("ok", &BatchResult::ok, "(N,) bool: status == 0 ('converged').")
          .def_readonly("iterations", &BatchResult::iterations, "(N,) int32: iterations over all attempts.")
          .def_readonly("attempts", &BatchResult::attempts, "(N,) int32: starts tried.")
          .def_readonly("position_error", &BatchResult::position_error, "(N,) float64, m.")
          .def_readonly("orientation_error", &BatchResult::orientation_error, "(N,) float64, rad.")
          .def_readonly("time_us", &BatchResult::time_us, "(N,) float64: each solve's wall time, microseconds.")
          .def_readonly("within_limits", &BatchResult::within_limits, "(N,) bool.")
          .def_readonly("input_error", &BatchResult::input_error,
                        "(N,) uint8: indices into dhik.INPUT_ERROR_NAMES (0 = 'none').")
          .def("__len__", [](const BatchResult& self) { return self.status.size(); })
          .def("__repr__", [](const BatchResult& self) {
            py::ssize_t ok = 0;
            for (py::ssize_t i = 0; i < self.ok.size(); ++i) ok += self.ok.data()[i] ? 1 : 0;
            return fmt::format("BatchResult({} targets, {} converged)", self.ok.size(), ok);
          });
  bind_state(m, batch_result, "BatchResult", "Robot.ik_batch returns one", &BatchResult::state,
             &BatchResult::from_state);

  auto solutions_class =
      py::class_<PySolutions>(m, "IkSolutions", kIkSolutionsDoc)
          .def_readonly("q", &PySolutions::q, "(k, n) float64: the solutions (rad, m).")
          .def_readonly(
              "within_limits", &PySolutions::within_limits,
              "(k,) bool: every joint within its limits, to 1e-10 (rad or m): robot.within_limits(q, 1e-10) agrees.")
          .def_readonly("position_error", &PySolutions::position_error, "(k,) float64, m, of the full pose.")
          .def_readonly("orientation_error", &PySolutions::orientation_error, "(k,) float64, rad, of the full pose.")
          .def_readonly("distance", &PySolutions::distance,
                        "(k,) float64: |q - q0| (Euclidean, SI), ascending within each group (within the limits, then "
                        "outside).")
          .def_readonly(
              "singular", &PySolutions::singular,
              "(k,) bool: a singular configuration (stretched or folded elbow, wrist axes 4 and 6 in line, the "
              "wrist point on axis 1).")
          .def_readonly(
              "branch", &PySolutions::branch,
              "(k, 3) int8: shoulder (+1 right, -1 left), elbow (+1 up, -1 down), wrist (+1 no flip, -1 flip); "
              "0: the class has no such branch.")
          .def_readonly(
              "family", &PySolutions::family,
              "(k,) int32: which geometrically distinct solution this is (0-based); its 2-pi copies share it.")
          .def_readonly(
              "free_joints", &PySolutions::free_joints,
              "(k,) uint32: bit i set where joint i (0-based) lies on a continuum of solutions; q holds those "
              "joints at their start values.")
          .def_property_readonly(
              "status", [](const PySolutions& self) { return to_string(self.status); },
              "'converged' (a solution within the limits), 'unreachable' (none), or, from the numerical method "
              "when it found none, lm's status ('iteration_limit', 'time_limit', 'non_finite'); 'invalid_input' with "
              "input_error and message.")
          .def_property_readonly(
              "ok", [](const PySolutions& self) { return self.ok(); }, "status == 'converged'.")
          .def_property_readonly(
              "input_error", [](const PySolutions& self) { return to_string(self.input_error); },
              "With status 'invalid_input': which part of the request was wrong (dhik.INPUT_ERROR_NAMES); else 'none'.")
          .def_property_readonly(
              "message", [](const PySolutions& self) { return self.message; },
              "With status 'invalid_input': what was wrong; else ''.")
          .def_property_readonly(
              "method", [](const PySolutions& self) { return to_string(self.method); },
              "'closed_form' (the class's closed form: the set is complete) or 'numerical' (seeded lm restarts: the "
              "set is what was found).")
          .def_property_readonly(
              "kinematic_class", [](const PySolutions& self) { return to_string(self.kinematic_class); },
              "The robot's class, as Robot.kinematic_class.")
          .def_property_readonly(
              "complete", [](const PySolutions& self) { return self.complete; },
              "The set is known to be every solution (the closed form, no candidate at the edge of the workspace left "
              "unverified, nothing truncated). False for the numerical method.")
          .def_property_readonly(
              "truncated", [](const PySolutions& self) { return self.truncated; },
              "The capacity (1024) was too small: the copies nearest the start were kept.")
          .def_property_readonly(
              "distinct", [](const PySolutions& self) { return self.distinct; },
              "Geometrically distinct solutions, before 2-pi copies (at most 8 for the 6-DoF classes, except near a "
              "singularity).")
          .def_property_readonly(
              "iterations", [](const PySolutions& self) { return self.iterations; },
              "The numerical method: lm iterations over all attempts (0 for the closed form).")
          .def_property_readonly(
              "attempts", [](const PySolutions& self) { return self.attempts; },
              "The numerical method: attempts (starts) run (0 for the closed form).")
          .def_property_readonly(
              "time_us", [](const PySolutions& self) { return self.time_us; },
              "Wall time of the solve inside dhik, microseconds.")
          .def("nearest", &PySolutions::nearest,
               "The index of the solution nearest the start within the limits (0: they come first), or None when no "
               "solution is within the limits.")
          .def("__len__", &PySolutions::size)
          .def("__bool__", &PySolutions::ok)
          .def("__repr__", &PySolutions::repr);
  bind_state(m, solutions_class, "IkSolutions", "Robot.ik_all returns one", &PySolutions::state,
             &PySolutions::from_state);

  auto all_batch_class =
      py::class_<AllBatchResult>(m, "AllBatchResult",
                                 R"doc(The result of Robot.ik_all_batch: every solution of every target.

Per solution (M rows, target by target): target (M,) int64, q (M, n) float64, within_limits (M,)
bool, position_error (m), orientation_error (rad), distance (M,) float64, singular (M,) bool,
branch (M, 3) int8, family (M,) int32, free_joints (M,) uint32. Per target (N): offsets (N + 1,)
int64, status, input_error, method (N,) uint8 codes (dhik.STATUS_NAMES, dhik.INPUT_ERROR_NAMES,
dhik.METHOD_NAMES), ok, complete, truncated (N,) bool, distinct, iterations, attempts (N,) int32,
time_us (N,) float64. len(r) is N.)doc")
          .def_readonly("target", &AllBatchResult::target, "(M,) int64: the target of each row.")
          .def_readonly("q", &AllBatchResult::q, "(M, n) float64: the solutions (rad, m).")
          .def_readonly("within_limits", &AllBatchResult::within_limits, "(M,) bool.")
          .def_readonly("position_error", &AllBatchResult::position_error, "(M,) float64, m, of the full pose.")
          .def_readonly("orientation_error", &AllBatchResult::orientation_error, "(M,) float64, rad, of the full pose.")
          .def_readonly("distance", &AllBatchResult::distance, "(M,) float64: |q - q0| of the row's target's start.")
          .def_readonly("singular", &AllBatchResult::singular, "(M,) bool.")
          .def_readonly("branch", &AllBatchResult::branch, "(M, 3) int8: shoulder, elbow, wrist signs (0: none).")
          .def_readonly("family", &AllBatchResult::family,
                        "(M,) int32: the geometrically distinct solution, per target.")
          .def_readonly("free_joints", &AllBatchResult::free_joints, "(M,) uint32: bit i where joint i is free.")
          .def_readonly("offsets", &AllBatchResult::offsets,
                        "(N + 1,) int64: target i's rows are offsets[i]:offsets[i+1].")
          .def_readonly("status", &AllBatchResult::status, "(N,) uint8: indices into dhik.STATUS_NAMES.")
          .def_readonly("input_error", &AllBatchResult::input_error, "(N,) uint8: indices into dhik.INPUT_ERROR_NAMES.")
          .def_readonly("method", &AllBatchResult::method, "(N,) uint8: indices into dhik.METHOD_NAMES.")
          .def_readonly("ok", &AllBatchResult::ok, "(N,) bool: some solution within the limits.")
          .def_readonly("complete", &AllBatchResult::complete, "(N,) bool: the set is known to be every solution.")
          .def_readonly("truncated", &AllBatchResult::truncated, "(N,) bool: the set's capacity (1024) was too small.")
          .def_readonly("distinct", &AllBatchResult::distinct, "(N,) int32: distinct solutions before 2-pi copies.")
          .def_readonly("iterations", &AllBatchResult::iterations, "(N,) int32: the numerical method's iterations.")
          .def_readonly("attempts", &AllBatchResult::attempts, "(N,) int32: the numerical method's attempts.")
          .def_readonly("time_us", &AllBatchResult::time_us, "(N,) float64: each target's solve, microseconds.")
          .def(
              "solutions",
              [](const AllBatchResult& self, py::ssize_t i) {
                const py::ssize_t count = self.targets();
                if (i < -count || i >= count)
                  throw py::index_error(fmt::format("target {} out of range for {} targets", i, count));
                if (i < 0) i += count;
                const py::slice rows(self.offsets.at(i), self.offsets.at(i + 1), 1);
                py::dict d;
                for (const char* name : {"q", "within_limits", "position_error", "orientation_error", "distance",
                                         "singular", "branch", "family", "free_joints"})
                  d[name] = py::cast(self).attr(name)[rows];
                return d;
              },
              py::arg("i"), "Target i's rows: a dict of the per-solution arrays, sliced (views).")
          .def("__len__", &AllBatchResult::targets)
          .def("__repr__", [](const AllBatchResult& self) {
            py::ssize_t ok = 0;
            for (py::ssize_t i = 0; i < self.ok.size(); ++i) ok += self.ok.data()[i] ? 1 : 0;
            return fmt::format("AllBatchResult({} targets, {} with a solution within the limits, {} solutions)",
                               self.targets(), ok, self.target.size());
          });
  bind_state(m, all_batch_class, "AllBatchResult", "Robot.ik_all_batch returns one", &AllBatchResult::state,
             &AllBatchResult::from_state);

  auto path_class =
      py::class_<PyPath>(m, "PathResult", kPathResultDoc)
          .def_readonly("q", &PyPath::q,
                        "(k, n) float64: the points reached, one per waypoint (and per subdivision with "
                        "keep_subdivisions) (rad, m).")
          .def_readonly("waypoint", &PyPath::waypoint, "(k,) int32: the waypoint each row reaches or lies before.")
          .def_readonly("fraction", &PyPath::fraction,
                        "(k,) float64: where the row lies on the tool's motion from the previous waypoint (or the "
                        "start) to its own: 1 at the waypoint, in (0, 1) at a subdivision.")
          .def_readonly("position_error", &PyPath::position_error, "(k,) float64, m.")
          .def_readonly("orientation_error", &PyPath::orientation_error, "(k,) float64, rad.")
          .def_readonly(
              "max_step", &PyPath::max_step,
              "(k,) float64: the largest joint step from the previous point (the start for the first), rad or "
              "m: largest against the joint's allowed step (max_joint_step, max_prismatic_step).")
          .def_readonly("max_step_joint", &PyPath::max_step_joint, "(k,) int32: max_step's joint (0-based), -1 none.")
          .def_readonly("subdivisions", &PyPath::subdivisions,
                        "(k,) int32: intermediate poses solved between the previous waypoint and this one (0 at a "
                        "subdivision).")
          .def_readonly("branch", &PyPath::branch,
                        "(k, 3) int8: with branch_labels, shoulder (+1 right, -1 left), elbow (+1 up, -1 down), wrist "
                        "(+1 no flip, -1 flip); 0: none, or a singular point.")
          .def_readonly("point_status", &PyPath::point_status,
                        "(k,) uint8: each point's solve, indices into dhik.STATUS_NAMES.")
          .def_property_readonly(
              "status", [](const PyPath& self) { return to_string(self.status); },
              "'complete', 'discontinuous' (followed up to failed_index) or 'invalid_input' (message says why).")
          .def_property_readonly(
              "ok", [](const PyPath& self) { return self.ok(); }, "status == 'complete'.")
          .def_property_readonly(
              "failed_index", [](const PyPath& self) { return PyPath::index_or_none(self.failed_index); },
              "The first waypoint (0-based) that could not be reached continuously, or None.")
          .def_property_readonly(
              "issue", [](const PyPath& self) { return to_string(self.issue); },
              "Why the path stopped: 'none', 'unreachable', 'joint_limit', 'singularity', 'other_branch' or "
              "'step_too_large' (larger than max_joint_step and the subdivisions, max_depth, ran out) or "
              "'subdivision_limit' (more subdivisions than max_subdivisions).")
          .def_property_readonly(
              "joint", [](const PyPath& self) { return PyPath::index_or_none(self.joint); },
              "The joint (0-based) the issue is about, or None.")
          .def_property_readonly(
              "message", [](const PyPath& self) { return self.message; },
              "Why the path stopped or the input was invalid; else ''.")
          .def_property_readonly(
              "branch_changes", [](const PyPath& self) { return self.branch_changes; },
              "With branch_labels: how many times a label changed between labelled points (0 without).")
          .def_property_readonly(
              "iterations", [](const PyPath& self) { return self.iterations; }, "lm iterations over the whole path.")
          .def_property_readonly(
              "time_us", [](const PyPath& self) { return self.time_us; },
              "Wall time of the solve inside dhik, microseconds.")
          .def("__len__", &PyPath::size)
          .def("__bool__", &PyPath::ok)
          .def("__repr__", &PyPath::repr);
  bind_state(m, path_class, "PathResult", "Robot.path returns one", &PyPath::state, &PyPath::from_state);

  for (std::size_t i = 0; i < kIkNames.size(); ++i) ik_names[i] = PyUnicode_InternFromString(kIkNames[i]);
  static PyMethodDef ik_method = {"ik", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&ik_fastcall)),
                                  METH_FASTCALL | METH_KEYWORDS, kIkDoc};
  robot.attr("ik") =
      py::reinterpret_steal<py::object>(PyDescr_NewMethod(reinterpret_cast<PyTypeObject*>(robot.ptr()), &ik_method));
  robot.def("ik_batch", &ik_batch, py::arg("targets"), py::arg("q0") = py::none(), py::kw_only(),
            py::arg("threads") = 0, py::arg("seed") = 0, py::arg("first_index") = 0, py::arg("tol") = 1e-6,
            py::arg("angle_tol") = 1e-6, py::arg("budget_ms") = py::none(), py::arg("max_iterations") = py::none(),
            py::arg("weights") = py::none(), py::arg("solver") = "auto", kIkBatchDoc);
  robot.def("ik_all", &ik_all, py::arg("target"), py::arg("q0") = py::none(), py::kw_only(), py::arg("tol") = 1e-6,
            py::arg("angle_tol") = 1e-6, py::arg("copies") = true, py::arg("hold_joint") = py::none(),
            py::arg("hold_value") = py::none(), py::arg("arm_angle") = py::none(), py::arg("max_attempts") = 50,
            py::arg("budget_ms") = py::none(), py::arg("max_iterations") = py::none(), py::arg("seed") = 0, kIkAllDoc);
  robot.def("ik_all_batch", &ik_all_batch, py::arg("targets"), py::arg("q0") = py::none(), py::kw_only(),
            py::arg("threads") = 0, py::arg("tol") = 1e-6, py::arg("angle_tol") = 1e-6, py::arg("copies") = true,
            py::arg("hold_joint") = py::none(), py::arg("hold_value") = py::none(), py::arg("arm_angle") = py::none(),
            py::arg("max_attempts") = 50, py::arg("budget_ms") = py::none(), py::arg("max_iterations") = py::none(),
            py::arg("seed") = 0, py::arg("first_index") = 0, kIkAllBatchDoc);
  robot.def("path", &path, py::arg("poses"), py::arg("start"), py::kw_only(), py::arg("max_joint_step") = py::none(),
            py::arg("max_prismatic_step") = py::none(), py::arg("max_depth") = 8, py::arg("tol") = 1e-6,
            py::arg("angle_tol") = 1e-6, py::arg("weights") = py::none(), py::arg("secondary") = "near_start",
            py::arg("branch_labels") = false, py::arg("keep_branch") = false, py::arg("smooth") = true,
            py::arg("keep_subdivisions") = false, py::arg("max_subdivisions") = 1000000, kPathDoc);
  robot.def("line", &line, py::arg("start_pose"), py::arg("end_pose"), py::arg("steps"), kLineDoc);
  robot.def("branch_of", &branch_of_q, py::arg("q"), kBranchOfDoc);
}

}  // namespace dhik::python
