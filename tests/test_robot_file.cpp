#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <cstring>

#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "test_support.hpp"

using namespace dhik;

namespace {

const char* kGood = R"(name: two
units: {length: mm, angle: deg}
joints:
  - {type: revolute, a: 100, alpha: 0, d: 0, theta: 0, limits: [-90, 90]}
  - {type: prismatic, a: 0, alpha: 0, d: 10, theta: 0, limits: [0, 200]}
)";

/// Parses `text` and returns the error; fails the test when it parses.
Error error_of(const std::string& text) {
  try {
    (void)io::parse_robot_yaml(text, "bad.yaml");
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return Error({}, "none");
}

std::string with_joint(const std::string& joint) {
  return "name: r\nunits: {length: mm, angle: deg}\njoints:\n  - {type: revolute, a: 0, alpha: 0, d: 0, theta: 0}\n  "
         "- " +
         joint + "\n";
}

}  // namespace

TEST(RobotFile, ReadsUnitsIntoSi) {
  const Robot r = io::parse_robot_yaml(kGood);
  ASSERT_EQ(r.dof(), 2u);
  EXPECT_EQ(r.name(), "two");
  EXPECT_DOUBLE_EQ(r.joint(0).dh.a, 0.1);
  EXPECT_DOUBLE_EQ(r.joint(0).limits->upper, M_PI / 2);
  EXPECT_EQ(r.joint(1).type, JointType::prismatic);
  EXPECT_DOUBLE_EQ(r.joint(1).limits->upper, 0.2);
  EXPECT_DOUBLE_EQ(r.joint(1).dh.d, 0.01);
  EXPECT_EQ(r.joint(0).name, "j1");
}

TEST(RobotFile, MetresAndRadiansToo) {
  const Robot r = io::parse_robot_yaml(
      "units: {length: m, angle: rad}\nconvention: modified\njoints:\n  - {type: revolute, a: 0.5, alpha: 1.5, d: 0, "
      "theta: 0.1}\n");
  EXPECT_DOUBLE_EQ(r.joint(0).dh.a, 0.5);
  EXPECT_DOUBLE_EQ(r.joint(0).dh.alpha, 1.5);
  EXPECT_EQ(r.convention(), DhConvention::modified);
  EXPECT_TRUE(r.joint(0).is_continuous());
}

TEST(RobotFile, MalformedYamlNamesTheLine) {
  const Error e = error_of("units: {length: mm, angle: deg}\njoints:\n  - {type: revolute, a: [0\n");
  EXPECT_EQ(e.context().file, "bad.yaml");
  ASSERT_TRUE(e.context().line.has_value());
  EXPECT_NE(std::string(e.what()).find("malformed YAML"), std::string::npos);
}

// A tab in an indent is named as such: yaml-cpp said "illegal block entry" for a tab-indented list
// item (audit). Tabs inside a line's content are no indent.
TEST(RobotFile, ATabIndentIsNamed) {
  const Error e = error_of("units: {length: mm, angle: deg}\njoints:\n\t- {type: revolute, a: 0, alpha: 0, d: 0}\n");
  EXPECT_EQ(e.context().line, 3);
  EXPECT_NE(std::string(e.what()).find("(line 3 is indented with a tab: YAML indents with spaces only)"),
            std::string::npos)
      << e.what();
  const Error inside = error_of("units: {length: mm,\tangle: deg}\njoints:\n  - [0\n");
  EXPECT_EQ(std::string(inside.what()).find("tab"), std::string::npos) << inside.what();
  // The error's own line, not an earlier tab inside a flow mapping (legal; it was blamed: audit).
  const Error later = error_of(
      "units: {length: mm, angle: deg}\njoints:\n  - {type: revolute, a: 0,\n\talpha: -90, d: 340, theta: 0}\n"
      "  - {type: revolute, a: 250, alpha: 0, d: 0, theta: 0}\n\t- {type: revolute, a: 250, alpha: 0, d: 0, theta: "
      "0}\n");
  EXPECT_EQ(later.context().line, 6);
  EXPECT_NE(std::string(later.what()).find("(line 6 is indented with a tab"), std::string::npos) << later.what();
}

