#pragma once
// Python arguments read with messages that name them: numbers, integers (saturated), bounded
// integers and 64-bit seeds. Shared by the binding sources.

#include <fmt/format.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <limits>
#include <string>

namespace dhik::python {

namespace py = pybind11;

/// A Python number as a double; TypeError naming the argument otherwise (str is no number here).
inline double number_arg(const py::handle& v, const char* name) {
  if (!py::isinstance<py::str>(v) && !py::isinstance<py::bytes>(v)) {
    try {
      return v.cast<double>();
    } catch (const py::cast_error&) {
    }
  }
  throw py::type_error(fmt::format("{} must be a number, got {}", name, py::repr(v).cast<std::string>()));
}

/// A Python str as UTF-8 text; TypeError naming the argument for another type, ValueError for a
/// str that UTF-8 cannot hold (a lone surrogate, as os.fsdecode leaves for undecodable bytes).
inline std::string text_arg(const py::handle& v, const char* name) {
  if (!py::isinstance<py::str>(v))
    throw py::type_error(fmt::format("{} must be a str, got {}", name, py::repr(v).cast<std::string>()));
  Py_ssize_t size = 0;
  const char* data = PyUnicode_AsUTF8AndSize(v.ptr(), &size);
  if (!data) {
    PyErr_Clear();
    throw py::value_error(fmt::format("{} holds a character that UTF-8 cannot encode (a lone surrogate)", name));
  }
  return std::string(data, static_cast<std::size_t>(size));
}

/// A Python integer (or anything with __index__), saturated to the long long range.
inline long long integer_arg(const py::handle& v, const char* name) {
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

/// An integer in [lo, hi]; ValueError naming the argument otherwise.
inline int int_option(const py::handle& v, const char* name, long long lo, long long hi) {
  const long long x = integer_arg(v, name);
  if (x < lo || x > hi) throw py::value_error(fmt::format("{} must be in [{}, {}], got {}", name, lo, hi, x));
  return static_cast<int>(x);
}

/// A seed: an integer in [0, 2**64); ValueError naming the argument otherwise.
inline std::uint64_t seed_arg(const py::handle& v, const char* name) {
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

}  // namespace dhik::python
