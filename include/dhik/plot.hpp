#pragma once
/// Convergence plots: a solve's trace (the error after every iteration) as CSV in and out, and
/// SVG figures of position and orientation error against iteration on log-scale axes, as the
/// seed paper's Figures 2 and 3. No plotting dependency: the SVG is written here, as deterministic
/// text (the same traces give the same bytes), so that it can be compared with a golden file.

#include <string>
#include <vector>

#include "dhik/ik.hpp"
#include "dhik/paper.hpp"

namespace dhik::plot {

/// One solve's trace, as IkResult::trace holds it (SI) with the units to show it in.
struct Trace {
  std::string label;           ///< the legend's text
  std::string source;          ///< the file it was read from, for messages (may be empty)
  Units units;                 ///< the units of the file, and of the plot's axes
  std::vector<TraceRow> rows;  ///< SI: m and rad
};

/// The CSV that `dhik ik --trace` writes: `iteration,position_error_<length>,orientation_error_<angle>,alpha`
/// with the errors in `units` (e.g. position_error_mm, orientation_error_deg).
std::string trace_csv(const std::vector<TraceRow>& rows, const Units& units);

/// Reads such a CSV. The header names the units; `alpha` may be left out. Iterations are integers
/// >= 0 in increasing order, errors finite and >= 0. Throws dhik::Error naming the file, the line,
/// the column and the value of the first problem, and for a file with no rows.
Trace parse_trace_csv(const std::string& text, const std::string& file = "<string>");
/// Reads a trace file; the label is the file's name without folder and extension.
Trace load_trace_csv(const std::string& path);

struct PlotOptions {
  std::string title = "Convergence";
  std::string subtitle;  ///< a second, smaller line under the title (may be empty)
  int width = 760;       ///< px, 320 to 4000
  int height = 620;      ///< px, 320 to 4000
};

/// Two panels, position error and orientation error against iteration, on log-scale y axes with
/// decade ticks, labelled axes with units, and a legend with one entry per trace (up to 8 have
/// their own colour and dash pattern; more repeat them). Errors of 0 are drawn on the lower edge.
/// Throws dhik::Error when there is no trace, a trace has no rows, the traces' units differ, or an
/// option is out of range.
std::string convergence_svg(const std::vector<Trace>& traces, const PlotOptions& options = {});

/// The paper's figure for one of its cases: the single method (Algorithm 1) against the parallel
/// one (Algorithm 2) on the same target, titled "Table <table>, row <row>" with the robot and the
/// target; the legend gives each method's iterations, and the subtitle the paper's. `row` is 1-based
/// within the case's table.
std::string paper_figure_svg(const paper::Case& c, int row, const Trace& single, const Trace& parallel);
/// The same for one of the built-in cases (paper::builtin_cases_tsv()), named by its table (e.g.
/// "II-a") and 1-based row; throws dhik::Error when there is no such case.
std::string paper_figure_svg(const std::string& table, int row, const Trace& single, const Trace& parallel);
/// The file name of that figure: "table_<table>_row<row>.svg", e.g. "table_II-c_row3.svg".
std::string paper_figure_file_name(const paper::Case& c, int row);

}  // namespace dhik::plot
