// Built against the installed package (find_package(dhik)), in Debug, in Release and under ASan:
// one proper solve, then every misuse of the API's contracts, each of which must be refused with
// the documented error. Exits 1 on the first contract that does not hold.
#include <cstdio>
#include <dhik/dhik.hpp>
#include <string>

namespace {
int failures = 0;

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "consumer: contract broken: %s\n", what);
    ++failures;
  }
}

/// f must throw dhik::Error whose message contains `needle`.
template <class F>
void throws(F&& f, const std::string& needle, const char* what) {
  try {
    f();
  } catch (const dhik::Error& e) {
    check(std::string(e.what()).find(needle) != std::string::npos, what);
    return;
  }
  check(false, what);
}
}  // namespace

int main() {
  const dhik::Robot panda = dhik::io::load_robot("panda");
  const dhik::Robot puma = dhik::io::load_robot("puma560");

  // A proper solve.
  dhik::IkRequest req;
  req.target = dhik::fk(puma, Eigen::VectorXd::Constant(6, 0.3));
  req.time_budget_s = 0;  // iterations only: no flakiness on a loaded machine
  check(dhik::LmSolver().solve(puma, req).ok(), "a proper solve converges");

  // Kinematics: a wrong q size throws, naming the function and both sizes.
  Eigen::VectorXd q3(3);
  q3.setZero();
  throws([&] { (void)dhik::fk(panda, q3); }, "fk: expected 7 entries (one per joint), got 3", "fk size");
  dhik::Jacobian j;
  throws([&] { (void)dhik::fk_jacobian(panda, q3, j); }, "expected 7", "fk_jacobian size");
  dhik::Workspace ws(panda);
  throws([&] { (void)dhik::fk_frames(panda, q3, ws); }, "expected 7", "fk_frames size");
  throws([&] { (void)dhik::fk_frames(puma, Eigen::VectorXd::Zero(6), ws); }, "another robot", "fk_frames workspace");
  throws([&] { (void)panda.within_limits(q3); }, "expected 7", "within_limits size");

  // Solves: invalid_input with a reason, never undefined behaviour.
  dhik::IkWorkspace iws(panda);
  const dhik::LmSolver lm;
  const dhik::JacobianSolver jacobian;
  const dhik::ParallelSolver parallel;
  for (const dhik::Solver* s : {static_cast<const dhik::Solver*>(&lm), static_cast<const dhik::Solver*>(&jacobian),
                                static_cast<const dhik::Solver*>(&parallel)}) {
    const dhik::IkResult wrong_ws = s->solve(puma, req, iws);
    check(wrong_ws.status == dhik::IkStatus::invalid_input && wrong_ws.input_error == dhik::InputError::workspace,
          "workspace of another robot");
    dhik::IkRequest bad = req;
    bad.start = q3;
    const dhik::IkResult wrong_start = s->solve(puma, bad);
    check(wrong_start.input_error == dhik::InputError::start_size &&
              wrong_start.message().find("start has 3 entries") != std::string_view::npos,
          "start of the wrong size");
    bad = req;
    bad.weights.setZero();
    check(s->solve(puma, bad).input_error == dhik::InputError::weights, "weights all zero");
    bad = req;
    bad.target.linear() *= 2.0;
    check(s->solve(puma, bad).input_error == dhik::InputError::target_not_rotation, "target not a rotation");
  }

  // More joints than the capacity: refused when the robot is built.
  dhik::RobotBuilder b;
  for (std::size_t i = 0; i <= dhik::kMaxJoints; ++i) b.add_revolute({0.1, 0, 0, 0});
  throws([&] { (void)b.build(); }, "too many joints", "capacity");

  // A batch's results must match its requests.
  dhik::BatchSolver batch(puma);
  std::vector<dhik::IkRequest> reqs(2, req);
  std::vector<dhik::IkResult> results(1);
  throws([&] { batch.solve(lm, reqs, results); }, "one result per request", "batch sizes");

  if (failures == 0) std::puts("consumer: every contract holds");
  return failures == 0 ? 0 : 1;
}
