#pragma once
// numpy in and out for the bindings: any array-like of real numbers read as float64 with its own
// strides (float32 and integers converted, Fortran-order and non-contiguous arrays read in place),
// shapes checked with messages that name the expected and the given shape, poses written as 4 x 4.

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstring>
#include <string>
#include <utility>

#include "dhik/pose.hpp"

namespace dhik::python {

namespace py = pybind11;

/// numpy's spelling of a shape: "(3,)", "(10, 4, 4)".
template <class Dims>
std::string shape_text(const Dims& dims, std::size_t ndim) {
  std::string s = "(";
  for (std::size_t k = 0; k < ndim; ++k) s += fmt::format("{}{}", k ? ", " : "", dims[k]);
  return s + (ndim == 1 ? ",)" : ")");
}

/// A read-only view of an array-like of real numbers as float64, up to 3 dimensions. The
/// conversion happens once, holding the GIL; reading (operator()) needs no GIL, so a view may be
/// read by a batch's threads while Python runs on. The source array is kept alive by the view.
class Doubles {
 public:
  static constexpr int kMaxDims = 3;

  /// `what` names the argument in error messages. Throws TypeError for anything that is not an
  /// array of real numbers (strings, objects, complex numbers, ragged lists), ValueError for more
  /// than three dimensions.
  Doubles(py::handle object, const char* what) : what_(what) {
    if (py::array_t<double>::check_(object)) {  // float64 already: read in place, whatever the strides
      keep_ = py::reinterpret_borrow<py::array_t<double>>(object);
    } else {
      py::array array = py::array::ensure(object);
      if (!array) throw py::type_error(fmt::format("{} must be an array of numbers", what));
      const char kind = array.dtype().kind();
      if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b')
        throw py::type_error(
            fmt::format("{} must hold real numbers, got dtype {}", what, py::str(array.dtype()).cast<std::string>()));
      keep_ = py::array_t<double, py::array::forcecast>::ensure(array);  // float32, integers, bool, byte-swapped
      if (!keep_) throw py::type_error(fmt::format("{} cannot be converted to float64", what));
    }
    ndim_ = static_cast<int>(keep_.ndim());
    for (int k = 0; k < std::min(ndim_, kMaxDims); ++k) {
      shape_[static_cast<std::size_t>(k)] = keep_.shape(k);
      strides_[static_cast<std::size_t>(k)] = keep_.strides(k);
    }
    if (ndim_ > kMaxDims)
      throw py::value_error(fmt::format("{} has shape {}: too many dimensions", what, shape_text()));
    base_ = reinterpret_cast<const char*>(keep_.data());
  }

  [[nodiscard]] int ndim() const noexcept { return ndim_; }
  [[nodiscard]] py::ssize_t shape(int k) const noexcept { return shape_[static_cast<std::size_t>(k)]; }
  [[nodiscard]] py::ssize_t size() const noexcept {
    py::ssize_t s = 1;
    for (int k = 0; k < ndim_; ++k) s *= shape(k);
    return s;
  }
  /// The bytes the elements lie in, [first, last + 8): for telling whether an output overlaps.
  [[nodiscard]] std::pair<const char*, const char*> byte_range() const noexcept {
    const char* lo = base_;
    const char* hi = base_;
    for (int k = 0; k < ndim_; ++k) {
      const py::ssize_t reach = (shape(k) - 1) * strides_[static_cast<std::size_t>(k)];
      (reach < 0 ? lo : hi) += reach;
    }
    return {lo, hi + sizeof(double)};
  }

  /// "(3,)", "(10, 4, 4)": numpy's spelling of the shape.
  [[nodiscard]] std::string shape_text() const {
    return python::shape_text(keep_.shape(), static_cast<std::size_t>(keep_.ndim()));
  }
  [[nodiscard]] const char* what() const noexcept { return what_; }

  // Element reads by byte strides; memcpy, so that unaligned buffers are read safely.
  [[nodiscard]] double operator()(py::ssize_t i) const noexcept { return read(i * strides_[0]); }
  [[nodiscard]] double operator()(py::ssize_t i, py::ssize_t j) const noexcept {
    return read(i * strides_[0] + j * strides_[1]);
  }
  [[nodiscard]] double operator()(py::ssize_t i, py::ssize_t j, py::ssize_t k) const noexcept {
    return read(i * strides_[0] + j * strides_[1] + k * strides_[2]);
  }

  /// ValueError: "<what> must have shape <expected>, got <given>".
  [[noreturn]] void shape_error(const std::string& expected) const {
    throw py::value_error(fmt::format("{} must have shape {}, got {}", what_, expected, shape_text()));
  }

 private:
  [[nodiscard]] double read(py::ssize_t offset) const noexcept {
    double v;
    std::memcpy(&v, base_ + offset, sizeof v);
    return v;
  }

  const char* what_;
  py::array_t<double> keep_;
  const char* base_ = nullptr;
  int ndim_ = 0;
  std::array<py::ssize_t, kMaxDims> shape_{};
  std::array<py::ssize_t, kMaxDims> strides_{};
};

/// Writes a pose as 16 doubles, row-major (a C-ordered 4 x 4).
inline void write_pose(const Transform& pose, double* out) noexcept {
  const auto& m = pose.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[4 * r + c] = m(r, c);
}

/// A pose as a new (4, 4) float64 array.
inline py::array_t<double> pose_array(const Transform& pose) {
  py::array_t<double> out({4, 4});
  write_pose(pose, out.mutable_data());
  return out;
}

}  // namespace dhik::python
