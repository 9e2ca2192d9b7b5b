#include "dhik/plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>

#include "csv.hpp"
#include "dhik/error.hpp"
#include "text.hpp"

namespace dhik::plot {

// ---------------------------------------------------------------------------------------------
// Trace CSV

std::string trace_csv(const std::vector<TraceRow>& rows, const Units& units) {
  std::string s = fmt::format("iteration,position_error_{},orientation_error_{},alpha\n", to_string(units.length),
                              to_string(units.angle));
  for (const auto& row : rows)
    s += fmt::format("{},{:.9g},{:.9g},{:.6g}\n", row.iteration, row.position_error / units.length_to_si(),
                     row.orientation_error / units.angle_to_si(), row.alpha);
  return s;
}

namespace {

template <class Unit>
bool unit_from_suffix(const std::string& column, const std::string& prefix, std::initializer_list<Unit> units,
                      Unit& out) {
  for (const Unit u : units)
    if (column == prefix + to_string(u)) {
      out = u;
      return true;
    }
  return false;
}

}  // namespace

Trace parse_trace_csv(const std::string& text, const std::string& file) {
  Trace trace;
  trace.source = file;
  std::size_t columns = 0;
  detail::for_each_csv_line(text, [&](int line, const std::string& content) {
    const std::vector<std::string> cells = detail::split_csv_line(content, file, line);
    if (columns == 0) {  // the header
      const bool ok =
          (cells.size() == 3 || (cells.size() == 4 && cells[3] == "alpha")) && cells[0] == "iteration" &&
          unit_from_suffix(cells[1], "position_error_", {LengthUnit::m, LengthUnit::mm}, trace.units.length) &&
          unit_from_suffix(cells[2], "orientation_error_", {AngleUnit::rad, AngleUnit::deg}, trace.units.angle);
      if (!ok)
        throw Error(
            ErrorContext{file, line, {}, "header", content},
            "a trace starts with the header iteration,position_error_<mm|m>,orientation_error_<deg|rad>[,alpha] "
            "(as dhik ik --trace writes it)");
      columns = cells.size();
      return;
    }
    if (cells.size() != columns)
      throw Error(ErrorContext{file, line, {}, "row", fmt::format("{} values", cells.size())},
                  fmt::format("expected {} values, as in the header", columns));
    TraceRow row;
    const double it = detail::finite_cell(cells[0], "iteration", file, line);
    if (it < 0 || it != std::floor(it) || it > 1e9)
      throw Error(ErrorContext{file, line, {}, "iteration", cells[0]}, "must be a whole number from 0 to 1e9");
    row.iteration = static_cast<int>(it);
    if (!trace.rows.empty() && row.iteration <= trace.rows.back().iteration)
      throw Error(ErrorContext{file, line, {}, "iteration", cells[0]},
                  fmt::format("iterations must increase (the row before has {})", trace.rows.back().iteration));
    const std::string position_column = fmt::format("position_error_{}", to_string(trace.units.length));
    const std::string orientation_column = fmt::format("orientation_error_{}", to_string(trace.units.angle));
    const double p = detail::finite_cell(cells[1], position_column, file, line);
    const double o = detail::finite_cell(cells[2], orientation_column, file, line);
    if (p < 0) throw Error(ErrorContext{file, line, {}, position_column, cells[1]}, "an error cannot be negative");
    if (o < 0) throw Error(ErrorContext{file, line, {}, orientation_column, cells[2]}, "an error cannot be negative");
    row.position_error = p * trace.units.length_to_si();
    row.orientation_error = o * trace.units.angle_to_si();
    if (columns == 4) row.alpha = detail::finite_cell(cells[3], "alpha", file, line);
    trace.rows.push_back(row);
  });
  if (columns == 0)
    throw Error(ErrorContext{file, {}, {}, "header", "(none)"}, "the trace is empty: it needs a header row");
  if (trace.rows.empty())
    throw Error(ErrorContext{file, {}, {}, "rows", "(none)"}, "the trace has a header but no rows");
  return trace;
}

Trace load_trace_csv(const std::string& path) {
  Trace t = parse_trace_csv(detail::read_text_file(path, "trace file"), path);
  t.label = std::filesystem::path(path).stem().string();
  return t;
}

// ---------------------------------------------------------------------------------------------
// SVG

namespace {

struct Style {
  const char* colour;
  const char* dash;  // empty: solid
};
// Okabe and Ito's colour-blind safe palette, each with its own dash pattern as well.
constexpr std::array<Style, 8> kStyles = {{{"#0072B2", ""},
                                           {"#D55E00", "7 4"},
                                           {"#009E73", "2 3"},
                                           {"#CC79A7", "9 3 2 3"},
                                           {"#E69F00", "5 2"},
                                           {"#56B4E9", "1 2"},
                                           {"#000000", "12 4"},
                                           {"#999999", "3 2 1 2"}}};
constexpr double kFont = 12.0;
constexpr int kMarkersUpTo = 80;  // rows; longer traces are drawn as lines only

/// Pixel width of a text at a font size, estimated (0.6 em per character), for the legend's layout.
double text_width(const std::string& s, double size) {
  std::size_t chars = 0;
  for (const char c : s)
    if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) ++chars;  // count UTF-8 code points
  return 0.6 * size * static_cast<double>(chars);
}

/// "10" with a superscript exponent.
std::string decade_label(int k) {
  return fmt::format("10<tspan dy=\"-5\" font-size=\"{:g}\">{}{}</tspan>", kFont * 0.75, k < 0 ? "\u2212" : "",
                     std::abs(k));
}

/// The decades [lo, hi] that hold every positive value (at least one decade).
std::array<int, 2> decades(const std::vector<double>& values) {
  double lo = INFINITY, hi = 0;
  for (const double v : values)
    if (v > 0) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (!(hi > 0)) return {-1, 0};  // nothing positive: every value is drawn on the lower edge
  int a = static_cast<int>(std::floor(std::log10(lo)));
  int b = static_cast<int>(std::ceil(std::log10(hi)));
  if (b <= a) return {a - 1, a + 1};  // one power of ten: put it in the middle, clear of the lower edge
  return {a, b};
}

/// A step of 1, 2 or 5 times a power of ten giving at most about 7 ticks from 0 to `max`.
int tick_step(int max) {
  if (max <= 0) return 1;
  const double raw = max / 7.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double step = (norm <= 1 ? 1 : norm <= 2 ? 2 : norm <= 5 ? 5 : 10) * mag;
  return std::max(1, static_cast<int>(std::lround(step)));
}

class Svg {
 public:
  std::string out;
  template <class... Args>
  void line(fmt::format_string<Args...> f, Args&&... args) {
    out += fmt::format(f, std::forward<Args>(args)...);
    out += '\n';
  }
};

struct Panel {
  double top, height;
  int lo, hi;  // decades
  bool zero;   // a value is 0: the lowest slot is the 0 line (labelled "0"), not a decade
  std::string axis_label;
  double unit;  // SI -> shown
  bool orientation;
};

void draw_series_style(Svg& svg, const Style& st) {
  svg.out += fmt::format(" stroke=\"{}\" stroke-width=\"1.8\"", st.colour);
  if (*st.dash) svg.out += fmt::format(" stroke-dasharray=\"{}\"", st.dash);
}

}  // namespace