// Values said as the file says them: the shortest decimal that reads back to the same SI value.
TEST(RobotFile, ValuesAreSaidAsWritten) {
  const double deg = std::numbers::pi / 180;
  EXPECT_EQ(io::as_written(15 * deg, deg), 15.0);  // the plain quotient is 14.999999999999998
  EXPECT_EQ(io::as_written(-3.9992 * deg, deg), -3.9992);
  EXPECT_EQ(io::as_written(0.25, 1e-3), 250.0);
  EXPECT_EQ(std::signbit(io::as_written(-0.0, deg)), false);
  Rng rng(11);
  for (int i = 0; i < 20000; ++i) {  // whatever the value, it reads back to the same double
    const double written = rng.uniform(-1000, 1000), unit = i % 2 ? deg : 1e-3;
    const double si = written * unit, said = io::as_written(si, unit);
    ASSERT_EQ(said * unit, si) << written;
    ASSERT_LE(fmt::format("{}", said).size(), fmt::format("{}", written).size()) << written;
  }
}

// A base's or tool's angles come back from its rotation matrix, a few ulps off those written:
// said as written, away from B = +-90 deg (where A and C are not apart).
TEST(RobotFile, AnglesOfARotationAreSaidAsWritten) {
  const Units deg_units{LengthUnit::mm, AngleUnit::deg};
  const double deg = std::numbers::pi / 180;
  EXPECT_EQ(io::nearly_as_written(44.99999999999999, 1e-12), 45.0);
  EXPECT_EQ(io::nearly_as_written(0.1 + 0.2, 1e-16), 0.3);
  EXPECT_EQ(io::nearly_as_written(0.1 + 0.2, 0), 0.1 + 0.2);
  EXPECT_EQ(io::nearly_as_written(-1.4e-14, 1e-12), 0.0);
  EXPECT_FALSE(std::signbit(io::nearly_as_written(-1.4e-14, 1e-12)));
  EXPECT_FALSE(std::signbit(io::nearly_as_written(-0.0, 1e-12)));
  EXPECT_EQ(io::nearly_as_written(-3.86000000000002, 1e-12), -3.86);
  EXPECT_EQ(io::angles_as_written(rotation_from_abc(15 * deg, 30 * deg, 45 * deg), deg_units),
            Eigen::Vector3d(15, 30, 45));
  EXPECT_EQ(io::angles_as_written(rotation_from_abc(0, 0, 360 * deg), deg_units), Eigen::Vector3d(0, 0, 0));
  Rng rng(12);
  int said = 0, cases = 0;
  for (int i = 0; i < 20000; ++i) {
    // Written with 1 to 3 decimals, as robot files are.
    const double scale = std::pow(10.0, 1 + i % 3);
    Eigen::Vector3d written(std::round(rng.uniform(-179, 179) * scale) / scale,
                            std::round(rng.uniform(-85, 85) * scale) / scale,
                            std::round(rng.uniform(-179, 179) * scale) / scale);
    const Eigen::Vector3d back = io::angles_as_written(rotation_from_abc(written * deg), deg_units);
    ++cases;
    said += back == written;
    // Never further than the matrix's rounding and the tolerance, whatever it prints; and said
    // again as it was said.
    ASSERT_LT((back - written).cwiseAbs().maxCoeff(), 1e-10) << written.transpose();
    ASSERT_EQ(io::angles_as_written(rotation_from_abc(back * deg), deg_units), back) << written.transpose();
  }
  EXPECT_EQ(said, cases);
}

