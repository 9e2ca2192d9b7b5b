// URDF in: the chain read out of URDF files, converted into D-H, checked against an independent
// product of the URDF's own transforms, against the published D-H tables of robots/, and for every
// geometry a chain can have (random chains, the degenerate cases one by one). Hostile files too.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>

#include "test_support.hpp"

using namespace dhik;

namespace {

constexpr double kPi = std::numbers::pi;

std::string data(const std::string& name) { return std::string(DHIK_TEST_DATA) + "/urdf/" + name; }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// ---------------------------------------------------------------------------------------------
// The reference: a URDF read with tinyxml2 directly and its FK as the plain product of
// Trans(xyz) RotZ(yaw) RotY(pitch) RotX(roll) and the joint's motion about (along) its axis, link by
// link from the base to the tip. It shares nothing with src/io_urdf.cpp or src/urdf_to_dh.cpp.
namespace ref {

struct Joint {
  std::string name, type, parent;
  Eigen::Matrix4d origin = Eigen::Matrix4d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
};

Eigen::Vector3d triple(const tinyxml2::XMLElement* e, const char* attr, Eigen::Vector3d fallback) {
  const char* v = e ? e->Attribute(attr) : nullptr;
  if (!v) return fallback;
  std::istringstream s(v);
  Eigen::Vector3d out;
  s >> out[0] >> out[1] >> out[2];
  return out;
}

Eigen::Matrix4d rot(const Eigen::Vector3d& axis, double angle) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  return m;
}

Eigen::Matrix4d trans(const Eigen::Vector3d& v) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topRightCorner<3, 1>() = v;
  return m;
}

/// Joints by their child link.
std::map<std::string, Joint> read(const std::string& xml) {
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.Parse(xml.c_str()), tinyxml2::XML_SUCCESS);
  std::map<std::string, Joint> joints;
  for (auto* e = doc.RootElement()->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    Joint j;
    j.name = e->Attribute("name");
    j.type = e->Attribute("type");
    j.parent = e->FirstChildElement("parent")->Attribute("link");
    const auto* o = e->FirstChildElement("origin");
    const Eigen::Vector3d xyz = triple(o, "xyz", Eigen::Vector3d::Zero()),
                          rpy = triple(o, "rpy", Eigen::Vector3d::Zero());
    j.origin = trans(xyz) * rot(Eigen::Vector3d::UnitZ(), rpy[2]) * rot(Eigen::Vector3d::UnitY(), rpy[1]) *
               rot(Eigen::Vector3d::UnitX(), rpy[0]);
    j.axis = triple(e->FirstChildElement("axis"), "xyz", Eigen::Vector3d::UnitX()).normalized();
    joints[e->FirstChildElement("child")->Attribute("link")] = j;
  }
  return joints;
}

/// The links from `link` up to the root, `link` first.
std::vector<std::string> up(const std::map<std::string, Joint>& joints, std::string link) {
  std::vector<std::string> out{link};
  while (joints.count(link)) out.push_back(link = joints.at(link).parent);
  return out;
}

/// base_T_tip with the joints at q (by name; fixed joints have none).
Eigen::Matrix4d fk(const std::map<std::string, Joint>& joints, const std::string& base, const std::string& tip,
                   const std::map<std::string, double>& q) {
  const auto from_base = up(joints, base), from_tip = up(joints, tip);
  std::size_t meet = 0;  // the first link above the base that is also above the tip
  while (std::find(from_tip.begin(), from_tip.end(), from_base[meet]) == from_tip.end()) ++meet;
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (std::size_t i = 0; i < meet; ++i) t = t * joints.at(from_base[i]).origin.inverse();  // up: fixed joints
  const auto stop = std::find(from_tip.begin(), from_tip.end(), from_base[meet]);
  for (auto it = std::make_reverse_iterator(stop); it != from_tip.rend(); ++it) {
    const Joint& j = joints.at(*it);
    Eigen::Matrix4d motion = Eigen::Matrix4d::Identity();
    if (j.type == "revolute" || j.type == "continuous") motion = rot(j.axis, q.at(j.name));
    if (j.type == "prismatic") motion = trans(j.axis * q.at(j.name));
    t = t * j.origin * motion;
  }
  return t;
}

}  // namespace ref

struct Deviation {
  double position = 0, orientation = 0;
};

Deviation deviation(const Eigen::Matrix4d& a, const Transform& b) {
  const Eigen::Matrix3d r = a.topLeftCorner<3, 3>().transpose() * b.linear();
  return {(a.topRightCorner<3, 1>() - b.translation()).norm(), Eigen::AngleAxisd(r).angle()};
}

/// The largest FK deviation of the converted robot from the reference, over `cases` random q:
/// beyond the limits too (an exact table does not care), or within them (where a snapped table's
/// residual is measured).
Deviation compare(const Robot& robot, const std::string& xml, const std::string& base, const std::string& tip,
                  int cases, std::uint64_t seed, bool within_limits = false) {
  const auto joints = ref::read(xml);
  Rng rng(seed);
  Deviation worst;
  for (int c = 0; c < cases; ++c) {
    Eigen::VectorXd q(static_cast<Eigen::Index>(robot.dof())), inside;
    random_configuration(robot, rng, inside);
    std::map<std::string, double> by_name;
    for (std::size_t i = 0; i < robot.dof(); ++i) {
      const double v = c == 0                                          ? 0.0
                       : within_limits                                 ? inside[static_cast<Eigen::Index>(i)]
                       : robot.joints()[i].type == JointType::revolute ? rng.uniform(-4.0, 4.0)
                                                                       : rng.uniform(-0.5, 0.5);
      q[static_cast<Eigen::Index>(i)] = v;
      by_name[robot.joints()[i].name] = v;
    }
    const Deviation d = deviation(ref::fk(joints, base, tip, by_name), fk(robot, q));
    worst.position = std::max(worst.position, d.position);
    worst.orientation = std::max(worst.orientation, d.orientation);
  }
  return worst;
}

io::UrdfOptions options(const std::string& base = {}, const std::string& tip = {},
                        DhConvention convention = DhConvention::standard, bool snap = true) {
  io::UrdfOptions o;
  o.base = base;
  o.tip = tip;
  o.convention = convention;
  o.snap = snap;
  return o;
}

/// The error a URDF text raises; fails the test when it converts.
Error error_of(const std::string& xml, const io::UrdfOptions& o = {}) {
  try {
    (void)io::import_urdf(xml, "bad.urdf", o);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << xml.substr(0, 2000);
  return Error({}, "none");
}

// ---------------------------------------------------------------------------------------------
// Small URDFs written in the tests.

struct J {
  J(std::string n, std::string t, std::string o = "0 0 0", std::string r = "0 0 0", std::string a = "0 0 1",
    std::string e = {})
      : name(std::move(n)),
        type(std::move(t)),
        xyz(std::move(o)),
        rpy(std::move(r)),
        axis(std::move(a)),
        extra(std::move(e)) {}
  std::string name, type, xyz, rpy, axis, extra;
};

/// A serial URDF: links l0 ... ln, joint i from l(i) to l(i+1).
std::string serial(const std::vector<J>& joints, const std::string& robot_extra = {}) {
  std::string s = "<robot name=\"t\">\n";
  for (std::size_t i = 0; i <= joints.size(); ++i) s += "  <link name=\"l" + std::to_string(i) + "\"/>\n";
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const J& j = joints[i];
    s += "  <joint name=\"" + j.name + "\" type=\"" + j.type + "\">\n    <parent link=\"l" + std::to_string(i) +
         "\"/>\n    <child link=\"l" + std::to_string(i + 1) + "\"/>\n    <origin xyz=\"" + j.xyz + "\" rpy=\"" +
         j.rpy + "\"/>\n    <axis xyz=\"" + j.axis + "\"/>\n";
    if (j.type == "revolute") s += "    <limit lower=\"-3\" upper=\"3\"/>\n";
    if (j.type == "prismatic") s += "    <limit lower=\"-0.5\" upper=\"0.5\"/>\n";
    s += j.extra + "  </joint>\n";
  }
  return s + robot_extra + "</robot>\n";
}

