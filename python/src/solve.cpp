// Robot.ik and Robot.ik_batch: arguments checked and converted while holding the GIL, then the
// solve runs without it; results as IkResult / BatchResult with numpy arrays.
#include <fmt/format.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string_view>

#include "arrays.hpp"
#include "bindings.hpp"

namespace dhik::python {
namespace {

// ---------------------------------------------------------------------------------------------
// Solver choice and options: the CLI's --solver and its options, checked here (the solvers trust them).

enum class Kind { lm, jacobian, parallel };

struct SolverSpec {
  Kind kind = Kind::lm;
  LmOptions lm;
  ParallelOptions parallel;  ///< .paper is Algorithm 1's options too
};

const char* kind_name(Kind k) { return k == Kind::lm ? "lm" : k == Kind::jacobian ? "jacobian" : "parallel"; }

Kind parse_kind(std::string_view name) {
  if (name == "lm") return Kind::lm;
  if (name == "jacobian") return Kind::jacobian;
  if (name == "parallel") return Kind::parallel;
  throw py::value_error(fmt::format("solver must be 'lm', 'jacobian' or 'parallel', got '{}'", name));
}

/// A Python number as a double; TypeError naming the argument otherwise (str is no number here).
double number_arg(const py::handle& v, const char* name) {
  if (!py::isinstance<py::str>(v) && !py::isinstance<py::bytes>(v)) {
    try {
      return v.cast<double>();
    } catch (const py::cast_error&) {
    }
  }
  throw py::type_error(fmt::format("{} must be a number, got {}", name, py::repr(v).cast<std::string>()));
}

/// A Python integer (or anything with __index__), saturated to the long long range.
long long integer_arg(const py::handle& v, const char* name) {
  if (py::isinstance<py::bool_>(v) || !PyIndex_Check(v.ptr()))
    throw py::type_error(fmt::format("{} must be an integer, got {}", name, py::repr(v).cast<std::string>()));
  const auto index = py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr()));
  if (!index) throw py::error_already_set();
  int overflow = 0;
  const long long x = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (overflow != 0)
    return overflow > 0 ? std::numeric_limits<long long>::max() : std::numeric_limits<long long>::min();
  return x;
}

double real_option(const py::handle& v, const char* name, double lo, double hi, bool lo_open = false) {
  const double x = number_arg(v, name);
  if (!(lo_open ? x > lo : x >= lo) || !(x <= hi))
    throw py::value_error(fmt::format("{} must be in {}{:g}, {:g}], got {:g}", name, lo_open ? "(" : "[", lo, hi, x));
  return x;
}

int int_option(const py::handle& v, const char* name, long long lo, long long hi) {
  const long long x = integer_arg(v, name);
  if (x < lo || x > hi) throw py::value_error(fmt::format("{} must be in [{}, {}], got {}", name, lo, hi, x));
  return static_cast<int>(x);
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
    const bool known = spec.kind == Kind::lm         ? set_lm_option(spec.lm, k, value)
                       : spec.kind == Kind::jacobian ? set_paper_option(spec.parallel.paper, k, value)
                                                     : set_parallel_option(spec.parallel, k, value);
    if (!known)
      throw py::type_error(
          fmt::format("{}() got an unexpected keyword argument '{}' (solver '{}' takes: {}{}{})", function, k,
                      kind_name(spec.kind), spec.kind == Kind::lm ? kLmOptions : kPaperOptions,
                      spec.kind == Kind::parallel ? ", " : "", spec.kind == Kind::parallel ? kParallelOptions : ""));
  }
  return spec;
}

