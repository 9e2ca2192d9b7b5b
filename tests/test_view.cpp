// The 3D view's data: configuration files in (any CSV with q1..qn), and the JSON the page reads.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "dhik/dhik.hpp"
#include "test_support.hpp"

namespace dhik {
namespace {

using test::error_message;

TEST(ConfigurationsCsv, ReadsQColumnsInTheRobotsUnitsBesideAnyOthers) {
  const Robot r = io::load_robot("scara");  // revolute (deg) and prismatic (mm) joints
  const std::string text =
      "# from a planner\n"
      "time,label,q4,q1,extra,q2,q3\n"
      "0,start,10,90,x,-45,100\n"
      "\n"
      "0.5,end,0,0,y,0,0\n";
  const view::ConfigurationTable t = view::parse_configurations_csv(text, "c.csv", r);
  EXPECT_EQ(t.time_label, "time");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0].label, "start");
  EXPECT_EQ(t.rows[0].line, 3);
  EXPECT_DOUBLE_EQ(t.rows[1].time, 0.5);
  const Eigen::VectorXd want = io::from_robot_units(r, Eigen::Vector4d(90, -45, 100, 10));
  EXPECT_TRUE(t.rows[0].q.isApprox(want, 1e-15)) << t.rows[0].q.transpose();
  EXPECT_NEAR(t.rows[0].q[2], 0.1, 1e-15) << "100 mm";
}

TEST(ConfigurationsCsv, ReadsResultsFilesAndSkipsTheirUnreadableRows) {
  const Robot r = io::load_robot("scara");
  const std::string text =
      "line,status,iterations,position_error,orientation_error,time_us,q1,q2,q3,q4\n"
      "2,converged,5,1e-7,1e-7,3.0,10,20,30,40\n"
      "3,invalid_input,,,,,,,,\n"
      "4,unreachable,50,1,1,9.0,1,2,3,4\n";
  const view::ConfigurationTable t = view::parse_configurations_csv(text, "r.csv", r);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0].label, "row 1 (converged)");
  EXPECT_EQ(t.rows[1].label, "row 3 (unreachable)");
  EXPECT_EQ(t.skipped_lines, std::vector<int>{3});
  EXPECT_EQ(t.time_label, "row");
  EXPECT_DOUBLE_EQ(t.rows[1].time, 3);
}

TEST(ConfigurationsCsv, BadFilesSayWhereAndWhat) {
  const Robot r = io::load_robot("puma560");
  const auto fails = [&](const std::string& text) {
    return error_message([&] { view::parse_configurations_csv(text, "c.csv", r); });
  };
  EXPECT_EQ(fails(""), "c.csv: field 'header': the file is empty: it needs a header row with q1..qn (value: (none))");
  EXPECT_EQ(fails("q1,q2,q3,q4,q5,q6\n"), "c.csv: field 'rows': the file has no configuration rows (value: (none))");
  EXPECT_EQ(fails("q1,q2,q3,q4,q5\n1,2,3,4,5\n"),
            "c.csv:1: field 'header': no column q6: the header needs q1 to q6, one per joint of puma560, in its units "
            "(value: q1,q2,q3,q4,q5)");
  EXPECT_EQ(fails("q1,q2,q3,q4,q5,q6,q7\n"),
            "c.csv:1: field 'header': puma560 has 6 joints: the columns are q1 to q6 (value: q7)");
  EXPECT_EQ(fails("q0,q1,q2,q3,q4,q5,q6\n"),
            "c.csv:1: field 'header': puma560 has 6 joints: the columns are q1 to q6 (value: q0)");
  // A long joint number is a joint too (q1000000 was taken for a label column, and ignored).
  EXPECT_EQ(fails("q1,q2,q3,q4,q5,q6,q1000000\n"),
            "c.csv:1: field 'header': puma560 has 6 joints: the columns are q1 to q6 (value: q1000000)");
  EXPECT_EQ(fails("q1,q2,q3,q4,q5,q6,q2\n"), "c.csv:1: field 'header': this column is given twice (value: q2)");
  EXPECT_EQ(fails("q1,q2,q3,q4,q5,q6\n1,2,3,4,5,6\n1,2,3\n"),
            "c.csv:3: field 'row': expected 6 values, as in the header (value: 3 values)");
  EXPECT_EQ(fails("q1,q2,q3,q4,q5,q6\n1,2,x,4,5,6\n"), "c.csv:2: field 'q3': not a number (value: x)");
  EXPECT_EQ(fails("q1,q2,q3,q4,q5,q6\n1,2,,4,5,6\n"), "c.csv:2: field 'q3': not a number (value: (empty))");
  EXPECT_EQ(fails("q1,q2,q3,q4,q5,q6\n1,2,3,4,5,nan\n"), "c.csv:2: field 'q6': must be finite (value: nan)");
  EXPECT_EQ(fails("t,q1,q2,q3,q4,q5,q6\nsoon,1,2,3,4,5,6\n"), "c.csv:2: field 't': not a number (value: soon)");
  EXPECT_EQ(error_message([&] { view::load_configurations_csv("/nonexistent.csv", r); }),
            "/nonexistent.csv: cannot open the path file (configurations, q1..qn)");
}

