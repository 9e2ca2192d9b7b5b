#pragma once
/// Robot files (YAML) and the registry of built-in robots. Units are converted here and nowhere
/// else: a file's lengths and angles are read in its declared units and stored in SI.

#include <string>
#include <string_view>
#include <vector>

#include "dhik/robot.hpp"

namespace dhik::io {

/// Parses a robot description. `file` names it in error messages. Throws dhik::Error with the file,
/// the line, the field and the value of the first problem.
Robot parse_robot_yaml(const std::string& text, const std::string& file = "<string>");
/// Reads and parses a robot file.
Robot load_robot_file(const std::string& path);

/// Names of the built-in robots, sorted.
std::vector<std::string> builtin_robot_names();
/// True when `name` is a built-in robot.
bool is_builtin_robot(const std::string& name);
/// The YAML text of a built-in robot; throws dhik::Error for an unknown name.
const std::string& builtin_robot_yaml(const std::string& name);
/// A built-in robot by name, or else a robot file by path: YAML, or URDF for a path ending in .urdf
/// (its root link to its one tip, with io::UrdfOptions' defaults: see urdf.hpp).
Robot load_robot(const std::string& name_or_path);

/// Values of `robot` that read as written in the other angle unit, one sentence each (empty: none).
/// Loading takes them (they are valid), and for robot files (not URDF, always in rad) the CLI and
/// Python's Robot.load say them. In a file in rad: a twist or offset beyond a turn (90 rad),
/// revolute limits beyond two turns ([-170, 170] rad is 27 turns). In a file in deg: a twist or
/// offset within 0.01 of a multiple of pi/2 as a number of degrees (1.5708 or 3.14 deg), or, with
/// two revolute joints or more, every revolute limit within 2 pi (6.28) deg. Each with 0.01 of
/// slack, so that rounded values (6.2832 rad) count as what they round. Base and tool angles are
/// not checked (the robot keeps their rotation, not the numbers).
std::vector<std::string> unit_notes(const Robot& robot);

/// `si` in a unit whose reader multiplies by `to_si` (a length or angle unit's to-SI factor), as a
/// file would say it: of the doubles within 4 ulps of the quotient whose product with to_si is si
/// again, the one printed shortest (15 deg, where the quotient is 14.999999999999998); the quotient
/// where none is. What robot_yaml writes and `dhik show --json` prints.
double as_written(double si, double to_si);
/// The decimal with the fewest significant digits within `tolerance` of v (0 where |v| is within
/// it): for a number known to that precision only, such as an angle recovered from a rotation.
double nearly_as_written(double v, double tolerance);
/// A rotation's A, B, C angles (abc_from_rotation) in `units`' angle unit, each the shortest decimal
/// within 1e-15 rad (nearly_as_written): [15, 30, 45] deg, not 44.99999999999999 for the last. What
/// robot_yaml writes for a base or tool and `dhik show --json` and `dhik fk --json` print.
Eigen::Vector3d angles_as_written(const Eigen::Matrix3d& rotation, const Units& units);

/// The robot file (the schema parse_robot_yaml reads) of `robot`, in the robot's units, reading back
/// to the same robot: bit for bit where the units can say each value (as_written), else within an
/// ulp or two (a URDF's 1.7628 rad limit has no decimal in deg that reads back to it exactly, and a
/// base's rotation goes through its A, B, C angles). `comment`'s lines come first, each after "# ".
std::string robot_yaml(const Robot& robot, const std::string& comment = {});

/// An output file written in pieces and put in place atomically and durably. The data go to a
/// temporary file beside `path`; commit() flushes and fsyncs it, renames it over `path` and fsyncs
/// the directory, so that a completed run survives a power cut. Destroyed without commit() (an
/// error, an interrupt), it removes the temporary file and leaves `path` as it was. A symbolic link
/// is written through (the file it leads to is replaced, the link kept), and a replaced file keeps
/// its mode (and owner, where allowed). The path "-" (or an empty one) writes to standard output,
/// and a path that is a pipe or a device (/dev/stdout, /dev/null) is written through: there, what
/// was written stays written. A directory is refused. Errors throw dhik::Error naming the path.
class OutputFile {
 public:
  explicit OutputFile(std::string path);
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile();

  void write(std::string_view data);
  /// Puts the file in place (stdout: flushes). Nothing may be written after.
  void commit();
  [[nodiscard]] bool is_stdout() const noexcept { return fd_ == 1; }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  /// The temporary file that commit() renames into place; empty when written through (stdout, a
  /// pipe, a device). A signal handler that ends the program may unlink it.
  [[nodiscard]] const std::string& temporary_path() const noexcept { return tmp_; }

 private:
  void flush();
  std::string path_, target_, tmp_;  ///< target_: path_ with its symbolic links followed
  int fd_ = -1;
  std::string buffer_;
  bool committed_ = false;
  bool stream_ = false;     ///< a pipe or a device, written through
  bool keep_mode_ = false;  ///< a regular file is replaced: its mode_, uid_ and gid_
  unsigned mode_ = 0, uid_ = 0, gid_ = 0;
};

/// Writes `content` to `path` atomically and durably with an OutputFile. On failure the old file
/// (if any) is untouched and dhik::Error names the path.
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace dhik::io
