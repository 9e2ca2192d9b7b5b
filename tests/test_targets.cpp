#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <thread>

#include "test_support.hpp"

using namespace dhik;

TEST(Targets, ReadsAbcAndQuaternionRowsInRobotUnits) {
  const Robot r = io::load_robot("puma560");
  const auto rows = io::parse_targets_csv("x,y,z,A,B,C\n450,200,200,0,60,-30\n", "t.csv", r);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_TRUE(rows[0].request.target.translation().isApprox(Eigen::Vector3d(0.45, 0.2, 0.2), 1e-15));
  EXPECT_TRUE(rows[0].request.target.linear().isApprox(rotation_from_abc(0, M_PI / 3, -M_PI / 6), 1e-14));
  EXPECT_EQ(rows[0].line, 2);
  const auto q = io::parse_targets_csv("# comment\nx,y,z,qw,qx,qy,qz\n\n1,2,3,0.7071,0.7071,0,0\n", "t.csv", r);
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q[0].line, 4);
  EXPECT_TRUE(q[0].request.target.linear().isApprox(rotation_from_abc(0, 0, M_PI / 2), 1e-4));  // normalised
  // Quoted cells, as a spreadsheet may write them: the same target.
  const auto quoted = io::parse_targets_csv("\"x\",y,z,A,B,C\n\"450\", \"200\" ,200,0,60,-30\n", "t.csv", r);
  ASSERT_EQ(quoted.size(), 1u);
  EXPECT_TRUE(quoted[0].request.target.isApprox(rows[0].request.target, 0));
}

TEST(Targets, SeedColumns) {
  const Robot r = io::load_robot("scara");
  const auto rows = io::parse_targets_csv("x,y,z,A,B,C,q1,q2,q3,q4\n500,300,-150,-85,0,180,10,20,30,40\n", "t.csv", r);
  ASSERT_EQ(rows[0].request.start.size(), 4);
  EXPECT_NEAR(rows[0].request.start[2], 0.03, 1e-15);  // prismatic: mm -> m
  EXPECT_NEAR(rows[0].request.start[0], 10 * M_PI / 180, 1e-15);
}

// The optional last column: a 7-DoF arm's redundancy per row, kept in the robot's units.
TEST(Targets, RedundancyColumn) {
  const Robot r = io::load_robot("iiwa7");
  std::istringstream in("x,y,z,A,B,C,q1,q2,q3,q4,q5,q6,q7,arm_angle\n400,0,600,0,90,0,0,10,0,-60,0,30,0,-25.5\n");
  io::TargetReader reader(in, "t.csv", r);
  std::vector<io::TargetRow> rows;
  ASSERT_TRUE(reader.read(8, rows));
  EXPECT_EQ(reader.layout().redundancy, io::RowRedundancy::arm_angle);
  EXPECT_TRUE(reader.layout().start);
  EXPECT_EQ(rows[0].redundancy, -25.5);
  EXPECT_NEAR(rows[0].request.start[3], -60 * M_PI / 180, 1e-15);
  const auto held = io::parse_targets_csv("x,y,z,qw,qx,qy,qz,hold_value\n400,0,600,1,0,0,0,7\n", "t.csv", r);
  EXPECT_EQ(held[0].redundancy, 7);
  EXPECT_EQ(held[0].request.start.size(), 0);
  const auto none = io::parse_targets_csv("x,y,z,A,B,C\n400,0,600,0,90,0\n", "t.csv", r);
  EXPECT_TRUE(std::isnan(none[0].redundancy));
  try {
    (void)io::parse_targets_csv("x,y,z,A,B,C,arm_angle\n400,0,600,0,90,0,abc\n", "t.csv", r);
    ADD_FAILURE() << "a bad arm_angle value";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().line, 2);
    EXPECT_EQ(e.context().field, "arm_angle");
    EXPECT_EQ(e.context().value, "abc");
  }
  EXPECT_THROW((void)io::parse_targets_csv("x,y,z,A,B,C,arm_angle,q1\n", "t.csv", r), Error);  // it comes last
}

