#pragma once
/// The data of the 3D view that `dhik view` writes: one JSON object that the page (web/src) reads,
/// holding the robot's D-H table, the configurations to switch between, an optional path to
/// animate and an optional target. The page itself (three.js, bundled at build time) lives in the
/// CLI; this part is plain data, so that new pictures (every IK solution, a planned path) are data
/// only.

#include <optional>
#include <string>
#include <vector>

#include "dhik/robot.hpp"

namespace dhik::view {

/// One configuration of the arm (SI), with the text the page shows for it.
struct Configuration {
  std::string label;
  Eigen::VectorXd q;  ///< SI: rad for revolute joints, m for prismatic ones
  double time = 0.0;  ///< a path step's time (or index), in the file's own unit; NaN: an empty time cell
  int line = 0;       ///< 1-based line in the file it came from (0: not from a file)
};

struct Scene {
  std::string title;
  /// The configurations the page switches between; the first is shown first. Empty: "home".
  std::vector<Configuration> configurations;
  /// A path animated with a time slider (empty: none); time_label names its time column.
  std::vector<Configuration> path;
  std::string path_time_label = "row";
  std::optional<Transform> target;  ///< base_T_tool wanted, drawn as a frame
  std::string target_label;
};

/// Rows of configurations read from a CSV file (see parse_configurations_csv).
struct ConfigurationTable {
  std::vector<Configuration> rows;
  std::string time_label;          ///< "time", "t", "index" or "row": where Configuration::time came from
  std::vector<int> skipped_lines;  ///< rows with every q cell empty (as results files write unreadable rows)
};

/// Reads any CSV whose header names the columns q1 ... qn (n the robot's joints), in the robot's
/// units, with any other columns beside them: `dhik ik --targets` results, a future `dhik path`'s
/// output, a hand-written list. A `label` column (else `status`) labels each row; a `time` (or `t`,
/// else `index`) column times it (an empty cell: NaN, no time), else the 1-based row number does.
/// Cells may be quoted ("elbow up, flip"). Lines starting with '#' are comments. Throws dhik::Error naming the file,
/// line, column and value: a missing or repeated q column, a q beyond qn, a row of another length, a q cell that is not
/// a finite number, no rows.
ConfigurationTable parse_configurations_csv(const std::string& text, const std::string& file, const Robot& robot);
ConfigurationTable load_configurations_csv(const std::string& path, const Robot& robot);

/// A path to animate (Scene::path, `dhik view --path`): parse_configurations_csv's table, whose
/// times must not decrease, since a path runs forward. A row timed before the row above it, or
/// with an empty time cell, throws dhik::Error naming the file, the line, the time column and the
/// value.
ConfigurationTable parse_path_csv(const std::string& text, const std::string& file, const Robot& robot);
ConfigurationTable load_path_csv(const std::string& path, const Robot& robot);

/// Each joint at 0 where 0 is within its limits, else at the middle of its limits.
Eigen::VectorXd home_configuration(const Robot& robot);

/// The page's data as one JSON object (the format is "dhik-view", version 1; ARCHITECTURE.md
/// describes it), safe to embed in an HTML <script> element: every '<' is written as \u003c.
/// Throws dhik::Error when a configuration has the wrong size or is not finite, or when a path's
/// time is not finite or goes back.
std::string scene_json(const Robot& robot, const Scene& scene);

}  // namespace dhik::view
