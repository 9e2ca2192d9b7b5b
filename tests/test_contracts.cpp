// The API's contracts at its boundary: wrong sizes and workspaces of another robot are refused, by
// dhik::Error where the function returns a value, by invalid_input with a reason where it solves.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <functional>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "helper_pool.hpp"  // detail::g_helper_thread_limit, the pool's size
#include "test_support.hpp"

using namespace dhik;

namespace {
/// Runs f, expects a dhik::Error, returns its message.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no dhik::Error";
  return {};
}
}  // namespace

TEST(Contracts, KinematicsRefuseAWrongNumberOfJoints) {
  const Robot panda = io::load_robot("panda");
  const Eigen::VectorXd q3 = Eigen::VectorXd::Zero(3);
  EXPECT_EQ(error_of([&] { (void)fk(panda, q3); }),
            "field 'q': fk: expected 7 entries (one per joint), got 3 (value: 3 entries)");
  Jacobian j;
  EXPECT_NE(error_of([&] { (void)fk_jacobian(panda, q3, j); }).find("fk_jacobian: expected 7 entries"),
            std::string::npos);
  Workspace ws(panda);
  EXPECT_NE(error_of([&] { (void)fk_frames(panda, Eigen::VectorXd::Zero(8), ws); }).find("got 8"), std::string::npos);
  EXPECT_NE(error_of([&] { (void)paper_jacobian(panda, q3, panda.units(), 0.01, j); }).find("paper_jacobian"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)panda.within_limits(q3); }).find("Robot::within_limits"), std::string::npos);
  EXPECT_NE(error_of([&] { (void)joint_axes(panda, q3); }).find("expected 7"), std::string::npos);
  // The right size works.
  EXPECT_TRUE(fk(panda, Eigen::VectorXd::Zero(7)).matrix().allFinite());
}

TEST(Contracts, WorkspacesBelongToTheirRobot) {
  const Robot panda = io::load_robot("panda"), iiwa = io::load_robot("iiwa7"), ur5 = io::load_robot("ur5");
  const Robot puma = io::load_robot("puma560");
  Workspace ws(panda);
  EXPECT_NE(error_of([&] { (void)fk_frames(iiwa, Eigen::VectorXd::Zero(7), ws); }).find("another robot"),
            std::string::npos);
  EXPECT_TRUE(ws.fits(io::load_robot("panda")));  // two loads of one robot are the same robot
  EXPECT_FALSE(ws.fits(iiwa));
  // Same DoF, other geometry: refused too.
  IkWorkspace iws(ur5);
  EXPECT_FALSE(iws.fits(puma));
  IkRequest req;
  req.target = fk(puma, test::deg({10, -20, 30, 40, 50, 60}));
  const std::unique_ptr<Solver> solvers[] = {std::make_unique<LmSolver>(), std::make_unique<JacobianSolver>(),
                                             std::make_unique<ParallelSolver>()};
  for (const auto& s : solvers) {
    const IkResult r = s->solve(puma, req, iws);
    EXPECT_EQ(r.status, IkStatus::invalid_input) << s->name();
    EXPECT_EQ(r.input_error, InputError::workspace) << s->name();
    EXPECT_NE(r.message().find("another robot"), std::string::npos) << r.message();
    EXPECT_EQ(r.q.size(), 6);
  }
}

TEST(Contracts, InvalidRequestsSayWhy) {
  const Robot iiwa = io::load_robot("iiwa7");
  IkRequest req;
  req.target = fk(iiwa, Eigen::VectorXd::Constant(7, 0.2));
  req.start = Eigen::VectorXd::Zero(3);
  const IkResult r = LmSolver().solve(iiwa, req);
  EXPECT_EQ(r.status, IkStatus::invalid_input);
  EXPECT_EQ(r.input_error, InputError::start_size);
  EXPECT_EQ(r.message(), "start has 3 entries, the robot has 7 joints (give one per joint, or none)");
  EXPECT_STREQ(to_string(r.input_error), "start_size");
  req.start = Eigen::VectorXd();
  const IkResult ok = LmSolver().solve(iiwa, req);
  EXPECT_TRUE(ok.ok());
  EXPECT_EQ(ok.input_error, InputError::none);
  EXPECT_TRUE(ok.message().empty());
}

