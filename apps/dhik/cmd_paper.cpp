// `dhik paper`: the seed paper's experiments (section IV, Tables II to IV) reproduced beside its
// own figures, then the averages over random reachable targets in the paper's trial counts.
#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <thread>

#include "common.hpp"

namespace dhik::cli {
namespace {

struct PaperArgs {
  std::uint64_t seed = 1;
  int threads = 0;  // 0: hardware concurrency
  bool json = false;
  double eps_r = 1.0;
};

/// The built-in robot for a row of cases.tsv: Table IV's robot has no printed D-H table.
std::string robot_for(const std::string& name) { return name == "redundant7" ? "iiwa7" : name; }

struct Run {
  IkResult result;
  double position_mm = 0, orientation_deg = 0;
};

Run run(const Solver& solver, const Robot& robot, const IkRequest& req) {
  IkWorkspace ws(robot);
  Run r;
  r.result = solver.solve(robot, req, ws);
  r.position_mm = r.result.position_error * 1e3;
  r.orientation_deg = r.result.orientation_error * 180.0 / std::numbers::pi;
  return r;
}

nlohmann::ordered_json run_json(const Run& r, const Robot& robot) {
  return {{"status", to_string(r.result.status)},
          {"iterations", r.result.iterations},
          {"position_error_mm", r.position_mm},
          {"orientation_error_deg", r.orientation_deg},
          {"time_ms", r.result.time_us * 1e-3},
          {"within_limits", r.result.within_limits},
          {"q", to_json(io::to_robot_units(robot, r.result.q))}};
}

/// The three solvers of one comparison, at one tolerance.
struct Solvers {
  std::unique_ptr<Solver> parallel, single, lm;
};

Solvers make_solvers(int threads, double eps_r) {
  PaperOptions paper;
  paper.pose_vector_tolerance = eps_r;
  ParallelOptions par;
  par.paper = paper;
  par.threads = threads;
  LmOptions lm;
  return {std::make_unique<ParallelSolver>(par), std::make_unique<JacobianSolver>(paper),
          std::make_unique<LmSolver>(lm)};
}

IkRequest paper_request(const Transform& target, std::uint64_t seed, bool tight) {
  IkRequest req;
  req.target = target;
  req.random_seed = seed;
  req.position_tolerance = tight ? 1e-6 : 1e-3;
  req.orientation_tolerance = tight ? 1e-6 : 1e-3;
  req.max_iterations = 5000;
  req.time_budget_s = 0;  // iterations only: results do not depend on the machine's load
  return req;
}

struct Stats {
  std::vector<double> iterations_parallel, iterations_single, position_mm, orientation_deg, time_parallel_ms,
      time_single_ms, time_lm_us;
  int converged_parallel = 0, converged_single = 0, converged_lm = 0, trials = 0;
};

double mean(const std::vector<double>& v) {
  return v.empty() ? NAN : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

void add_paper(CLI::App& app, Outcome& /*out*/) {
  auto* cmd =
      app.add_subcommand("paper", "Reproduce the seed paper's experiments (Tables II to IV) beside its own figures");
  auto a = std::make_shared<PaperArgs>();
  cmd->add_option("--seed", a->seed, "Seed for the random targets and the parallel method's noise");
  cmd->add_option("--threads", a->threads,
                  "Threads for the parallel method's candidates (default: all cores; the paper used 16)")
      ->check(CLI::Range(0, 256));
  cmd->add_option("--eps", a->eps_r, "The paper's stop threshold eps_r on |X - X_final| (mm and deg)")
      ->check(CLI::Range(1e-9, 1e3));
  cmd->add_flag("--json", a->json, "Print JSON");
  cmd->callback([a] {
    const int threads =
        a->threads > 0 ? a->threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const auto cases = paper::parse_cases(paper::builtin_cases_tsv(), "tests/data/paper_cases.tsv");
    const Solvers loose = make_solvers(threads, a->eps_r);
    const Solvers tight = make_solvers(threads, 0.0);
    nlohmann::ordered_json doc;
    doc["settings"] = {{"eps_r", a->eps_r},
                       {"threads", threads},
                       {"candidates", 16},
                       {"sigma", ParallelOptions{}.sigma},
                       {"seed", a->seed},
                       {"attenuation", "exponential: alpha_t = max(0.2, 0.995^t)"},
                       {"home", "q = 0 (the paper never prints it)"}};
    std::map<std::string, Robot> robots;
    auto robot = [&](const std::string& n) -> const Robot& {
      const std::string b = robot_for(n);
      if (!robots.count(b)) robots.emplace(b, io::load_robot(b));
      return robots.at(b);
    };

    if (!a->json) {
      fmt::print("dhik paper: the seed paper's experiments, reproduced\n");
      fmt::print(
          "Stop: |X - X_final| < {} (the paper's eps_r, mm and deg); errors below are true ones: position distance "
          "and\n",
          a->eps_r);
      fmt::print(
          "the rotation angle of R_target^T R. Parallel: m = 16 noisy Jacobians, sigma = {} rms(J), {} threads.\n",
          ParallelOptions{}.sigma, threads);
      fmt::print("Start: as printed, or home, taken as q = 0 (the paper never prints the manufacturer's home).\n");
      fmt::print("'printed q' is the paper's own solution run through FK: how far it really is from its target.\n\n");
    }
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    std::string last_table;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const paper::Case& c = cases[i];
      const Robot& r = robot(c.robot);
      const Units& u = r.units();
      const Transform target = transform_from_pose_vector(c.target, u);
      IkRequest req = paper_request(target, derive_seed(a->seed, i), false);
      if (c.start) req.start = io::from_robot_units(r, *c.start);
      const Run par = run(*loose.parallel, r, req);
      const Run sgl = run(*loose.single, r, req);
      nlohmann::ordered_json row = {{"robot", c.robot},
                                    {"table", c.table},
                                    {"built_in", robot_for(c.robot)},
                                    {"target", to_json(c.target)},
                                    {"start", c.start ? to_json(*c.start) : nlohmann::ordered_json("home (q = 0)")},
                                    {"parallel", run_json(par, r)},
                                    {"single", run_json(sgl, r)},
                                    {"paper",
                                     {{"iterations_parallel", c.paper_iterations_parallel},
                                      {"iterations_single", c.paper_iterations_single},
                                      {"position_error_mm", c.paper_position_error_mm},
                                      {"orientation_error_deg", c.paper_orientation_error_deg},
                                      {"time_ms", c.paper_time_ms}}}};
      std::string printed = "-";
      if (c.robot != "redundant7") {
        const PoseError pe = pose_error(target, fk(r, io::from_robot_units(r, c.paper_q)));
        row["paper_q_reaches"] = {{"position_error_mm", pe.position * 1e3},
                                  {"orientation_error_deg", pe.orientation * 180 / std::numbers::pi}};
        printed = fmt::format("{:.2f}/{:.1f}", pe.position * 1e3, pe.orientation * 180 / std::numbers::pi);
      }
      std::string note;
      if (c.robot == "scara") {
        // NOTES: (A, 0, 0) is unreachable with alpha2 = 180; (A, 0, 180) is the reachable reading.
        Vector6 flipped = c.target;
        flipped[5] = 180;
        IkRequest rq = paper_request(transform_from_pose_vector(flipped, u), derive_seed(a->seed, i), false);
        const Run par180 = run(*loose.parallel, r, rq);
        const Run sgl180 = run(*loose.single, r, rq);
        row["c180"] = {
            {"target", to_json(flipped)}, {"parallel", run_json(par180, r)}, {"single", run_json(sgl180, r)}};
        note =
            fmt::format("  C=180 reading: {} {}/{} it, {:.2f} mm/{:.2f} deg", to_string(par180.result.status),
                        par180.result.iterations, sgl180.result.iterations, par180.position_mm, par180.orientation_deg);
      }
      if (c.robot == "redundant7") note = "  (on iiwa7, standing in)";
      rows.push_back(row);
      if (!a->json) {
        if (c.table != last_table) {
          last_table = c.table;
          fmt::print("Table {} ({}{})\n", c.table, robot_for(c.robot),
                     c.robot == "redundant7" ? ", standing in for the paper's 7-DoF robot" : "");
          fmt::print("  {:<34} {:>11} {:>13} {:>13} {:>17} {:>9} {:>14} {:>9} {:>9}\n", "target x y z A B C", "status",
                     "iter par/sgl", "paper iter", "err mm/deg (par)", "ms (par)", "paper err", "paper ms",
                     "printed q");
        }
        fmt::print("  {:<34} {:>11} {:>13} {:>13} {:>17} {:>9.3f} {:>14} {:>9.3f} {:>9}{}\n",
                   fmt::format("{:g} {:g} {:g} {:g} {:g} {:g}", c.target[0], c.target[1], c.target[2], c.target[3],
                               c.target[4], c.target[5]),
                   to_string(par.result.status), fmt::format("{}/{}", par.result.iterations, sgl.result.iterations),
                   fmt::format("{}/{}", c.paper_iterations_parallel, c.paper_iterations_single),
                   fmt::format("{:.2f}/{:.2f}", par.position_mm, par.orientation_deg), par.result.time_us * 1e-3,
                   fmt::format("{:.2f}/{:.2f}", c.paper_position_error_mm, c.paper_orientation_error_deg),
                   c.paper_time_ms, printed, note);
      }
    }
    doc["cases"] = rows;

    // Averages over random reachable targets, in the paper's trial counts.
    if (!a->json) {
      fmt::print(
          "\nAverages over random reachable targets (uniform q within the limits, FK gives the target; start home = "
          "0)\n");
      fmt::print("  {:<9} {:>6} {:<10} {:>9} {:>9} {:>8} {:>16} {:>10} {:>10} {:>9} {:>8} | {:>20} {:>11}\n", "robot",
                 "trials", "tolerance", "conv par", "conv sgl", "conv lm", "iter par/sgl", "err mm", "err deg",
                 "ms par", "ms sgl", "paper iter par/sgl", "paper ms");
    }
    nlohmann::ordered_json averages = nlohmann::ordered_json::array();
    for (const auto& h : paper::headlines()) {
      const Robot& r = robot(h.robot);
      for (const bool is_tight : {false, true}) {
        const Solvers& s = is_tight ? tight : loose;
        Stats st;
        Rng rng(derive_seed(a->seed, seed_from_text(h.robot)));
        for (int t = 0; t < h.trials; ++t) {
          Eigen::VectorXd q;
          random_configuration(r, rng, q);
          IkRequest req = paper_request(fk(r, q), rng.next(), is_tight);
          const Run par = run(*s.parallel, r, req);
          const Run sgl = run(*s.single, r, req);
          const Run lm = run(*s.lm, r, paper_request(req.target, req.random_seed, true));
          ++st.trials;
          st.converged_parallel += par.result.ok();
          st.converged_single += sgl.result.ok();
          st.converged_lm += lm.result.ok();
          st.iterations_parallel.push_back(par.result.iterations);
          st.iterations_single.push_back(sgl.result.iterations);
          if (par.result.ok()) {  // errors over the converged trials; the others are counted apart
            st.position_mm.push_back(par.position_mm);
            st.orientation_deg.push_back(par.orientation_deg);
          }
          st.time_parallel_ms.push_back(par.result.time_us * 1e-3);
          st.time_single_ms.push_back(sgl.result.time_us * 1e-3);
          st.time_lm_us.push_back(lm.result.time_us);
        }
        const std::string tol = is_tight ? "1e-6 m/rad" : fmt::format("eps_r={:g}", a->eps_r);
        averages.push_back({{"robot", robot_for(h.robot)},
                            {"paper_robot", h.robot},
                            {"trials", st.trials},
                            {"tolerance", tol},
                            {"converged_parallel", st.converged_parallel},
                            {"converged_single", st.converged_single},
                            {"converged_lm", st.converged_lm},
                            {"mean_iterations_parallel", mean(st.iterations_parallel)},
                            {"mean_iterations_single", mean(st.iterations_single)},
                            {"mean_position_error_mm", mean(st.position_mm)},
                            {"mean_orientation_error_deg", mean(st.orientation_deg)},
                            {"mean_time_parallel_ms", mean(st.time_parallel_ms)},
                            {"mean_time_single_ms", mean(st.time_single_ms)},
                            {"median_time_lm_us", median(st.time_lm_us)},
                            {"paper",
                             {{"iterations_parallel", h.iterations_parallel},
                              {"iterations_single", h.iterations_single},
                              {"position_error_mm", h.position_error_mm},
                              {"orientation_error_deg", h.orientation_error_deg},
                              {"time_ms", h.time_ms}}}});
        if (!a->json)
          fmt::print(
              "  {:<9} {:>6} {:<10} {:>9} {:>9} {:>8} {:>16} {:>10.3g} {:>10.3g} {:>9.3f} {:>8.3f} | {:>20} "
              "{:>11.3f}\n",
              robot_for(h.robot), st.trials, tol, fmt::format("{}/{}", st.converged_parallel, st.trials),
              fmt::format("{}/{}", st.converged_single, st.trials), fmt::format("{}/{}", st.converged_lm, st.trials),
              fmt::format("{:.1f}/{:.1f}", mean(st.iterations_parallel), mean(st.iterations_single)),
              mean(st.position_mm), mean(st.orientation_deg), mean(st.time_parallel_ms), mean(st.time_single_ms),
              fmt::format("{:.2f}/{:.2f}", h.iterations_parallel, h.iterations_single), h.time_ms);
      }
    }
    doc["averages"] = averages;
    if (a->json) {
      fmt::print("{}\n", doc.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace));
    } else {
      fmt::print("\nconv lm: dhik's default solver (lm) on the same targets, always at 1e-6 m and 1e-6 rad.\n");
      fmt::print(
          "iiwa7 stands in for the paper's 7-DoF robot (Ivlev and Graser, 1998), whose D-H table is not published.\n");
    }
  });
}

}  // namespace dhik::cli
