// dhik's default IK solver side by side with Orocos KDL (ChainIkSolverPos_LMA and
// ChainIkSolverPos_NR_JL, both with random restarts) on the same targets, the project's IK protocol
// (issue 4):
//  - per robot, N random joint vectors within the limits; FK gives the targets (the same targets as
//    bench_ik for the same --seed);
//  - seeds: the middle of the limits (as TRAC-IK's own benchmark does), and a random q within the
//    limits drawn from a separate stream;
//  - success = 1e-6 m and 1e-6 rad, measured by dhik::pose_error on dhik's FK of the returned q for
//    every solver alike, with q inside the limits (1e-9);
//  - a wall-clock budget per target and solver (default 5 ms), timed around the whole solve,
//    restarts included. KDL's solvers cannot be interrupted, so the budget is checked between
//    attempts and a KDL solve can overrun it by up to one attempt.
//
//   bench_kdl_compare [N] [--n N] [--robots puma560,ur5,iiwa7,panda,stanford] [--budget-ms 5]
//                     [--seed 7] [--lma-eps 1e-6] [--nrjl-eps 5e-7] [--warmup 200] [--kdl-wrap]
//
// The output is Markdown, ready for BENCHMARKS.md. Everything random is seeded: two runs with the
// same arguments solve the same problems from the same starts (the times differ, of course).
#include <fmt/format.h>

#include <kdl/config.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/segment.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <limits>
#include <memory>
#include <numbers>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "bench_common.hpp"
#include "dhik/dhik.hpp"

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kPositionTolerance = 1e-6;     // m
constexpr double kOrientationTolerance = 1e-6;  // rad
constexpr double kLimitTolerance = 1e-9;        // rad or m
constexpr double kFkAgreement = 1e-9;           // KDL's FK vs dhik's, m and rad
constexpr int kFkChecks = 100;

struct Args {
  int n = 10000;
  std::vector<std::string> robots;
  double budget_ms = 5;
  std::uint64_t seed = 7;
  // LMA stops when the norm of the weighted 6-vector twist error is below eps; with unit weights
  // that bounds both the position and the rotation error (KDL's rotation-vector norm is the same
  // angle dhik::pose_error measures) by eps, so eps = the tolerance suffices; the "loose" column of
  // the outcome table checks it.
  double lma_eps = 1e-6;
  // NR_JL stops when every twist component is below eps, so |p| < sqrt(3) eps: 5e-7 keeps both the
  // position and the rotation within 1e-6.
  double nrjl_eps = 5e-7;
  int warmup = 200;  // solves per solver and robot, untimed, before the timed ones
  // Off by default (the protocol): when on, a KDL result outside the limits is first moved into
  // them by whole turns of its revolute joints, where that is possible, before it is judged.
  bool kdl_wrap = false;
};

std::string command_line(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) {
    if (i > 0) s += ' ';
    s += argv[i];
  }
  return s;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

// ---------------------------------------------------------------------------------------------
// dhik::Robot -> KDL::Chain

KDL::Frame to_kdl(const dhik::Transform& t) {
  const auto& m = t.linear();
  const auto& p = t.translation();
  return KDL::Frame(KDL::Rotation(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), m(2, 0), m(2, 1), m(2, 2)),
                    KDL::Vector(p.x(), p.y(), p.z()));
}

dhik::Transform from_kdl(const KDL::Frame& f) {
  dhik::Transform t = dhik::Transform::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.linear()(r, c) = f.M(r, c);
    t.translation()(r) = f.p(r);
  }
  return t;
}

bool is_identity(const KDL::Frame& f) { return KDL::Equal(f, KDL::Frame::Identity(), 1e-15); }

