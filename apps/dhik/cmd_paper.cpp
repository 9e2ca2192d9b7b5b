// `dhik paper`: the seed paper's experiments (section IV, Tables II to IV) reproduced beside its
// own figures, then the averages over random reachable targets in the paper's trial counts. The
// library's paper module runs them; this file prints what it returns.
#include <fmt/format.h>

#include <filesystem>
#include <map>

#include "common.hpp"

namespace dhik::cli {
namespace {

struct PaperArgs {
  paper::ExperimentOptions options;
  bool json = false;
  std::string plots;  ///< a folder for the figures, one SVG per printed case
};

/// The paper's figures: for each printed case, the single method against the parallel one on the
/// same target, named after its table and row. Returns the number written.
int write_figures(const paper::ExperimentReport& rep, const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::map<std::string, int> rows;  // 1-based row within each table
  int written = 0;
  for (const auto& run : rep.cases) {
    const int row = ++rows[run.paper_case.table];
    const Robot r = io::load_robot(run.robot);
    const plot::Trace single{"", "", r.units(), run.single.trace}, parallel{"", "", r.units(), run.parallel.trace};
    io::write_file_atomically((std::filesystem::path(dir) / plot::paper_figure_file_name(run.paper_case, row)).string(),
                              plot::paper_figure_svg(run.paper_case, row, single, parallel));
    ++written;
  }
  return written;
}

/// The paper's units, mm and degrees, for printing the library's SI results.
const Units kPaperUnits{LengthUnit::mm, AngleUnit::deg};
double mm(double m) { return m / kPaperUnits.length_to_si(); }
double deg(double rad) { return rad / kPaperUnits.angle_to_si(); }

nlohmann::ordered_json run_json(const IkResult& r, const Robot& robot) {
  return {{"status", to_string(r.status)},
          {"iterations", r.iterations},
          {"position_error_mm", mm(r.position_error)},
          {"orientation_error_deg", deg(r.orientation_error)},
          {"time_ms", r.time_us * 1e-3},
          {"within_limits", r.within_limits},
          {"q", to_json(io::to_robot_units(robot, r.q))}};
}

nlohmann::ordered_json report_json(const paper::ExperimentReport& rep) {
  nlohmann::ordered_json doc;
  doc["settings"] = {{"eps_r", rep.options.eps_r},
                     {"threads", rep.threads},
                     {"candidates", rep.candidates},
                     {"sigma", rep.sigma},
                     {"seed", rep.options.seed},
                     {"attenuation", "exponential: alpha_t = max(0.2, 0.995^t)"},
                     {"home", "q = 0 (the paper never prints it)"}};
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const auto& run : rep.cases) {
    const paper::Case& c = run.paper_case;
    const Robot r = io::load_robot(run.robot);
    nlohmann::ordered_json row = {{"robot", c.robot},
                                  {"table", c.table},
                                  {"built_in", run.robot},
                                  {"target", to_json(c.target)},
                                  {"start", c.start ? to_json(*c.start) : nlohmann::ordered_json("home (q = 0)")},
                                  {"parallel", run_json(run.parallel, r)},
                                  {"single", run_json(run.single, r)},
                                  {"paper",
                                   {{"iterations_parallel", c.paper_iterations_parallel},
                                    {"iterations_single", c.paper_iterations_single},
                                    {"position_error_mm", c.paper_position_error_mm},
                                    {"orientation_error_deg", c.paper_orientation_error_deg},
                                    {"time_ms", c.paper_time_ms}}}};
    if (run.paper_q_reaches)
      row["paper_q_reaches"] = {{"position_error_mm", mm(run.paper_q_reaches->position)},
                                {"orientation_error_deg", deg(run.paper_q_reaches->orientation)}};
    if (run.c180)
      row["c180"] = {{"target", to_json(run.c180->target)},
                     {"parallel", run_json(run.c180->parallel, r)},
                     {"single", run_json(run.c180->single, r)}};
    rows.push_back(row);
  }
  doc["cases"] = rows;
  nlohmann::ordered_json averages = nlohmann::ordered_json::array();
  for (const auto& a : rep.averages)
    averages.push_back({{"robot", a.robot},
                        {"paper_robot", a.paper_robot},
                        {"trials", a.trials},
                        {"tolerance", a.tight ? "1e-6 m/rad" : fmt::format("eps_r={:g}", rep.options.eps_r)},
                        {"converged_parallel", a.converged_parallel},
                        {"converged_single", a.converged_single},
                        {"converged_lm", a.converged_lm},
                        {"mean_iterations_parallel", a.mean_iterations_parallel},
                        {"mean_iterations_single", a.mean_iterations_single},
                        {"mean_position_error_mm", mm(a.mean_position_error)},
                        {"mean_orientation_error_deg", deg(a.mean_orientation_error)},
                        {"mean_time_parallel_ms", a.mean_time_parallel_us * 1e-3},
                        {"mean_time_single_ms", a.mean_time_single_us * 1e-3},
                        {"median_time_lm_us", a.median_time_lm_us},
                        {"paper",
                         {{"iterations_parallel", a.paper.iterations_parallel},
                          {"iterations_single", a.paper.iterations_single},
                          {"position_error_mm", a.paper.position_error_mm},
                          {"orientation_error_deg", a.paper.orientation_error_deg},
                          {"time_ms", a.paper.time_ms}}}});
  doc["averages"] = averages;
  return doc;
}

void print_report(const paper::ExperimentReport& rep) {
  fmt::print("dhik paper: the seed paper's experiments, reproduced\n");
  fmt::print(
      "Stop: |X - X_final| < {} (the paper's eps_r, mm and deg); errors below are true ones: position distance and\n",
      rep.options.eps_r);
  fmt::print("the rotation angle of R_target^T R. Parallel: m = {} noisy Jacobians, sigma = {} rms(J), {} threads.\n",
             rep.candidates, rep.sigma, rep.threads);
  fmt::print("Start: as printed, or home, taken as q = 0 (the paper never prints the manufacturer's home).\n");
  fmt::print("'printed q' is the paper's own solution run through FK: how far it really is from its target.\n\n");
  std::string last_table;
  for (const auto& run : rep.cases) {
    const paper::Case& c = run.paper_case;
    if (c.table != last_table) {
      last_table = c.table;
      fmt::print("Table {} ({}{})\n", c.table, run.robot,
                 c.robot == "redundant7" ? ", standing in for the paper's 7-DoF robot" : "");
      fmt::print("  {:<34} {:>11} {:>13} {:>13} {:>17} {:>9} {:>14} {:>9} {:>9}\n", "target x y z A B C", "status",
                 "iter par/sgl", "paper iter", "err mm/deg (par)", "ms (par)", "paper err", "paper ms", "printed q");
    }
    const std::string printed = run.paper_q_reaches ? fmt::format("{:.2f}/{:.1f}", mm(run.paper_q_reaches->position),
                                                                  deg(run.paper_q_reaches->orientation))
                                                    : "-";
    std::string note;
    if (run.c180)
      note = fmt::format("  C=180 reading: {} {}/{} it, {:.2f} mm/{:.2f} deg", to_string(run.c180->parallel.status),
                         run.c180->parallel.iterations, run.c180->single.iterations,
                         mm(run.c180->parallel.position_error), deg(run.c180->parallel.orientation_error));
    if (c.robot == "redundant7") note = "  (on iiwa7, standing in)";
    fmt::print("  {:<34} {:>11} {:>13} {:>13} {:>17} {:>9.3f} {:>14} {:>9.3f} {:>9}{}\n",
               fmt::format("{:g} {:g} {:g} {:g} {:g} {:g}", c.target[0], c.target[1], c.target[2], c.target[3],
                           c.target[4], c.target[5]),
               to_string(run.parallel.status), fmt::format("{}/{}", run.parallel.iterations, run.single.iterations),
               fmt::format("{}/{}", c.paper_iterations_parallel, c.paper_iterations_single),
               fmt::format("{:.2f}/{:.2f}", mm(run.parallel.position_error), deg(run.parallel.orientation_error)),
               run.parallel.time_us * 1e-3,
               fmt::format("{:.2f}/{:.2f}", c.paper_position_error_mm, c.paper_orientation_error_deg), c.paper_time_ms,
               printed, note);
  }
  fmt::print(
      "\nAverages over random reachable targets (uniform q within the limits, FK gives the target; start home = 0)\n");
  fmt::print("  {:<9} {:>6} {:<10} {:>9} {:>9} {:>8} {:>16} {:>10} {:>10} {:>9} {:>8} | {:>20} {:>11}\n", "robot",
             "trials", "tolerance", "conv par", "conv sgl", "conv lm", "iter par/sgl", "err mm", "err deg", "ms par",
             "ms sgl", "paper iter par/sgl", "paper ms");
  for (const auto& a : rep.averages)
    fmt::print(
        "  {:<9} {:>6} {:<10} {:>9} {:>9} {:>8} {:>16} {:>10.3g} {:>10.3g} {:>9.3f} {:>8.3f} | {:>20} {:>11.3f}\n",
        a.robot, a.trials, a.tight ? "1e-6 m/rad" : fmt::format("eps_r={:g}", rep.options.eps_r),
        fmt::format("{}/{}", a.converged_parallel, a.trials), fmt::format("{}/{}", a.converged_single, a.trials),
        fmt::format("{}/{}", a.converged_lm, a.trials),
        fmt::format("{:.1f}/{:.1f}", a.mean_iterations_parallel, a.mean_iterations_single), mm(a.mean_position_error),
        deg(a.mean_orientation_error), a.mean_time_parallel_us * 1e-3, a.mean_time_single_us * 1e-3,
        fmt::format("{:.2f}/{:.2f}", a.paper.iterations_parallel, a.paper.iterations_single), a.paper.time_ms);
  fmt::print("\nconv lm: dhik's default solver (lm) on the same targets, always at 1e-6 m and 1e-6 rad.\n");
  fmt::print(
      "iiwa7 stands in for the paper's 7-DoF robot (Ivlev and Graser, 1998), whose D-H table is not published.\n");
}

}  // namespace

