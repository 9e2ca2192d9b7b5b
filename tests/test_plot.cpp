// Convergence plots: the trace CSV in and out, clear errors for bad traces, the SVG's geometry
// against hand-computed coordinates, and the paper's figure against a golden file.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "dhik/dhik.hpp"
#include "test_support.hpp"

namespace dhik {
namespace {

const std::string kData = DHIK_TEST_DATA;

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

using test::error_message;

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST(TraceCsv, WritesAndReadsBackInTheRobotsUnits) {
  const std::vector<TraceRow> rows = {{0, 0.25, 0.5, 1.0}, {1, 1.5e-3, 2e-4, 0.5}, {7, 0.0, 0.0, 0.25}};
  const Units mm_deg{LengthUnit::mm, AngleUnit::deg};
  const std::string csv = plot::trace_csv(rows, mm_deg);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "iteration,position_error_mm,orientation_error_deg,alpha");
  EXPECT_NE(csv.find("\n1,1.5,0.0114591559,0.5\n"), std::string::npos) << csv;  // 2e-4 rad = 0.0114591559 deg
  const plot::Trace t = plot::parse_trace_csv(csv, "t.csv");
  EXPECT_EQ(t.units.length, LengthUnit::mm);
  EXPECT_EQ(t.units.angle, AngleUnit::deg);
  ASSERT_EQ(t.rows.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(t.rows[i].iteration, rows[i].iteration);
    EXPECT_NEAR(t.rows[i].position_error, rows[i].position_error, 1e-8 * rows[i].position_error);
    EXPECT_NEAR(t.rows[i].orientation_error, rows[i].orientation_error, 1e-8 * rows[i].orientation_error);
    EXPECT_DOUBLE_EQ(t.rows[i].alpha, rows[i].alpha);
  }
  const plot::Trace si = plot::parse_trace_csv("iteration,position_error_m,orientation_error_rad\n3,0.5,0.25\n");
  EXPECT_EQ(si.units.length, LengthUnit::m);
  EXPECT_DOUBLE_EQ(si.rows[0].position_error, 0.5);
  EXPECT_DOUBLE_EQ(si.rows[0].orientation_error, 0.25);
}

TEST(TraceCsv, ReadsWhatDhikIkWrites) {
  const plot::Trace t = plot::load_trace_csv(kData + "/trace_II-a_row3_single.csv");
  EXPECT_EQ(t.label, "trace_II-a_row3_single");
  ASSERT_EQ(t.rows.size(), 47u);
  EXPECT_EQ(t.rows.front().iteration, 0);
  EXPECT_EQ(t.rows.back().iteration, 46);
  EXPECT_LT(t.rows.back().position_error, 1e-3);  // the paper's stop: |X - X_final| < 1 (mm, deg)
}

TEST(TraceCsv, BadTracesSayWhereAndWhat) {
  const std::string h = "iteration,position_error_mm,orientation_error_deg,alpha\n";
  const auto fails = [](const std::string& text) {
    return error_message([&] { plot::parse_trace_csv(text, "t.csv"); });
  };
  EXPECT_EQ(fails(""), "t.csv: field 'header': the trace is empty: it needs a header row (value: (none))");
  EXPECT_EQ(fails(h), "t.csv: field 'rows': the trace has a header but no rows (value: (none))");
  EXPECT_NE(fails("iteration,position_error_cm,orientation_error_deg\n0,1,1\n")
                .find("t.csv:1: field 'header': a trace starts with the header iteration,position_error_<mm|m>"),
            std::string::npos);
  EXPECT_NE(fails("x,y,z\n").find("t.csv:1: field 'header'"), std::string::npos);
  EXPECT_EQ(fails(h + "0,1,1,1\n1,abc,1,1\n"), "t.csv:3: field 'position_error_mm': not a number (value: abc)");
  EXPECT_EQ(fails(h + "0,1,,1\n"), "t.csv:2: field 'orientation_error_deg': not a number (value: (empty))");
  EXPECT_EQ(fails(h + "0,nan,1,1\n"), "t.csv:2: field 'position_error_mm': must be finite (value: nan)");
  EXPECT_EQ(fails(h + "0,inf,1,1\n"), "t.csv:2: field 'position_error_mm': must be finite (value: inf)");
  EXPECT_EQ(fails(h + "0,-1,1,1\n"), "t.csv:2: field 'position_error_mm': an error cannot be negative (value: -1)");
  EXPECT_EQ(fails(h + "0.5,1,1,1\n"), "t.csv:2: field 'iteration': must be a whole number from 0 to 1e9 (value: 0.5)");
  EXPECT_EQ(fails(h + "-1,1,1,1\n"), "t.csv:2: field 'iteration': must be a whole number from 0 to 1e9 (value: -1)");
  EXPECT_EQ(fails(h + "2,1,1,1\n2,1,1,1\n"),
            "t.csv:3: field 'iteration': iterations must increase (the row before has 2) (value: 2)");
  EXPECT_EQ(fails(h + "0,1,1\n"), "t.csv:2: field 'row': expected 4 values, as in the header (value: 3 values)");
  EXPECT_EQ(error_message([] { plot::load_trace_csv("/nonexistent/trace.csv"); }),
            "/nonexistent/trace.csv: cannot open the trace file");
  // Comments, blank lines and CRLF line ends are fine.
  EXPECT_EQ(plot::parse_trace_csv("# made by hand\r\n" + h + "\r\n0,1,1,1\r\n").rows.size(), 1u);
}

TEST(ConvergenceSvg, PutsPointsWhereALogScaleSays) {
  // 100 mm at iteration 0 and 0.01 mm at iteration 10: the y axis spans the decades 1e-2 to 1e2, so
  // the first point is at the panel's top left and the last at its bottom right. With the default
  // 760 x 620 px: the panels start at x = 84 and are 652 px wide; no subtitle and one legend row put
  // the upper panel at y = 58, and each panel is (620 - 58 - 52 - 22) / 2 = 244 px high.
  plot::Trace t{"a", "", {LengthUnit::mm, AngleUnit::deg}, {{0, 0.1, 0.0, 0}, {10, 1e-5, 0.0, 0}}};
  const std::string svg = plot::convergence_svg({t});
  EXPECT_NE(svg.find("points=\"84.00,58.00 736.00,302.00\""), std::string::npos) << svg;
  // Orientation errors of 0 lie on the lower panel's lower edge, 58 + 244 + 22 + 244 = 568, which is
  // labelled 0 (not a decade: drawn on 10^-1's labelled tick, a 0 read as 0.1) ...
  EXPECT_NE(svg.find("points=\"84.00,568.00 736.00,568.00\""), std::string::npos) << svg;
  EXPECT_NE(svg.find("y=\"572.00\" text-anchor=\"end\">0</text>"), std::string::npos) << svg;
  // ... and the upper panel, without zeros, has no 0 line: its lowest tick is 10^-2, at 302.
  EXPECT_EQ(svg.find("y=\"306.00\" text-anchor=\"end\">0</text>"), std::string::npos) << svg;
  // A 0 among positive values: a slot of its own below their lowest decade (1e-1 .. 1e0 and the 0
  // line: three slots of 244 / 2 px), the 0 at the edge and 0.1 one slot above it.
  plot::Trace z{"z", "", {LengthUnit::m, AngleUnit::rad}, {{0, 1e-3, 1.0, 0}, {1, 1e-3, 0.1, 0}, {2, 1e-3, 0.0, 0}}};
  const std::string with_zero = plot::convergence_svg({z});
  EXPECT_NE(with_zero.find("points=\"84.00,324.00 410.00,446.00 736.00,568.00\""), std::string::npos) << with_zero;
  EXPECT_NE(with_zero.find("y=\"572.00\" text-anchor=\"end\">0</text>"), std::string::npos) << with_zero;
  EXPECT_NE(svg.find(">position error (mm)<"), std::string::npos);
  EXPECT_NE(svg.find(">orientation error (deg)<"), std::string::npos);
  EXPECT_NE(svg.find(">iteration<"), std::string::npos);
  // Decades 1e-2 .. 1e2 labelled as powers of ten, iterations 0, 2, ..., 10.
  EXPECT_NE(svg.find(">10<tspan dy=\"-5\" font-size=\"9\">\u22122</tspan></text>"), std::string::npos);
  EXPECT_NE(svg.find(">10<tspan dy=\"-5\" font-size=\"9\">2</tspan></text>"), std::string::npos);
  EXPECT_NE(svg.find("text-anchor=\"middle\">10</text>"), std::string::npos);
  EXPECT_EQ(svg, plot::convergence_svg({t})) << "the same traces give the same text";
}

TEST(ConvergenceSvg, OneLineAndLegendEntryPerTraceAndEscapedText) {
  std::vector<plot::Trace> traces;
  for (int k = 0; k < 10; ++k)
    traces.push_back({"trace " + std::to_string(k), "", {}, {{0, 1.0 + k, 0.5, 0}, {100, 1e-6, 1e-7, 0}}});
  traces[3].label = "a<b & \"c\" \xff";
  plot::PlotOptions o;
  o.title = "<title>";
  const std::string svg = plot::convergence_svg(traces, o);
  EXPECT_EQ(count(svg, "<polyline"), 2 * traces.size());
  EXPECT_EQ(count(svg, "stroke=\"#0072B2\""), 3u * 2u) << "the first colour again for the ninth trace";
  EXPECT_NE(svg.find(">a&lt;b &amp; &quot;c&quot; \xEF\xBF\xBD<"), std::string::npos);
  EXPECT_NE(svg.find("<title>&lt;title&gt;</title>"), std::string::npos);
  EXPECT_EQ(svg.find("\xff"), std::string::npos);
}

TEST(ConvergenceSvg, RefusesWhatItCannotDraw) {
  const plot::Trace mm{"a", "a.csv", {LengthUnit::mm, AngleUnit::deg}, {{0, 1, 1, 0}}};
  const plot::Trace m{"b", "b.csv", {LengthUnit::m, AngleUnit::rad}, {{0, 1, 1, 0}}};
  EXPECT_EQ(error_message([] { plot::convergence_svg({}); }),
            "field 'traces': a plot needs at least one trace (value: (none))");
  EXPECT_EQ(error_message([&] {
              plot::convergence_svg({mm, m});
            }),
            "b.csv: field 'units': all traces must be in the same units; the first is in mm and deg (value: m, rad)");
  EXPECT_EQ(error_message([&] {
              plot::convergence_svg({plot::Trace{"e", "e.csv", {}, {}}});
            }),
            "e.csv: field 'rows': trace 'e' has no rows (value: (none))");
  plot::PlotOptions o;
  o.width = 100;
  EXPECT_EQ(error_message([&] { plot::convergence_svg({mm}, o); }),
            "field 'width': must be from 320 to 4000 px (value: 100)");
}

TEST(PaperFigure, MatchesTheGoldenFile) {
  plot::Trace single = plot::load_trace_csv(kData + "/trace_II-a_row3_single.csv");
  plot::Trace parallel = plot::load_trace_csv(kData + "/trace_II-a_row3_parallel.csv");
  const std::string svg = plot::paper_figure_svg("II-a", 3, single, parallel);
  const std::string golden_path = kData + "/paper_figure_II-a_row3.svg";
  const std::string golden = read(golden_path);
  if (svg != golden) {
    const std::string actual = ::testing::TempDir() + "paper_figure_II-a_row3.svg";
    std::ofstream(actual, std::ios::binary) << svg;
    FAIL() << "the SVG differs from " << golden_path << "; if the change is meant, cp " << actual << " " << golden_path;
  }
  EXPECT_NE(svg.find(">Table II-a, row 3: puma260<"), std::string::npos);
  EXPECT_NE(svg.find("single inverse Jacobian (Algorithm 1): 46 iterations"), std::string::npos);
  EXPECT_NE(svg.find("parallel inverse Jacobians (Algorithm 2): 6 iterations"), std::string::npos);
  EXPECT_NE(svg.find("the paper: 40 (single) and 25 (parallel) iterations"), std::string::npos);
  const auto cases = paper::parse_cases(paper::builtin_cases_tsv());
  EXPECT_EQ(plot::paper_figure_file_name(cases[2], 3), "table_II-a_row3.svg");
  EXPECT_EQ(error_message([&] { plot::paper_figure_svg("II-a", 5, single, parallel); }),
            "field 'row': Table II-a has rows 1 to 4 (value: 5)");
  EXPECT_EQ(error_message([&] { plot::paper_figure_svg("II-z", 1, single, parallel); }),
            "field 'table': the paper has no such table (II-a to IV) (value: II-z)");
}

}  // namespace
}  // namespace dhik
