// dhik.Robot: loading, the model's attributes, FK, every frame, Jacobians, pickling.
#include <fmt/format.h>
#include <pybind11/stl.h>

#include <limits>

#include "args.hpp"
#include "arrays.hpp"
#include "bindings.hpp"

namespace dhik::python {
namespace {

// Batches at least this large run with the GIL released.
constexpr py::ssize_t kReleaseGilFrom = 256;

std::string fs_path(const py::handle& path) {
  // str, bytes and os.PathLike alike, as open() takes them.
  return py::module_::import("os").attr("fsencode")(path).cast<std::string>();
}

/// A UserWarning for each value that reads as written in the other angle unit (io::unit_notes); a
/// warning filter that turns them into errors raises.
void warn_unit_notes(const Robot& robot, const py::str& source) {
  for (const std::string& note : io::unit_notes(robot)) {
    const std::string text = fmt::format("{}: {}", source.cast<std::string>(), note);
    if (PyErr_WarnEx(PyExc_UserWarning, text.c_str(), 1) != 0) throw py::error_already_set();  // the caller's line
  }
}

/// The URDF options of Robot.from_urdf and dhik.import_urdf; ValueError names a bad one.
io::UrdfOptions urdf_options(const py::object& base, const py::object& tip, const std::string& convention,
                             const std::string& units, bool snap, const py::object& snap_angle,
                             const py::object& snap_length, const py::object& max_offset) {
  auto link = [](const py::object& v, const char* name) {
    if (v.is_none()) return std::string();
    if (!py::isinstance<py::str>(v))
      throw py::type_error(
          fmt::format("{} must be a link's name (str), got {}", name, py::repr(v).cast<std::string>()));
    return v.cast<std::string>();
  };
  io::UrdfOptions o;
  o.base = link(base, "base");
  o.tip = link(tip, "tip");
  if (convention == "modified")
    o.convention = DhConvention::modified;
  else if (convention != "standard")
    throw py::value_error(fmt::format("convention must be 'standard' or 'modified', got '{}'", convention));
  if (units == "mm-deg")
    o.units = Units{LengthUnit::mm, AngleUnit::deg};
  else if (units != "m-rad")
    throw py::value_error(fmt::format("units must be 'm-rad' or 'mm-deg', got '{}'", units));
  o.snap = snap;
  // Their ranges are the library's to check (dhik.Error, as the CLI reports them).
  o.snap_angle = number_arg(snap_angle, "snap_angle");
  o.snap_length = number_arg(snap_length, "snap_length");
  o.max_offset = number_arg(max_offset, "max_offset");
  return o;
}

/// A URDF chain converted: from a file (path) or from its text (xml), exactly one of the two.
io::UrdfImport urdf_import(const py::object& path, const py::object& xml, const std::string& file,
                           const io::UrdfOptions& options) {
  if (path.is_none() == xml.is_none())
    throw py::value_error("give a URDF file's path or its text (xml=), one of the two");
  if (!path.is_none()) return io::import_urdf_file(fs_path(path), options);
  return io::import_urdf(text_arg(xml, "xml"), file, options);
}

/// q as (n,) or (N, n): the count N, or -1 for a single configuration. ValueError otherwise.
py::ssize_t configurations(const Robot& robot, const Doubles& q) {
  const auto n = static_cast<py::ssize_t>(robot.dof());
  if (q.ndim() == 1 && q.shape(0) == n) return -1;
  if (q.ndim() == 2 && q.shape(1) == n) return q.shape(0);
  q.shape_error(fmt::format("({},) or (N, {}) for {}", n, n, robot.name()));
}

/// Row i of q (or q itself when i < 0) into v.
void read_q(const Doubles& q, py::ssize_t i, JointVector& v) {
  const auto n = static_cast<py::ssize_t>(v.size());
  for (py::ssize_t j = 0; j < n; ++j) v[j] = i < 0 ? q(j) : q(i, j);
}

/// Runs f(i) for i in [0, count), without the GIL for large counts.
template <class F>
void for_each_row(py::ssize_t count, F f) {
  if (count >= kReleaseGilFrom) {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < count; ++i) f(i);
  } else {
    for (py::ssize_t i = 0; i < count; ++i) f(i);
  }
}

/// The array a kinematics call writes: `out` when one is given (float64, C-contiguous, writeable,
/// of exactly this shape, not overlapping q), else a new one.
py::array_t<double> output_array(const py::object& out, const std::vector<py::ssize_t>& shape, const Doubles& q) {
  if (out.is_none()) return py::array_t<double>(shape);
  if (!py::array_t<double>::check_(out))
    throw py::type_error(fmt::format("out must be a float64 numpy array of shape {}", shape_text(shape, shape.size())));
  auto a = py::reinterpret_borrow<py::array_t<double>>(out);
  const bool same_shape =
      static_cast<std::size_t>(a.ndim()) == shape.size() && std::equal(shape.begin(), shape.end(), a.shape());
  if (!same_shape || !(a.flags() & py::array::c_style) || !a.writeable())
    throw py::value_error(fmt::format("out must be a C-contiguous, writeable float64 array of shape {}, got {}{}",
                                      shape_text(shape, shape.size()),
                                      shape_text(a.shape(), static_cast<std::size_t>(a.ndim())),
                                      same_shape ? " (not C-contiguous or read-only)" : ""));
  const auto* lo = reinterpret_cast<const char*>(a.data());
  const auto [q_lo, q_hi] = q.byte_range();
  if (q.size() > 0 && a.size() > 0 && q_lo < lo + a.nbytes() && lo < q_hi)
    throw py::value_error("out must not share memory with q");
  return a;
}

/// The kinematics of each configuration in q ((n,) or (N, n)) into an array of shape [N,] per_row:
/// write(v, destination) for each row v. Large batches run without the GIL.
template <class Write>
py::array_t<double> per_configuration(const Robot& robot, const Doubles& q, std::vector<py::ssize_t> per_row,
                                      const py::object& out_obj, Write write) {
  const py::ssize_t count = configurations(robot, q);
  py::ssize_t stride = 1;
  for (const py::ssize_t d : per_row) stride *= d;
  if (count >= 0) per_row.insert(per_row.begin(), count);
  py::array_t<double> out = output_array(out_obj, per_row, q);
  double* o = out.mutable_data();
  JointVector v(static_cast<Eigen::Index>(robot.dof()));
  for_each_row(count < 0 ? 1 : count, [&](py::ssize_t i) {
    read_q(q, count < 0 ? -1 : i, v);
    write(v, o + stride * i);
  });
  return out;
}

py::array_t<double> poses_of(const Robot& robot, const Doubles& q, const py::object& out) {
  return per_configuration(robot, q, {4, 4}, out,
                           [&](const JointVector& v, double* o) { write_pose(fk(robot, v), o); });
}

/// (n+1, 4, 4) or (N, n+1, 4, 4): every frame.
py::array_t<double> frames_of(const Robot& robot, const Doubles& q, const py::object& out) {
  const auto n = static_cast<py::ssize_t>(robot.dof());
  Workspace ws(robot);
  return per_configuration(robot, q, {n + 1, 4, 4}, out, [&](const JointVector& v, double* o) {
    (void)fk_frames(robot, v, ws);
    for (py::ssize_t k = 0; k <= n; ++k) write_pose(ws.frames()[static_cast<std::size_t>(k)], o + 16 * k);
  });
}

/// The arm angle of each configuration: a float for q (n,), (N,) for q (N, n).
py::object arm_angles_of(const Robot& robot, const Doubles& q) {
  const py::ssize_t count = configurations(robot, q);  // the shape's error first
  require_arm_angle(robot);
  const py::array_t<double> out =
      per_configuration(robot, q, {}, py::none(), [&](const JointVector& v, double* o) { *o = arm_angle(robot, v); });
  if (count < 0) return py::float_(*out.data());
  return out;
}

py::array_t<double> jacobians_of(const Robot& robot, const Doubles& q, const py::object& out) {
  const auto n = static_cast<py::ssize_t>(robot.dof());
  Jacobian jac;
  return per_configuration(robot, q, {6, n}, out, [&](const JointVector& v, double* o) {
    (void)fk_jacobian(robot, v, jac);
    for (py::ssize_t r = 0; r < 6; ++r)
      for (py::ssize_t c = 0; c < n; ++c) o[r * n + c] = jac(r, c);
  });
}

py::array_t<double> limits_of(const Robot& robot, bool lower) {
  py::array_t<double> out(static_cast<py::ssize_t>(robot.dof()));
  double* o = out.mutable_data();
  const double inf = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < robot.dof(); ++i) {
    const auto& lim = robot.joints()[i].limits;
    o[i] = lim ? (lower ? lim->lower : lim->upper) : (lower ? -inf : inf);
  }
  return out;
}