TEST(Targets, ErrorsNameFileLineColumnAndValue) {
  const Robot r = io::load_robot("puma560");
  auto error = [&](const std::string& text) -> Error {
    try {
      (void)io::parse_targets_csv(text, "t.csv", r);
    } catch (const Error& e) {
      return e;
    }
    ADD_FAILURE() << text;
    return Error({}, "");
  };
  Error e = error("x,y,z,A,B,C\n1,2,3,4,5,6\n1,2,abc,4,5,6\n");
  EXPECT_EQ(e.context().line, 3);
  EXPECT_EQ(e.context().field, "z");
  EXPECT_EQ(e.context().value, "abc");
  e = error("x,y,z,A,B,C\n1,2,3,nan,5,6\n");
  EXPECT_EQ(e.context().field, "A");
  e = error("x,y,z,A,B,C\n1,2,3,inf,5,6\n");
  EXPECT_EQ(e.context().field, "A");
  e = error("x,y,z,A,B,C\n1,2,3,4,5\n");
  EXPECT_NE(std::string(e.what()).find("expected 6 values"), std::string::npos);
  e = error("x,y,z,qw,qx,qy,qz\n1,2,3,1,1,1,1\n");
  EXPECT_NE(std::string(e.what()).find("not a unit quaternion"), std::string::npos);
  e = error("x,y,z,A,B,C,q1,q2\n1,2,3,4,5,6,1,2\n");
  EXPECT_EQ(e.context().field, "header");
  EXPECT_NE(std::string(e.what()).find("exactly 6 columns"), std::string::npos);
  e = error("a,b,c\n");
  EXPECT_EQ(e.context().line, 1);
  e = error("x,y,z,A,B,C\n1,2,3,4,5,6\n1,2,3,\"4,5,6\n");  // a quote left open
  EXPECT_EQ(e.context().line, 3);
  EXPECT_EQ(e.context().field, "cell");
  EXPECT_EQ(e.context().value, "\"4,5,6");
  e = error("");
  EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos);
}

TEST(Targets, KeepGoingReportsBadRowsAndReadsTheRest) {
  const Robot r = io::load_robot("puma560");
  const auto rows =
      io::parse_targets_csv("x,y,z,A,B,C\n450,200,200,0,60,-30\nbad\n150,200,250,60,-45,0\n", "t.csv", r, true);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_TRUE(rows[0].error.empty());
  EXPECT_FALSE(rows[1].error.empty());
  EXPECT_EQ(rows[1].line, 3);
  EXPECT_TRUE(rows[2].error.empty());
  std::vector<IkResult> results(3);
  results[0] = LmSolver().solve(r, rows[0].request);
  results[2] = LmSolver().solve(r, rows[2].request);
  const std::string csv = io::results_csv(r, rows, results);
  EXPECT_NE(csv.find("line,status,iterations,position_error,orientation_error,time_us,q1,q2,q3,q4,q5,q6\n"),
            std::string::npos);
  EXPECT_NE(csv.find("\n3,invalid_input,"), std::string::npos);
  EXPECT_NE(csv.find("\n2,converged,"), std::string::npos);
  const std::string json = io::results_json(r, rows, results);
  EXPECT_NE(json.find("\"invalid_input\""), std::string::npos);
}

TEST(Batch, ResultsInInputOrderOnEveryThreadCount) {
  const Robot r = io::load_robot("ur5");
  Rng rng(12);
  std::vector<IkRequest> reqs(200);
  for (std::size_t i = 0; i < reqs.size(); ++i) {
    Eigen::VectorXd q;
    random_configuration(r, rng, q);
    reqs[i].target = fk(r, q);
    reqs[i].random_seed = i;
    reqs[i].time_budget_s = 0;
    reqs[i].max_iterations = 20000;
  }
  const LmSolver solver;
  BatchOptions one, two;
  one.threads = 1;
  two.threads = 2;
  std::size_t last_progress = 0;
  two.progress = [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, reqs.size());
    last_progress = done;
  };
  const auto a = solve_batch(solver, r, reqs, one);
  const auto b = solve_batch(solver, r, reqs, two);
  ASSERT_EQ(a.size(), reqs.size());
  EXPECT_EQ(last_progress, reqs.size());
  for (std::size_t i = 0; i < reqs.size(); ++i) {
    EXPECT_TRUE(a[i].ok());
    EXPECT_EQ(a[i].q, b[i].q) << i;
    EXPECT_LE(pose_error(reqs[i].target, fk(r, b[i].q)).position, 1e-6);
  }
}

TEST(Io, AtomicWriteReplacesWholeOrNothing) {
  const std::string path = ::testing::TempDir() + "/dhik_atomic.txt";
  io::write_file_atomically(path, "first");
  io::write_file_atomically(path, "second");
  std::ifstream in(path);
  std::string s;
  std::getline(in, s);
  EXPECT_EQ(s, "second");
  EXPECT_THROW(io::write_file_atomically("/no/such/dir/out.csv", "x"), Error);
  for (const auto& entry : std::filesystem::directory_iterator(::testing::TempDir()))
    EXPECT_EQ(entry.path().string().find("dhik_atomic.txt.tmp"), std::string::npos);
}

