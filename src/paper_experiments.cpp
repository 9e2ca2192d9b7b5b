// The seed paper's experiments (section IV, Tables II to IV), reproduced: every printed case by both
// methods, and the averages over random reachable targets in the paper's trial counts.
#include <algorithm>
#include <map>
#include <numeric>
#include <thread>

#include "dhik/io.hpp"
#include "dhik/kinematics.hpp"
#include "dhik/paper.hpp"
#include "dhik/targets.hpp"

namespace dhik::paper {

std::string builtin_robot_for(const std::string& paper_robot) {
  return paper_robot == "redundant7" ? "iiwa7" : paper_robot;
}

namespace {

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
  return {std::make_unique<ParallelSolver>(par), std::make_unique<JacobianSolver>(paper), std::make_unique<LmSolver>()};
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

double mean(const std::vector<double>& v) {
  return v.empty() ? NAN : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

/// Robots loaded once each; each with its workspace, so the parallel method's threads are reused.
class Robots {
 public:
  struct Entry {
    Robot robot;
    IkWorkspace ws;
  };
  Entry& get(const std::string& paper_robot) {
    const std::string name = builtin_robot_for(paper_robot);
    auto it = entries_.find(name);
    if (it == entries_.end()) {
      const Robot r = io::load_robot(name);
      it = entries_.emplace(name, std::make_unique<Entry>(Entry{r, IkWorkspace(r)})).first;
    }
    return *it->second;
  }

 private:
  std::map<std::string, std::unique_ptr<Entry>> entries_;
};

}  // namespace

ExperimentReport run_experiments(const ExperimentOptions& options) {
  ExperimentReport report;
  report.options = options;
  report.threads =
      options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  report.candidates = ParallelOptions{}.candidates;
  report.sigma = ParallelOptions{}.sigma;
  const Solvers loose = make_solvers(report.threads, options.eps_r);
  const Solvers tight = make_solvers(report.threads, 0.0);
  Robots robots;

  const auto cases = parse_cases(builtin_cases_tsv(), "tests/data/paper_cases.tsv");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    auto& [r, ws] = robots.get(c.robot);
    CaseRun run;
    run.paper_case = c;
    run.robot = builtin_robot_for(c.robot);
    run.target = transform_from_pose_vector(c.target, r.units());
    run.request = paper_request(run.target, derive_seed(options.seed, i), false);
    run.request.record_trace = options.record_traces;
    if (c.start) run.request.start = io::from_robot_units(r, *c.start);
    run.parallel = loose.parallel->solve(r, run.request, ws);
    run.single = loose.single->solve(r, run.request, ws);
    if (c.robot != "redundant7")
      run.paper_q_reaches = pose_error(run.target, fk(r, io::from_robot_units(r, c.paper_q)));
    if (c.robot == "scara") {
      CaseRun::Flipped f;
      f.target = c.target;
      f.target[5] = 180;
      const IkRequest rq =
          paper_request(transform_from_pose_vector(f.target, r.units()), derive_seed(options.seed, i), false);
      f.parallel = loose.parallel->solve(r, rq, ws);
      f.single = loose.single->solve(r, rq, ws);
      run.c180 = std::move(f);
    }
    report.cases.push_back(std::move(run));
  }
  if (!options.averages) return report;

  for (const Headline& h : headlines()) {
    auto& [r, ws] = robots.get(h.robot);
    for (const bool is_tight : {false, true}) {
      const Solvers& s = is_tight ? tight : loose;
      AverageRun a;
      a.robot = builtin_robot_for(h.robot);
      a.paper_robot = h.robot;
      a.tight = is_tight;
      a.paper = h;
      std::vector<double> it_par, it_sgl, pos, ori, t_par, t_sgl, t_lm;
      Rng rng(derive_seed(options.seed, seed_from_text(h.robot)));
      for (int t = 0; t < h.trials; ++t) {
        Eigen::VectorXd q;
        random_configuration(r, rng, q);
        const IkRequest req = paper_request(fk(r, q), rng.next(), is_tight);
        const IkResult par = s.parallel->solve(r, req, ws);
        const IkResult sgl = s.single->solve(r, req, ws);
        const IkResult lm = s.lm->solve(r, paper_request(req.target, req.random_seed, true), ws);
        ++a.trials;
        a.converged_parallel += par.ok();
        a.converged_single += sgl.ok();
        a.converged_lm += lm.ok();
        it_par.push_back(par.iterations);
        it_sgl.push_back(sgl.iterations);
        if (par.ok()) {  // errors over the converged trials; the others are counted apart
          pos.push_back(par.position_error);
          ori.push_back(par.orientation_error);
        }
        t_par.push_back(par.time_us);
        t_sgl.push_back(sgl.time_us);
        t_lm.push_back(lm.time_us);
      }
      a.mean_iterations_parallel = mean(it_par);
      a.mean_iterations_single = mean(it_sgl);
      a.mean_position_error = mean(pos);
      a.mean_orientation_error = mean(ori);
      a.mean_time_parallel_us = mean(t_par);
      a.mean_time_single_us = mean(t_sgl);
      a.median_time_lm_us = median(t_lm);
      report.averages.push_back(std::move(a));
    }
  }
  return report;
}

}  // namespace dhik::paper