// yaml-cpp quotes the offending byte raw; a NUL must not cut what() short (fuzzing finding 5).
TEST(RobotFile, ANulByteInTheInputDoesNotCutTheMessage) {
  const Error e = error_of(std::string("name: \"a\\") + '\0' + "\"\n");
  const std::string what = e.what();
  EXPECT_EQ(what.size(), std::strlen(e.what()));
  EXPECT_NE(what.find("unknown escape character: \\0"), std::string::npos) << what;
  EXPECT_EQ(e.message().find('\0'), std::string::npos);
}

TEST(RobotFile, MissingFieldNamesJointFieldAndLine) {
  const Error e = error_of(with_joint("{type: revolute, a: 0, alpha: 0, theta: 0}"));
  EXPECT_EQ(e.context().joint, 2);
  EXPECT_EQ(e.context().field, "d");
  EXPECT_EQ(e.context().line, 5);
  EXPECT_NE(std::string(e.what()).find("missing field"), std::string::npos);
  EXPECT_NE(std::string(e.what()).find("bad.yaml:5"), std::string::npos);
}

TEST(RobotFile, WrongType) {
  const Error e = error_of(with_joint("{type: revolute, a: [1, 2], alpha: 0, d: 0, theta: 0}"));
  EXPECT_EQ(e.context().field, "a");
  EXPECT_NE(std::string(e.what()).find("single value"), std::string::npos);
  const Error e2 = error_of(with_joint("{type: revolute, a: ten, alpha: 0, d: 0, theta: 0}"));
  EXPECT_EQ(e2.context().value, "ten");
  EXPECT_NE(std::string(e2.what()).find("must be a number"), std::string::npos);
}

// What the audit of 2026-12-24 found misleading or silent: an empty value read as "a list or
// mapping"; refusals of lists and mappings that showed no value; an empty name taken for none; and
// 'continuous: false' without limits loaded as a continuous joint.
TEST(RobotFile, EmptyValuesListsAndContradictionsAreSaidAsWritten) {
  Error e = error_of(with_joint("{type: revolute, a: ~, alpha: 0, d: 0, theta: 0}"));
  EXPECT_EQ(std::string(e.what()), "bad.yaml:5: joint 2: field 'a': is empty: give it a value (value: (empty))");
  struct Shown {
    std::string text, field, value;
  };
  for (const Shown& c : std::vector<Shown>{
           {"name: r\nunits: {length: mm, angle: deg}\njoints:\n  - type: revolute\n    a:\n    alpha: 0\n    d: 0\n"
            "    theta: 0\n",
            "a", "(empty)"},
           {with_joint("{type: revolute, a: 0, alpha: 0, d: 0, theta: 0, limits: [-1, 0, 1]}"), "limits", "[-1, 0, 1]"},
           {"name: r\nunits: mm\njoints:\n  - {type: revolute, a: 0, alpha: 0, d: 0, theta: 0}\n", "units", "mm"},
           {"name: r\nunits: {length: mm, angle: deg}\nbase: {xyz: [0, 0]}\njoints:\n"
            "  - {type: revolute, a: 0, alpha: 0, d: 0, theta: 0}\n",
            "base.xyz", "[0, 0]"},
       }) {
    e = error_of(c.text);
    EXPECT_EQ(e.context().field, c.field) << c.text;
    EXPECT_EQ(e.context().value, c.value) << c.text;
  }
  e = error_of(with_joint("{name: '', type: revolute, a: 0, alpha: 0, d: 0, theta: 0}"));
  EXPECT_EQ(e.context().field, "name");
  EXPECT_NE(std::string(e.what()).find("is empty: give the joint a name, or drop 'name'"), std::string::npos);
  e = error_of(with_joint("{type: revolute, a: 0, alpha: 0, d: 0, theta: 0, continuous: false}"));
  EXPECT_EQ(e.context().field, "continuous");
  EXPECT_NE(std::string(e.what()).find("false needs 'limits: [lower, upper]'"), std::string::npos) << e.what();
  // With limits, 'continuous: false' says what they say.
  const Robot r = io::parse_robot_yaml(
      with_joint("{type: revolute, a: 0, alpha: 0, d: 0, theta: 0, continuous: false, limits: [-90, 90]}"), "ok.yaml");
  EXPECT_TRUE(r.joints()[1].limits.has_value());
}