TEST(Contracts, RobotsAreCheckedWhenBuilt) {
  RobotBuilder b;
  for (std::size_t i = 0; i < kMaxJoints + 1; ++i) b.add_revolute({0.1, 0, 0, 0});
  EXPECT_NE(error_of([&] { (void)b.build(); }).find("too many joints"), std::string::npos);
  EXPECT_NE(error_of([&] { (void)RobotBuilder().build(); }).find("empty"), std::string::npos);
}

namespace {

/// An invalid_input answer to a refused option: the reason, the message, and q the request's start
/// (6 or 7 entries), as every refusal of LM's.
void expect_refused(const IkResult& r, const Eigen::VectorXd& start, const std::string& message) {
  EXPECT_EQ(r.status, IkStatus::invalid_input) << message << ": " << to_string(r.status);
  EXPECT_EQ(r.input_error, InputError::options) << message;
  EXPECT_EQ(r.message(), message);
  ASSERT_EQ(r.q.size(), start.size()) << message;
  EXPECT_EQ(Eigen::VectorXd(r.q), start) << message;
  EXPECT_EQ(r.iterations, 0) << message;
}

IkRequest reachable_request(const Robot& robot, const Eigen::VectorXd& start) {
  IkRequest req;
  req.target = fk(robot, Eigen::VectorXd::Constant(static_cast<Eigen::Index>(robot.dof()), 0.3));
  req.start = start;
  req.time_budget_s = 0;
  req.max_iterations = 20000;
  return req;
}

}  // namespace