Transform transform_from(const Doubles& m) {
  if (m.ndim() != 2 || m.shape(0) != 4 || m.shape(1) != 4) m.shape_error("(4, 4)");
  Transform t = Transform::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) t.matrix()(r, c) = m(r, c);
  return t;
}

// Pickling: everything RobotBuilder takes, in SI, so that the copy is the same robot bit for bit
// (the same fingerprint). Version 1 of the state.
py::tuple robot_state(const PyRobot& self) {
  const Robot& r = self.robot;
  py::list joints;
  for (const Joint& j : r.joints()) {
    py::object lower = py::none(), upper = py::none();
    if (j.limits) {
      lower = py::float_(j.limits->lower);
      upper = py::float_(j.limits->upper);
    }
    joints.append(
        py::make_tuple(py::bytes(j.name), to_string(j.type), j.dh.a, j.dh.alpha, j.dh.d, j.dh.theta, lower, upper));
  }
  return py::make_tuple(1, py::bytes(r.name()), py::bytes(r.source()), to_string(r.convention()),
                        to_string(r.units().length), to_string(r.units().angle), pose_array(r.base()),
                        pose_array(r.tool()), joints);
}

std::unique_ptr<PyRobot> robot_from_state(const py::tuple& s) {
  if (s.size() != 9 || s[0].cast<int>() != 1) throw py::value_error("not the state of a pickled dhik.Robot");
  RobotBuilder b;
  b.name(s[1].cast<std::string>()).source(s[2].cast<std::string>());
  b.convention(s[3].cast<std::string>() == "modified" ? DhConvention::modified : DhConvention::standard);
  b.units(Units{s[4].cast<std::string>() == "mm" ? LengthUnit::mm : LengthUnit::m,
                s[5].cast<std::string>() == "deg" ? AngleUnit::deg : AngleUnit::rad});
  b.base(transform_from(Doubles(s[6], "base")));
  b.tool(transform_from(Doubles(s[7], "tool")));
  for (const py::handle j : s[8].cast<py::list>()) {
    const auto t = j.cast<py::tuple>();
    Joint joint;
    joint.name = t[0].cast<std::string>();
    joint.type = t[1].cast<std::string>() == "prismatic" ? JointType::prismatic : JointType::revolute;
    joint.dh = DhRow{t[2].cast<double>(), t[3].cast<double>(), t[4].cast<double>(), t[5].cast<double>()};
    if (!t[6].is_none()) joint.limits = JointLimits{t[6].cast<double>(), t[7].cast<double>()};
    b.add_joint(joint);
  }
  return std::make_unique<PyRobot>(b.build());
}

}  // namespace

