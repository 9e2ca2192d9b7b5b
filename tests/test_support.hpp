#pragma once
// Helpers shared by the tests: an independent FK reference and the case count.

#include <Eigen/SVD>
#include <cstdlib>
#include <string>
#include <vector>

#include "dhik/dhik.hpp"

namespace dhik::test {

/// How many random cases a property test runs: DHIK_TEST_CASES, else `fallback` (small for CI).
inline int cases(int fallback) {
  if (const char* s = std::getenv("DHIK_TEST_CASES")) return std::max(1, std::atoi(s));
  return fallback;
}

/// FK the slow, obvious way: 4 x 4 products of elementary transforms built with Eigen's own
/// AngleAxis and Translation, independent of the library's chain code.
inline Eigen::Matrix4d reference_fk(const Robot& robot, const Eigen::VectorXd& q) {
  auto rot = [](double angle, const Eigen::Vector3d& axis) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.block<3, 3>(0, 0) = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    return m;
  };
  auto trans = [](const Eigen::Vector3d& t) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.block<3, 1>(0, 3) = t;
    return m;
  };
  Eigen::Matrix4d t = robot.base().matrix();
  for (std::size_t i = 0; i < robot.dof(); ++i) {
    const Joint& j = robot.joints()[i];
    const double qi = q[static_cast<Eigen::Index>(i)];
    const double theta = j.dh.theta + (j.type == JointType::revolute ? qi : 0.0);
    const double d = j.dh.d + (j.type == JointType::prismatic ? qi : 0.0);
    const Eigen::Matrix4d rz = rot(theta, Eigen::Vector3d::UnitZ()), tz = trans({0, 0, d});
    const Eigen::Matrix4d tx = trans({j.dh.a, 0, 0}), rx = rot(j.dh.alpha, Eigen::Vector3d::UnitX());
    t = robot.convention() == DhConvention::standard ? Eigen::Matrix4d(t * rz * tz * tx * rx)
                                                     : Eigen::Matrix4d(t * rx * tx * rz * tz);
  }
  return t * robot.tool().matrix();
}

/// What the dhik::Error that f throws says (its what()), or "" when f throws none.
template <class F>
std::string error_message(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

/// The largest and smallest singular values of the Jacobian at q over the joints other than `held`
/// (-1: all): how far the configuration is from a singularity.
struct SingularValues {
  double largest, smallest;
};
inline SingularValues jacobian_singular_values(const Robot& robot, const Eigen::VectorXd& q, int held = -1) {
  Jacobian jac;
  fk_jacobian(robot, q, jac);
  Eigen::MatrixXd j(6, jac.cols() - (held >= 0 ? 1 : 0));
  for (Eigen::Index c = 0, k = 0; c < jac.cols(); ++c)
    if (c != held) j.col(k++) = jac.col(c);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd{j};
  const auto& sv = svd.singularValues();
  return {sv[0], sv[sv.size() - 1]};
}

inline Eigen::VectorXd deg(std::initializer_list<double> v) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) q[i++] = x * M_PI / 180.0;
  return q;
}

/// `count` reachable targets (FK of random configurations) with random starts, drawn from `seed`
/// in that order, and iteration budgets only (no time budget: the same work whatever the machine).
inline std::vector<IkRequest> random_requests(const Robot& robot, std::uint64_t seed, std::size_t count,
                                              int max_iterations) {
  Rng rng(seed);
  std::vector<IkRequest> reqs(count);
  for (auto& r : reqs) {
    Eigen::VectorXd q;
    random_configuration(robot, rng, q);
    r.target = fk(robot, q);
    random_configuration(robot, rng, r.start);
    r.time_budget_s = 0;
    r.max_iterations = max_iterations;
  }
  return reqs;
}

}  // namespace dhik::test