std::string tip_of(const std::vector<J>& joints) { return "l" + std::to_string(joints.size()); }

/// Converts a serial URDF both ways (standard and modified, snapping off) and checks it is exact.
io::UrdfImport exact(const std::vector<J>& joints, DhConvention convention = DhConvention::standard) {
  const std::string xml = serial(joints);
  const io::UrdfImport imp = io::import_urdf(xml, "t.urdf", options({}, {}, convention, false));
  const Deviation d = compare(imp.robot, xml, "l0", tip_of(joints), test::cases(200), 5);
  EXPECT_LE(d.position, 1e-12);
  EXPECT_LE(d.orientation, 1e-12);
  EXPECT_LE(imp.residual_position, 1e-12);
  EXPECT_TRUE(imp.snapped.empty());
  return imp;
}

const DhRow& row(const io::UrdfImport& imp, std::size_t i) { return imp.robot.joint(i).dh; }

}  // namespace

// ---------------------------------------------------------------------------------------------
// The project's URDF files: FK of the conversion against the reference at 1000 random q.

struct Fixture {
  std::string file, base, tip, ref_base, ref_tip;  // ref_*: the links the reference walks (defaults spelled out)
};

class UrdfFixtures : public ::testing::TestWithParam<Fixture> {};

TEST_P(UrdfFixtures, MatchesTheUrdfChainAtRandomConfigurations) {
  const Fixture& f = GetParam();
  const std::string xml = read_text(data(f.file));
  for (const DhConvention convention : {DhConvention::standard, DhConvention::modified}) {
    for (const bool snap : {false, true}) {
      SCOPED_TRACE(std::string(to_string(convention)) + (snap ? ", snapping" : ", exact"));
      const io::UrdfImport imp = io::import_urdf(xml, f.file, options(f.base, f.tip, convention, snap));
      EXPECT_EQ(imp.base, f.ref_base);
      EXPECT_EQ(imp.tip, f.ref_tip);
      EXPECT_EQ(imp.robot.convention(), convention);
      const Deviation d = compare(imp.robot, xml, f.ref_base, f.ref_tip, test::cases(1000), 11, snap);
      if (snap) {
        // Within the limits, within what was reported (a maximum over other random configurations,
        // hence the margin), and within what rounded rpy values can cause.
        EXPECT_LE(d.position, 1.1 * imp.residual_position + 1e-12);
        EXPECT_LE(d.orientation, 1.1 * imp.residual_orientation + 1e-12);
        EXPECT_LE(imp.residual_position, 1e-5);
        EXPECT_LE(imp.residual_orientation, 1e-5);
      } else {
        EXPECT_LE(d.position, 1e-12);
        EXPECT_LE(d.orientation, 1e-12);
        EXPECT_TRUE(imp.snapped.empty());
      }
      // Names, types and limits come through.
      const auto joints = ref::read(xml);
      for (const Joint& j : imp.robot.joints()) {
        const auto it =
            std::find_if(joints.begin(), joints.end(), [&](const auto& kv) { return kv.second.name == j.name; });
        ASSERT_NE(it, joints.end()) << j.name;
        EXPECT_EQ(j.type == JointType::prismatic, it->second.type == "prismatic");
        EXPECT_EQ(j.is_continuous(), it->second.type == "continuous");
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Files, UrdfFixtures,
                         ::testing::Values(Fixture{"ur5.urdf", "", "", "base_link", "tool0"},
                                           Fixture{"ur5.urdf", "base", "tool0", "base", "tool0"},
                                           Fixture{"ur5.urdf", "", "ee_link", "base_link", "ee_link"},
                                           Fixture{"panda.urdf", "", "panda_hand", "panda_link0", "panda_hand"},
                                           Fixture{"panda.urdf", "", "panda_hand_tcp", "panda_link0", "panda_hand_tcp"},
                                           Fixture{"panda.urdf", "", "panda_link8", "panda_link0", "panda_link8"},
                                           Fixture{"panda.urdf", "panda_link2", "panda_leftfinger", "panda_link2",
                                                   "panda_leftfinger"},
                                           Fixture{"iiwa7.urdf", "", "", "world", "left_arm/iiwa_link_ee"},
                                           Fixture{"iiwa7.urdf", "left_arm/iiwa_link_0", "left_arm/iiwa_link_7",
                                                   "left_arm/iiwa_link_0", "left_arm/iiwa_link_7"},
                                           Fixture{"scara_lift.urdf", "", "", "base_link", "flange"},
                                           Fixture{"stanford.urdf", "", "", "base_link", "flange"}));

// ---------------------------------------------------------------------------------------------
// Against the published tables in robots/.

namespace {
/// The same D-H rows (to 1e-12), types and limits (to `limit_tolerance`).
void expect_same_table(const Robot& a, const Robot& b, double limit_tolerance) {
  ASSERT_EQ(a.dof(), b.dof());
  EXPECT_EQ(a.convention(), b.convention());
  for (std::size_t i = 0; i < a.dof(); ++i) {
    SCOPED_TRACE(i);
    const Joint &x = a.joint(i), &y = b.joint(i);
    EXPECT_EQ(x.type, y.type);
    EXPECT_NEAR(x.dh.a, y.dh.a, 1e-12);
    EXPECT_NEAR(x.dh.alpha, y.dh.alpha, 1e-12);
    EXPECT_NEAR(x.dh.d, y.dh.d, 1e-12);
    EXPECT_NEAR(x.dh.theta, y.dh.theta, 1e-12);
    ASSERT_TRUE(x.limits && y.limits);
    EXPECT_NEAR(x.limits->lower, y.limits->lower, limit_tolerance);
    EXPECT_NEAR(x.limits->upper, y.limits->upper, limit_tolerance);
  }
}
}  // namespace

TEST(UrdfPublished, Ur5FromItsBaseFrameIsUrsDhTable) {
  // UR's 'base' frame is the frame of UR's D-H table, and tool0 its flange frame: from 'base' to
  // 'tool0' the conversion is robots/ur5.yaml row for row, with identity base and tool. The rounded
  // rpy values (3.14159 for the base, 1.570796 for the pitches) are what snapping removes.
  const Robot yaml = io::load_robot("ur5");
  const io::UrdfImport imp = io::import_urdf_file(data("ur5.urdf"), options("base", "tool0"));
  expect_same_table(imp.robot, yaml, 1e-12);
  EXPECT_TRUE(imp.robot.base_is_identity());
  EXPECT_TRUE(imp.robot.tool_is_identity());
  EXPECT_GT(imp.residual_position, 1e-7);  // the snapping was real: 2.65e-6 rad at the base
  EXPECT_LE(imp.residual_position, 5e-6);
  // Without snapping: the same table up to theta offsets of a few 1e-6 rad (the rounded values).
  const io::UrdfImport exact = io::import_urdf_file(data("ur5.urdf"), options("base", "tool0", {}, false));
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(exact.robot.joint(i).dh.theta, yaml.joint(i).dh.theta, 3e-6);
}

TEST(UrdfPublished, Ur5FromBaseLinkIsUrsRobotTurnedHalfAround) {
  // From base_link (the root), the same robot seen from a frame turned by -3.14159 about z: FK of
  // the conversion equals RotZ(-3.14159) FK(robots/ur5.yaml) at every q (an external reference).
  const Robot yaml = io::load_robot("ur5");
  const io::UrdfImport imp = io::import_urdf_file(data("ur5.urdf"));
  EXPECT_EQ(imp.base, "base_link");
  EXPECT_EQ(imp.tip, "tool0");
  Transform turn = Transform::Identity();
  turn.linear() = Eigen::AngleAxisd(-3.14159, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Rng rng(3);
  for (int c = 0; c < test::cases(1000); ++c) {
    Eigen::VectorXd q;
    random_configuration(yaml, rng, q);
    const PoseError e = pose_error(turn * fk(yaml, q), fk(imp.robot, q));
    ASSERT_LE(e.position, imp.residual_position + 3e-6);  // 2.65e-6 rad of the base's rounding, times ~1 m
    ASSERT_LE(e.orientation, imp.residual_orientation + 3e-6);
  }
}

TEST(UrdfPublished, PandaToItsFlangeIsFrankasModifiedTable) {
  const Robot yaml = io::load_robot("panda");
  const io::UrdfImport imp =
      io::import_urdf_file(data("panda.urdf"), options("", "panda_link8", DhConvention::modified));
  expect_same_table(imp.robot, yaml, 1e-6);  // the yaml's limits: deg with 4 decimals
  EXPECT_TRUE(imp.robot.base_is_identity());
  EXPECT_TRUE(imp.robot.tool().isApprox(yaml.tool(), 1e-12));  // the flange, d = 0.107
  EXPECT_LE(imp.residual_position, 1e-10);                     // pi/2 written 1.57079632679
  // The hand: the flange turned by -45 deg, whatever the convention.
  for (const DhConvention c : {DhConvention::standard, DhConvention::modified}) {
    const Robot hand = io::import_urdf_file(data("panda.urdf"), options("", "panda_hand", c)).robot;
    Transform turn = Transform::Identity();
    turn.linear() = Eigen::AngleAxisd(-0.785398163397, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Rng rng(4);
    for (int k = 0; k < 200; ++k) {
      Eigen::VectorXd q;
      random_configuration(yaml, rng, q);
      const PoseError e = pose_error(fk(yaml, q) * turn, fk(hand, q));
      ASSERT_LE(e.position, 1e-10);
      ASSERT_LE(e.orientation, 1e-10);
    }
  }
}

TEST(UrdfPublished, StanfordIsTheStanfordArm) {
  // Same robot as robots/stanford.yaml; its D-H frame 6 is the URDF flange turned by -90 deg about z.
  const Robot yaml = io::load_robot("stanford");
  const Robot urdf = io::load_robot(data("stanford.urdf"));  // io::load_robot reads .urdf too
  Transform turn = Transform::Identity();
  turn.linear() = Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Rng rng(5);
  for (int k = 0; k < test::cases(1000); ++k) {
    Eigen::VectorXd q;
    random_configuration(yaml, rng, q);
    const PoseError e = pose_error(fk(yaml, q), fk(urdf, q) * turn);
    ASSERT_LE(e.position, 1e-12);
    ASSERT_LE(e.orientation, 1e-12);
  }
  // The prismatic boom meets axis 2 and lies on axis 4: no link length anywhere.
  for (const Joint& j : urdf.joints()) EXPECT_EQ(j.dh.a, 0.0) << j.name;
}

TEST(UrdfPublished, Iiwa7FromItsBaseHasKukasOffsetsAndTheMountInTheBase) {
  const Robot yaml = io::load_robot("iiwa7");
  const io::UrdfImport imp = io::import_urdf_file(data("iiwa7.urdf"));
  // The table mount (world -> iiwa_link_0) is the base transform; the rows carry KUKA's d values,
  // with signs where the URDF turns an axis around.
  EXPECT_TRUE(imp.robot.base().translation().isApprox(Eigen::Vector3d(0.5, -0.2, 0.75), 1e-12));
  const double d_yaml[] = {0.34, 0, 0.4, 0, 0.4, 0, 0.126};
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_NEAR(std::abs(row(imp, i).d), d_yaml[i], 1e-12) << i;
    EXPECT_NEAR(std::abs(row(imp, i).d), yaml.joint(i).dh.d, 1e-12) << i;
    EXPECT_EQ(row(imp, i).a, 0.0) << i;
    EXPECT_NEAR(std::abs(row(imp, i).alpha), i < 6 ? kPi / 2 : 0.0, 1e-15) << i;
  }
  EXPECT_EQ(imp.robot.joint(0).name, "left_arm::iiwa_joint_1");  // xacro-expanded names kept
}

// ---------------------------------------------------------------------------------------------
// Every geometry: random chains (snapping off: exact or refused).

namespace {

/// A random serial URDF: 1 to 8 movable joints, fixed joints between them, before and after. With
/// `structured`, lengths and angles come from a few round values (0, 0.1, pi/2, pi, ...), so that
/// parallel, meeting and coincident axes, prismatic joints along revolute ones, and zero offsets
/// are common; otherwise they are random.
std::string random_urdf(Rng& rng, bool structured, std::string& tip) {
  auto pick = [&](std::initializer_list<double> v) {
    return *(v.begin() + static_cast<std::ptrdiff_t>(rng.uniform() * static_cast<double>(v.size())));
  };
  auto num = [](double v) { return fmt::format("{}", v); };
  auto xyz = [&] {
    if (structured)
      return num(pick({0, 0, 0.1, -0.2, 0.35})) + " " + num(pick({0, 0, 0.1, -0.2})) + " " +
             num(pick({0, 0, 0.1, 0.3}));
    return num(rng.uniform(-0.4, 0.4)) + " " + num(rng.uniform(-0.4, 0.4)) + " " + num(rng.uniform(-0.4, 0.4));
  };
  auto rpy = [&] {
    if (structured)
      return num(pick({0, 0, kPi / 2, -kPi / 2, kPi})) + " " + num(pick({0, 0, kPi / 2, -kPi / 2})) + " " +
             num(pick({0, 0, kPi / 2, kPi}));
    return num(rng.uniform(-kPi, kPi)) + " " + num(rng.uniform(-kPi, kPi)) + " " + num(rng.uniform(-kPi, kPi));
  };
  auto axis = [&]() -> std::string {
    if (structured || rng.uniform() < 0.3) {
      const char* axes[] = {"1 0 0", "0 1 0", "0 0 1", "-1 0 0", "0 -1 0", "0 0 -1", "0 0 2.5", "0 -3 0"};
      return axes[static_cast<int>(rng.uniform() * 8)];
    }
    return num(rng.normal()) + " " + num(rng.normal()) + " " + num(rng.normal());
  };
  std::string links, joints;
  int link = 0, fixed = 0;
  auto add = [&](const std::string& type, int index) {
    const std::string name = type == "fixed" ? "f" + std::to_string(fixed++) : "q" + std::to_string(index);
    joints += "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"l" + std::to_string(link) +
              "\"/><child link=\"l" + std::to_string(link + 1) + "\"/><origin xyz=\"" + xyz() + "\" rpy=\"" + rpy() +
              "\"/><axis xyz=\"" + axis() + "\"/>";
    if (type == "revolute") joints += "<limit lower=\"-2.5\" upper=\"2\"/>";
    if (type == "prismatic") joints += "<limit lower=\"-0.3\" upper=\"0.4\"/>";
    joints += "</joint>\n";
    ++link;
  };
  const int n = 1 + static_cast<int>(rng.uniform() * 8);
  for (int k = static_cast<int>(rng.uniform() * 3); k > 0; --k) add("fixed", 0);
  for (int i = 0; i < n; ++i) {
    if (rng.uniform() < 0.3) add("fixed", 0);
    const double t = rng.uniform();
    add(t < 0.55 ? "revolute" : t < 0.7 ? "continuous" : "prismatic", i + 1);
  }
  for (int k = static_cast<int>(rng.uniform() * 3); k > 0; --k) add("fixed", 0);
  for (int l = 0; l <= link; ++l) links += "<link name=\"l" + std::to_string(l) + "\"/>";
  tip = "l" + std::to_string(link);
  return "<robot name=\"random\">" + links + "\n" + joints + "</robot>\n";
}

}  // namespace

TEST(UrdfGeometry, RandomChainsConvertExactly) {
  Rng rng(2024);
  std::map<AxisRelation, int> seen;
  int converted = 0, refused = 0;
  const int robots = test::cases(400);
  for (int r = 0; r < robots; ++r) {
    std::string tip;
    const bool structured = r % 2 == 0;
    const std::string xml = random_urdf(rng, structured, tip);
    for (const DhConvention c : {DhConvention::standard, DhConvention::modified}) {
      SCOPED_TRACE(xml);
      std::optional<io::UrdfImport> converted_robot;
      try {
        converted_robot = io::import_urdf(xml, "random.urdf", options({}, {}, c, false));
      } catch (const Error& e) {
        // Only a pair whose common normal would lie far off may be refused, and never a structured
        // chain (whose axes are parallel, perpendicular or well apart).
        EXPECT_FALSE(structured) << e.what() << "\n" << xml;
        EXPECT_NE(std::string(e.what()).find("would put their common normal"), std::string::npos) << e.what();
        ++refused;
        continue;
      }
      const io::UrdfImport& imp = *converted_robot;
      ++converted;
      const Deviation d = compare(imp.robot, xml, "l0", tip, 50, static_cast<std::uint64_t>(r));
      ASSERT_LE(d.position, 1e-12);
      ASSERT_LE(d.orientation, 1e-12);
      ASSERT_LE(imp.residual_position, 1e-12);
      // Never far-off offsets: within the default bound (10 m, the chains being shorter than 1 m
      // per joint) plus the chain's length.
      for (const Joint& j : imp.robot.joints()) {
        ASSERT_LE(std::abs(j.dh.a), 10.0 * 20 + 20);
        ASSERT_LE(std::abs(j.dh.d), 10.0 * 20 + 20);
      }
      // And snapping on the exact geometry changes nothing that matters.
      const io::UrdfImport snapped = io::import_urdf(xml, "random.urdf", options({}, {}, c, true));
      const Deviation ds = compare(snapped.robot, xml, "l0", tip, 50, static_cast<std::uint64_t>(r), true);
      ASSERT_LE(ds.position, 1.1 * snapped.residual_position + 1e-12);
      if (structured) {
        ASSERT_LE(snapped.residual_position, 1e-12);
      }
      if (c == DhConvention::standard) {
        const auto axes = joint_axes(imp.robot);
        for (std::size_t i = 0; i + 1 < axes.size(); ++i) ++seen[relate(axes[i], axes[i + 1]).relation];
      }
    }
  }
  EXPECT_EQ(converted + refused, 2 * robots);
  EXPECT_LE(refused, robots / 50);  // random axes come within a few degrees of parallel now and then
  // The random chains did exercise every relation between consecutive axes.
  for (const AxisRelation rel :
       {AxisRelation::coincident, AxisRelation::parallel, AxisRelation::intersecting, AxisRelation::skew})
    EXPECT_GE(seen[rel], robots / 20) << to_string(rel);
}

// ---------------------------------------------------------------------------------------------
// The degenerate cases, one at a time.

TEST(UrdfGeometry, CoincidentAxesHaveNoOffset) {
  // Two revolute joints on one line, the second reversed, 0.2 m further along it.
  const auto imp = exact({{"a", "revolute", "0 0 0.1"},
                          {"b", "revolute", "0 0 0.2", "0 0 0", "0 0 -1"},
                          {"c", "revolute", "0.3 0 0", "0 0 0", "0 1 0"}});
  EXPECT_EQ(row(imp, 0).a, 0.0);
  EXPECT_NEAR(std::abs(row(imp, 0).alpha), kPi, 1e-15);  // opposite directions
  EXPECT_EQ(row(imp, 0).d, 0.0);                         // frame 0 and frame 1 share their origin: d is free, kept 0
  EXPECT_EQ(row(imp, 0).theta, 0.0);
  EXPECT_NEAR(row(imp, 1).d, -0.3, 1e-15);  // the 0.1 + 0.2 along axis b, reversed
  EXPECT_NEAR(std::abs(row(imp, 1).a), 0.3, 1e-15);
  const auto axes = joint_axes(imp.robot);
  EXPECT_EQ(relate(axes[0], axes[1]).relation, AxisRelation::coincident);
  for (const DhConvention c : {DhConvention::standard, DhConvention::modified})
    exact({{"a", "revolute"}, {"b", "continuous", "0 0 0.5"}, {"c", "revolute", "0 0 0.25"}}, c);
}

TEST(UrdfGeometry, ParallelAxesTakeDZeroAndTheNormalThroughThePreviousOrigin) {
  // A planar 3R arm whose links also rise and step sideways along the axes: D-H leaves d free for
  // parallel axes; the conversion keeps d = 0 on the parallel rows and puts the sum on the last.
  const auto imp = exact({{"a", "revolute", "0 0 0"},
                          {"b", "revolute", "0.4 0 0.05"},
                          {"c", "revolute", "0.3 0 -0.02"},
                          {"d", "revolute", "0 0 0.1", "0 0 0", "1 0 0"}});
  EXPECT_EQ(row(imp, 0).d, 0.0);
  EXPECT_EQ(row(imp, 1).d, 0.0);
  EXPECT_NEAR(row(imp, 2).d, 0.05 - 0.02 + 0.1, 1e-15);
  EXPECT_NEAR(row(imp, 0).a, 0.4, 1e-15);
  EXPECT_NEAR(row(imp, 1).a, 0.3, 1e-15);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_EQ(row(imp, i).alpha, 0.0);
}

TEST(UrdfGeometry, PrismaticAlongARevoluteAxisLiesOnIt) {
  // A lift under a revolute joint 0.3 m off its centre line, and a quill (prismatic, reversed)
  // carrying a roll joint 0.2 m off the previous axis: each prismatic axis is put on the line of the
  // revolute joint it carries, so no link length separates them.
  const auto imp = exact({{"lift", "prismatic", "0 0 0.5"},
                          {"pan", "revolute", "0.3 0 0.1"},
                          {"arm", "revolute", "0.4 0 0"},
                          {"quill", "prismatic", "0.2 0 0", "0 0 0", "0 0 -1"},
                          {"roll", "continuous", "0 0 -0.1", "0 0 0", "0 0 -1"}});
  EXPECT_EQ(row(imp, 0).a, 0.0);  // lift on pan's axis
  EXPECT_EQ(row(imp, 3).a, 0.0);  // quill on roll's axis
  EXPECT_NEAR(row(imp, 2).a, 0.2, 1e-15);
  EXPECT_TRUE(imp.robot.base().translation().isApprox(Eigen::Vector3d(0.3, 0, 0), 1e-15));
  EXPECT_TRUE(imp.robot.joint(4).is_continuous());
  // Prismatic first and last, two in a row (perpendicular, then parallel), in both conventions.
  for (const DhConvention c : {DhConvention::standard, DhConvention::modified}) {
    exact({{"x", "prismatic", "0.1 0.2 0", "0 0 0", "1 0 0"},
           {"y", "prismatic", "0 0 0.3", "0 0 0", "0 1 0"},
           {"z", "prismatic", "0.1 0 0", "0 0 0", "0 0 1"},
           {"z2", "prismatic", "0 0.1 0", "0 0 0", "0 0 -1"}},
          c);
    exact({{"r", "revolute", "0 0 0.2", "0.3 0.1 0"}, {"p", "prismatic", "0.1 -0.2 0.05", "0 0.7 0", "0 0 1"}}, c);
  }
}

TEST(UrdfGeometry, SkewAndNegativeAxesAndATiltedFirstJoint) {
  // The first axis neither through the base origin nor along z, axes reversed, skew pairs at odd
  // angles, a tool offset sideways and turned.
  for (const DhConvention c : {DhConvention::standard, DhConvention::modified}) {
    const auto imp = exact({{"a", "revolute", "0.2 -0.1 0.3", "0.4 -0.3 0.2", "0 0 -1"},
                            {"b", "revolute", "0.1 0.05 0.2", "0.3 0.9 -1.1", "0 -1 0"},
                            {"c", "continuous", "0.25 0 0", "-0.7 0 0.2", "1 2 -3"},
                            {"d", "prismatic", "0 0.1 0", "0 0 0", "-1 0 0"},
                            {"e", "revolute", "0.03 0.02 0.1", "0.1 0.2 0.3", "0 0 1"},
                            {"tool", "fixed", "0.05 0.07 0.12", "0.3 -0.2 1.0"}},
                           c);
    EXPECT_FALSE(imp.robot.base_is_identity());
    EXPECT_FALSE(imp.robot.tool_is_identity());
  }
}

TEST(UrdfGeometry, TheLastFrameAndTheTool) {
  // Standard: the last frame sits on the last axis level with the tip (d_n takes the tip's offset
  // along the axis, the tool the rest, across it); modified: where the last normal meets the last
  // axis, the tool holding the whole offset.
  const std::vector<J> arm = {
      {"a", "revolute"}, {"b", "revolute", "0.3 0 0.1", "0 0 0", "0 1 0"}, {"t", "fixed", "0.04 0.15 0.2", "0 0 0.5"}};
  const auto s = exact(arm, DhConvention::standard);
  EXPECT_NEAR(row(s, 1).d, 0.15, 1e-15);
  EXPECT_NEAR(s.robot.tool().translation().z(), 0.0, 1e-15);
  EXPECT_NEAR(s.robot.tool().translation().norm(), std::hypot(0.04, 0.2), 1e-15);
  const auto m = exact(arm, DhConvention::modified);
  EXPECT_EQ(row(m, 1).d, 0.0);
  EXPECT_NEAR(m.robot.tool().translation().norm(), std::sqrt(0.04 * 0.04 + 0.15 * 0.15 + 0.2 * 0.2), 1e-15);
}

// The notes name their numbers in the robot's units (UrdfOptions::units): "theta offset 3.27e-07
// rad from 0 deg" mixed them, on an m-rad robot as on a mm-deg one.
TEST(UrdfGeometry, SnappedNotesAreInTheRobotsUnits) {
  const std::vector<J> arm = {{"a", "revolute"},
                              {"b", "revolute", "0.3 0 0.1", "0 3.14159 0", "0 0 -1"},
                              {"c", "revolute", "0.2 0 0", "0 0 0", "1 0 0"}};
  const std::vector<J> dz = {{"a", "revolute", "0 0 0.3"},
                             {"b", "revolute", "0 0 0", "0 0 0", "0 1 0"},
                             {"c", "revolute", "0 0.000003 0", "0 0 0", "1 0 0"},
                             {"t", "fixed", "0.1 0 0"}};
  io::UrdfOptions mm_deg;
  mm_deg.units = {LengthUnit::mm, AngleUnit::deg};
  const io::UrdfImport a = io::import_urdf(serial(arm), "t.urdf", mm_deg);
  ASSERT_FALSE(a.snapped.empty());
  EXPECT_NE(a.snapped[0].find("a -> b: axes 0.000152 deg from parallel"), std::string::npos) << a.snapped[0];
  const io::UrdfImport d = io::import_urdf(serial(dz), "t.urdf", mm_deg);
  EXPECT_NE(d.snapped.back().find("b: offset d 0.003 mm from 0, snapped"), std::string::npos) << d.snapped.back();
  for (const io::UrdfImport* imp : {&a, &d})
    for (const std::string& note : imp->snapped) {
      EXPECT_EQ(note.find(" rad"), std::string::npos) << note;
      EXPECT_EQ(note.find(" m "), std::string::npos) << note;
    }
  // ur5.urdf's rounded rpy: theta offsets from a quarter turn in the robot's angle unit, both numbers.
  const io::UrdfImport ur5 = io::import_urdf_file(data("ur5.urdf"));
  bool theta = false;
  for (const std::string& note : ur5.snapped) {
    if (note.find("theta offset") == std::string::npos) continue;
    theta = true;
    EXPECT_NE(note.find(" rad from 0 rad, snapped"), std::string::npos) << note;
  }
  EXPECT_TRUE(theta);
}

TEST(UrdfGeometry, RoundedAnglesAreSnappedAndReported) {
  // Two axes meant parallel, 2.65e-6 rad off (rpy 3.14159 about y, the axis then reversed), 0.3 m
  // apart in the plane they nearly share: snapped to parallel, with a residual of about the angle
  // times the lever; without snapping an exact table would have them meet 113 km away: refused.
  const std::vector<J> arm = {{"a", "revolute"},
                              {"b", "revolute", "0.3 0 0.1", "0 3.14159 0", "0 0 -1"},
                              {"c", "revolute", "0.2 0 0", "0 0 0", "1 0 0"}};
  const std::string xml = serial(arm);
  const io::UrdfImport imp = io::import_urdf(xml, "t.urdf");
  ASSERT_FALSE(imp.snapped.empty());
  EXPECT_NE(imp.snapped[0].find("a -> b: axes 2.65e-06 rad from parallel"), std::string::npos) << imp.snapped[0];
  EXPECT_GT(imp.residual_position, 1e-7);
  EXPECT_LT(imp.residual_position, 3e-6);
  const Deviation d = compare(imp.robot, xml, "l0", "l3", test::cases(1000), 1, true);
  EXPECT_LE(d.position, 1.1 * imp.residual_position);
  EXPECT_EQ(row(imp, 0).alpha, 0.0);  // exactly parallel (the flip and the reversed axis cancel)
  // The same axes tilted out of their common plane (about x) are exact as they stand: skew, their
  // common normal at the joints, alpha the small angle.
  const std::string skew = serial({{"a", "revolute"}, {"b", "revolute", "0.3 0 0.1", "3.14159 0 0", "0 0 -1"}});
  const io::UrdfImport sk = io::import_urdf(skew, "t.urdf", options({}, {}, DhConvention::standard, false));
  EXPECT_NEAR(std::abs(row(sk, 0).alpha), kPi - 3.14159, 1e-12);
  EXPECT_NEAR(std::abs(row(sk, 0).a), 0.3, 1e-12);
  const Error e = error_of(xml, options({}, {}, DhConvention::standard, false));
  EXPECT_EQ(e.context().line, 13);  // joint b's line
  EXPECT_NE(std::string(e.what()).find("joints 'a' (line 6) and 'b' (line 13)"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("from parallel"), std::string::npos);
  // 1e-3 rad off is beyond the default tolerance: refused with snapping on too, as its normal would
  // lie 100 m away; a larger tolerance takes it.
  const std::string far = serial({{"a", "revolute"}, {"b", "revolute", "0.3 0 0.1", "0 0.001 0", "0 0 1"}});
  EXPECT_NE(std::string(error_of(far).what()).find("'a' (line 5) and 'b' (line 12)"), std::string::npos);
  io::UrdfOptions loose;
  loose.snap_angle = 2e-3;
  EXPECT_LT(io::import_urdf(far, "t.urdf", loose).residual_position, 1e-3);
  // rpy 1.5708 (3.7e-6 rad from a right angle) and an axis 2e-6 m from meeting: made exact.
  const std::vector<J> near = {{"a", "revolute", "0 0 0.3"},
                               {"b", "revolute", "0.000002 0 0.1", "1.5708 0 0", "0 0 1"},
                               {"c", "revolute", "0.25 0 0", "0 0 0", "0 0 1"}};
  const io::UrdfImport n = io::import_urdf(serial(near), "t.urdf");
  EXPECT_EQ(row(n, 0).alpha, kPi / 2);
  EXPECT_EQ(row(n, 0).a, 0.0);
  EXPECT_GE(n.snapped.size(), 2u);
  EXPECT_LE(compare(n.robot, serial(near), "l0", "l3", 200, 2, true).position, 1.1 * n.residual_position + 1e-12);
  // An axis 3 um along the previous one from where their normal meets it: d snapped to 0.
  const std::vector<J> dz = {{"a", "revolute", "0 0 0.3"},
                             {"b", "revolute", "0 0 0", "0 0 0", "0 1 0"},
                             {"c", "revolute", "0 0.000003 0", "0 0 0", "1 0 0"},
                             {"t", "fixed", "0.1 0 0"}};
  const io::UrdfImport dzi = io::import_urdf(serial(dz), "t.urdf");
  EXPECT_EQ(row(dzi, 1).d, 0.0);
  EXPECT_NE(dzi.snapped.back().find("b: offset d 3e-06 m from 0, snapped"), std::string::npos) << dzi.snapped.back();
  EXPECT_LE(compare(dzi.robot, serial(dz), "l0", "l4", 200, 2, true).position, 1.1 * dzi.residual_position + 1e-12);
  EXPECT_GT(dzi.residual_position, 1e-6);
  // Exact without snapping: alpha is then the rounded angle and a the 2 um.
  const io::UrdfImport ne = io::import_urdf(serial(near), "t.urdf", options({}, {}, DhConvention::standard, false));
  EXPECT_NEAR(row(ne, 0).alpha, 1.5708, 1e-12);
  EXPECT_NEAR(std::abs(row(ne, 0).a), 2e-6, 1e-12);
}

TEST(UrdfGeometry, ModifiedConventionTooAndOptionsAreChecked) {
  io::UrdfOptions bad;
  bad.snap_angle = -1;
  EXPECT_THROW(io::import_urdf(serial({{"a", "revolute"}}), "t.urdf", bad), Error);
  bad.snap_angle = 1e-5;
  bad.snap_length = NAN;
  EXPECT_THROW(io::import_urdf(serial({{"a", "revolute"}}), "t.urdf", bad), Error);
  // One joint alone, both conventions.
  for (const DhConvention c : {DhConvention::standard, DhConvention::modified}) {
    exact({{"a", "revolute", "0.1 0.2 0.3", "0.4 0.5 0.6", "1 1 0"}}, c);
    exact({{"p", "prismatic", "0.1 0.2 0.3", "0.4 0.5 0.6", "1 1 0"}}, c);
  }
}

// ---------------------------------------------------------------------------------------------
// IK on URDF robots, as on the built-ins.

TEST(UrdfIk, LmReachesRandomTargets) {
  const LmSolver solver;
  const std::pair<const char*, const char*> robots[] = {
      {"ur5.urdf", ""}, {"iiwa7.urdf", ""}, {"panda.urdf", "panda_hand_tcp"}, {"stanford.urdf", ""}};
  for (const auto& [file, tip] : robots) {
    const Robot robot = io::load_urdf(data(file), options("", tip));
    IkWorkspace ws(robot);
    Rng rng(17);
    int converged = 0;
    const int n = test::cases(200);
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd q;
      random_configuration(robot, rng, q);
      IkRequest req;
      req.target = fk(robot, q);
      req.random_seed = static_cast<std::uint64_t>(i);
      req.time_budget_s = 0;
      req.max_iterations = 20000;
      const IkResult r = solver.solve(robot, req, ws);
      const PoseError e = pose_error(req.target, fk(robot, r.q));
      if (r.ok() && e.position <= 1e-6 && e.orientation <= 1e-6 && robot.within_limits(r.q, 1e-12)) ++converged;
    }
    EXPECT_EQ(converged, n) << file;
  }
}

// ---------------------------------------------------------------------------------------------
// The robot file writer: what import-urdf writes reads back to the same robot.

TEST(UrdfYaml, WrittenRobotsReadBackTheSame) {
  std::vector<Robot> robots;
  for (const auto& name : io::builtin_robot_names()) robots.push_back(io::load_robot(name));
  robots.push_back(io::load_urdf(data("ur5.urdf")));
  robots.push_back(io::load_urdf(data("iiwa7.urdf"), options("", "", DhConvention::modified)));
  robots.push_back(io::load_urdf(data("scara_lift.urdf")));
  io::UrdfOptions mm = options("", "panda_hand");
  mm.units = Units{LengthUnit::mm, AngleUnit::deg};
  robots.push_back(io::load_urdf(data("panda.urdf"), mm));
  for (const Robot& r : robots) {
    SCOPED_TRACE(r.name());
    const std::string text = io::robot_yaml(r, "a comment\nover two lines");
    EXPECT_EQ(text.rfind("# a comment\n# over two lines\n", 0), 0u);
    const Robot back = io::parse_robot_yaml(text, "written.yaml");
    ASSERT_EQ(back.dof(), r.dof());
    EXPECT_EQ(back.name(), r.name());
    EXPECT_EQ(back.source(), r.source());
    EXPECT_EQ(back.convention(), r.convention());
    EXPECT_EQ(back.units().length, r.units().length);
    EXPECT_EQ(back.units().angle, r.units().angle);
    for (std::size_t i = 0; i < r.dof(); ++i) {
      const Joint &a = r.joint(i), &b = back.joint(i);
      EXPECT_EQ(a.name, b.name);
      EXPECT_EQ(a.type, b.type);
      // In metres and radians the very doubles; in mm and deg the writer picks the decimal that the
      // reader's conversion turns back into the same double where one exists (x * pi/180 skips some
      // doubles), else the next one.
      const bool si = r.units().length == LengthUnit::m && r.units().angle == AngleUnit::rad;
      auto same = [&](double x, double y) {
        if (si)
          EXPECT_EQ(x, y);
        else
          EXPECT_LE(std::abs(x - y), 2.3e-16 * std::abs(x));
      };
      same(a.dh.a, b.dh.a);
      same(a.dh.alpha, b.dh.alpha);
      same(a.dh.d, b.dh.d);
      same(a.dh.theta, b.dh.theta);
      ASSERT_EQ(a.limits.has_value(), b.limits.has_value());
      if (a.limits) {
        same(a.limits->lower, b.limits->lower);
        same(a.limits->upper, b.limits->upper);
      }
    }
    EXPECT_TRUE(back.base().isApprox(r.base(), 1e-14));
    EXPECT_TRUE(back.tool().isApprox(r.tool(), 1e-14));
    Rng rng(8);
    for (int k = 0; k < 50; ++k) {
      Eigen::VectorXd q;
      random_configuration(r, rng, q);
      const PoseError e = pose_error(fk(r, q), fk(back, q));
      EXPECT_LE(e.position, 1e-14);
      EXPECT_LE(e.orientation, 1e-14);
    }
  }
  // Names that need quoting.
  const Robot odd =
      RobotBuilder().name("a \"b\" \\ c: #d\te").add_revolute({0.1, 0, 0, 0}, std::nullopt, "j: 1 #x").build();
  const Robot back = io::parse_robot_yaml(io::robot_yaml(odd));
  EXPECT_EQ(back.name(), odd.name());
  EXPECT_EQ(back.joint(0).name, odd.joint(0).name);
}

// ---------------------------------------------------------------------------------------------
// Choosing the chain, and hostile files: every one a clear dhik::Error, none a crash.

TEST(UrdfChain, DefaultsAndChoices) {
  const std::string panda = read_text(data("panda.urdf"));
  // Three leaves end chains with movable joints: the error lists them.
  const Error amb = error_of(panda);
  EXPECT_NE(std::string(amb.what()).find("the tip is ambiguous: 3 leaf links below the base 'panda_link0'"),
            std::string::npos)
      << amb.what();
  EXPECT_NE(std::string(amb.what()).find("panda_hand_tcp, panda_leftfinger, panda_rightfinger"), std::string::npos);
  // A mimic finger on the chain is refused with its line.
  const Error mimic = error_of(panda, options("", "panda_rightfinger"));
  EXPECT_NE(std::string(mimic.what()).find("mimics joint 'panda_finger_joint1'"), std::string::npos) << mimic.what();
  EXPECT_EQ(mimic.context().line, 104);
  // The non-mimic finger is a prismatic joint like any other.
  EXPECT_EQ(io::import_urdf(panda, "p.urdf", options("", "panda_leftfinger")).robot.dof(), 8u);
  // Unknown links are named, with the links there are.
  EXPECT_NE(std::string(error_of(panda, options("nope")).what()).find("no link of this name (links: panda_link0"),
            std::string::npos);
  // Tip not below the base; the base below the tip; the tip the base.
  EXPECT_NE(
      std::string(error_of(panda, options("panda_link3", "panda_link2")).what())
          .find("the tip 'panda_link2' is not below the base 'panda_link3' (the base is below the tip: swap them)"),
      std::string::npos);
  EXPECT_NE(std::string(error_of(panda, options("panda_leftfinger", "panda_rightfinger")).what())
                .find("joint 'panda_finger_joint1' moves"),
            std::string::npos);
  EXPECT_NE(std::string(error_of(panda, options("panda_link3", "panda_link3")).what()).find("the chain is empty"),
            std::string::npos);
  EXPECT_NE(std::string(error_of(panda, options("panda_link8", "panda_hand")).what()).find("only fixed ones"),
            std::string::npos);
  // Up through fixed joints is allowed (UR's 'base'); the tip above the base through them is not.
  EXPECT_NE(std::string(error_of(read_text(data("ur5.urdf")), options("base", "base_link")).what())
                .find("the tip is above the base"),
            std::string::npos);
}

TEST(UrdfHostile, ClearErrorsWithFileAndLine) {
  auto expect = [](const std::string& xml, int line, const std::string& part, const io::UrdfOptions& o = {}) {
    const Error e = error_of(xml, o);
    const std::string what = e.what();
    EXPECT_EQ(e.context().file, "bad.urdf") << what;
    if (line > 0) {
      EXPECT_EQ(e.context().line, line) << what;
      EXPECT_EQ(what.rfind("bad.urdf:" + std::to_string(line) + ": ", 0), 0u) << what;
    }
    EXPECT_NE(what.find(part), std::string::npos) << what;
  };
  const std::string good = serial({{"a", "revolute"}, {"b", "revolute", "0 0 0.3", "0 0 0", "0 1 0"}});
  // Truncated anywhere, non-XML, empty, another root element, unexpanded xacro.
  for (std::size_t cut = 0; cut + 1 < good.size(); cut += 7) (void)error_of(good.substr(0, cut));
  expect(good.substr(0, good.size() / 2), 0, "not a well-formed XML document");
  expect(
      "\x7f"
      "ELF\x01\x02\x03 binary \xff\xfe garbage",
      0, "not a well-formed XML document");
  expect("", 0, "not a well-formed XML document");
  expect("<?xml version=\"1.0\"?>\n<sdf><model/></sdf>", 2, "root element must be <robot>");
  expect("<robot>\n<xacro:property name=\"d1\" value=\"0.1\"/></robot>", 2, "unexpanded xacro");
  expect(serial({{"a", "revolute", "0 0 ${d1}"}}), 7, "unexpanded xacro expression");
  // Numbers: NaN, infinity, exponent overflow, beyond 10 km, two numbers, not a number.
  expect(serial({{"a", "revolute", "0 nan 0"}}), 7,
         "field '<origin xyz> of joint \"a\"': must be a finite number (value: 0 nan 0)");
  expect(serial({{"a", "revolute", "0 0 0", "inf 0 0"}}), 7, "<origin rpy> of joint \"a\"': must be a finite number");
  expect(serial({{"a", "revolute", "0 0 1e999"}}), 7, "out of the range of a double (value: 0 0 1e999)");
  expect(serial({{"a", "revolute", "0 0 -1e999"}}), 7, "out of the range of a double");  // 1e-999 reads as 0
  expect(serial({{"a", "revolute", "0 0 2e4"}}), 7, "is beyond 10000 m");
  expect(serial({{"a", "revolute", "0 0"}}), 7, "must be 3 numbers, not 2");
  expect(serial({{"a", "revolute", "0 0 1O"}}), 7, "not a number (value: 0 0 1O)");
  expect(serial({{"a", "revolute", "0 0 0", "0 0 0", "0 0 0"}}), 8, "the axis must not be zero");
  expect(serial({{"a", "revolute", "0 0 0", "0 0 0", "0 0 nan"}}), 8, "<axis xyz> of joint \"a\"");
  // Joints: unknown type, missing or reversed limits, mimic, planar and floating on the chain.
  expect(serial({{"a", "rotary"}}), 4, "unknown joint type (expected revolute, continuous, prismatic");
  {
    std::string s = serial({{"a", "revolute"}});
    s.replace(s.find("<limit lower=\"-3\" upper=\"3\"/>"), 29, "");
    expect(s, 4, "a revolute joint needs <limit lower=... upper=...>");
  }
  expect(serial({{"a", "prismatic", "0 0 0", "0 0 0", "0 0 1", "<limit lower=\"0.5\" upper=\"0.1\"/>"}}), 10,
         "given twice (first on line 9)");
  {
    std::string s = serial({{"a", "revolute"}});
    s.replace(s.find("lower=\"-3\" upper=\"3\""), 20, "lower=\"3\" upper=\"-3\"");
    expect(s, 9, "the lower limit is above the upper one");
    s.replace(s.find("upper=\"-3\""), 10, "");
    expect(s, 9, "<limit> has no 'upper'");
  }
  expect(serial({{"a", "revolute"}, {"b", "revolute", "0 0 0", "0 0 0", "0 0 1", "<mimic joint=\"a\"/>\n"}}), 18,
         "joint 'b' mimics joint 'a'");
  expect(serial({{"a", "planar"}}), 4, "a floating or planar joint cannot be in a D-H chain");
  expect(serial({{"a", "floating"}}), 4, "a floating or planar joint cannot be in a D-H chain");
  // The tree: a missing parent link, a link with two parents, cycles, a joint on itself, duplicates,
  // two roots, nothing movable.
  {
    std::string s = serial({{"a", "revolute"}, {"b", "revolute"}});
    s.replace(s.find("<parent link=\"l1\"/>"), 19, "<parent link=\"l9\"/>");
    expect(s, 13, "field '<parent link> of joint \"b\"': no <link> of this name in the file (value: l9)");
  }
  expect(serial({{"a", "revolute"}},
                "<joint name=\"x\" type=\"fixed\"><parent link=\"l0\"/><child link=\"l1\"/></joint>\n"),
         11, "the link is already the child of joint 'a' (line 4): a URDF is a tree");
  expect(
      "<robot>\n<link name=\"a\"/>\n<link name=\"b\"/>\n<link name=\"c\"/>\n"
      "<joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><limit lower=\"0\" "
      "upper=\"1\"/></joint>\n"
      "<joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>\n"
      "<joint name=\"j3\" type=\"fixed\"><parent link=\"c\"/><child link=\"a\"/></joint>\n</robot>",
      7, "the joints form a cycle (a <- c <- b <- a): a URDF is a tree");
  expect(
      "<robot>\n<link name=\"a\"/>\n<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child "
      "link=\"a\"/></joint>\n</robot>",
      3, "connects a link to itself");
  expect("<robot>\n<link name=\"a\"/>\n<link name=\"a\"/>\n</robot>", 3,
         "a second link of this name (the first is on line 2)");
  expect(serial({{"a", "revolute"}, {"a", "revolute"}}), 12, "a second joint of this name (the first is on line 5)");
  expect("<robot>\n<link name=\"a\"/>\n<link name=\"b\"/>\n</robot>", 3,
         "the links form 2 trees, not one (roots: a, b)");
  expect(serial({{"a", "fixed"}}), 0, "no leaf link below the base 'l0' is reached through a movable joint");
  expect("<robot/>", 0, "the robot has no links");
  // Deeply nested XML stops at tinyxml2's depth limit, without recursion trouble.
  std::string deep = "<robot>";
  for (int i = 0; i < 100000; ++i) deep += "<a>";
  expect(deep, 0, "not a well-formed XML document");
}

TEST(UrdfHostile, TenThousandJoints) {
  // A chain of 10,000 revolute joints: too many for a D-H robot (32), said so at once.
  std::vector<J> many;
  for (int i = 0; i < 10000; ++i) many.push_back({"j" + std::to_string(i), "revolute", "0 0 0.01"});
  const Error e = error_of(serial(many));
  EXPECT_NE(std::string(e.what()).find("has 10000 movable joints; at most 32 are supported"), std::string::npos);
  // 10,000 fixed joints around six revolute ones: read, folded and exact.
  std::vector<J> fixed;
  for (int i = 0; i < 10000; ++i)
    fixed.push_back({"f" + std::to_string(i), i % 1700 == 3 ? "revolute" : "fixed", "0 0.0001 0.0001",
                     i % 2 ? "0 0 0.0003" : "0 0 -0.0003", i % 3400 == 3 ? "0 1 0" : "0 0 1"});
  const std::string xml = serial(fixed);
  const io::UrdfImport imp = io::import_urdf(xml, "t.urdf", options({}, {}, DhConvention::standard, false));
  EXPECT_EQ(imp.robot.dof(), 6u);
  EXPECT_LE(compare(imp.robot, xml, "l0", "l10000", 20, 3).position, 1e-11);
  // 10,000 leaves on one base: an ambiguous tip, listed shortly.
  std::string star = "<robot><link name=\"b\"/>";
  for (int i = 0; i < 10000; ++i)
    star += "<link name=\"t" + std::to_string(i) + "\"/><joint name=\"j" + std::to_string(i) +
            "\" type=\"continuous\"><parent link=\"b\"/><child link=\"t" + std::to_string(i) + "\"/></joint>";
  const Error s = error_of(star + "</robot>");
  EXPECT_NE(std::string(s.what()).find("10000 leaf links"), std::string::npos);
  EXPECT_NE(std::string(s.what()).find("... (10000 in all)"), std::string::npos);
  EXPECT_LT(std::string(s.what()).size(), 400u);
}

TEST(UrdfChain, LoadRobotWithOptions) {
  const Robot r = io::load_robot(data("panda.urdf"), options("", "panda_link8", DhConvention::modified));
  EXPECT_EQ(r.dof(), 7u);
  EXPECT_EQ(r.convention(), DhConvention::modified);
  EXPECT_EQ(io::load_robot("ur5", io::UrdfOptions{}).dof(), 6u);  // defaults: any robot
  EXPECT_THROW(io::load_robot("ur5", options("base")), Error);
  io::UrdfOptions mm;
  mm.units = Units{LengthUnit::mm, AngleUnit::deg};
  EXPECT_THROW(io::load_robot("ur5", mm), Error);
  EXPECT_EQ(io::load_robot(data("ur5.urdf"), mm).units().length, LengthUnit::mm);
}

TEST(UrdfHostile, FilesOnDisk) {
  EXPECT_THROW(io::load_urdf(data("no_such_file.urdf")), Error);
  EXPECT_THROW(io::load_robot(data("no_such_file.urdf")), Error);  // "neither a built-in robot nor a file"
  EXPECT_TRUE(io::is_urdf_path("a/b.URDF"));
  EXPECT_FALSE(io::is_urdf_path("a/b.urdf.xacro"));
  const Error e = [] {
    try {
      (void)io::load_urdf(data("bad_nan.urdf"));
    } catch (const Error& err) {
      return err;
    }
    return Error({}, "none");
  }();
  EXPECT_EQ(e.context().line, 9);
  EXPECT_NE(std::string(e.what()).find("bad_nan.urdf:9: field '<origin rpy> of joint \"j2\"'"), std::string::npos)
      << e.what();
}