// A KDL segment is Segment(joint, f_tip) with pose(q) = joint.pose(q) * f_tip, so each D-H row is
// split as   row(q) = pre * joint_motion(q) * post   with pre and post constant:
//   standard  RotZ(theta + q) TransZ(d) TransX(a) RotX(alpha)
//             = [joint: RotZ(q)] * Frame::DH(a, alpha, d, theta)                    (pre = I)
//   prismatic RotZ(theta) TransZ(d + q) TransX(a) RotX(alpha)
//             = [joint: TransZ(q)] * Frame::DH(a, alpha, d, theta)   (TransZ and RotZ commute)
//   modified  RotX(alpha) TransX(a) RotZ(theta + q) TransZ(d)    (or TransZ(d + q), prismatic)
//             = Frame(RotX(alpha), (a,0,0)) * [joint] * Frame(RotZ(theta), (0,0,d)).
// Every constant transform between two joint motions is folded into the f_tip of the segment
// before it (post_i * pre_{i+1}, the tool after the last one); base * pre_0 becomes one fixed
// segment at the root when it is not the identity. The chain thus has one segment per joint plus at
// most one: the cheapest chain for KDL, equivalent to one segment per elementary transform.
KDL::Chain make_kdl_chain(const dhik::Robot& robot) {
  const std::size_t n = robot.dof();
  std::vector<KDL::Frame> pre(n), post(n);
  for (std::size_t i = 0; i < n; ++i) {
    const dhik::DhRow& dh = robot.joints()[i].dh;
    if (robot.convention() == dhik::DhConvention::standard) {
      pre[i] = KDL::Frame::Identity();
      post[i] = KDL::Frame::DH(dh.a, dh.alpha, dh.d, dh.theta);
    } else {
      pre[i] = KDL::Frame(KDL::Rotation::RotX(dh.alpha), KDL::Vector(dh.a, 0.0, 0.0));
      post[i] = KDL::Frame(KDL::Rotation::RotZ(dh.theta), KDL::Vector(0.0, 0.0, dh.d));
    }
  }
  KDL::Chain chain;
  const KDL::Frame root = to_kdl(robot.base()) * (n > 0 ? pre[0] : KDL::Frame::Identity());
  if (!is_identity(root)) chain.addSegment(KDL::Segment("base", KDL::Joint(KDL::Joint::Fixed), root));
  for (std::size_t i = 0; i < n; ++i) {
    const dhik::Joint& joint = robot.joints()[i];
    const KDL::Joint::JointType axis = joint.type == dhik::JointType::revolute ? KDL::Joint::RotZ : KDL::Joint::TransZ;
    const KDL::Frame tip = post[i] * (i + 1 < n ? pre[i + 1] : to_kdl(robot.tool()));
    const std::string name = joint.name.empty() ? fmt::format("joint{}", i + 1) : joint.name;
    chain.addSegment(KDL::Segment(name, KDL::Joint(name, axis), tip));
  }
  if (n == 0 && !is_identity(to_kdl(robot.tool())))
    chain.addSegment(KDL::Segment("tool", KDL::Joint(KDL::Joint::Fixed), to_kdl(robot.tool())));
  return chain;
}

// ---------------------------------------------------------------------------------------------
// The success test, the same for every solver.

struct Judge {
  const dhik::Robot& robot;
  dhik::Workspace ws;  // so that judging allocates nothing

  explicit Judge(const dhik::Robot& r) : robot(r), ws(r) {}

  bool pose_ok(const dhik::Transform& target, const Eigen::Ref<const Eigen::VectorXd>& q) {
    const dhik::PoseError e = dhik::pose_error(target, dhik::fk(robot, q));
    return e.position <= kPositionTolerance && e.orientation <= kOrientationTolerance;
  }
  bool success(const dhik::Transform& target, const Eigen::Ref<const Eigen::VectorXd>& q) {
    return q.size() == static_cast<Eigen::Index>(robot.dof()) && robot.within_limits(q, kLimitTolerance) &&
           pose_ok(target, q);
  }
};

// How each KDL attempt ended, summed over the targets: how the solvers fail.
struct AttemptOutcomes {
  long ok = 0;              // passes the success test
  long out_of_limits = 0;   // the pose is within tolerance but q is not within the limits
  long loose = 0;           // KDL reported success but the pose is not within 1e-6 (eps too loose)
  long max_iterations = 0;  // E_MAX_ITERATIONS_EXCEEDED
  long stalled = 0;         // LMA: joint increment or gradient too small (a local minimum)
  long other = 0;           // any other error code
  long iterations = 0;      // LMA only: iterations over all attempts
  [[nodiscard]] long total() const { return ok + out_of_limits + loose + max_iterations + stalled + other; }
};

