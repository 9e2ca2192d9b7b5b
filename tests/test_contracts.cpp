// The API's contracts at its boundary: wrong sizes and workspaces of another robot are refused, by
// dhik::Error where the function returns a value, by invalid_input with a reason where it solves.
#include <gtest/gtest.h>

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