// Options out of range are refused at solve time, naming the field and its value: they gave a
// plausible status (NaN damping: iteration_limit; fd_step 0: a NaN Jacobian, non_finite; 0
// candidates taken as 1; an infinite held value taken as none).
TEST(Contracts, SolverOptionsOutOfRangeAreInvalidInput) {
  const Robot puma = io::load_robot("puma560");
  const Eigen::VectorXd start = Eigen::VectorXd::Constant(6, 0.25);
  const IkRequest req = reachable_request(puma, start);
  IkWorkspace ws(puma);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();

  const std::vector<std::pair<std::function<void(LmOptions&)>, std::string>> lm_cases = {
      {[](LmOptions& o) { o.max_iterations_per_attempt = 0; }, "max_iterations_per_attempt must be >= 1, got 0"},
      {[&](LmOptions& o) { o.damping_initial = nan; }, "damping_initial must be finite and > 0, got nan"},
      {[](LmOptions& o) { o.damping_initial = 0; }, "damping_initial must be finite and > 0, got 0"},
      {[](LmOptions& o) { o.damping_min = -1e-10; }, "damping_min must be finite and > 0, got -1e-10"},
      {[](LmOptions& o) { o.damping_decrease = 1.5; }, "damping_decrease must be in (0, 1], got 1.5"},
      {[](LmOptions& o) { o.damping_increase = 0.5; }, "damping_increase must be finite and >= 1, got 0.5"},
      {[&](LmOptions& o) { o.damping_bias = inf; }, "damping_bias must be finite and >= 0, got inf"},
      {[](LmOptions& o) { o.stall_iterations = -2; }, "stall_iterations must be >= 1, got -2"},
      {[&](LmOptions& o) { o.progress_ratio = nan; }, "progress_ratio must be in (0, 1], got nan"},
      {[](LmOptions& o) { o.centring = -1; }, "centring must be finite and >= 0, got -1"},
      {[](LmOptions& o) { o.threads = 0; }, "threads must be >= 1, got 0"},
      {[&](LmOptions& o) { o.race_after_us = nan; }, "race_after_us must be finite and >= 0, got nan"},
  };
  for (const auto& [set, message] : lm_cases) {
    LmOptions o;
    set(o);
    expect_refused(LmSolver(o).solve(puma, req, ws), start, "LmOptions::" + message);
    AutoOptions a;
    a.lm = o;
    expect_refused(AutoSolver(a).solve(puma, req, ws), start, "AutoOptions::lm." + message);
    SolveAllOptions all;
    all.lm = o;
    const IkSolutions s = solve_all(puma, req, all);
    EXPECT_EQ(s.status, IkStatus::invalid_input);
    EXPECT_EQ(s.input_error, InputError::options);
    EXPECT_EQ(s.message(), "SolveAllOptions::lm." + message);
    EXPECT_TRUE(s.empty());
  }

  const std::vector<std::pair<std::function<void(PaperOptions&)>, std::string>> paper_cases = {
      {[](PaperOptions& o) { o.fd_step = 0; }, "fd_step must be finite and > 0, got 0"},
      {[](PaperOptions& o) { o.fd_step = -0.01; }, "fd_step must be finite and > 0, got -0.01"},
      {[&](PaperOptions& o) { o.fd_step = nan; }, "fd_step must be finite and > 0, got nan"},
      {[](PaperOptions& o) { o.attenuation = static_cast<Attenuation>(7); },
       "attenuation must be an Attenuation (0 constant, 1 exponential, 2 error_ratio), got 7"},
      {[](PaperOptions& o) { o.alpha_min = 0; }, "alpha_min must be in (0, 1], got 0"},
      {[&](PaperOptions& o) { o.decay = nan; }, "decay must be in (0, 1], got nan"},
      {[](PaperOptions& o) { o.pose_vector_tolerance = -1; }, "pose_vector_tolerance must be finite and >= 0, got -1"},
      {[](PaperOptions& o) { o.stall_iterations = 0; }, "stall_iterations must be >= 1, got 0"},
  };
  for (const auto& [set, message] : paper_cases) {
    PaperOptions o;
    set(o);
    expect_refused(JacobianSolver(o).solve(puma, req, ws), start, "PaperOptions::" + message);
    ParallelOptions p;
    p.paper = o;
    expect_refused(ParallelSolver(p).solve(puma, req, ws), start, "ParallelOptions::paper." + message);
  }

  const std::vector<std::pair<std::function<void(ParallelOptions&)>, std::string>> parallel_cases = {
      {[](ParallelOptions& o) { o.candidates = 0; }, "candidates must be >= 1, got 0"},
      {[](ParallelOptions& o) { o.candidates = -4; }, "candidates must be >= 1, got -4"},
      {[&](ParallelOptions& o) { o.sigma = nan; }, "sigma must be finite and >= 0, got nan"},
      {[](ParallelOptions& o) { o.sigma = -0.01; }, "sigma must be finite and >= 0, got -0.01"},
      {[](ParallelOptions& o) { o.threads = 0; }, "threads must be >= 1, got 0"},
  };
  for (const auto& [set, message] : parallel_cases) {
    ParallelOptions o;
    set(o);
    expect_refused(ParallelSolver(o).solve(puma, req, ws), start, "ParallelOptions::" + message);
  }
  EXPECT_FALSE(ws.helpers.pool) << "a refused parallel solve starts no thread";

  // The held value and the arm angle: finite, or NaN for none (an infinity was read as none).
  const Robot iiwa = io::load_robot("iiwa7");
  const Eigen::VectorXd start7 = Eigen::VectorXd::Constant(7, 0.25);
  const IkRequest req7 = reachable_request(iiwa, start7);
  for (const double bad : {inf, -inf}) {
    const std::string value = bad > 0 ? "inf" : "-inf";
    SolveAllOptions all;
    all.locked_value = bad;
    IkSolutions s = solve_all(iiwa, req7, all);
    EXPECT_EQ(s.input_error, InputError::options);
    EXPECT_EQ(s.message(), "SolveAllOptions::locked_value must be finite, or NaN for none, got " + value);
    all = {};
    all.arm_angle = bad;
    s = solve_all(iiwa, req7, all);
    EXPECT_EQ(s.input_error, InputError::options);
    EXPECT_EQ(s.message(), "SolveAllOptions::arm_angle must be finite, or NaN for none, got " + value);
    AutoOptions a;
    a.locked_joint = 2;
    a.locked_value = bad;
    expect_refused(AutoSolver(a).solve(iiwa, req7), start7,
                   "AutoOptions::locked_value must be finite, or NaN for none, got " + value);
    a = {};
    a.arm_angle = bad;
    expect_refused(AutoSolver(a).solve(iiwa, req7), start7,
                   "AutoOptions::arm_angle must be finite, or NaN for none, got " + value);
  }
  SolveAllOptions all;
  all.max_attempts = 0;
  EXPECT_EQ(solve_all(puma, req, all).message(), "SolveAllOptions::max_attempts must be >= 1, got 0");

  // The defaults and the edges of the ranges solve.
  LmOptions edge;
  edge.damping_decrease = 1;
  edge.damping_increase = 1;
  edge.damping_bias = 0;
  edge.centring = 0;
  edge.progress_ratio = 1;
  edge.race_after_us = 0;
  EXPECT_NE(LmSolver(edge).solve(puma, req, ws).status, IkStatus::invalid_input);
  EXPECT_TRUE(LmSolver().solve(puma, req, ws).ok());
  EXPECT_TRUE(AutoSolver().solve(puma, req, ws).ok());
  EXPECT_TRUE(solve_all(puma, req).ok());
  ParallelOptions quiet;
  quiet.sigma = 0;
  quiet.threads = 1;
  quiet.paper.pose_vector_tolerance = 1.0;
  EXPECT_NE(ParallelSolver(quiet).solve(puma, req, ws).status, IkStatus::invalid_input);
  EXPECT_STREQ(to_string(InputError::options), "options");
}

