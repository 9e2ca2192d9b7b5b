#pragma once
/// Robot files (YAML) and the registry of built-in robots. Units are converted here and nowhere
/// else: a file's lengths and angles are read in its declared units and stored in SI.

#include <string>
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

/// The robot file (the schema parse_robot_yaml reads) of `robot`, in the robot's units, reading back
/// to the same robot. `comment`'s lines come first, each after "# ".
std::string robot_yaml(const Robot& robot, const std::string& comment = {});

/// Writes `content` to `path` atomically: a temporary file beside it, then a rename. On failure the
/// old file (if any) is untouched and dhik::Error names the path.
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace dhik::io
