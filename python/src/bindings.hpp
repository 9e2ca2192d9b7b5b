#pragma once
// Shared by the binding sources: the Python-side robot (the model and the buffers reused across
// calls) and the functions that add each part of the module.

#include <pybind11/pybind11.h>

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "dhik/dhik.hpp"

namespace dhik::python {

namespace py = pybind11;

/// Counts fork()s: a child inherits the parent's cached workspaces and batch runners, but not their
/// helper threads, so a cache made before the last fork is abandoned (never used, never destroyed:
/// its threads do not exist in this process) and a new one is made.
std::uint64_t fork_generation() noexcept;

/// What a cache holds, and the fork generation it was made in.
template <class T>
struct Cached {
  std::unique_ptr<T> object;
  std::uint64_t generation = 0;
  int key = 0;  ///< what the object was made for (BatchSolver: its thread count)

  /// The cached object for `key`, made by make() when there is none, it was made for another key,
  /// or made before a fork.
  template <class Make>
  T& get(int wanted, Make make) {
    const std::uint64_t now = fork_generation();
    if (object && generation != now) (void)object.release();  // its threads are the parent's
    if (!object || key != wanted) {
      object.reset();
      object = make();
      key = wanted;
      generation = now;
    }
    return *object;
  }
};

/// What Robot.ik_all solves into: a workspace and a solution set of fixed capacity, reused.
struct AllSolve {
  explicit AllSolve(const Robot& robot) : ws(robot) {}
  IkWorkspace ws;
  IkSolutions solutions;
};

/// dhik.Robot: an immutable model, plus a workspace for single solves, one for every-solution solves
/// and a batch runner, each used by one call at a time (a second concurrent call, from another
/// Python thread while the GIL is released, makes its own). The robot itself is shared read-only.
struct PyRobot {
  explicit PyRobot(Robot r) : robot(std::move(r)) {}
  PyRobot(const PyRobot&) = delete;
  PyRobot& operator=(const PyRobot&) = delete;

  const Robot robot;
  std::mutex single_mutex;
  Cached<IkWorkspace> single;
  std::mutex all_mutex;
  Cached<AllSolve> all;
  std::mutex batch_mutex;
  Cached<BatchSolver> batch;
  /// ik_all_batch's sets without copies (key: their capacity), under batch_mutex: made once, so that
  /// later calls touch no fresh pages for them (sets with copies, 300 KB each, are not kept).
  Cached<std::vector<IkSolutions>> distinct_sets;
};

/// Text from a robot file or a message as str: invalid UTF-8 is replaced (U+FFFD), never an error.
inline py::str utf8(std::string_view text) {
  PyObject* s = PyUnicode_DecodeUTF8(text.data(), static_cast<Py_ssize_t>(text.size()), "replace");
  if (!s) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(s);
}

/// Sets the Python error for a dhik::Error: dhik.Error (a ValueError) with the CLI's message, and
/// its file, line, joint, field and value as attributes.
void set_python_error(const Error& e);

/// For a raw CPython entry point: runs f (a new reference, or null with the error set) and turns
/// C++ exceptions into Python ones, as pybind11 does for the functions it wraps.
template <class F>
PyObject* guarded(F&& f) noexcept {
  try {
    return f();
  } catch (py::error_already_set& e) {
    e.restore();
  } catch (const py::builtin_exception& e) {
    e.set_error();
  } catch (const Error& e) {
    set_python_error(e);
  } catch (const std::bad_alloc&) {
    PyErr_NoMemory();
  } catch (const std::exception& e) {
    PyErr_SetString(PyExc_RuntimeError, e.what());
  } catch (...) {
    PyErr_SetString(PyExc_RuntimeError, "unknown C++ exception");
  }
  return nullptr;
}

/// Raises ValueError unless the robot has an arm angle (robot.cpp).
void require_arm_angle(const Robot& robot);

using RobotClass = py::class_<PyRobot>;

/// Pickling and copying without __new__. pybind11 2.10 lets cls.__new__(cls) make an instance whose
/// C++ object was never constructed, and any method on it then reads unconstructed memory (a
/// crash: pybind11 issue 6153). None of these classes has a Python constructor, so __new__ raises
/// TypeError (`made_by` says what makes one), and pickle and copy go through __reduce__:
/// (dhik._restore, (name, get(self))) (get: a function or a member function), a Python function (the compiled module's
/// functions are bound to a capsule, which pickle cannot name) that calls _dhik._restore_<name>, restore(state).
template <class T, class... Extra, class Get, class Restore>
void bind_state(py::module_& m, py::class_<T, Extra...>& cls, const char* name, const char* made_by, Get get,
                Restore restore) {
  m.def((std::string("_restore_") + name).c_str(), restore, py::arg("state"),
        (std::string("Rebuilds a pickled dhik.") + name + " (dhik._restore calls it).").c_str());
  cls.def("__reduce__", [get, type = std::string(name)](const T& self) {
    return py::make_tuple(py::module_::import("dhik").attr("_restore"), py::make_tuple(type, std::invoke(get, self)));
  });
  const std::string message = std::string("dhik.") + name + " has no constructor: " + made_by;
  cls.def_static("__new__",
                 [message](const py::args&, const py::kwargs&) -> py::object { throw py::type_error(message); });
}

/// robot.cpp: Robot (loading, the model, FK, Jacobians, pickling) and robots().
RobotClass bind_robot(py::module_& m);
/// solve.cpp: Robot.ik, Robot.ik_batch, Robot.ik_all, Robot.path, Robot.line, Robot.branch_of, IkResult,
/// BatchResult, IkSolutions, PathResult, STATUS_NAMES, batch_random_seed().
void bind_solve(py::module_& m, RobotClass& robot);
/// bench_helpers.cpp: C++ timings on the same inputs, for bench/python/bench_python.py.
void bind_bench(py::module_& bench);

}  // namespace dhik::python
