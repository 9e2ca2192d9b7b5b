// dhik._dhik._bench: the C++ side of bench/python/bench_python.py, timed on the very inputs the
// Python side gets, in the same process: per-solve wall times measured as bench_ik measures them,
// solve_batch's wall time, and an FK loop. Not part of the API.
#include <fmt/format.h>

#include <pybind11/stl.h>
#include <time.h>

#include <chrono>
#include <utility>

#include "arrays.hpp"
#include "bindings.hpp"

namespace dhik::python {
namespace {

using Clock = std::chrono::steady_clock;

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::vector<Transform> read_targets(const Doubles& t) {
  if (t.ndim() != 3 || t.shape(1) != 4 || t.shape(2) != 4) t.shape_error("(N, 4, 4)");
  std::vector<Transform> out(static_cast<std::size_t>(t.shape(0)), Transform::Identity());
  for (py::ssize_t i = 0; i < t.shape(0); ++i)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) out[static_cast<std::size_t>(i)].matrix()(r, c) = t(i, r, c);
  return out;
}

/// The requests a batch of these targets makes: target i seeded batch_random_seed(seed, i).
std::vector<IkRequest> batch_requests(const py::object& targets_obj, std::uint64_t seed, double budget_ms) {
  const std::vector<Transform> targets = read_targets(Doubles(targets_obj, "targets"));
  std::vector<IkRequest> requests(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    requests[i].target = targets[i];
    requests[i].time_budget_s = budget_ms * 1e-3;
    requests[i].random_seed = batch_random_seed(seed, i);
  }
  return requests;
}

}  // namespace

void bind_bench(py::module_& bench) {
  bench.def(
      "solve_times",
      [](const PyRobot& self, const py::object& targets_obj, double budget_ms) {
        const std::vector<Transform> targets = read_targets(Doubles(targets_obj, "targets"));
        py::array_t<double> out(static_cast<py::ssize_t>(targets.size()));
        double* o = out.mutable_data();
        py::gil_scoped_release release;
        const LmSolver solver;
        IkWorkspace ws(self.robot);
        for (std::size_t i = 0; i < targets.size(); ++i) {
          IkRequest req;  // built inside the timed loop, as bench_ik does
          req.target = targets[i];
          req.time_budget_s = budget_ms * 1e-3;
          req.random_seed = i;
          const auto t0 = Clock::now();
          const IkResult r = solver.solve(self.robot, req, ws);
          o[i] = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
          if (r.iterations < 0) o[i] = -1;  // keeps the result alive
        }
        return out;
      },
      py::arg("robot"), py::arg("targets"), py::arg("budget_ms") = 5.0,
      "Wall time (us) of LmSolver::solve on each target, default options, start at the middle of the limits, "
      "random_seed = i, one IkWorkspace: robot.ik(targets[i], seed=i) solves the same problems.");
  // A BatchSolver with its requests and results made once, so that each run() times the solves
  // alone, on reused threads: the strictest baseline for ik_batch (which keeps its runner too).
  struct BatchTimer {
    BatchTimer(const PyRobot& r, std::vector<IkRequest> q, int threads)
        : robot(r.robot), requests(std::move(q)), results(requests.size()), batch(robot, BatchOptions{threads, {}}) {}
    Robot robot;
    std::vector<IkRequest> requests;
    std::vector<IkResult> results;
    BatchSolver batch;
    LmSolver solver;
  };
  py::class_<BatchTimer>(bench, "BatchTimer",
                         "dhik::BatchSolver on the targets with the requests built beforehand: the same solves as "
                         "robot.ik_batch(targets, threads=threads, seed=seed).")
      .def(py::init([](const PyRobot& self, const py::object& targets_obj, int threads, std::uint64_t seed,
                       double budget_ms) {
             return std::make_unique<BatchTimer>(self, batch_requests(targets_obj, seed, budget_ms), threads);
           }),
           py::arg("robot"), py::arg("targets"), py::arg("threads"), py::arg("seed") = 0, py::arg("budget_ms") = 5.0)
      .def(
          "run",
          [](BatchTimer& self) {
            py::gil_scoped_release release;
            const auto t0 = Clock::now();
            self.batch.solve(self.solver, self.requests, self.results);
            return std::chrono::duration<double>(Clock::now() - t0).count();
          },
          "Solves the batch once; its wall time, s.");
  // BatchSolver::solve_all with its requests and sets made once (the sets' capacity as
  // ik_all_batch's): the baseline for robot.ik_all_batch, which also copies the rows out.
  struct AllTimer {
    AllTimer(const PyRobot& r, std::vector<IkRequest> q, int threads, bool copies)
        : robot(r.robot),
          requests(std::move(q)),
          sets(requests.size(), IkSolutions(copies ? IkSolutions::kDefaultCapacity : 50)),
          batch(robot, BatchOptions{threads, {}}) {
      options.periodic_copies = copies;
    }
    Robot robot;
    std::vector<IkRequest> requests;
    std::vector<IkSolutions> sets;
    BatchSolver batch;
    SolveAllOptions options;
  };
  py::class_<AllTimer>(bench, "AllTimer",
                       "dhik::BatchSolver::solve_all on the targets with the requests and sets made beforehand: the "
                       "same solves as robot.ik_all_batch(targets, threads=threads, copies=copies).")
      .def(py::init([](const PyRobot& self, const py::object& targets_obj, int threads, bool copies) {
             return std::make_unique<AllTimer>(self, batch_requests(targets_obj, 0, 5.0), threads, copies);
           }),
           py::arg("robot"), py::arg("targets"), py::arg("threads"), py::arg("copies") = false)
      .def(
          "run",
          [](AllTimer& self) {
            double seconds = 0;
            std::size_t rows = 0;
            {
              py::gil_scoped_release release;
              const auto t0 = Clock::now();
              self.batch.solve_all(self.requests, self.sets, self.options);
              seconds = std::chrono::duration<double>(Clock::now() - t0).count();
              for (const IkSolutions& set : self.sets) rows += set.size();
            }
            return py::make_tuple(seconds, rows);
          },
          "Solves the batch once: (wall time in s, solutions in all).");
  bench.def(
      "fk_seconds",
      [](const PyRobot& self, const py::array_t<double, py::array::c_style | py::array::forcecast>& q) {
        const auto n = static_cast<py::ssize_t>(self.robot.dof());
        if (q.ndim() != 2 || q.shape(1) != n) throw py::value_error(fmt::format("q must have shape (N, {})", n));
        const double* rows = q.data();
        std::vector<double> poses(static_cast<std::size_t>(16 * q.shape(0)));  // touched here, before the clock
        py::gil_scoped_release release;
        const double c0 = thread_cpu_seconds();
        const auto t0 = Clock::now();
        for (py::ssize_t i = 0; i < q.shape(0); ++i)
          write_pose(fk(self.robot, Eigen::Map<const Eigen::VectorXd>(rows + n * i, n)), poses.data() + 16 * i);
        const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
        const double cpu = thread_cpu_seconds() - c0;
        return std::make_pair(poses.empty() || poses[0] == poses[0] ? wall : -wall, cpu);  // the poses are used
      },
      py::arg("robot"), py::arg("q"),
      "(wall, CPU) seconds of dhik::fk over the rows of q (C-ordered), each pose written to a buffer made "
      "beforehand; CPU: this thread's (CLOCK_THREAD_CPUTIME_ID), as time.thread_time() measures.");
}

}  // namespace dhik::python
