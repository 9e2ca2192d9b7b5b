#include <fmt/format.h>

#include <charconv>

#include "common.hpp"

namespace dhik::cli {

void add_plot(CLI::App& app, Outcome& /*out*/) {
  auto* cmd = app.add_subcommand(
      "plot", "Convergence plot (SVG) of traces written by dhik ik --trace: error against iteration, log scale");
  struct Args {
    std::vector<std::string> traces, labels;
    std::string out, title = "Convergence", subtitle;
    int width = plot::PlotOptions{}.width, height = plot::PlotOptions{}.height;
    std::vector<std::string> paper_case;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("traces", a->traces, "Trace CSV files (dhik ik --trace FILE)")->required();
  cmd->add_option("--labels", a->labels, "One legend label per trace (default: the file names)");
  cmd->add_option("-o,--out", a->out, "Write the SVG here (atomically); default or '-': stdout");
  cmd->add_option("--title", a->title, "The plot's title");
  cmd->add_option("--subtitle", a->subtitle, "A second line under the title");
  cmd->add_option("--width", a->width, "Width in px")->transform(integer_in(320, 4000));
  cmd->add_option("--height", a->height, "Height in px")->transform(integer_in(320, 4000));
  cmd->add_option("--paper-case", a->paper_case,
                  "TABLE ROW: the paper's figure for that case (e.g. II-a 3), from two traces: the single method's "
                  "(--solver jacobian), then the parallel one's")
      ->expected(2);
  cmd->callback([a] {
    if (!a->labels.empty() && a->labels.size() != a->traces.size())
      throw Error(ErrorContext{{}, {}, {}, "--labels", fmt::format("{} labels", a->labels.size())},
                  fmt::format("give one label per trace ({} traces)", a->traces.size()));
    std::vector<plot::Trace> traces;
    for (std::size_t i = 0; i < a->traces.size(); ++i) {
      traces.push_back(plot::load_trace_csv(a->traces[i]));
      if (!a->labels.empty()) traces.back().label = a->labels[i];
    }
    if (!a->paper_case.empty()) {
      if (traces.size() != 2)
        throw Error(ErrorContext{{}, {}, {}, "--paper-case", fmt::format("{} traces", traces.size())},
                    "needs two traces: the single method's, then the parallel one's");
      const std::string& row_text = a->paper_case[1];
      int row = 0;
      const auto [end, ec] = std::from_chars(row_text.data(), row_text.data() + row_text.size(), row);
      if (ec != std::errc() || end != row_text.data() + row_text.size() || row < 1)
        throw Error(ErrorContext{{}, {}, {}, "--paper-case", row_text}, "the row must be a whole number from 1");
      write_file_or_stdout(a->out, plot::paper_figure_svg(a->paper_case[0], row, traces[0], traces[1]));
      return;
    }
    write_file_or_stdout(a->out, plot::convergence_svg(traces, {a->title, a->subtitle, a->width, a->height}));
  });
}

}  // namespace dhik::cli