std::string convergence_svg(const std::vector<Trace>& traces, const PlotOptions& o) {
  if (traces.empty()) throw Error(ErrorContext{{}, {}, {}, "traces", "(none)"}, "a plot needs at least one trace");
  if (o.width < 320 || o.width > 4000)
    throw Error(ErrorContext{{}, {}, {}, "width", fmt::format("{}", o.width)}, "must be from 320 to 4000 px");
  if (o.height < 320 || o.height > 4000)
    throw Error(ErrorContext{{}, {}, {}, "height", fmt::format("{}", o.height)}, "must be from 320 to 4000 px");
  const Units units = traces.front().units;
  int max_iteration = 0;
  std::vector<double> position, orientation;
  for (const Trace& t : traces) {
    if (t.rows.empty())
      throw Error(ErrorContext{t.source, {}, {}, "rows", "(none)"}, fmt::format("trace '{}' has no rows", t.label));
    if (t.units.length != units.length || t.units.angle != units.angle)
      throw Error(
          ErrorContext{
              t.source, {}, {}, "units", fmt::format("{}, {}", to_string(t.units.length), to_string(t.units.angle))},
          fmt::format("all traces must be in the same units; the first is in {} and {}", to_string(units.length),
                      to_string(units.angle)));
    for (const TraceRow& r : t.rows) {
      max_iteration = std::max(max_iteration, r.iteration);
      position.push_back(r.position_error / units.length_to_si());
      orientation.push_back(r.orientation_error / units.angle_to_si());
    }
  }

  const double width = o.width, height = o.height;
  const double left = 84, right = 24, bottom = 52, gap = 22;
  const double plot_width = width - left - right;
  double y = o.subtitle.empty() ? 44 : 62;  // below the title (and subtitle): the legend
  // The legend flows left to right and wraps.
  struct Entry {
    double x, y;
  };
  std::vector<Entry> entries;
  double x = left;
  for (const Trace& t : traces) {
    const double w = 34 + text_width(t.label, kFont) + 18;
    if (x > left && x + w > width - right) {
      x = left;
      y += 18;
    }
    entries.push_back({x, y});
    x += w;
  }
  const double top = y + 14;
  const double panel_height = (height - top - bottom - gap) / 2;
  if (panel_height < 60)
    throw Error(ErrorContext{{}, {}, {}, "height", fmt::format("{}", o.height)},
                fmt::format("too small for {} traces' legend and two panels", traces.size()));

  // An error of exactly 0 (a converged closed form, a masked component) has no place on a log axis:
  // it goes on a line of its own below the lowest decade, labelled 0 (it was drawn on the lowest
  // decade's labelled tick, and read as that value).
  auto has_zero = [](const std::vector<double>& values) {
    return std::any_of(values.begin(), values.end(), [](double v) { return !(v > 0); });
  };
  const bool pzero = has_zero(position), ozero = has_zero(orientation);
  const auto [plo, phi] = decades(position);
  const auto [olo, ohi] = decades(orientation);
  const std::array<Panel, 2> panels = {
      Panel{top, panel_height, pzero ? plo - 1 : plo, phi, pzero,
            fmt::format("position error ({})", to_string(units.length)), units.length_to_si(), false},
      Panel{top + panel_height + gap, panel_height, ozero ? olo - 1 : olo, ohi, ozero,
            fmt::format("orientation error ({})", to_string(units.angle)), units.angle_to_si(), true}};
  const int step = tick_step(max_iteration);
  const int x_max = max_iteration == 0 ? 1 : (max_iteration + step - 1) / step * step;
  auto px = [&](double iteration) { return left + iteration / x_max * plot_width; };

  Svg svg;
  svg.line("<?xml version=\"1.0\" encoding=\"UTF-8\"?>");
  svg.line(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" font-size=\"{2:g}\" fill=\"#1d2430\">",
      o.width, o.height, kFont);
  svg.line("<title>{}</title>", detail::xml_text(o.title));
  svg.line("<rect width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>", o.width, o.height);
  svg.line("<text x=\"{:.2f}\" y=\"26\" font-size=\"17\" font-weight=\"bold\">{}</text>", left,
           detail::xml_text(o.title));
  if (!o.subtitle.empty())
    svg.line("<text x=\"{:.2f}\" y=\"45\" font-size=\"12.5\" fill=\"#5a6474\">{}</text>", left,
             detail::xml_text(o.subtitle));

  for (std::size_t s = 0; s < traces.size(); ++s) {
    const Style& st = kStyles[s % kStyles.size()];
    const Entry& e = entries[s];
    svg.out +=
        fmt::format("<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\"", e.x, e.y - 4, e.x + 28, e.y - 4);
    draw_series_style(svg, st);
    svg.out += "/>\n";
    if (traces[s].rows.size() <= kMarkersUpTo)
      svg.line("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"2.4\" fill=\"{}\"/>", e.x + 14, e.y - 4, st.colour);
    svg.line("<text x=\"{:.2f}\" y=\"{:.2f}\">{}</text>", e.x + 34, e.y, detail::xml_text(traces[s].label));
  }

  for (std::size_t k = 0; k < panels.size(); ++k) {
    const Panel& p = panels[k];
    const double y0 = p.top + p.height;  // the lower edge
    auto py = [&](double v) {
      if (!(v > 0)) return y0;
      return y0 - (std::log10(v) - p.lo) / (p.hi - p.lo) * p.height;
    };
    svg.line("<clipPath id=\"panel{}\"><rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\"/></clipPath>",
             k + 1, left - 3, p.top - 3, plot_width + 6, p.height + 6);
    // Decade grid lines and labels; minor ticks at 2..9 when there are few decades.
    const int span = p.hi - p.lo;
    const int label_every = std::max(1, (span + 7) / 8);
    for (int d = p.lo; d <= p.hi; ++d) {
      const double yd = y0 - static_cast<double>(d - p.lo) / span * p.height;
      if (d > p.lo && d < p.hi)
        svg.line("<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#e3e6ea\"/>", left, yd,
                 left + plot_width, yd);
      svg.line("<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#444\"/>", left - 5, yd, left,
               yd);
      if (p.zero && d == p.lo)
        svg.line("<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"end\">0</text>", left - 8, yd + 4);
      else if ((d - p.lo) % label_every == 0)
        svg.line("<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"end\">{}</text>", left - 8, yd + 4, decade_label(d));
      if (p.zero && d == p.lo) {  // the 0 line's slot: a break in the axis, no minor ticks
        const double yb = yd - 0.5 / span * p.height;
        svg.line("<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#444\"/>", left - 6, yb + 2,
                 left + 6, yb - 2);
        continue;
      }
      if (span <= 8 && d < p.hi)
        for (int m = 2; m <= 9; ++m) {
          const double ym = yd - std::log10(m) / span * p.height;
          svg.line("<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#444\"/>", left - 3, ym,
                   left, ym);
        }
    }
    // Iteration ticks: labelled under the lower panel only.
    for (int it = 0; it <= x_max; it += step) {
      svg.line("<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{0:.2f}\" y2=\"{2:.2f}\" stroke=\"#444\"/>", px(it), y0,
               y0 + 5);
      if (k + 1 == panels.size())
        svg.line("<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"middle\">{}</text>", px(it), y0 + 18, it);
    }
    svg.line("<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill=\"none\" stroke=\"#444\"/>", left,
             p.top, plot_width, p.height);
    svg.line("<text transform=\"translate(22 {:.2f}) rotate(-90)\" text-anchor=\"middle\">{}</text>",
             p.top + p.height / 2, detail::xml_text(p.axis_label));
    svg.line("<g clip-path=\"url(#panel{})\">", k + 1);
    for (std::size_t s = 0; s < traces.size(); ++s) {
      const Style& st = kStyles[s % kStyles.size()];
      const auto& rows = traces[s].rows;
      svg.out += "<polyline fill=\"none\" stroke-linejoin=\"round\"";
      draw_series_style(svg, st);
      svg.out += " points=\"";
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const double v = (p.orientation ? rows[i].orientation_error : rows[i].position_error) / p.unit;
        svg.out += fmt::format("{}{:.2f},{:.2f}", i ? " " : "", px(rows[i].iteration), py(v));
      }
      svg.out += "\"/>\n";
      if (rows.size() <= kMarkersUpTo)
        for (const TraceRow& r : rows) {
          const double v = (p.orientation ? r.orientation_error : r.position_error) / p.unit;
          svg.line("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"2.4\" fill=\"{}\"/>", px(r.iteration), py(v), st.colour);
        }
    }
    svg.line("</g>");
  }
  svg.line("<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"middle\">iteration</text>", left + plot_width / 2,
           height - 12);
  svg.line("</svg>");
  return svg.out;
}