// The KDL side for one robot. The solvers keep references to the chain and to each other, so this
// object never moves (it lives in a unique_ptr).
struct KdlRobot {
  explicit KdlRobot(const dhik::Robot& robot, const Args& args)
      : chain(make_kdl_chain(robot)),
        fk(chain),
        vel(chain),
        nr_jl(chain, limits(robot, true), limits(robot, false), fk, vel, 100, args.nrjl_eps),
        // Unit weights: the default (1,1,1,0.01,0.01,0.01) lets the rotation error stop at
        // 100 eps, far above 1e-6 rad. maxiter and eps_joints: KDL's defaults.
        lma(chain, Eigen::Matrix<double, 6, 1>::Ones(), args.lma_eps) {}
  KdlRobot(const KdlRobot&) = delete;
  KdlRobot& operator=(const KdlRobot&) = delete;

  // NR_JL clamps every step into [q_min, q_max]. A continuous joint gets infinite bounds, which
  // never clamp. (KDL's own "no limits" constructor uses numeric_limits::min(), a small positive
  // number, as the lower bound.)
  static KDL::JntArray limits(const dhik::Robot& robot, bool lower) {
    KDL::JntArray a(static_cast<unsigned>(robot.dof()));
    for (std::size_t i = 0; i < robot.dof(); ++i) {
      const auto& lim = robot.joints()[i].limits;
      const double inf = std::numeric_limits<double>::infinity();
      a(static_cast<unsigned>(i)) = lim ? (lower ? lim->lower : lim->upper) : (lower ? -inf : inf);
    }
    return a;
  }

  KDL::Chain chain;
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainIkSolverVel_pinv vel;
  KDL::ChainIkSolverPos_NR_JL nr_jl;
  KDL::ChainIkSolverPos_LMA lma;
};

// Throws when KDL's FK of the chain disagrees with dhik::fk; returns the worst disagreement.
dhik::PoseError verify_chain(const dhik::Robot& robot, KdlRobot& kdl, std::uint64_t seed) {
  if (kdl.chain.getNrOfJoints() != robot.dof())
    throw std::runtime_error(fmt::format("{}: the KDL chain has {} joints, the robot {}", robot.name(),
                                         kdl.chain.getNrOfJoints(), robot.dof()));
  dhik::Rng rng(dhik::derive_seed(seed, 0xF00D));
  KDL::JntArray q(static_cast<unsigned>(robot.dof()));
  KDL::Frame f;
  double worst_p = 0, worst_r = 0;
  for (int k = 0; k < kFkChecks; ++k) {
    dhik::random_configuration(robot, rng, q.data);
    if (kdl.fk.JntToCart(q, f) < 0) throw std::runtime_error(robot.name() + ": KDL's FK failed");
    const dhik::Transform mine = dhik::fk(robot, q.data), theirs = from_kdl(f);
    const dhik::PoseError e = dhik::pose_error(mine, theirs);
    // The rotation angle rounds to 0 below ~1e-8; the matrix entries show the real agreement.
    const double entries = (mine.linear() - theirs.linear()).cwiseAbs().maxCoeff();
    worst_p = std::max(worst_p, e.position);
    worst_r = std::max({worst_r, e.orientation, entries});
  }
  if (!(worst_p <= kFkAgreement && worst_r <= kFkAgreement))
    throw std::runtime_error(
        fmt::format("{}: KDL's FK disagrees with dhik::fk by {:.3g} m in position, {:.3g} in rotation (limit {:g})",
                    robot.name(), worst_p, worst_r, kFkAgreement));
  return {worst_p, worst_r};
}

struct Solve {
  double us = 0;
  bool ok = false;
  int attempts = 0;
};

// Moves each revolute joint that is outside its limits by whole turns into them, where it fits.
void wrap_into_limits(const dhik::Robot& robot, Eigen::VectorXd& q) {
  constexpr double turn = 2 * std::numbers::pi;
  for (std::size_t i = 0; i < robot.dof(); ++i) {
    const dhik::Joint& joint = robot.joints()[i];
    if (joint.type != dhik::JointType::revolute || !joint.limits) continue;
    double& v = q[static_cast<Eigen::Index>(i)];
    if (v >= joint.limits->lower && v <= joint.limits->upper) continue;
    const double moved = v + turn * std::ceil((joint.limits->lower - v) / turn);  // the least value >= lower
    if (moved <= joint.limits->upper) v = moved;
  }
}