// A selection rule that throws, on the caller's thread or a helper's: the solve answers
// invalid_input with the exception's message (it threw out of ParallelSolver::solve, or, on a
// helper thread, ended the process), and the workspace's threads still serve the next solve.
TEST(Contracts, ASelectionRuleThatThrowsIsInvalidInput) {
  const Robot puma = io::load_robot("puma560");
  const Eigen::VectorXd start = Eigen::VectorXd::Constant(6, 0.25);
  const IkRequest req = reachable_request(puma, start);
  IkWorkspace ws(puma);
  for (const int threads : {1, 4}) {
    SCOPED_TRACE(threads);
    ParallelOptions o;
    o.threads = threads;
    o.paper.pose_vector_tolerance = 1.0;
    // Candidate 5 (with threads 4, on whichever thread takes it); the others run on.
    std::atomic<int> calls{0};
    o.selection = [&calls](const Candidate& c, const IkRequest& r) {
      ++calls;
      if (c.index == 5) throw std::runtime_error("rule failed");
      return select_closest(c, r);
    };
    IkResult r;
    ASSERT_NO_THROW(r = ParallelSolver(o).solve(puma, req, ws));
    EXPECT_EQ(r.status, IkStatus::invalid_input);
    EXPECT_EQ(r.input_error, InputError::options);
    EXPECT_EQ(r.message(), "ParallelOptions::selection threw at iteration 0, candidate 5: rule failed");
    ASSERT_EQ(r.q.size(), 6);
    EXPECT_EQ(Eigen::VectorXd(r.q), start);
    EXPECT_EQ(r.iterations, 1);
    EXPECT_EQ(calls.load(), 16);  // one iteration's candidates, none after
    o.selection = [](const Candidate&, const IkRequest&) -> double { throw 42; };
    ASSERT_NO_THROW(r = ParallelSolver(o).solve(puma, req, ws));
    EXPECT_EQ(r.input_error, InputError::options);
    EXPECT_NE(r.message().find("an exception that is no std::exception"), std::string_view::npos) << r.message();
    EXPECT_EQ(r.iterations, 1);
    // The same workspace (its helpers) solves on.
    o.selection = select_closest;
    EXPECT_TRUE(ParallelSolver(o).solve(puma, req, ws).ok());
  }
}

// More candidates than the memory holds: ParallelSolver's first step cannot size their buffers
// (std::bad_alloc, which used to escape the solve). It answers invalid_input, and the workspace
// solves on. The sanitizers' allocators abort on such a request instead of throwing: not there.
TEST(Contracts, CandidatesBeyondTheMemoryAreInvalidInput) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "the sanitizers' allocators abort on a 900 GB request";
#else
  // Linux that always overcommits (vm.overcommit_memory = 1) grants the request and kills the
  // process as the buffers are filled: the test needs a system that refuses it.
  if (std::ifstream f("/proc/sys/vm/overcommit_memory"); f && f.get() == '1')
    GTEST_SKIP() << "vm.overcommit_memory is 1: the allocation would be granted";
  const Robot puma = io::load_robot("puma560");
  const Eigen::VectorXd start = Eigen::VectorXd::Constant(6, 0.25);
  const IkRequest req = reachable_request(puma, start);
  IkWorkspace ws(puma);
  ParallelOptions o;
  o.candidates = std::numeric_limits<int>::max();  // 2^31 - 1 slots of 416 bytes: about 890 GB
  IkResult r;
  ASSERT_NO_THROW(r = ParallelSolver(o).solve(puma, req, ws));
  EXPECT_EQ(r.status, IkStatus::invalid_input);
  EXPECT_EQ(r.input_error, InputError::options);
  const std::string bytes = std::to_string(static_cast<std::size_t>(o.candidates) * sizeof(detail::CandidateSlot));
  EXPECT_EQ(r.message(),
            "ParallelOptions::candidates = 2147483647: their buffers (" + bytes + " bytes) could not be allocated");
  ASSERT_EQ(r.q.size(), 6);
  EXPECT_EQ(Eigen::VectorXd(r.q), start);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_TRUE(ws.candidates.empty());
  o.candidates = 16;
  o.paper.pose_vector_tolerance = 1.0;
  EXPECT_TRUE(ParallelSolver(o).solve(puma, req, ws).ok());
