#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_support.hpp"

using namespace dhik;

TEST(Targets, ReadsAbcAndQuaternionRowsInRobotUnits) {
  const Robot r = io::load_robot("puma560");
  const auto rows = io::parse_targets_csv("x,y,z,A,B,C\n450,200,200,0,60,-30\n", "t.csv", r);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_TRUE(rows[0].request.target.translation().isApprox(Eigen::Vector3d(0.45, 0.2, 0.2), 1e-15));
  EXPECT_TRUE(rows[0].request.target.linear().isApprox(rotation_from_abc(0, M_PI / 3, -M_PI / 6), 1e-14));
  EXPECT_EQ(rows[0].line, 2);
  const auto q = io::parse_targets_csv("# comment\nx,y,z,qw,qx,qy,qz\n\n1,2,3,0.7071,0.7071,0,0\n", "t.csv", r);
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q[0].line, 4);
  EXPECT_TRUE(q[0].request.target.linear().isApprox(rotation_from_abc(0, 0, M_PI / 2), 1e-4));  // normalised
}

TEST(Targets, SeedColumns) {
  const Robot r = io::load_robot("scara");
  const auto rows = io::parse_targets_csv("x,y,z,A,B,C,q1,q2,q3,q4\n500,300,-150,-85,0,180,10,20,30,40\n", "t.csv", r);
  ASSERT_EQ(rows[0].request.start.size(), 4);
  EXPECT_NEAR(rows[0].request.start[2], 0.03, 1e-15);  // prismatic: mm -> m
  EXPECT_NEAR(rows[0].request.start[0], 10 * M_PI / 180, 1e-15);
}

TEST(Targets, ErrorsNameFileLineColumnAndValue) {
  const Robot r = io::load_robot("puma560");
  auto error = [&](const std::string& text) -> Error {
    try {
      (void)io::parse_targets_csv(text, "t.csv", r);
    } catch (const Error& e) {
      return e;
    }
    ADD_FAILURE() << text;
    return Error({}, "");
  };
  Error e = error("x,y,z,A,B,C\n1,2,3,4,5,6\n1,2,abc,4,5,6\n");
  EXPECT_EQ(e.context().line, 3);
  EXPECT_EQ(e.context().field, "z");
  EXPECT_EQ(e.context().value, "abc");
  e = error("x,y,z,A,B,C\n1,2,3,nan,5,6\n");
  EXPECT_EQ(e.context().field, "A");
  e = error("x,y,z,A,B,C\n1,2,3,inf,5,6\n");
  EXPECT_EQ(e.context().field, "A");
  e = error("x,y,z,A,B,C\n1,2,3,4,5\n");
  EXPECT_NE(std::string(e.what()).find("expected 6 values"), std::string::npos);
  e = error("x,y,z,qw,qx,qy,qz\n1,2,3,1,1,1,1\n");
  EXPECT_NE(std::string(e.what()).find("not a unit quaternion"), std::string::npos);
  e = error("x,y,z,A,B,C,q1,q2\n1,2,3,4,5,6,1,2\n");
  EXPECT_EQ(e.context().field, "header");
  EXPECT_NE(std::string(e.what()).find("exactly 6 columns"), std::string::npos);
  e = error("a,b,c\n");
  EXPECT_EQ(e.context().line, 1);
  e = error("");
  EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos);
}

TEST(Targets, KeepGoingReportsBadRowsAndReadsTheRest) {
  const Robot r = io::load_robot("puma560");
  const auto rows =
      io::parse_targets_csv("x,y,z,A,B,C\n450,200,200,0,60,-30\nbad\n150,200,250,60,-45,0\n", "t.csv", r, true);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_TRUE(rows[0].error.empty());
  EXPECT_FALSE(rows[1].error.empty());
  EXPECT_EQ(rows[1].line, 3);
  EXPECT_TRUE(rows[2].error.empty());
  std::vector<IkResult> results(3);
  results[0] = LmSolver().solve(r, rows[0].request);
  results[2] = LmSolver().solve(r, rows[2].request);
  const std::string csv = io::results_csv(r, rows, results);
  EXPECT_NE(csv.find("line,status,iterations,position_error,orientation_error,time_us,q1,q2,q3,q4,q5,q6\n"),
            std::string::npos);
  EXPECT_NE(csv.find("\n3,invalid_input,"), std::string::npos);
  EXPECT_NE(csv.find("\n2,converged,"), std::string::npos);
  const std::string json = io::results_json(r, rows, results);
  EXPECT_NE(json.find("\"invalid_input\""), std::string::npos);
}

TEST(Batch, ResultsInInputOrderOnEveryThreadCount) {
  const Robot r = io::load_robot("ur5");
  Rng rng(12);
  std::vector<IkRequest> reqs(200);
  for (std::size_t i = 0; i < reqs.size(); ++i) {
    Eigen::VectorXd q;
    random_configuration(r, rng, q);
    reqs[i].target = fk(r, q);
    reqs[i].random_seed = i;
    reqs[i].time_budget_s = 0;
    reqs[i].max_iterations = 20000;
  }
  const LmSolver solver;
  BatchOptions one, two;
  one.threads = 1;
  two.threads = 2;
  std::size_t last_progress = 0;
  two.progress = [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, reqs.size());
    last_progress = done;
  };
  const auto a = solve_batch(solver, r, reqs, one);
  const auto b = solve_batch(solver, r, reqs, two);
  ASSERT_EQ(a.size(), reqs.size());
  EXPECT_EQ(last_progress, reqs.size());
  for (std::size_t i = 0; i < reqs.size(); ++i) {
    EXPECT_TRUE(a[i].ok());
    EXPECT_EQ(a[i].q, b[i].q) << i;
    EXPECT_LE(pose_error(reqs[i].target, fk(r, b[i].q)).position, 1e-6);
  }
}

TEST(Io, AtomicWriteReplacesWholeOrNothing) {
  const std::string path = ::testing::TempDir() + "/dhik_atomic.txt";
  io::write_file_atomically(path, "first");
  io::write_file_atomically(path, "second");
  std::ifstream in(path);
  std::string s;
  std::getline(in, s);
  EXPECT_EQ(s, "second");
  EXPECT_THROW(io::write_file_atomically("/no/such/dir/out.csv", "x"), Error);
  for (const auto& entry : std::filesystem::directory_iterator(::testing::TempDir()))
    EXPECT_EQ(entry.path().string().find("dhik_atomic.txt.tmp"), std::string::npos);
}