// One KDL solver with random restarts: first from the seed, then from random configurations within
// the limits, until an attempt passes the success test or the budget is spent. The test is inside
// the timed region: a user of these solvers has to make it (LMA ignores the limits, and neither
// solver's stopping rule is the 1e-6 m / 1e-6 rad criterion).
template <class KdlSolver>
Solve kdl_solve(KdlSolver& solver, Judge& judge, const dhik::Transform& target, const Eigen::VectorXd& seed,
                dhik::Rng& rng, double budget_s, bool wrap, KDL::JntArray& q_init, KDL::JntArray& q_out,
                AttemptOutcomes& outcomes) {
  const auto t0 = Clock::now();
  const KDL::Frame goal = to_kdl(target);
  q_init.data = seed;
  Solve s;
  for (;;) {
    const int rc = solver.CartToJnt(q_init, goal, q_out);
    ++s.attempts;
    if constexpr (std::is_same_v<KdlSolver, KDL::ChainIkSolverPos_LMA>) outcomes.iterations += solver.lastNrOfIter;
    if (wrap) wrap_into_limits(judge.robot, q_out.data);
    if (judge.success(target, q_out.data)) {
      s.ok = true;
      ++outcomes.ok;
    } else if (judge.pose_ok(target, q_out.data)) {
      ++outcomes.out_of_limits;
    } else if (rc == KDL::SolverI::E_NOERROR) {
      ++outcomes.loose;
    } else if (rc == KDL::SolverI::E_MAX_ITERATIONS_EXCEEDED) {
      ++outcomes.max_iterations;
    } else if (rc == KDL::ChainIkSolverPos_LMA::E_GRADIENT_JOINTS_TOO_SMALL ||
               rc == KDL::ChainIkSolverPos_LMA::E_INCREMENT_JOINTS_TOO_SMALL) {
      ++outcomes.stalled;
    } else {
      ++outcomes.other;
    }
    if (s.ok || std::chrono::duration<double>(Clock::now() - t0).count() >= budget_s) break;
    dhik::random_configuration(judge.robot, rng, q_init.data);
  }
  s.us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  return s;
}

Solve dhik_solve(const dhik::LmSolver& solver, Judge& judge, dhik::IkWorkspace& ws, const dhik::Transform& target,
                 const Eigen::VectorXd& seed, std::uint64_t random_seed, double budget_s) {
  dhik::IkRequest req;
  req.target = target;
  req.start = seed;
  req.position_tolerance = kPositionTolerance;
  req.orientation_tolerance = kOrientationTolerance;
  req.time_budget_s = budget_s;
  req.random_seed = random_seed;
  const auto t0 = Clock::now();
  const dhik::IkResult r = solver.solve(judge.robot, req, ws);
  Solve s;
  s.us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  s.ok = judge.success(target, r.q);
  s.attempts = r.attempts;
  return s;
}

struct Summary {
  double success_pct, median, mean, p99, max, attempts;
};

Summary summarise(const std::vector<Solve>& solves) {
  std::vector<double> t;
  t.reserve(solves.size());
  double ok = 0, attempts = 0;
  for (const Solve& s : solves) {
    t.push_back(s.us);
    ok += s.ok ? 1 : 0;
    attempts += s.attempts;
  }
  std::sort(t.begin(), t.end());
  const auto n = static_cast<double>(solves.size());
  return {100.0 * ok / n,
          dhik::bench::percentile_sorted(t, 0.5),
          std::accumulate(t.begin(), t.end(), 0.0) / n,
          dhik::bench::percentile_sorted(t, 0.99),
          t.back(),
          attempts / n};
}

enum SolverId { kDhik = 0, kLma = 1, kNrJl = 2, kSolvers = 3 };
constexpr std::array<const char*, kSolvers> kSolverNames = {"dhik LM", "KDL LMA", "KDL NR_JL"};

}  // namespace