void add_paper(CLI::App& app, Outcome& /*out*/) {
  auto* cmd =
      app.add_subcommand("paper", "Reproduce the seed paper's experiments (Tables II to IV) beside its own figures");
  auto a = std::make_shared<PaperArgs>();
  cmd->add_option("--seed", a->options.seed, "Seed for the random targets and the parallel method's noise")
      ->transform(unsigned_integer());
  cmd->add_option("--threads", a->options.threads,
                  "Threads for the parallel method's candidates (default: all cores; the paper used 16)")
      ->transform(integer_in(0, 256));
  cmd->add_option("--eps", a->options.eps_r, "The paper's stop threshold eps_r on |X - X_final| (mm and deg)")
      ->check(finite_number(1e-9, 1e3));
  cmd->add_flag("--json", a->json, "Print JSON");
  cmd->add_option("--plots", a->plots,
                  "Also write the paper's figures into this folder: one SVG per printed case, single against parallel "
                  "method, named after its table and row (table_II-a_row3.svg)");
  cmd->callback([a] {
    if (!a->plots.empty()) {  // before the experiments run: a folder that cannot be made is bad input
      std::error_code ec;
      std::filesystem::create_directories(a->plots, ec);
      if (ec || !std::filesystem::is_directory(a->plots))
        throw Error(
            ErrorContext{{}, {}, {}, "--plots", a->plots},
            ec ? fmt::format("cannot make the folder: {}", ec.message()) : std::string("exists and is not a folder"));
    }
    a->options.record_traces = !a->plots.empty();
    const paper::ExperimentReport rep = paper::run_experiments(a->options);
    if (!a->plots.empty())
      fmt::print(stderr, "dhik: wrote {} figures into {}\n", write_figures(rep, a->plots), a->plots);
    if (a->json)
      fmt::print("{}\n", report_json(rep).dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace));
    else
      print_report(rep);
  });
}

}  // namespace dhik::cli