std::string paper_figure_svg(const paper::Case& c, int row, const Trace& single, const Trace& parallel) {
  Trace s = single, p = parallel;
  const auto iterations = [](const Trace& t) { return t.rows.empty() ? 0 : t.rows.back().iteration; };
  s.label = fmt::format("single inverse Jacobian (Algorithm 1): {} iterations", iterations(single));
  p.label = fmt::format("parallel inverse Jacobians (Algorithm 2): {} iterations", iterations(parallel));
  PlotOptions o;
  o.title = fmt::format("Table {}, row {}: {}", c.table, row, c.robot);
  const Vector6& x = c.target;
  o.subtitle = fmt::format(
      "target x y z A B C = {:g} {:g} {:g} {:g} {:g} {:g} (mm, deg); the paper: {} (single) and {} (parallel) "
      "iterations",
      x[0], x[1], x[2], x[3], x[4], x[5], c.paper_iterations_single, c.paper_iterations_parallel);
  return convergence_svg({s, p}, o);
}

std::string paper_figure_svg(const std::string& table, int row, const Trace& single, const Trace& parallel) {
  const std::vector<paper::Case> cases = paper::parse_cases(paper::builtin_cases_tsv());
  int rows = 0;
  for (const paper::Case& c : cases)
    if (c.table == table && ++rows == row) return paper_figure_svg(c, row, single, parallel);
  if (rows == 0) throw Error(ErrorContext{{}, {}, {}, "table", table}, "the paper has no such table (II-a to IV)");
  throw Error(ErrorContext{{}, {}, {}, "row", fmt::format("{}", row)},
              fmt::format("Table {} has rows 1 to {}", table, rows));
}

std::string paper_figure_file_name(const paper::Case& c, int row) {
  std::string table = c.table;
  for (char& ch : table)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-') ch = '_';
  return fmt::format("table_{}_row{}.svg", table, row);
}

}  // namespace dhik::plot