// Quoted cells, as spreadsheets and pandas write a label holding a comma (it was split in two, and
// the row refused as one value too long); a quote inside one is doubled. A quote that is not closed
// on its line, or text after the closing quote, is refused naming the line and the cell.
TEST(ConfigurationsCsv, QuotedCellsHoldCommasAndQuotes) {
  const Robot r = io::load_robot("puma560");
  const view::ConfigurationTable t = view::parse_configurations_csv(
      "label,q1,q2,q3,q4,q5,q6\n"
      "\"elbow up, flip\",1,2,3,4,5,6\n"
      " \"the \"\"far\"\" one\" ,\"7\",8,9,10,11,12\n"
      "plain,0,0,0,0,0,0\n",
      "c.csv", r);
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[0].label, "elbow up, flip");
  EXPECT_EQ(t.rows[1].label, "the \"far\" one");
  EXPECT_NEAR(t.rows[1].q[0], 7 * std::numbers::pi / 180, 1e-15) << "a quoted number";
  EXPECT_EQ(t.rows[2].label, "plain");
  const auto fails = [&](const std::string& row) {
    return error_message([&] { view::parse_configurations_csv("label,q1,q2,q3,q4,q5,q6\n" + row, "c.csv", r); });
  };
  EXPECT_EQ(fails("\"open,1,2,3,4,5,6\n"),
            "c.csv:2: field 'cell': a quoted cell must end on its line (its closing quote is missing) (value: "
            "\"open,1,2,3,4,5,6)");
  EXPECT_EQ(fails("\"a\"b,1,2,3,4,5,6\n"),
            "c.csv:2: field 'cell': a quoted cell's closing quote must be followed by a comma or the line's end "
            "(value: \"a\"b,1,2,3,4,5,6)");
  // A quote inside an unquoted cell is text, as before.
  EXPECT_EQ(view::parse_configurations_csv("label,q1,q2,q3,q4,q5,q6\n6\" pipe,0,0,0,0,0,0\n", "c.csv", r).rows[0].label,
            "6\" pipe");
}

// An empty time cell is no time: configurations need none (it was refused as "not a number"), a
// path refuses it, naming the line.
TEST(ConfigurationsCsv, AnEmptyTimeIsNoTime) {
  const Robot r = io::load_robot("puma560");
  const std::string text =
      "time,q1,q2,q3,q4,q5,q6\n"
      "0,0,0,0,0,0,0\n"
      ",1,0,0,0,0,0\n";
  const view::ConfigurationTable t = view::parse_configurations_csv(text, "c.csv", r);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(t.rows[0].time, 0);
  EXPECT_TRUE(std::isnan(t.rows[1].time));
  EXPECT_EQ(error_message([&] { view::parse_path_csv(text, "p.csv", r); }),
            "p.csv:3: field 'time': a path's rows each need their time (configurations need none) (value: (empty))");
  EXPECT_EQ(
      error_message([&] { view::parse_configurations_csv("time,q1,q2,q3,q4,q5,q6\nx,0,0,0,0,0,0\n", "c.csv", r); }),
      "c.csv:2: field 'time': not a number (value: x)");
}

// A path runs forward: a row timed before the one above it is refused with the file, the line, the
// time column and the value (dhik view took it). Equal times and configurations in any order are
// taken.
TEST(ConfigurationsCsv, APathsTimesMustNotGoBack) {
  const Robot r = io::load_robot("puma560");
  const std::string backwards =
      "time,q1,q2,q3,q4,q5,q6\n"
      "0,0,0,0,0,0,0\n"
      "# a comment\n"
      "0.5,1,0,0,0,0,0\n"
      "0.25,2,0,0,0,0,0\n";
  EXPECT_EQ(error_message([&] { view::parse_path_csv(backwards, "p.csv", r); }),
            "p.csv:5: field 'time': the path goes back in time: the row above (line 4) is at 0.5; a path's times "
            "must not decrease (value: 0.25)");
  EXPECT_EQ(
      error_message([&] { view::parse_path_csv("t,q1,q2,q3,q4,q5,q6\n3,0,0,0,0,0,0\n-1,0,0,0,0,0,0\n", "p.csv", r); }),
      "p.csv:3: field 't': the path goes back in time: the row above (line 2) is at 3; a path's times must "
      "not decrease (value: -1)");
  EXPECT_EQ(view::parse_configurations_csv(backwards, "c.csv", r).rows.size(), 3u);  // configurations: any order
  const view::ConfigurationTable still =
      view::parse_path_csv("time,q1,q2,q3,q4,q5,q6\n0,0,0,0,0,0,0\n0,1,0,0,0,0,0\n2,1,0,0,0,0,0\n", "p.csv", r);
  ASSERT_EQ(still.rows.size(), 3u);
  EXPECT_DOUBLE_EQ(still.rows[2].time, 2);
  // scene_json refuses such a path too, naming the step.
  view::Scene scene;
  scene.path = {{"a", Eigen::VectorXd::Zero(6), 1.0, 0}, {"b", Eigen::VectorXd::Zero(6), 0.5, 0}};
  EXPECT_EQ(error_message([&] { view::scene_json(r, scene); }),
            "field 'path time': goes back in time: 0.5 comes after a at 1 (value: b)");
}

