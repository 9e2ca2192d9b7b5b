// Joint axes as lines and the relations between them, against hand-derived geometry.
#include <gtest/gtest.h>

#include "test_support.hpp"

using namespace dhik;

namespace {
std::vector<AxisRelation> consecutive(const Robot& r) {
  const auto axes = joint_axes(r);
  std::vector<AxisRelation> out;
  for (std::size_t i = 0; i + 1 < axes.size(); ++i) out.push_back(relate(axes[i], axes[i + 1]).relation);
  return out;
}
}  // namespace

TEST(Geometry, RelationsOfTwoLines) {
  const Line z{{0, 0, 0}, {0, 0, 1}};
  // x-parallel line 2 m away along y, raised: skew, common normal 2 m, at right angles.
  const AxisPair skew = relate(z, Line{{0, 2, 5}, {1, 0, 0}});
  EXPECT_EQ(skew.relation, AxisRelation::skew);
  EXPECT_NEAR(skew.distance, 2.0, 1e-15);
  EXPECT_NEAR(skew.angle, M_PI / 2, 1e-15);
  EXPECT_TRUE(skew.on_a.isApprox(Eigen::Vector3d(0, 0, 5)));
  EXPECT_TRUE(skew.on_b.isApprox(Eigen::Vector3d(0, 2, 5)));
  EXPECT_EQ(relate(z, Line{{1, 1, 3}, {0, 0, -1}}).relation, AxisRelation::parallel);
  EXPECT_NEAR(relate(z, Line{{1, 1, 3}, {0, 0, -1}}).distance, std::sqrt(2.0), 1e-15);
  EXPECT_EQ(relate(z, Line{{0, 0, 7}, {0, 0, -1}}).relation, AxisRelation::coincident);
  EXPECT_EQ(relate(z, Line{{0, 0, 1}, {0, 0.6, 0.8}}).relation, AxisRelation::intersecting);
  // 1e-9 away from a class is not in it.
  EXPECT_EQ(relate(z, Line{{1e-9, 0, 1}, {0, 1, 0}}).relation, AxisRelation::skew);
  EXPECT_EQ(relate(z, Line{{1, 0, 0}, Eigen::Vector3d(0, 1e-9, 1).normalized()}).relation, AxisRelation::skew);
  // Coplanar and 1e-9 rad from parallel: they meet, a long way off.
  EXPECT_EQ(relate(z, Line{{1, 0, 0}, Eigen::Vector3d(1e-9, 0, 1).normalized()}).relation, AxisRelation::intersecting);
}

TEST(Geometry, BuiltInRobotsHaveTheirTextbookAxes) {
  using R = AxisRelation;
  // PUMA 560: 1-2 meet at right angles, 2-3 parallel, 3-4 skew (a3 = -20.32 mm), the wrist meets.
  EXPECT_EQ(consecutive(io::load_robot("puma560")),
            (std::vector<R>{R::intersecting, R::parallel, R::skew, R::intersecting, R::intersecting}));
  // UR5: axes 2, 3, 4 parallel; 4-5 and 5-6 meet (a4 = a5 = 0), but not in one point (d5).
  EXPECT_EQ(consecutive(io::load_robot("ur5")),
            (std::vector<R>{R::intersecting, R::parallel, R::parallel, R::intersecting, R::intersecting}));
  // Panda (modified D-H): a4 = 82.5 mm and a5 = -82.5 mm make 3-4 and 4-5 skew.
  EXPECT_EQ(consecutive(io::load_robot("panda")),
            (std::vector<R>{R::intersecting, R::intersecting, R::skew, R::skew, R::intersecting, R::skew}));
  const auto axes = joint_axes(io::load_robot("puma560"));
  EXPECT_NEAR(relate(axes[3], axes[5]).distance, 0.0, 1e-12);  // spherical wrist: 4 and 6 meet too
  EXPECT_THROW(joint_axes(io::load_robot("puma560"), Eigen::VectorXd::Zero(3)), Error);
}