// A symbolic link is written through (the link kept, the file it leads to replaced), a replaced
// file keeps its mode, a pipe is written through (not replaced by a file), and a directory is
// refused. Before, each was replaced by a new file of mode 0644 (dhik ik --out /dev/stdout, as
// root, replaced /dev/stdout).
TEST(Io, OutputFilesWriteThroughLinksAndPipesAndKeepTheMode) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / fmt::format("dhik_output_{}", ::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir / "sub");
  const fs::path real = dir / "sub" / "real.csv", link = dir / "link.csv";
  io::write_file_atomically(real.string(), "old");
  fs::create_symlink("sub/real.csv", link);  // relative: from the link's folder
  fs::permissions(real, fs::perms::owner_read | fs::perms::owner_write);
  io::write_file_atomically(link.string(), "new");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  auto read = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(read(real), "new");
  EXPECT_EQ(fs::status(real).permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write);
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();

  const fs::path fifo = dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] { received = read(fifo); });
  io::write_file_atomically(fifo.string(), "through the pipe");
  reader.join();
  EXPECT_EQ(received, "through the pipe");
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));

  try {
    io::write_file_atomically((dir / "sub").string(), "x");
    ADD_FAILURE() << "a directory was written";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("it is a directory"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(dir / "sub"));
  fs::remove_all(dir);
}

namespace {
std::vector<IkRequest> batch_requests(const Robot& r, std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<IkRequest> reqs(n);
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::VectorXd q;
    random_configuration(r, rng, q);
    reqs[i].target = fk(r, q);
    reqs[i].random_seed = batch_random_seed(seed, i);
    reqs[i].time_budget_s = 0;
    reqs[i].max_iterations = 20000;
  }
  return reqs;
}

int threads_of_this_process() {
  int n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/task")) ++n;
  return n;
}
}  // namespace

// Each result owns its trace: a batch with traces shares nothing between threads (run under TSan).
TEST(Batch, TracesBelongToTheirResults) {
  const Robot r = io::load_robot("puma560");
  std::vector<IkRequest> reqs = batch_requests(r, 64, 5);
  for (auto& q : reqs) q.record_trace = true;
  BatchOptions two;
  two.threads = 2;
  const auto res = solve_batch(LmSolver(), r, reqs, two);
  for (std::size_t i = 0; i < res.size(); ++i) {
    ASSERT_TRUE(res[i].ok());
    EXPECT_EQ(static_cast<int>(res[i].trace.size()), res[i].iterations) << i;
    const IkResult alone = LmSolver().solve(r, reqs[i]);
    ASSERT_EQ(alone.trace.size(), res[i].trace.size());
    for (std::size_t k = 0; k < alone.trace.size(); ++k)
      EXPECT_EQ(alone.trace[k].position_error, res[i].trace[k].position_error);
  }
}

// Solvers that start helper threads of their own (LM racing, the parallel method) start none inside
// a batch: the batch's threads are all the threads there are, and q is the same as serially.
TEST(Batch, SolverThreadsDoNotMultiply) {
  const Robot r = io::load_robot("panda");
  const std::vector<IkRequest> reqs = batch_requests(r, 48, 6);
  LmOptions racing;
  racing.threads = 8;
  racing.race_after_us = 0;
  ParallelOptions par;
  par.threads = 16;
  par.paper.pose_vector_tolerance = 1.0;
  BatchOptions opts;
  opts.threads = 2;
  BatchSolver batch(r, opts);
  std::vector<IkResult> results(reqs.size());
  // ThreadSanitizer starts a background thread of its own at the process's first thread creation:
  // let that happen before counting.
  std::thread([] {}).join();
  const int before = threads_of_this_process();
  batch.solve(LmSolver(racing), reqs, results);
  EXPECT_EQ(threads_of_this_process(), before + 1);  // the batch's one helper, kept for the next batch
  std::vector<IkRequest> paper_reqs(reqs.begin(), reqs.begin() + 8);
  for (auto& q : paper_reqs) q.max_iterations = 300;
  std::vector<IkResult> paper_results(paper_reqs.size());
  batch.solve(ParallelSolver(par), paper_reqs, paper_results);
  EXPECT_EQ(threads_of_this_process(), before + 1);
  for (std::size_t i = 0; i < reqs.size(); ++i) {
    ASSERT_TRUE(results[i].ok()) << i;
    EXPECT_EQ(results[i].q, LmSolver().solve(r, reqs[i]).q) << i;  // deterministic racing = serial
  }
  for (std::size_t i = 0; i < paper_reqs.size(); ++i) {
    par.threads = 1;
    EXPECT_EQ(paper_results[i].q, ParallelSolver(par).solve(r, paper_reqs[i]).q) << i;
  }
}