#endif
}

// Every refusal of AutoSolver's is LM's: q the start where it is usable, else the middle of the
// limits (a held joint the robot lacks came back with an empty q).
TEST(Contracts, AutoSolverRefusalsCarryTheStartAsLmDoes) {
  const Robot puma = io::load_robot("puma560");
  const Eigen::VectorXd start = Eigen::VectorXd::Constant(6, 0.25);
  IkRequest req = reachable_request(puma, start);
  AutoOptions held;
  held.locked_joint = 9;
  IkResult r = AutoSolver(held).solve(puma, req);
  EXPECT_EQ(r.input_error, InputError::held_joint);
  ASSERT_EQ(r.q.size(), 6);
  EXPECT_EQ(Eigen::VectorXd(r.q), start);
  EXPECT_TRUE(std::isfinite(r.position_error));
  EXPECT_TRUE(r.within_limits);
  held = {};
  held.locked_value = 0.5;  // puma560 holds no joint by default
  req.start = Eigen::VectorXd();
  r = AutoSolver(held).solve(puma, req);
  EXPECT_EQ(r.input_error, InputError::held_joint);
  ASSERT_EQ(r.q.size(), 6);
  EXPECT_EQ(Eigen::VectorXd(r.q), puma.mid_configuration());
  // LM's own refusal of the same request, a tolerance of 0: the same q.
  req.position_tolerance = 0;
  const IkResult lm = LmSolver().solve(puma, req);
  const IkResult automatic = AutoSolver().solve(puma, req);
  EXPECT_EQ(lm.input_error, InputError::tolerance);
  EXPECT_EQ(automatic.input_error, InputError::tolerance);
  EXPECT_EQ(Eigen::VectorXd(automatic.q), Eigen::VectorXd(lm.q));
  EXPECT_EQ(Eigen::VectorXd(lm.q), puma.mid_configuration());
}

// A system that refuses threads (a container's process limit, say) leaves the helper pools smaller,
// down to none: the solves that race or share candidates still answer, with the results of the
// threads they got (bit-identical: deterministic racing, the parallel method, batches), and nothing
// throws. Before, a refused std::thread escaped the solve, or ended the process with threads
// started and not joined.
TEST(Contracts, RefusedHelperThreadsLeaveTheSolveOnFewerThreads) {
  const Robot robot = io::load_robot("panda");
  // Iteration budgets: the same work whatever the threads.
  const std::vector<IkRequest> requests = test::random_requests(robot, 11, 40, 2000);
  LmOptions racing;
  racing.threads = 4;
  racing.race_after_us = 0;
  ParallelOptions parallel;
  parallel.threads = 4;
  parallel.candidates = 8;
  const LmSolver lm(racing);
  const ParallelSolver par(parallel);
  auto solve_all_with = [&](int limit, std::vector<IkResult>& lm_out, std::vector<IkResult>& par_out,
                            std::vector<IkResult>& batch_out) {
    detail::g_helper_thread_limit = limit;
    IkWorkspace ws(robot);
    for (const IkRequest& r : requests) {
      lm_out.push_back(lm.solve(robot, r, ws));
      IkRequest p = r;
      p.max_iterations = 60;
      par_out.push_back(par.solve(robot, p, ws));
    }
    EXPECT_EQ(ws.helpers.pool->size(), limit < 0 ? 3 : std::min(limit, 3)) << limit;
    BatchOptions b;
    b.threads = 4;
    BatchSolver batch(robot, b);
    batch_out.resize(requests.size());
    EXPECT_NO_THROW(batch.solve(AutoSolver{}, requests, batch_out));
    detail::g_helper_thread_limit = -1;
  };
  std::vector<IkResult> lm_all, par_all, batch_all;
  solve_all_with(-1, lm_all, par_all, batch_all);
  for (const int limit : {0, 1}) {
    std::vector<IkResult> lm_few, par_few, batch_few;
    solve_all_with(limit, lm_few, par_few, batch_few);
    for (std::size_t i = 0; i < requests.size(); ++i) {
      EXPECT_EQ(lm_few[i].status, lm_all[i].status) << limit << " " << i;
      EXPECT_EQ(lm_few[i].q, lm_all[i].q) << limit << " " << i;
      EXPECT_EQ(par_few[i].q, par_all[i].q) << limit << " " << i;
      EXPECT_EQ(par_few[i].iterations, par_all[i].iterations) << limit << " " << i;
      EXPECT_EQ(batch_few[i].q, batch_all[i].q) << limit << " " << i;
    }
  }
  int converged = 0;
  for (const IkResult& r : lm_all) converged += r.ok() ? 1 : 0;
  EXPECT_GE(converged, 38);  // the comparison is of real answers
}