void require_arm_angle(const Robot& robot) {
  if (!has_arm_angle(robot))
    throw py::value_error(
        fmt::format("robot '{}' has no arm angle (kinematic_class '{}'): it is for 7-joint arms "
                    "with a spherical shoulder and wrist",
                    robot.name(), to_string(classify(robot))));
}

RobotClass bind_robot(py::module_& m) {
  m.def("robots", &io::builtin_robot_names, "The names of the built-in robots, sorted.");

  RobotClass cls(m, "Robot", R"doc(
A serial robot from its Denavit-Hartenberg table: immutable, SI units inside (metres, radians).

Make one with Robot.load(name_or_path) or Robot.from_yaml(text); dhik.robots() lists the built-ins.
Every method is thread-safe; ik and ik_batch release the GIL while they solve. A Robot pickles
(for multiprocessing and dask) into the same robot, bit for bit.

Joint values are in SI: radians for revolute joints, metres for prismatic ones. A pose is a 4x4
numpy array (base_T_tool); batches add a leading dimension.)doc");

  cls.def_static(
         "load",
         [](const py::object& name_or_path) {
           const std::string path = fs_path(name_or_path);
           auto robot = std::make_unique<PyRobot>(io::load_robot(path));
           if (!io::is_urdf_path(path)) warn_unit_notes(robot->robot, py::str(name_or_path));  // a URDF is in rad
           return robot;
         },
         py::arg("name_or_path"),
         R"doc(A built-in robot by name (see dhik.robots()), or else a robot file by path: YAML, or URDF when
the path ends in .urdf (the root link to the one tip; Robot.from_urdf takes the links and options).

Values that read as written in the other angle unit (io::unit_notes: limits of [-170, 170] in a file
in rad, a twist of 1.5708 in one in deg) load, with a UserWarning for each.

Raises dhik.Error (a ValueError) naming the file, line, field and value of the first problem.)doc")
      .def_static(
          "from_urdf",
          [](const py::object& path, const py::object& xml, const std::string& file, const py::object& base,
             const py::object& tip, const std::string& convention, const std::string& units, bool snap,
             const py::object& snap_angle, const py::object& snap_length, const py::object& max_offset) {
            const io::UrdfOptions o =
                urdf_options(base, tip, convention, units, snap, snap_angle, snap_length, max_offset);
            return std::make_unique<PyRobot>(urdf_import(path, xml, file, o).robot);
          },
          py::arg("path") = py::none(), py::kw_only(), py::arg("xml") = py::none(), py::arg("file") = "<string>",
          py::arg("base") = py::none(), py::arg("tip") = py::none(), py::arg("convention") = "standard",
          py::arg("units") = "m-rad", py::arg("snap") = true, py::arg("snap_angle") = io::kUrdfSnapAngle,
          py::arg("snap_length") = io::kUrdfSnapLength, py::arg("max_offset") = 0.0,
          R"doc(The serial chain of a URDF file (path) or text (xml=, named `file` in errors), as an exact D-H robot.

base, tip: the chain's links (default: the root link, and the one leaf below it with movable joints).
convention: the table's, 'standard' or 'modified'. units: the units the robot is printed and read
in, 'm-rad' or 'mm-deg' (SI inside either way). snap: make geometry within snap_angle (rad) of
parallel, perpendicular or a quarter turn, and within snap_length (m) of meeting or of a zero
offset, exact; off, the table is exact to 1e-12 or the conversion refuses. max_offset: the farthest
a D-H origin may lie from its URDF joint (0: 10 m or 10 times the chain's length).
dhik.import_urdf also returns the links used and the FK residual.

Raises dhik.Error (a ValueError) naming the file, line, element and value of the first problem.)doc")
      .def_static(
          "from_yaml",
          [](const py::object& text, const std::string& file) {
            auto robot = std::make_unique<PyRobot>(io::parse_robot_yaml(text_arg(text, "text"), file));
            warn_unit_notes(robot->robot, py::str(file));
            return robot;
          },
          py::arg("text"), py::arg("file") = "<string>",
          R"doc(A robot from the text of a robot file (YAML); `file` names it in error messages. Values that read
as written in the other angle unit load, with a UserWarning for each (as Robot.load).

Raises dhik.Error (a ValueError) naming the line, field and value of the first problem.)doc")
      .def_property_readonly(
          "name", [](const PyRobot& self) { return utf8(self.robot.name()); }, "The robot's name.")
      .def_property_readonly(
          "source", [](const PyRobot& self) { return utf8(self.robot.source()); }, "Where the numbers come from.")
      .def_property_readonly(
          "dof", [](const PyRobot& self) { return self.robot.dof(); }, "The number of joints, n.")
      .def_property_readonly(
          "convention", [](const PyRobot& self) { return std::string(to_string(self.robot.convention())); },
          "'standard' (RotZ(theta) TransZ(d) TransX(a) RotX(alpha)) or 'modified' (Craig's: RotX(alpha) TransX(a) "
          "RotZ(theta) TransZ(d)).")
      .def_property_readonly(
          "joint_names",
          [](const PyRobot& self) {
            py::list names;
            for (const Joint& j : self.robot.joints()) names.append(utf8(j.name));
            return names;
          },
          "The joints' names (j1, j2, ... where the file gives none).")
      .def_property_readonly(
          "joint_types",
          [](const PyRobot& self) {
            std::vector<std::string> types;
            for (const Joint& j : self.robot.joints()) types.emplace_back(to_string(j.type));
            return types;
          },
          "'revolute' or 'prismatic', per joint.")
      .def_property_readonly(
          "lower", [](const PyRobot& self) { return limits_of(self.robot, true); },
          "Lower joint limits, (n,), rad or m. A continuous joint (a revolute joint without limits) has -inf.")
      .def_property_readonly(
          "upper", [](const PyRobot& self) { return limits_of(self.robot, false); },
          "Upper joint limits, (n,), rad or m. A continuous joint has +inf.")
      .def_property_readonly(
          "continuous",
          [](const PyRobot& self) {
            py::array_t<bool> out(static_cast<py::ssize_t>(self.robot.dof()));
            for (std::size_t i = 0; i < self.robot.dof(); ++i)
              out.mutable_data()[i] = self.robot.joints()[i].is_continuous();
            return out;
          },
          "(n,) bool: True for continuous joints (no limits). lm and the paper's methods return them in (-pi, pi]; "
          "auto, ik_all and path return the 2-pi copy nearest the start (q0).")
      .def_property_readonly(
          "base", [](const PyRobot& self) { return pose_array(self.robot.base()); }, "base_T_frame0, (4, 4).")
      .def_property_readonly(
          "tool", [](const PyRobot& self) { return pose_array(self.robot.tool()); }, "flange_T_tool, (4, 4).")
      .def_property_readonly(
          "units",
          [](const PyRobot& self) {
            py::dict d;
            d["length"] = to_string(self.robot.units().length);
            d["angle"] = to_string(self.robot.units().angle);
            return d;
          },
          "The units the robot file was written in, e.g. {'length': 'mm', 'angle': 'deg'}. Everything dhik.Robot "
          "takes and returns is SI regardless.")
      .def_property_readonly(
          "reach_bound", [](const PyRobot& self) { return self.robot.reach_bound(); },
          "An upper bound on the reach, m: the sum of |a| + |d| over the chain plus the base and tool offsets.")
      .def_property_readonly(
          "kinematic_class", [](const PyRobot& self) { return std::string(to_string(self.robot.kinematic_class())); },
          "The closed-form class recognised from the D-H table when the robot was built: 'spherical_wrist' (6 "
          "joints, axes 4-6 meeting in a point), 'three_parallel' (6 revolute joints, axes 2-4 parallel: the UR "
          "family), 'planar', 'scara', 'spherical_shoulder_wrist' (7 joints, axes 1-3 and 5-7 meeting in points: "
          "closed form with joint 1, 2 or 3 held), or 'general' (none: solved numerically). ik_all and "
          "solver='auto' use the closed form where there is one.")
      .def_property_readonly(
          "fingerprint", [](const PyRobot& self) { return self.robot.fingerprint(); },
          "A hash of everything the kinematics depend on: equal for two loads of the same robot.")
      .def(
          "dh_table",
          [](const PyRobot& self) {
            const auto n = static_cast<py::ssize_t>(self.robot.dof());
            py::array_t<double> out({n, py::ssize_t{4}});
            double* o = out.mutable_data();
            for (py::ssize_t i = 0; i < n; ++i) {
              const DhRow& dh = self.robot.joints()[static_cast<std::size_t>(i)].dh;
              o[4 * i] = dh.a;
              o[4 * i + 1] = dh.alpha;
              o[4 * i + 2] = dh.d;
              o[4 * i + 3] = dh.theta;
            }
            return out;
          },
          R"doc(The D-H table, (n, 4), one row per joint: a (m), alpha (rad), d (m), theta (rad).

The joint variable adds to theta (revolute) or to d (prismatic); `convention` says the order of the
four transforms. robot.fk(q) = base @ A_1(q_1) @ ... @ A_n(q_n) @ tool.)doc")
      .def(
          "mid_configuration",
          [](const PyRobot& self) {
            const Eigen::VectorXd mid = self.robot.mid_configuration();
            return py::array_t<double>(mid.size(), mid.data());
          },
          "The middle of the limits, (n,) (0 for continuous joints): the default solver's start.")
      .def(
          "random_configurations",
          [](const PyRobot& self, const py::object& count_obj, const py::object& seed_obj) {
            const long long wanted = integer_arg(count_obj, "count");
            if (wanted < 0 || wanted > std::numeric_limits<py::ssize_t>::max() / 64)
              throw py::value_error(fmt::format("count must be in [0, 2**57), got {}", wanted));
            const auto count = static_cast<py::ssize_t>(wanted);
            const std::uint64_t seed = seed_arg(seed_obj, "seed");
            const auto n = static_cast<py::ssize_t>(self.robot.dof());
            py::array_t<double> out({count, n});
            double* o = out.mutable_data();
            Rng rng(seed);
            JointVector v;
            for (py::ssize_t i = 0; i < count; ++i) {
              random_configuration(self.robot, rng, v);
              for (py::ssize_t j = 0; j < n; ++j) o[i * n + j] = v[j];
            }
            return out;
          },
          py::arg("count"), py::arg("seed") = 0,
          R"doc((count, n) configurations drawn uniformly within the limits ([-pi, pi) for continuous joints)
with dhik's portable RNG: the same seed gives the same draws on every machine, and the same ones as
the C++ benchmarks (bench_ik --seed).)doc")
      .def(
          "within_limits",
          [](const PyRobot& self, const py::object& q_obj, const py::object& tolerance_obj) -> py::object {
            const double tolerance = number_arg(tolerance_obj, "tolerance");
            if (!(tolerance >= 0) || !std::isfinite(tolerance))
              throw py::value_error(fmt::format("tolerance must be finite and >= 0, got {}", tolerance));
            const Doubles q(q_obj, "q");
            const py::ssize_t count = configurations(self.robot, q);
            JointVector v(static_cast<Eigen::Index>(self.robot.dof()));
            if (count < 0) {
              read_q(q, -1, v);
              return py::bool_(self.robot.within_limits(v, tolerance));
            }
            py::array_t<bool> out(count);
            for (py::ssize_t i = 0; i < count; ++i) {
              read_q(q, i, v);
              out.mutable_data()[i] = self.robot.within_limits(v, tolerance);
            }
            return out;
          },
          py::arg("q"), py::arg("tolerance") = 0.0,
          "True where q is finite and within the limits (tolerance in rad or m); q is (n,) or (N, n).")
      .def(
          "fk",
          [](const PyRobot& self, const py::object& q, const py::object& out) {
            return poses_of(self.robot, Doubles(q, "q"), out);
          },
          py::arg("q"), py::kw_only(), py::arg("out") = py::none(),
          R"doc(Forward kinematics: the tool pose base_T_tool.

q: (n,) joint values (rad, m) -> a (4, 4) pose; (N, n) -> (N, 4, 4). Any real dtype, any strides.
out: an array to write into instead of a new one (float64, C-contiguous, of that shape); it is
    returned. Reusing one saves allocating (and the first-touch page faults of) a large result.
Raises ValueError when q's last dimension is not n. Large batches release the GIL.)doc")
      .def(
          "fk_frames",
          [](const PyRobot& self, const py::object& q, const py::object& out) {
            return frames_of(self.robot, Doubles(q, "q"), out);
          },
          py::arg("q"), py::kw_only(), py::arg("out") = py::none(),
          R"doc(Every frame: (n + 1, 4, 4) for q (n,), (N, n + 1, 4, 4) for q (N, n); `out` as in fk.

frames[0] is the base frame after the base transform, frames[i] base_T_frame_i, frames[n] the
flange; robot.fk(q) == frames[n] @ robot.tool.)doc")
      .def(
          "jacobian",
          [](const PyRobot& self, const py::object& q, const py::object& out) {
            return jacobians_of(self.robot, Doubles(q, "q"), out);
          },
          py::arg("q"), py::kw_only(), py::arg("out") = py::none(),
          R"doc(The geometric Jacobian at the tool point in the base frame: (6, n) for q (n,), (N, 6, n) for
q (N, n); `out` as in fk. Rows: v_x, v_y, v_z (m per joint unit), w_x, w_y, w_z (rad per joint unit).)doc")
      .def(
          "arm_angle",
          [](const PyRobot& self, const py::object& q) { return arm_angles_of(self.robot, Doubles(q, "q")); },
          py::arg("q"),
          R"doc(The arm angle (rad, in (-pi, pi]) of a 7-joint arm with a spherical shoulder and wrist
(kinematic_class 'spherical_shoulder_wrist', as the iiwa): a float for q (n,), (N,) for q (N, n).

The shoulder point (where axes 1-3 meet), the elbow point (axis 4's point nearest it) and the
wrist point (where axes 5-7 meet) make a triangle whose shape joint 4 alone sets; the arm angle
is the triangle's turn about the shoulder-wrist line (right-hand rule), 0 with the elbow in the
plane of that line and axis 1, on axis 1's side. Where the line runs along axis 1, axis 2's
direction at q = 0 stands in for axis 1. NaN where q is not finite or the elbow is stretched or
folded (no triangle). Give it to Robot.ik_all(..., arm_angle=) or Robot.ik(..., solver='auto',
arm_angle=) to keep an arm's self-motion where it is. Raises ValueError for a wrong shape or a
robot without an arm angle. Large batches release the GIL.)doc")
      .def_property_readonly(
          "has_arm_angle", [](const PyRobot& self) { return has_arm_angle(self.robot); },
          "True for a 7-joint arm with a spherical shoulder and wrist (kinematic_class "
          "'spherical_shoulder_wrist'): Robot.arm_angle and the arm_angle options apply.")
      .def("__repr__", [](const PyRobot& self) {
        return fmt::format("dhik.Robot({}, dof={}, convention='{}')",
                           py::repr(utf8(self.robot.name())).cast<std::string>(), self.robot.dof(),
                           to_string(self.robot.convention()));
      });
  bind_state(m, cls, "Robot", "use Robot.load (a built-in robot, a robot file or a URDF file) or Robot.from_yaml",
             &robot_state, &robot_from_state);
  m.def(
      "import_urdf",
      [](const py::object& path, const py::object& xml, const std::string& file, const py::object& base,
         const py::object& tip, const std::string& convention, const std::string& units, bool snap,
         const py::object& snap_angle, const py::object& snap_length, const py::object& max_offset) {
        const io::UrdfOptions o = urdf_options(base, tip, convention, units, snap, snap_angle, snap_length, max_offset);
        io::UrdfImport r = urdf_import(path, xml, file, o);
        py::list snapped;
        for (const std::string& line : r.snapped) snapped.append(utf8(line));
        py::dict d;
        d["robot"] = py::cast(std::make_unique<PyRobot>(std::move(r.robot)));
        d["base"] = utf8(r.base);
        d["tip"] = utf8(r.tip);
        d["residual_position"] = r.residual_position;
        d["residual_orientation"] = r.residual_orientation;
        d["snapped"] = snapped;
        return d;
      },
      py::arg("path") = py::none(), py::kw_only(), py::arg("xml") = py::none(), py::arg("file") = "<string>",
      py::arg("base") = py::none(), py::arg("tip") = py::none(), py::arg("convention") = "standard",
      py::arg("units") = "m-rad", py::arg("snap") = true, py::arg("snap_angle") = io::kUrdfSnapAngle,
      py::arg("snap_length") = io::kUrdfSnapLength, py::arg("max_offset") = 0.0,
      R"doc(Robot.from_urdf, with what the conversion did: a dict of robot, base and tip (the links used),
residual_position (m) and residual_orientation (rad) (the largest FK deviation from the URDF chain,
at q = 0 and 1000 random configurations within the limits) and snapped (one line per snapped
feature).)doc");
  return cls;
}

}  // namespace dhik::python