// A duplicated name names the other joint, and says where a default name (j<k>) is involved: joint
// 2 without a name was blamed for the 'j2' joint 1 was given, with no hint.
TEST(RobotFile, DuplicatedNamesSayWhoseNameItIs) {
  const std::string two = "name: r\nunits: {length: mm, angle: deg}\njoints:\n";
  const auto joint = [](const std::string& extra) {
    return "  - {type: revolute, a: 0, alpha: 0, d: 0, theta: 0" + extra + "}\n";
  };
  Error e = error_of(two + joint(", name: j2") + joint(""));
  EXPECT_EQ(e.context().joint, 2);
  EXPECT_EQ(e.message(),
            "duplicated joint name: joint 2 has no name, and its default name is joint 1's; name one of them");
  e = error_of(two + joint("") + joint(", name: j1"));
  EXPECT_EQ(e.message(), "duplicated joint name: it is joint 1's default name (joint 1 has none); name one of them");
  e = error_of(two + joint(", name: elbow") + joint(", name: elbow"));
  EXPECT_EQ(e.context().line, 5);
  EXPECT_EQ(e.context().value, "elbow");
  EXPECT_EQ(e.message(), "duplicated joint name: joint 1 has it too");
}

TEST(RobotFile, NanAndInfinity) {
  for (const char* v : {".nan", ".inf", "-.inf", "nan"}) {
    const Error e = error_of(with_joint(std::string("{type: revolute, a: 0, alpha: ") + v + ", d: 0, theta: 0}"));
    EXPECT_EQ(e.context().field, "alpha") << v;
    EXPECT_EQ(e.context().value, v);
    EXPECT_NE(std::string(e.what()).find("finite"), std::string::npos);
  }
  const Error e = error_of(with_joint("{type: revolute, a: 1e300, alpha: 0, d: 0, theta: 0}"));
  EXPECT_EQ(e.context().field, "a");
  EXPECT_EQ(e.context().line, 5);
  EXPECT_NE(std::string(e.what()).find("beyond"), std::string::npos);
}

TEST(RobotFile, UnknownJointType) {
  const Error e = error_of(with_joint("{type: spherical, a: 0, alpha: 0, d: 0, theta: 0}"));
  EXPECT_EQ(e.context().field, "type");
  EXPECT_EQ(e.context().value, "spherical");
  EXPECT_EQ(e.context().joint, 2);
}

TEST(RobotFile, ReversedLimits) {
  const Error e = error_of(with_joint("{type: revolute, a: 0, alpha: 0, d: 0, theta: 0, limits: [90, -90]}"));
  EXPECT_EQ(e.context().field, "limits");
  EXPECT_EQ(e.context().value, "[90, -90]");
  EXPECT_NE(std::string(e.what()).find("lower limit is above"), std::string::npos);
}

TEST(RobotFile, EmptyChain) {
  const Error e = error_of("units: {length: mm, angle: deg}\njoints: []\n");
  EXPECT_EQ(e.context().field, "joints");
  EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos);
  EXPECT_THROW(RobotBuilder().build(), Error);
}

TEST(RobotFile, TooManyJoints) {
  std::string text = "units: {length: mm, angle: deg}\njoints:\n";
  for (int i = 0; i < 40; ++i) text += "  - {type: revolute, a: 1, alpha: 0, d: 0, theta: 0}\n";
  const Error e = error_of(text);
  EXPECT_NE(std::string(e.what()).find("too many joints"), std::string::npos);
}

TEST(RobotFile, UnknownKeysAreRejected) {
  const Error e = error_of(with_joint("{type: revolute, a: 0, alfa: 0, d: 0, theta: 0}"));
  EXPECT_EQ(e.context().field, "alfa");
  EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos);
  const Error top = error_of(std::string(kGood) + "colour: red\n");
  EXPECT_EQ(top.context().field, "colour");
  EXPECT_EQ(top.context().line, 6);
}