TEST(SceneJson, HoldsTheRobotTheConfigurationsAndTheTargetInSi) {
  const Robot r = io::load_robot("panda");
  view::Scene scene;
  scene.title = "t";
  const Eigen::VectorXd q = test::deg({10, 20, 30, -40, 50, 60, 70});
  scene.configurations.push_back({"a", q, 0, 0});
  scene.path = {{"row 1", q, 0.0, 2}, {"row 2", 2 * q, 0.1, 3}};
  scene.path_time_label = "time";
  scene.target = fk(r, q);
  scene.target_label = "--pose";
  const auto doc = nlohmann::json::parse(view::scene_json(r, scene));
  EXPECT_EQ(doc["format"], "dhik-view");
  EXPECT_EQ(doc["version"], 1);
  EXPECT_EQ(doc["robot"]["convention"], "modified");
  EXPECT_EQ(doc["robot"]["units"]["length"], "mm");
  ASSERT_EQ(doc["robot"]["joints"].size(), 7u);
  EXPECT_DOUBLE_EQ(doc["robot"]["joints"][0]["d"].get<double>(), 0.333);
  EXPECT_DOUBLE_EQ(doc["robot"]["joints"][3]["limits"][0].get<double>(), r.joint(3).limits->lower);
  EXPECT_DOUBLE_EQ(doc["robot"]["tool"][11].get<double>(), 0.107) << "row-major: the z translation is element 11";
  ASSERT_EQ(doc["configurations"].size(), 1u);
  EXPECT_DOUBLE_EQ(doc["configurations"][0]["q"][6].get<double>(), q[6]);
  EXPECT_EQ(doc["configurations"][0]["within_limits"], true);
  EXPECT_EQ(doc["path"]["q"].size(), 2u);
  EXPECT_DOUBLE_EQ(doc["path"]["times"][1].get<double>(), 0.1);
  const Transform t = fk(r, q);
  EXPECT_DOUBLE_EQ(doc["target"]["matrix"][3].get<double>(), t.translation().x());
  EXPECT_DOUBLE_EQ(doc["target"]["matrix"][4].get<double>(), t.linear()(1, 0));
}

TEST(SceneJson, ShowsHomeWhenGivenNothingAndEscapesEveryAngleBracket) {
  RobotBuilder b;
  b.name("</script><!--").units({LengthUnit::mm, AngleUnit::deg});
  b.add_revolute({0.3, 0, 0.1, 0}, JointLimits{0.1, 1.0});  // 0 is outside: home is the middle, 0.55
  b.add_revolute({0.2, 0, 0, 0});                           // continuous: home is 0
  const Robot r = b.build();
  const std::string json = view::scene_json(r, {});
  EXPECT_EQ(json.find('<'), std::string::npos) << json;
  const auto doc = nlohmann::json::parse(json);
  EXPECT_EQ(doc["robot"]["name"], "</script><!--");
  EXPECT_EQ(doc["title"], "</script><!--");
  ASSERT_EQ(doc["configurations"].size(), 1u);
  EXPECT_EQ(doc["configurations"][0]["label"], "home");
  EXPECT_DOUBLE_EQ(doc["configurations"][0]["q"][0].get<double>(), 0.55);
  EXPECT_DOUBLE_EQ(doc["configurations"][0]["q"][1].get<double>(), 0.0);
  EXPECT_TRUE(doc["path"].is_null());
  EXPECT_TRUE(doc["target"].is_null());
}

TEST(SceneJson, RefusesConfigurationsOfTheWrongSize) {
  const Robot r = io::load_robot("puma560");
  view::Scene scene;
  scene.configurations.push_back({"short", Eigen::VectorXd::Zero(3), 0, 0});
  EXPECT_EQ(error_message([&] { view::scene_json(r, scene); }),
            "field 'configuration': has 3 joint values, puma560 has 6 joints (value: short)");
  scene.configurations[0].q = Eigen::VectorXd::Constant(6, NAN);
  EXPECT_EQ(error_message([&] { view::scene_json(r, scene); }),
            "field 'configuration': has a joint value that is not finite (value: short)");
}

}  // namespace
}  // namespace dhik