int main(int argc, char** argv) try {
  Args args;
  CLI::App app{"dhik's default solver side by side with Orocos KDL's LMA and NR_JL"};
  app.add_option("--n,N", args.n, "Targets per robot")->check(CLI::PositiveNumber);
  app.add_option("--budget-ms", args.budget_ms, "Time budget per target and solver")->check(CLI::PositiveNumber);
  app.add_option("--seed", args.seed, "Seed of the targets (the same targets as bench_ik)");
  dhik::bench::add_robots_option(app, args.robots);
  app.add_option("--lma-eps", args.lma_eps, "KDL LMA's eps");
  app.add_option("--nrjl-eps", args.nrjl_eps, "KDL NR_JL's eps (per twist component)");
  app.add_option("--warmup", args.warmup, "Untimed solves per solver and robot first");
  app.add_flag("--kdl-wrap", args.kdl_wrap,
               "Move KDL results outside the limits by whole turns first (not the protocol)");
  CLI11_PARSE(app, argc, argv);
  const double budget_s = args.budget_ms * 1e-3;
  const auto n = static_cast<std::size_t>(args.n);

  fmt::print("## dhik vs Orocos KDL {}\n\n", KDL_VERSION_STRING);
  fmt::print("- command: `{}`\n", command_line(argc, argv));
  fmt::print("- machine: {}\n", dhik::bench::cpu_model());
  fmt::print("- date: {}\n", utc_now());
  fmt::print(
      "- N = {} targets per robot, seed {}, budget {} ms per target and solver (wall clock, restarts included)\n",
      args.n, args.seed, args.budget_ms);
  fmt::print(
      "- success: {:g} m and {:g} rad (dhik::pose_error on dhik::fk of the returned q) with q within the limits "
      "({:g})\n",
      kPositionTolerance, kOrientationTolerance, kLimitTolerance);
  fmt::print("- dhik LM: LmSolver, default options, one call per target (its own restarts)\n");
  fmt::print(
      "- KDL LMA: unit weights, eps {:g}, maxiter 500; KDL NR_JL: ChainIkSolverVel_pinv, eps {:g} per twist component, "
      "maxiter 100; both restarted from random q within the limits until success or the budget{}\n",
      args.lma_eps, args.nrjl_eps,
      args.kdl_wrap ? "; results outside the limits wrapped into them by whole turns first" : "");
  // Every chain is checked before anything is timed.
  std::vector<dhik::Robot> robots;
  std::vector<std::unique_ptr<KdlRobot>> kdl_robots;
  std::string fk_check;
  for (const std::string& name : args.robots) {
    robots.push_back(dhik::io::load_robot(name));
    kdl_robots.push_back(std::make_unique<KdlRobot>(robots.back(), args));
    const dhik::PoseError e = verify_chain(robots.back(), *kdl_robots.back(), args.seed);
    fk_check += fmt::format("{}{} {:.1e} / {:.1e}", fk_check.empty() ? "" : ", ", name, e.position, e.orientation);
  }
  fmt::print("- KDL chains: FK agrees with dhik::fk on {} random q, worst position (m) / rotation entry: {}\n",
             kFkChecks, fk_check);
  fmt::print("- times in microseconds over all targets, failures counted at their time; ratio = KDL / dhik\n\n");

  fmt::print(
      "| robot | seed | solver | success % | median | mean | p99 | max | attempts | median ratio | mean ratio |\n");
  fmt::print("|---|---|---|--:|--:|--:|--:|--:|--:|--:|--:|\n");

  struct OutcomeRow {
    std::string robot, seed;
    int solver;
    AttemptOutcomes outcomes;
  };
  std::vector<OutcomeRow> outcome_rows;
  const dhik::LmSolver dhik_solver;

  for (std::size_t k = 0; k < robots.size(); ++k) {
    const dhik::Robot& robot = robots[k];
    KdlRobot* const kdl = kdl_robots[k].get();
    const std::string& name = robot.name();

    // Targets and random seeds drawn exactly as bench_ik draws them.
    dhik::Rng target_rng(args.seed);
    std::vector<Eigen::VectorXd> truth(n), random_seeds(n);
    std::vector<dhik::Transform> targets(n);
    for (std::size_t i = 0; i < n; ++i) {
      dhik::random_configuration(robot, target_rng, truth[i]);
      targets[i] = dhik::fk(robot, truth[i]);
    }
    dhik::Rng seed_rng(args.seed + 1);
    for (std::size_t i = 0; i < n; ++i) {
      do dhik::random_configuration(robot, seed_rng, random_seeds[i]);
      while (random_seeds[i] == truth[i]);  // never start at the answer
    }
    const Eigen::VectorXd mid = robot.mid_configuration();

    Judge judge(robot);
    dhik::IkWorkspace ws(robot);
    KDL::JntArray q_init(static_cast<unsigned>(robot.dof())), q_out(static_cast<unsigned>(robot.dof()));

    for (const bool random_seed : {false, true}) {
      const char* mode = random_seed ? "random" : "mid";
      std::array<std::vector<Solve>, kSolvers> solves;
      for (auto& v : solves) v.reserve(n);
      std::array<AttemptOutcomes, kSolvers> outcomes{};
      AttemptOutcomes warmup_outcomes;

      // Untimed warm-up (caches, branch predictors, CPU frequency), then the timed run. The solvers
      // take turns on each target, so that a change in machine load hits all three alike. Each
      // solver and target has its own restart stream, so the order does not change the draws.
      const auto warm = std::min(n, static_cast<std::size_t>(std::max(0, args.warmup)));
      for (int pass = 0; pass < 2; ++pass) {
        const bool timed = pass == 1;
        for (std::size_t i = 0; i < (timed ? n : warm); ++i) {
          const Eigen::VectorXd& seed = random_seed ? random_seeds[i] : mid;
          const std::uint64_t stream = dhik::derive_seed(args.seed, 2 * i + (random_seed ? 1 : 0));
          const Solve d = dhik_solve(dhik_solver, judge, ws, targets[i], seed, stream, budget_s);
          dhik::Rng lma_rng(dhik::derive_seed(stream, kLma)), nr_rng(dhik::derive_seed(stream, kNrJl));
          const Solve l = kdl_solve(kdl->lma, judge, targets[i], seed, lma_rng, budget_s, args.kdl_wrap, q_init, q_out,
                                    timed ? outcomes[kLma] : warmup_outcomes);
          const Solve r = kdl_solve(kdl->nr_jl, judge, targets[i], seed, nr_rng, budget_s, args.kdl_wrap, q_init, q_out,
                                    timed ? outcomes[kNrJl] : warmup_outcomes);
          if (!timed) continue;
          solves[kDhik].push_back(d);
          solves[kLma].push_back(l);
          solves[kNrJl].push_back(r);
        }
      }

      std::array<Summary, kSolvers> sum{};
      for (int s = 0; s < kSolvers; ++s) sum[s] = summarise(solves[s]);
      for (int s = 0; s < kSolvers; ++s) {
        const std::string median_ratio = s == kDhik ? "" : fmt::format("{:.2f}", sum[s].median / sum[kDhik].median);
        const std::string mean_ratio = s == kDhik ? "" : fmt::format("{:.2f}", sum[s].mean / sum[kDhik].mean);
        fmt::print("| {} | {} | {} | {:.2f} | {:.1f} | {:.1f} | {:.1f} | {:.0f} | {:.2f} | {} | {} |\n", name, mode,
                   kSolverNames[s], sum[s].success_pct, sum[s].median, sum[s].mean, sum[s].p99, sum[s].max,
                   sum[s].attempts, median_ratio, mean_ratio);
        if (s != kDhik) outcome_rows.push_back({name, mode, s, outcomes[s]});
      }
      std::fflush(stdout);
    }
  }

  fmt::print(
      "\nHow the KDL attempts ended (all targets, % of attempts): ok = success; limits = pose within tolerance, q "
      "outside "
      "the limits; loose = KDL reported success, pose not within tolerance; max iter = iteration limit; stalled = "
      "LMA's "
      "increment or gradient too small; other = any other error; LMA iter = LMA's iterations per attempt.\n\n");
  fmt::print("| robot | seed | solver | attempts | ok | limits | loose | max iter | stalled | other | LMA iter |\n");
  fmt::print("|---|---|---|--:|--:|--:|--:|--:|--:|--:|--:|\n");
  for (const OutcomeRow& row : outcome_rows) {
    const AttemptOutcomes& o = row.outcomes;
    const double t = static_cast<double>(std::max(1L, o.total()));
    auto pct = [t](long v) { return fmt::format("{:.2f}", 100.0 * static_cast<double>(v) / t); };
    const std::string iterations =
        row.solver == kLma ? fmt::format("{:.1f}", static_cast<double>(o.iterations) / t) : "";
    fmt::print("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", row.robot, row.seed,
               kSolverNames[row.solver], o.total(), pct(o.ok), pct(o.out_of_limits), pct(o.loose),
               pct(o.max_iterations), pct(o.stalled), pct(o.other), iterations);
  }
  return 0;
} catch (const std::exception& e) {
  fmt::print(stderr, "bench_kdl_compare: {}\n", e.what());
  return 2;
}