TEST(RobotFile, UnitsMustBeKnownAndPresent) {
  const Error e =
      error_of("units: {length: inch, angle: deg}\njoints:\n  - {type: revolute, a: 0, alpha: 0, d: 0, theta: 0}\n");
  EXPECT_EQ(e.context().field, "units.length");
  EXPECT_EQ(e.context().value, "inch");
  const Error e2 = error_of("joints:\n  - {type: revolute, a: 0, alpha: 0, d: 0, theta: 0}\n");
  EXPECT_EQ(e2.context().field, "units");
}

TEST(RobotFile, PrismaticCannotBeContinuousNorUnlimited) {
  const Error e = error_of(with_joint("{type: prismatic, a: 0, alpha: 0, d: 0, theta: 0, continuous: true}"));
  EXPECT_EQ(e.context().field, "continuous");
  const Error e2 = error_of(with_joint("{type: prismatic, a: 0, alpha: 0, d: 0, theta: 0}"));
  EXPECT_EQ(e2.context().field, "limits");
  EXPECT_EQ(e2.context().line, 5);
}

TEST(RobotFile, DuplicatedJointNames) {
  const Error e = error_of(
      "units: {length: mm, angle: deg}\njoints:\n  - {name: a, type: revolute, a: 0, alpha: 0, d: 0, theta: 0}\n"
      "  - {name: a, type: revolute, a: 0, alpha: 0, d: 0, theta: 0}\n");
  EXPECT_EQ(e.context().field, "name");
  EXPECT_EQ(e.context().joint, 2);
  EXPECT_EQ(e.context().line, 4);
}

// Found by an audit: bounds were checked in SI by the builder (1e5 deg named as 1745.3 rad), a name
// that is not valid UTF-8 broke the JSON output, and a second YAML document was dropped unread.
TEST(RobotFile, BoundsInTheFilesUnitsNamesInUtf8AndOneDocument) {
  Error e = error_of(with_joint("{type: revolute, a: 0, alpha: 0, d: 0, theta: 0, limits: [-1e5, 1e5]}"));
  EXPECT_EQ(e.context().field, "limits");
  EXPECT_EQ(e.context().value, "-1e5");
  EXPECT_NE(std::string(e.what()).find("is beyond 57295.8 deg (1000 rad) in absolute value"), std::string::npos)
      << e.what();
  e = error_of(with_joint("{type: revolute, a: 2e7, alpha: 0, d: 0, theta: 0}"));
  EXPECT_EQ(e.context().value, "2e7");
  EXPECT_NE(std::string(e.what()).find("is beyond 1e+07 mm (10000 m)"), std::string::npos) << e.what();
  // Just within: 1e7 mm is 1e4 m.
  EXPECT_NO_THROW((void)io::parse_robot_yaml(with_joint("{type: revolute, a: 1e7, alpha: 0, d: 0, theta: 0}"), "x"));

  e = error_of(
      "name: \"r\xff\"\nunits: {length: mm, angle: deg}\njoints:\n  - {type: revolute, a: 1, alpha: 0, d: 0, "
      "theta: 0}\n");
  EXPECT_EQ(e.context().field, "name");
  EXPECT_EQ(e.context().line, 1);
  EXPECT_EQ(e.context().value, "r\\xff");
  e = error_of(with_joint("{type: revolute, a: 0, alpha: 0, d: 0, theta: 0, name: \"\xc3\x28\"}"));
  EXPECT_EQ(e.context().field, "name");
  EXPECT_EQ(e.context().joint, 2);
  EXPECT_THROW(RobotBuilder().name("bad\xff").add_revolute({}).build(), Error);
  EXPECT_EQ(io::parse_robot_yaml(with_joint("{type: revolute, a: 0, alpha: 0, d: 0, theta: 0, name: \"\u00e9\"}"), "x")
                .joints()[1]
                .name,
            "\u00e9");

  e = error_of(std::string(kGood) + "---\n" + kGood);
  EXPECT_EQ(e.context().line, 6);  // the "---"
  EXPECT_NE(std::string(e.what()).find("a second YAML document starts here: a robot file holds one robot"),
            std::string::npos)
      << e.what();
}