TEST(Batch, SizesMustMatch) {
  const Robot r = io::load_robot("ur5");
  BatchSolver batch(r);
  const std::vector<IkRequest> reqs(3);
  std::vector<IkResult> results(2);
  EXPECT_THROW(batch.solve(LmSolver(), reqs, results), Error);
}

// BatchSolver::solve_all gives each target the set that solve_all gives it alone, on any number of
// threads; the per-solution writer writes one row per solution (one for a target with none).
TEST(Batch, SolveAllMatchesTheSerialSets) {
  const Robot r = io::load_robot("puma560");
  std::vector<IkRequest> reqs = batch_requests(r, 40, 7);
  reqs[5].target.translation() << 5.0, 0.0, 0.0;  // beyond reach
  std::vector<IkSolutions> sets(reqs.size());
  BatchOptions two;
  two.threads = 2;
  BatchSolver batch(r, two);
  batch.solve_all(reqs, sets);
  io::ResultWriter csv(r, io::ResultFormat::csv, io::ResultRows::per_solution);
  std::size_t expected_rows = 1;  // the header
  for (std::size_t i = 0; i < reqs.size(); ++i) {
    const IkSolutions alone = solve_all(r, reqs[i]);
    ASSERT_EQ(sets[i].size(), alone.size()) << i;
    for (std::size_t k = 0; k < alone.size(); ++k) EXPECT_EQ(sets[i][k].q, alone[k].q) << i << " " << k;
    if (i != 5) {
      EXPECT_EQ(sets[i].distinct, 8) << i;  // generic targets of a spherical-wrist arm
    }
    io::TargetRow row;
    row.line = static_cast<int>(i) + 2;
    csv.append(row, sets[i]);
    expected_rows += std::max<std::size_t>(1, sets[i].size());
  }
  EXPECT_EQ(sets[5].status, IkStatus::unreachable);
  EXPECT_TRUE(sets[5].complete);
  const std::string text = csv.take();
  EXPECT_EQ(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')), expected_rows);
  EXPECT_NE(text.find("\n7,0,0,"), std::string::npos) << "the unreachable target's row";
  std::vector<IkSolutions> wrong(3);
  EXPECT_THROW(batch.solve_all(reqs, wrong), Error);
  io::ResultWriter per_target(r, io::ResultFormat::csv);
  EXPECT_THROW(per_target.append(io::TargetRow{}, sets[0]), Error);
}

// for_each runs every index once, on the batch's threads, each with a workspace for the robot:
// the work a caller does beside the solves (reading inputs, writing outputs) spread like them.
TEST(Batch, ForEachRunsEveryIndexOnceWithAWorkspace) {
  const Robot r = io::load_robot("ur5");
  BatchOptions two;
  two.threads = 2;
  BatchSolver batch(r, two);
  const std::vector<IkRequest> reqs = batch_requests(r, 300, 8);
  std::vector<int> runs(reqs.size(), 0);
  std::vector<IkResult> results(reqs.size());
  auto task = [&](std::size_t i, IkWorkspace& ws) noexcept {
    ++runs[i];  // each index belongs to one thread
    if (ws.fits(r)) results[i] = AutoSolver().solve(r, reqs[i], ws);
  };
  batch.for_each(reqs.size(), task);
  for (std::size_t i = 0; i < reqs.size(); ++i) {
    EXPECT_EQ(runs[i], 1) << i;
    EXPECT_TRUE(results[i].ok()) << i;
    EXPECT_EQ(results[i].q, AutoSolver().solve(r, reqs[i]).q) << i;
  }
  std::size_t none = 0;
  auto count = [&](std::size_t, IkWorkspace&) noexcept { ++none; };
  batch.for_each(0, count);
  EXPECT_EQ(none, 0u);
}

// Per-request options: each target of a 7-DoF arm at its own arm angle (the generating
// configuration's, so that the set must hold it) gets the set that solve_all gives it alone with
// those options, and every solution in it has that arm angle.
TEST(Batch, SolveAllTakesOptionsPerRequest) {
  const Robot r = io::load_robot("iiwa7");
  ASSERT_TRUE(has_arm_angle(r));
  Rng rng(19);
  std::vector<IkRequest> reqs(24);
  std::vector<SolveAllOptions> options(reqs.size());
  std::vector<Eigen::VectorXd> truth(reqs.size());
  for (std::size_t i = 0; i < reqs.size(); ++i) {
    random_configuration(r, rng, truth[i]);
    reqs[i].target = fk(r, truth[i]);
    options[i].arm_angle = arm_angle(r, truth[i]);
    options[i].periodic_copies = false;
  }
  std::vector<IkSolutions> sets(reqs.size());
  BatchOptions two;
  two.threads = 2;
  BatchSolver batch(r, two);
  batch.solve_all(reqs, sets, options);
  for (std::size_t i = 0; i < reqs.size(); ++i) {
    const IkSolutions alone = solve_all(r, reqs[i], options[i]);
    ASSERT_EQ(sets[i].size(), alone.size()) << i;
    ASSERT_GE(sets[i].size(), 1u) << i;
    EXPECT_EQ(sets[i].method, SolveMethod::closed_form) << i;
    bool found = false;
    for (std::size_t k = 0; k < alone.size(); ++k) {
      EXPECT_EQ(sets[i][k].q, alone[k].q) << i << " " << k;
      EXPECT_NEAR(std::remainder(arm_angle(r, sets[i][k].q) - options[i].arm_angle, 2 * std::numbers::pi), 0, 1e-8)
          << i << " " << k;
      found = found || (sets[i][k].q - truth[i]).cwiseAbs().maxCoeff() < 1e-9;
    }
    EXPECT_TRUE(found) << "target " << i << ": the generating configuration is among its solutions";
  }
  // The arm angles differ from target to target: one set of options for all would not hold them.
  EXPECT_GT(std::abs(options[0].arm_angle - options[1].arm_angle), 1e-3);
  std::vector<SolveAllOptions> short_options(reqs.size() - 1);
  EXPECT_THROW(batch.solve_all(reqs, sets, short_options), Error);
  std::vector<IkSolutions> wrong(3);
  EXPECT_THROW(batch.solve_all(reqs, wrong, options), Error);
}

// auto with per-request options: each iiwa7 target at its generating configuration's arm angle
// (even i) or with joint 3 held at its generating value (odd i). Each answer is the one AutoSolver
// gives that target alone with its options, and it holds that redundancy: the generating
// configuration is a solution within the limits there, so auto must find one.
TEST(Batch, AutoTakesOptionsPerRequest) {
  const Robot r = io::load_robot("iiwa7");
  Rng rng(23);
  std::vector<IkRequest> reqs(30);
  std::vector<AutoOptions> options(reqs.size());
  for (std::size_t i = 0; i < reqs.size(); ++i) {
    Eigen::VectorXd truth;
    random_configuration(r, rng, truth);
    reqs[i].target = fk(r, truth);
    options[i].lm.threads = 1;
    if (i % 2 == 0)
      options[i].arm_angle = arm_angle(r, truth);
    else
      options[i].locked_value = truth[2];
  }
  std::vector<IkResult> results(reqs.size());
  BatchOptions two;
  two.threads = 2;
  BatchSolver batch(r, two);
  batch.solve(reqs, results, options);
  for (std::size_t i = 0; i < reqs.size(); ++i) {
    const IkResult alone = AutoSolver(options[i]).solve(r, reqs[i]);
    ASSERT_EQ(results[i].status, IkStatus::converged) << i;
    EXPECT_EQ(results[i].q, alone.q) << i;
    const PoseError e = pose_error(reqs[i].target, fk(r, results[i].q));
    EXPECT_LE(e.position, 1e-9) << i;
    EXPECT_LE(e.orientation, 1e-9) << i;
    if (i % 2 == 0)
      EXPECT_NEAR(std::remainder(arm_angle(r, results[i].q) - options[i].arm_angle, 2 * std::numbers::pi), 0, 1e-8)
          << i;
    else
      EXPECT_NEAR(std::remainder(results[i].q[2] - options[i].locked_value, 2 * std::numbers::pi), 0, 1e-12) << i;
  }
  // One set of options for all would not hold them: the targets' values differ.
  EXPECT_GT(std::abs(options[0].arm_angle - options[2].arm_angle), 1e-3);
  std::vector<AutoOptions> short_options(reqs.size() - 1);
  EXPECT_THROW(batch.solve(reqs, results, short_options), Error);
  std::vector<IkResult> wrong(3);
  EXPECT_THROW(batch.solve(reqs, wrong, options), Error);
}
