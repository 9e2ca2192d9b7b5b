// dhik._dhik: the compiled part of the dhik Python package (python/dhik/__init__.py re-exports it).
#include <pthread.h>

#include "bindings.hpp"

namespace dhik::python {
namespace {

std::atomic<std::uint64_t> forks{0};

py::handle error_type;  // dhik.Error; the module keeps it alive

}  // namespace

void set_python_error(const Error& e) {
  const ErrorContext& c = e.context();
  py::object exc = error_type(utf8(e.what()));
  exc.attr("file") = c.file.empty() ? py::none() : py::object(utf8(c.file));
  exc.attr("line") = c.line ? py::object(py::int_(*c.line)) : py::none();
  exc.attr("joint") = c.joint ? py::object(py::int_(*c.joint)) : py::none();
  exc.attr("field") = c.field.empty() ? py::none() : py::object(utf8(c.field));
  exc.attr("value") = c.value.empty() ? py::none() : py::object(utf8(c.value));
  exc.attr("message") = utf8(e.message());
  PyErr_SetObject(error_type.ptr(), exc.ptr());
}

std::uint64_t fork_generation() noexcept { return forks.load(std::memory_order_relaxed); }

}  // namespace dhik::python

PYBIND11_MODULE(_dhik, m) {
  namespace py = pybind11;
  using namespace dhik::python;
  m.doc() = "dhik: exact, fast inverse kinematics from a Denavit-Hartenberg table (the compiled module).";
  m.attr("__version__") = DHIK_VERSION;
  pthread_atfork(nullptr, nullptr, [] { forks.fetch_add(1, std::memory_order_relaxed); });

  const py::object error = py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc("dhik.Error",
                                "A robot file, a model or a file of targets is wrong. A ValueError; str(e) is the "
                                "message the dhik CLI prints (file, line, joint, field, value), and e.file, e.line, "
                                "e.joint, e.field, e.value and e.message hold its parts (None where absent).",
                                PyExc_ValueError, nullptr));
  m.attr("Error") = error;
  error_type = error;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const dhik::Error& e) {
      set_python_error(e);
    }
  });

  RobotClass robot = bind_robot(m);
  bind_solve(m, robot);
  py::module_ bench = m.def_submodule("_bench", "C++ timings for bench/python/bench_python.py; not part of the API.");
  bind_bench(bench);
}
