#pragma once
/// URDF in: the serial chain between two links of a URDF file, as an exact D-H robot.
///
/// The chain from the base link to the tip link is read (fixed joints folded into their
/// neighbours; revolute, continuous and prismatic joints kept; mimic, planar and floating joints on
/// the chain refused), and converted into a D-H table (standard or modified) with a base and a tool
/// transform that absorb what D-H cannot express: the URDF base frame's pose relative to D-H frame
/// 0 and the tip link's frame relative to the last D-H frame. Joint names, limits and types are kept;
/// lengths are metres and angles radians inside, as everywhere in dhik.
///
/// Exactness: without snapping, FK of the D-H robot equals FK of the URDF chain to 1e-12 m and
/// 1e-12 rad (times the chain's length in metres, for chains longer than 1 m) at every q, or the
/// conversion refuses. With snapping (the default), geometry within `snap_angle` of parallel,
/// perpendicular or a quarter turn, or within `snap_length` of meeting or of a zero offset, is made
/// exact (the downstream chain moved rigidly by the small correction); the resulting FK deviation
/// from the URDF chain is measured and reported in UrdfImport.

#include <string>
#include <vector>

#include "dhik/robot.hpp"

namespace dhik::io {

/// Default snapping tolerances: rounded rpy values (1.5708, 3.14159, 1.570796) are 2.7e-6 to
/// 3.7e-6 rad off, and lengths derived from them a few micrometres over a metre.
inline constexpr double kUrdfSnapAngle = 1e-5;   ///< rad
inline constexpr double kUrdfSnapLength = 1e-5;  ///< m

struct UrdfOptions {
  std::string base;  ///< base link; empty: the root link
  /// Tip link; empty: the one leaf link below the base with a movable joint on the way (an error
  /// lists the candidates when there are several).
  std::string tip;
  DhConvention convention = DhConvention::standard;
  /// The units the robot is printed and read in (SI inside either way). URDF is metres and radians.
  Units units{LengthUnit::m, AngleUnit::rad};
  /// Snap near-parallel, near-perpendicular, near-meeting geometry and near-zero offsets (see the
  /// header comment). Off: the conversion is exact or refuses.
  bool snap = true;
  double snap_angle = kUrdfSnapAngle;    ///< rad, in [0, 0.1]
  double snap_length = kUrdfSnapLength;  ///< m, in [0, 0.1]
  /// No D-H origin may lie farther than this from the URDF joint it stands for (the common normal of
  /// two nearly parallel axes runs off towards infinity): such a pair is refused, naming the two
  /// joints. 0: 10 m or 10 times the chain's length, whichever is more.
  double max_offset = 0.0;
};

/// What import_urdf made, and how close it is to the URDF chain.
struct UrdfImport {
  Robot robot;
  std::string file;  ///< as given
  std::string base;  ///< the base link used
  std::string tip;   ///< the tip link used
  /// Largest FK deviation of `robot` from the URDF chain, measured at q = 0 and at 1000 random
  /// configurations within the limits: metres and radians. Round-off only (below 1e-12) without
  /// snapping.
  double residual_position = 0.0;
  double residual_orientation = 0.0;
  /// One line per snapped feature: the joints, what was snapped and by how much, in the robot's
  /// units (UrdfOptions::units).
  std::vector<std::string> snapped;
};

/// Converts URDF text. `file` names it in errors and in the robot's source. Throws dhik::Error with
/// the file, line, element and value of the first problem (XML errors, missing or unknown links,
/// cycles, a tip not below the base, non-finite or out-of-range numbers, joints that cannot be in a
/// D-H chain, axis pairs that cannot be represented within the tolerances).
UrdfImport import_urdf(const std::string& xml, const std::string& file = "<string>", const UrdfOptions& options = {});
/// Reads and converts a URDF file.
UrdfImport import_urdf_file(const std::string& path, const UrdfOptions& options = {});
/// import_urdf_file(path, options).robot.
Robot load_urdf(const std::string& path, const UrdfOptions& options = {});

/// True when `path` ends in .urdf (any case): io::load_robot reads it as URDF.
bool is_urdf_path(const std::string& path);

/// io::load_robot with the options for a URDF path (load_urdf). For a built-in robot or a YAML file
/// the options must be left as they are by default: a base, a tip or other units are an error.
Robot load_robot(const std::string& name_or_path, const UrdfOptions& urdf);

}  // namespace dhik::io