/// Calls f(solver) with the solver the spec describes, made on the stack (no allocation).
template <class F>
decltype(auto) with_solver(const SolverSpec& spec, F&& f) {
  switch (spec.kind) {
    case Kind::jacobian:
      return f(JacobianSolver(spec.parallel.paper));
    case Kind::parallel:
      return f(ParallelSolver(spec.parallel));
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
  const bool paper = kind != Kind::lm;
  // As the CLI: 5 ms for lm, 2 s for the paper's methods; 0: no time limit.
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

/// After the solve: the reason for a target that was no rigid transform.
void report_problem(const TargetProblem& p, IkResult& r) {
  if (!p.bad) return;
  r.set_invalid(InputError::target_not_rotation,
                p.quaternion
                    ? fmt::format("the target's quaternion (w, x, y, z) has norm {:.6g}; it must be within {:g} "
                                  "of 1",
                                  p.value, kQuaternionNormTolerance)
                    : fmt::format("the target's bottom row is not 0 0 0 1 (off by {:.3g})", p.value));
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
  std::string_view solver = "lm";
  bool record_trace = false;
  py::handle options;  ///< the other keyword arguments (a dict), or null
};

PyIkResult ik(PyRobot& self, const IkArgs& a) {
  const Robot& robot = self.robot;
  const SolverSpec spec = parse_solver(a.solver, a.options, "ik");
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

std::uint64_t seed_arg(const py::handle& v, const char* name) {
  const long long x = integer_arg(v, name);
  if (x < 0 || x == std::numeric_limits<long long>::max()) {
    // Beyond long long's range (or negative): ask Python for the unsigned value.
    const auto index = py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr()));
    const unsigned long long u = index ? PyLong_AsUnsignedLongLong(index.ptr()) : 0;
    if (!index || PyErr_Occurred()) {
      PyErr_Clear();
      throw py::value_error(
          fmt::format("{} must be an integer in [0, 2**64), got {}", name, py::repr(v).cast<std::string>()));
    }
    return u;
  }
  return static_cast<std::uint64_t>(x);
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
      if (!PyUnicode_Check(value[8])) throw py::type_error("solver must be a str: 'lm', 'jacobian' or 'parallel'");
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

// Requests built and solved this many at a time, so that a batch of millions holds no more than
// its input and output arrays; each chunk runs on all the batch's threads.
constexpr std::size_t kChunk = 8192;

BatchResult ik_batch(PyRobot& self, const py::object& targets_obj, const py::object& q0_obj, int threads,
                     const py::object& seed_obj, const py::object& first_index_obj, double tol, double angle_tol,
                     const py::object& budget_ms, const py::object& max_iterations, const py::object& weights,
                     std::string_view solver, const py::kwargs& options) {
  const std::uint64_t seed = seed_arg(seed_obj, "seed"), first_index = seed_arg(first_index_obj, "first_index");
  const Robot& robot = self.robot;
  const auto n = static_cast<py::ssize_t>(robot.dof());
  SolverSpec spec = parse_solver(solver, options, "ik_batch");
  spec.lm.threads = 1;  // the batch's threads are spread across the targets
  spec.parallel.threads = 1;
  if (threads < 0 || threads > 256) throw py::value_error(fmt::format("threads must be in [0, 256], got {}", threads));
  const IkRequest base = base_request({tol, angle_tol, budget_ms, max_iterations, weights, seed}, spec.kind);

  const Doubles targets(targets_obj, "targets");
  const bool matrices = targets.ndim() == 3 && targets.shape(1) == 4 && targets.shape(2) == 4;
  if (!matrices && !(targets.ndim() == 2 && targets.shape(1) == 7))
    targets.shape_error("(N, 4, 4) or (N, 7) (x y z qw qx qy qz)");
  const py::ssize_t count = targets.shape(0);
  std::optional<Doubles> q0;
  bool q0_per_target = false;
  if (!q0_obj.is_none()) {
    q0.emplace(q0_obj, "q0");
    q0_per_target = q0->ndim() == 2 && q0->shape(0) == count && q0->shape(1) == n;
    if (!q0_per_target && !(q0->ndim() == 1 && q0->shape(0) == n))
      q0->shape_error(fmt::format("({},) or ({}, {}) for {} and {} targets", n, count, n, robot.name(), count));
  }

  BatchResult result(count, n);
  const BatchResult::Out out = result.out(n);
  const std::size_t chunk = std::min<std::size_t>(kChunk, static_cast<std::size_t>(count));
  {
    py::gil_scoped_release release;
    std::vector<IkRequest> requests(chunk, base);
    std::vector<IkResult> results(chunk);
    std::vector<TargetProblem> problems(chunk);
    if (q0)
      for (IkRequest& r : requests) r.start.resize(n);
    std::unique_lock lock(self.batch_mutex, std::try_to_lock);
    std::unique_ptr<BatchSolver> own;  // another thread is using the robot's
    auto make = [&] { return std::make_unique<BatchSolver>(robot, BatchOptions{threads, {}}); };
    BatchSolver& runner = lock.owns_lock() ? self.batch.get(threads, make) : *(own = make());
    with_solver(spec, [&](const Solver& s) {
      for (std::size_t begin = 0; begin < static_cast<std::size_t>(count); begin += chunk) {
        const std::size_t len = std::min(chunk, static_cast<std::size_t>(count) - begin);
        for (std::size_t k = 0; k < len; ++k) {
          const auto i = static_cast<py::ssize_t>(begin + k);
          IkRequest& req = requests[k];
          problems[k] = {};
          if (matrices) {
            pose_from_matrix([&](int r, int c) { return targets(i, r, c); }, req.target, problems[k]);
          } else {
            double v[7];
            for (int c = 0; c < 7; ++c) v[c] = targets(i, c);
            pose_from_xyz_quaternion(v, req.target, problems[k]);
          }
          if (q0)
            for (py::ssize_t j = 0; j < n; ++j) req.start[j] = q0_per_target ? (*q0)(i, j) : (*q0)(j);
          req.random_seed = batch_random_seed(seed, first_index + begin + k);
        }
        runner.solve(s, std::span(requests.data(), len), std::span(results.data(), len));
        for (std::size_t k = 0; k < len; ++k) {
          report_problem(problems[k], results[k]);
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
// Docstrings

constexpr const char* kIkDoc =
    R"doc(ik($self, target, q0=None, *, tol=1e-06, angle_tol=1e-06, budget_ms=None, max_iterations=None, weights=None, seed=0, solver='lm', record_trace=False, **solver_options)
--

Inverse kinematics: joint values that put the tool at `target`.

target: a pose, (4, 4) base_T_tool (metres), or a pair (position (3,), quaternion (4,) as
    w, x, y, z). A quaternion within 1e-3 of unit norm is normalised; another one, a rotation
    that is not orthonormal or a bottom row other than 0 0 0 1 gives status 'invalid_input'.
q0: the start, (n,) (rad, m). None: the middle of the limits (lm), q = 0 (the paper's methods).
tol, angle_tol: the position (m) and orientation (rad) tolerances; both must be met.
budget_ms: wall-clock budget; None: 5 ms for lm, 2000 ms for the paper's methods; 0: no time
    limit (iterations only: the same result on every machine).
max_iterations: over all attempts; None: 100000 (lm), 20000 (the paper's methods).
weights: (6,) weights of the error's vx vy vz wx wy wz; 0 masks a component
    (position only: [1, 1, 1, 0, 0, 0]).
seed: the random seed of the restarts (and of the parallel method's noise): the same seed, the
    same result.
solver: 'lm' (default: damped least squares with restarts), 'jacobian' (the paper's Algorithm 1)
    or 'parallel' (Algorithm 2).
record_trace: keep the error after every iteration in result.trace.
**solver_options:
    lm: threads (racing restarts, default 1), race_after_us, deterministic, centring,
        max_iterations_per_attempt, stall_iterations, progress_ratio, damping_initial,
        damping_min, damping_decrease, damping_increase, damping_bias.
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

Returns a BatchResult of numpy arrays, one entry per target: q (N, n), status (N,) uint8 codes
(names in dhik.STATUS_NAMES), ok (N,) bool, iterations, attempts (N,) int32, position_error (m),
orientation_error (rad), time_us (N,) float64, within_limits (N,) bool, input_error (N,) uint8
(names in dhik.INPUT_ERROR_NAMES).

The requests are built in chunks, so a batch of millions holds no more than these arrays.
Ctrl-C stops it between chunks (KeyboardInterrupt).)doc";

}  // namespace

void bind_solve(py::module_& m, RobotClass& robot) {
  py::tuple status_names(6), input_error_names(10);
  for (int i = 0; i < 6; ++i) status_names[static_cast<std::size_t>(i)] = to_string(static_cast<IkStatus>(i));
  for (int i = 0; i < 10; ++i) input_error_names[static_cast<std::size_t>(i)] = to_string(static_cast<InputError>(i));
  m.attr("STATUS_NAMES") = status_names;
  m.attr("INPUT_ERROR_NAMES") = input_error_names;
  m.def(
      "batch_random_seed", [](std::uint64_t seed, std::uint64_t index) { return batch_random_seed(seed, index); },
      py::arg("seed"), py::arg("index"),
      "The random seed ik_batch gives the target with global index `index` (first_index + i) in a batch seeded with "
      "`seed`: robot.ik(targets[i], seed=dhik.batch_random_seed(seed, i)) solves it as ik_batch does.");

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
          "q lies within the joint limits (the paper's methods may leave them).")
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
      .def("__repr__", &result_repr)
      .def(py::pickle(
          [](const PyIkResult& self) {
            const IkResult& r = self.r;
            py::list trace;
            for (const TraceRow& row : r.trace)
              trace.append(py::make_tuple(row.iteration, row.position_error, row.orientation_error, row.alpha));
            return py::make_tuple(static_cast<int>(r.status), vector_array(r.q), r.iterations, r.attempts,
                                  r.position_error, r.orientation_error, r.time_us, r.within_limits,
                                  static_cast<int>(r.input_error), std::string(r.message()), self.traced, trace);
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
            const int input = std::clamp(t[8].cast<int>(), 0, 9);
            if (input != 0) r.set_invalid(static_cast<InputError>(input), t[9].cast<std::string>());
            r.status = static_cast<IkStatus>(std::clamp(t[0].cast<int>(), 0, 5));
            out.traced = t[10].cast<bool>();
            for (const py::handle row : t[11].cast<py::list>()) {
              const auto v = row.cast<py::tuple>();
              r.trace.push_back({v[0].cast<int>(), v[1].cast<double>(), v[2].cast<double>(), v[3].cast<double>()});
            }
            return out;
          }));

  py::class_<BatchResult>(m, "BatchResult", R"doc(The result of Robot.ik_batch: numpy arrays, one entry per target.

q (N, n) float64; status (N,) uint8, names in dhik.STATUS_NAMES (0 = 'converged'); ok (N,) bool;
iterations, attempts (N,) int32; position_error (m), orientation_error (rad), time_us (N,)
float64; within_limits (N,) bool; input_error (N,) uint8, names in dhik.INPUT_ERROR_NAMES.)doc")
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
      .def("__repr__",
           [](const BatchResult& self) {
             py::ssize_t ok = 0;
             for (py::ssize_t i = 0; i < self.ok.size(); ++i) ok += self.ok.data()[i] ? 1 : 0;
             return fmt::format("BatchResult({} targets, {} converged)", self.ok.size(), ok);
           })
      .def(py::pickle([](const BatchResult& self) { return self.state(); }, &BatchResult::from_state));

  for (std::size_t i = 0; i < kIkNames.size(); ++i) ik_names[i] = PyUnicode_InternFromString(kIkNames[i]);
  static PyMethodDef ik_method = {"ik", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&ik_fastcall)),
                                  METH_FASTCALL | METH_KEYWORDS, kIkDoc};
  robot.attr("ik") =
      py::reinterpret_steal<py::object>(PyDescr_NewMethod(reinterpret_cast<PyTypeObject*>(robot.ptr()), &ik_method));
  robot.def("ik_batch", &ik_batch, py::arg("targets"), py::arg("q0") = py::none(), py::kw_only(),
            py::arg("threads") = 0, py::arg("seed") = 0, py::arg("first_index") = 0, py::arg("tol") = 1e-6,
            py::arg("angle_tol") = 1e-6, py::arg("budget_ms") = py::none(), py::arg("max_iterations") = py::none(),
            py::arg("weights") = py::none(), py::arg("solver") = "lm", kIkBatchDoc);
}

}  // namespace dhik::python