// An error quotes at most 200 bytes of a field or value, printable: a 1 MB cell made a 1 MB
// message, and a binary header went raw to the terminal.
TEST(Contracts, ErrorsQuoteInputShortAndPrintable) {
  const Error big(ErrorContext{"t.csv", 2, {}, "x", std::string(1000000, '7')}, "not a number");
  EXPECT_LT(std::string(big.what()).size(), 300u);
  EXPECT_NE(std::string(big.what()).find("(value: " + std::string(200, '7') + "... (1000000 bytes))"),
            std::string::npos)
      << big.what();
  const Error binary(ErrorContext{"t.csv", 1, {}, "header", "x,y\x01\xff,z"}, "bad header");
  EXPECT_STREQ(binary.what(), "t.csv:1: field 'header': bad header (value: x,y\\x01\\xff,z)");
  // A cut never splits a UTF-8 character: 199 bytes, then a 2-byte one across the 200th.
  const Error cut(ErrorContext{{}, {}, {}, "v", std::string(199, 'a') + "\xc3\xa9" + "tail"}, "m");
  EXPECT_NE(std::string(cut.what()).find(std::string(199, 'a') + "... (205 bytes)"), std::string::npos) << cut.what();
}

// A budget too long for the clock is none: an infinite or 1e300 s budget overflowed the clock's
// ticks into a deadline long past, and the solve answered time_limit after a few iterations.
TEST(Contracts, ABudgetBeyondTheClockIsNoLimit) {
  const Robot panda = io::load_robot("panda");                       // no closed form: LM iterates
  const Eigen::VectorXd start = Eigen::VectorXd::Constant(7, -1.0);  // far from the target: many iterations
  IkRequest req = reachable_request(panda, start);
  for (const double budget : {std::numeric_limits<double>::infinity(), 1e300, 1e13}) {
    req.time_budget_s = budget;
    for (const Solver* solver :
         std::initializer_list<const Solver*>{new LmSolver, new AutoSolver, new JacobianSolver}) {
      const std::unique_ptr<const Solver> owned(solver);
      const IkResult r = solver->solve(panda, req);
      EXPECT_EQ(r.status, IkStatus::converged) << budget << " " << solver->name() << ": " << to_string(r.status);
    }
  }
}

// within_limits means Robot::within_limits(q, kWithinLimitsTolerance), for every solver and for
// solve_all, on targets with a joint exactly at a limit (whose closed-form solutions lie up to a few
// 1e-13 beyond it: the audit of 2026-12-24 found them flagged within, and robot.within_limits(q)
// saying not).
TEST(Contracts, WithinLimitsIsTheRobotsWithinLimitsToItsTolerance) {
  for (const char* name : {"stanford", "ur5", "kuka"}) {
    SCOPED_TRACE(name);
    const Robot robot = io::load_robot(name);
    IkWorkspace ws(robot);
    Rng rng(11);
    int beyond = 0;
    for (int t = 0; t < 200; ++t) {
      Eigen::VectorXd q;
      random_configuration(robot, rng, q);
      const auto j = static_cast<std::size_t>(t % 6);
      if (robot.joints()[j].limits) q[static_cast<Eigen::Index>(j)] = robot.joints()[j].limits->upper;
      IkRequest req;
      req.target = fk(robot, q);
      req.start = q;
      for (const IkResult& r : {AutoSolver().solve(robot, req, ws), LmSolver().solve(robot, req, ws)}) {
        ASSERT_TRUE(r.ok());
        EXPECT_EQ(r.within_limits, robot.within_limits(Eigen::VectorXd(r.q), kWithinLimitsTolerance));
        beyond += r.within_limits && !robot.within_limits(Eigen::VectorXd(r.q));
      }
      for (const IkSolution& s : solve_all(robot, req))
        EXPECT_EQ(s.within_limits, robot.within_limits(Eigen::VectorXd(s.q), kWithinLimitsTolerance));
    }
    RecordProperty(std::string(name) + "_within_but_beyond_exactly", beyond);
  }
}
