// libFuzzer target: a D-H table decoded from the bytes (see fuzz_common.hpp), then a q vector.
// fk, fk_frames, fk_jacobian and paper_jacobian must agree with each other and, whenever the inputs
// are finite and of sane magnitude, give finite output; FK must also match an independent reference
// (4 x 4 products of Eigen's AngleAxis and Translation) within a tolerance scaled by the chain's size.

#include <cstdint>

#include "fuzz_common.hpp"
#include "test_support.hpp"

using namespace dhik;

namespace {

using dhik::test::reference_fk;  // the tests' independent FK (Eigen AngleAxis 4 x 4 products)

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Reader in(data, size);
  const std::optional<Robot> robot = fuzz::decode_robot(in);
  if (!robot) return 0;
  static constexpr double steps[4] = {0.01, 1e-3, 1.0, 1e-6};
  const double step = steps[in.u8() % 4];
  const Eigen::VectorXd q = fuzz::decode_q(in, robot->dof());
  const auto n = static_cast<Eigen::Index>(robot->dof());

  // Sane inputs: finite, revolute |q| <= 1e6 rad, prismatic |q| <= 1e100 m (beyond that a position
  // may overflow legitimately). Revolute q of any finite size still gives a finite pose.
  bool finite_q = q.allFinite();
  double scale = robot->reach_bound() + 1.0;
  bool moderate = finite_q;
  for (Eigen::Index i = 0; i < n; ++i) {
    const bool prismatic = robot->joints()[static_cast<std::size_t>(i)].type == JointType::prismatic;
    if (prismatic) {
      if (!(std::abs(q[i]) <= 1e100)) finite_q = false;
      scale += std::abs(q[i]);
    }
    if (!(std::abs(q[i]) <= 1e3)) moderate = false;
  }

  Workspace ws(*robot);
  Jacobian jac;
  const Transform t_fk = fk(*robot, q);
  const Transform t_fk_alloc = fk(*robot, q);
  const Transform t_frames = fk_frames(*robot, q, ws);
  const Transform t_jac = fk_jacobian(*robot, q, jac);
  DHIK_FUZZ_CHECK(ws.frames().size() == robot->dof() + 1);
  DHIK_FUZZ_CHECK(jac.rows() == 6 && jac.cols() == n);

  if (finite_q) {
    DHIK_FUZZ_CHECK(fuzz::finite(t_fk));
    DHIK_FUZZ_CHECK(fuzz::finite(t_frames));
    DHIK_FUZZ_CHECK(fuzz::finite(t_jac));
    DHIK_FUZZ_CHECK(jac.allFinite());
    for (const Transform& f : ws.frames()) DHIK_FUZZ_CHECK(fuzz::finite(f));
    DHIK_FUZZ_CHECK(fuzz::orthonormality_error(t_fk) < 1e-8);
    // The three FK entry points walk the same chain: the same pose, to rounding.
    const double tol = 1e-12 * scale;
    DHIK_FUZZ_CHECK((t_fk.matrix() - t_fk_alloc.matrix()).cwiseAbs().maxCoeff() <= tol);
    DHIK_FUZZ_CHECK((t_fk.matrix() - t_frames.matrix()).cwiseAbs().maxCoeff() <= tol);
    DHIK_FUZZ_CHECK((t_fk.matrix() - t_jac.matrix()).cwiseAbs().maxCoeff() <= tol);
    // The last frame, times the tool, is the tool pose.
    const Transform flange_tool = ws.frames().back() * robot->tool();
    DHIK_FUZZ_CHECK((flange_tool.matrix() - t_fk.matrix()).cwiseAbs().maxCoeff() <= 1e-9 * scale);
    // Jacobian columns: a revolute joint's angular part is its unit axis, a prismatic joint's linear part.
    for (Eigen::Index i = 0; i < n; ++i) {
      const bool revolute = robot->joints()[static_cast<std::size_t>(i)].type == JointType::revolute;
      const double axis_norm = revolute ? jac.block<3, 1>(3, i).norm() : jac.block<3, 1>(0, i).norm();
      DHIK_FUZZ_CHECK(std::abs(axis_norm - 1.0) < 1e-9);
      if (!revolute) DHIK_FUZZ_CHECK(jac.block<3, 1>(3, i).isZero(0.0));
      // |v| = |z x arm| <= |arm| <= twice the reach
      if (revolute) DHIK_FUZZ_CHECK(jac.block<3, 1>(0, i).norm() <= 2.0 * scale * (1 + 1e-9));
    }
    if (moderate) {
      const Eigen::Matrix4d ref = reference_fk(*robot, q);
      const double ptol = 1e-9 * scale * static_cast<double>(n + 2);
      DHIK_FUZZ_CHECK((ref.block<3, 1>(0, 3) - t_fk.translation()).cwiseAbs().maxCoeff() <= ptol);
      DHIK_FUZZ_CHECK((ref.block<3, 3>(0, 0) - t_fk.linear()).cwiseAbs().maxCoeff() <=
                      1e-9 * static_cast<double>(n + 2));
    }
  }

  // The paper's forward-difference Jacobian, in every unit system.
  static const Units units[4] = {{LengthUnit::m, AngleUnit::rad},
                                 {LengthUnit::mm, AngleUnit::deg},
                                 {LengthUnit::m, AngleUnit::deg},
                                 {LengthUnit::mm, AngleUnit::rad}};
  const Units& u = units[in.u8() % 4];
  Jacobian pj;
  const Vector6 x0 = paper_jacobian(*robot, q, u, step, pj);
  DHIK_FUZZ_CHECK(pj.rows() == 6 && pj.cols() == n);
  if (finite_q) {
    DHIK_FUZZ_CHECK(x0.allFinite());
    DHIK_FUZZ_CHECK(pj.allFinite());
    // X at q is the pose vector of FK at q.
    const Vector6 x_fk = pose_vector(t_fk, u);
    DHIK_FUZZ_CHECK((x0 - x_fk).cwiseAbs().maxCoeff() <= 1e-9 * (1 + x_fk.cwiseAbs().maxCoeff()));
    // Euler angle rows are differences wrapped to a half turn, divided by the step.
    const double half_turn = u.angle == AngleUnit::deg ? 180.0 : std::numbers::pi;
    DHIK_FUZZ_CHECK(pj.bottomRows<3>().cwiseAbs().maxCoeff() <= half_turn / step * (1 + 1e-9));
  }
  return 0;
}