TEST(RobotFile, FileErrorsNameTheFile) {
  const std::string path = ::testing::TempDir() + "/dhik_bad_robot.yaml";
  {
    std::ofstream out(path);
    out << with_joint("{type: revolute, a: 0, alpha: 0, d: 0}");
  }
  try {
    (void)io::load_robot(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.context().file, path);
    EXPECT_NE(std::string(e.what()).find(path + ":5: joint 2: field 'theta': missing field"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)io::load_robot("/no/such/robot.yaml"), Error);
  EXPECT_THROW((void)io::load_robot("not_a_robot_name"), Error);
}

TEST(RobotFile, OddButLegitimateRobotsWork) {
  // One joint; zero-length links; every axis parallel; prismatic only; 32 joints.
  EXPECT_EQ(io::parse_robot_yaml(
                "units: {length: m, angle: rad}\njoints:\n  - {type: revolute, a: 0, alpha: 0, d: 0, theta: 0}\n")
                .dof(),
            1u);
  std::string planar = "units: {length: m, angle: rad}\njoints:\n";
  for (int i = 0; i < 32; ++i) planar += "  - {type: revolute, a: 0.1, alpha: 0, d: 0, theta: 0}\n";
  EXPECT_EQ(io::parse_robot_yaml(planar).dof(), 32u);
  const Robot cart = io::parse_robot_yaml(
      "units: {length: m, angle: deg}\njoints:\n"
      "  - {type: prismatic, a: 0, alpha: -90, d: 0, theta: 0, limits: [0, 1]}\n"
      "  - {type: prismatic, a: 0, alpha: -90, d: 0, theta: -90, limits: [0, 1]}\n"
      "  - {type: prismatic, a: 0, alpha: 0, d: 0, theta: 0, limits: [0, 1]}\n");
  EXPECT_EQ(cart.dof(), 3u);
  const Transform t = fk(cart, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_TRUE(t.translation().allFinite());
}

// Values that read as written in the other angle unit load (they are valid), and unit_notes names
// each (audit: degrees in a file in rad loaded silently, [-170, 170] as 27 turns).
TEST(RobotFile, ValuesInTheOtherAngleUnitAreNoted) {
  auto notes = [](const std::string& units, const std::string& rows) {
    return io::unit_notes(io::parse_robot_yaml("units: {length: m, angle: " + units + "}\njoints:\n" + rows));
  };
  const std::vector<std::string> rad =
      notes("rad",
            "  - {name: base, type: revolute, a: 0, alpha: 90, d: 0.3, theta: 0, limits: [-170, 170]}\n"
            "  - {type: revolute, a: 0.4, alpha: 0, d: 0, theta: 0, limits: [-2.9, 2.9]}\n"
            "  - {type: revolute, a: 0.4, alpha: 0, d: 0, theta: -6.3, limits: [-12.5, 12.5]}\n");
  ASSERT_EQ(rad.size(), 3u);
  EXPECT_EQ(rad[0],
            "joint 1 (base): alpha = 90 rad is more than a turn: if it is in degrees, the file's units.angle "
            "should be deg");
  EXPECT_EQ(rad[1],
            "joint 1 (base): limits [-170, 170] rad reach 27.1 turns: if they are in degrees, the file's "
            "units.angle should be deg");
  EXPECT_EQ(rad[2].rfind("joint 3 (j3): theta = -6.3 rad is more than a turn", 0), 0u) << rad[2];
  // Two turns of limits (12.5 rad) and a turn of offset (6.28) are real robots' (UR: +-360 deg).
  EXPECT_TRUE(
      notes("rad", "  - {type: revolute, a: 0, alpha: 1.5708, d: 0.3, theta: 6.28, limits: [-12.5, 12.5]}\n").empty());
  const std::vector<std::string> deg =
      notes("deg",
            "  - {type: revolute, a: 0, alpha: 1.5708, d: 0.3, theta: 0, limits: [-3.14, 3.14]}\n"
            "  - {type: revolute, a: 0.4, alpha: -3.14159, d: 0, theta: 0, limits: [-2.9, 2.9]}\n");
  ASSERT_EQ(deg.size(), 3u);
  EXPECT_EQ(deg[0],
            "joint 1 (j1): alpha = 1.5708 deg is a multiple of pi/2 as a number of degrees: if it is in "
            "radians, the file's units.angle should be rad");
  EXPECT_EQ(deg[1].rfind("joint 2 (j2): alpha = -3.14159 deg is a multiple of pi/2", 0), 0u) << deg[1];
  EXPECT_EQ(deg[2],
            "every revolute joint's limits lie within +-6.283 deg (2 pi as a number of degrees): if they are "
            "in radians, the file's units.angle should be rad");
  // Rounded values count as what they round (audit): 3.14 deg is pi; 12.5664 rad (720 deg) and an
  // offset of -6.2832 rad are two turns and one, and one wrist of +-5 deg on a gantry is a robot.
  EXPECT_EQ(notes("deg", "  - {type: revolute, a: 0, alpha: 3.14, d: 0.3, theta: 0, limits: [-90, 90]}\n").size(), 1u);
  EXPECT_TRUE(
      notes("rad", "  - {type: revolute, a: 0, alpha: 0, d: 0.3, theta: -6.2832, limits: [-12.5664, 12.5664]}\n")
          .empty());
  EXPECT_TRUE(notes("deg",
                    "  - {type: prismatic, a: 0, alpha: -90, d: 0, theta: 0, limits: [0, 1]}\n"
                    "  - {type: revolute, a: 0, alpha: 0, d: 0.1, theta: 0, limits: [-5, 5]}\n")
                  .empty());
  // 1.5 deg or 90 deg twists, and one joint with a wide range, are no such values.
  EXPECT_TRUE(notes("deg",
                    "  - {type: revolute, a: 0, alpha: 1.5, d: 0.3, theta: 90, limits: [-3, 3]}\n"
                    "  - {type: revolute, a: 0, alpha: 90, d: 0.3, theta: 0, limits: [-170, 170]}\n")
                  .empty());
}

TEST(RobotFile, EveryBuiltInParsesAndNamesItsSource) {
  for (const auto& name : io::builtin_robot_names()) {
    const Robot r = io::load_robot(name);
    EXPECT_EQ(r.name(), name);
    EXPECT_FALSE(r.source().empty()) << name;
    EXPECT_EQ(r.units().length, LengthUnit::mm) << name;
    EXPECT_EQ(r.units().angle, AngleUnit::deg) << name;
  }
  EXPECT_EQ(io::load_robot("iiwa7").dof(), 7u);
  for (const auto& name : io::builtin_robot_names()) {
    EXPECT_TRUE(io::unit_notes(io::load_robot(name)).empty()) << name;
  }
  EXPECT_EQ(io::load_robot("stanford").joint(2).type, JointType::prismatic);
  EXPECT_EQ(io::load_robot("panda").convention(), DhConvention::modified);
}

TEST(RobotBuilder, ErrorsNameJointFieldAndValue) {
  RobotBuilder b;
  b.add_revolute({0.1, 0, 0, 0});
  b.add_revolute({0, std::nan(""), 0, 0});
  try {
    (void)b.build();
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.context().joint, 2);
    EXPECT_EQ(e.context().field, "alpha");
    EXPECT_EQ(e.context().value, "nan");
  }
  Transform skew = Transform::Identity();
  skew.linear()(0, 1) = 0.5;
  EXPECT_THROW(RobotBuilder().add_revolute({}).tool(skew).build(), Error);
}
