// The seed paper's two methods on its own Table II(c) case, from home (q = 0).
#include <dhik/dhik.hpp>
#include <iostream>

int main() {
  const dhik::Robot puma = dhik::io::load_robot("puma560");
  dhik::Vector6 x;  // the paper's pose vector, in the robot's units (mm, deg)
  x << 450, 200, 200, 0, 60, -30;
  dhik::IkRequest request;
  request.target = dhik::transform_from_pose_vector(x, puma.units());
  request.time_budget_s = 0;
  request.max_iterations = 5000;

  dhik::PaperOptions paper;
  paper.pose_vector_tolerance = 1.0;  // the paper's eps_r, about 1 mm
  dhik::ParallelOptions parallel;
  parallel.paper = paper;  // m = 16 noisy Jacobians per step
  const dhik::IkResult single = dhik::JacobianSolver(paper).solve(puma, request);
  const dhik::IkResult multi = dhik::ParallelSolver(parallel).solve(puma, request);
  std::cout << "Algorithm 1: " << dhik::to_string(single.status) << " in " << single.iterations << " iterations, "
            << single.position_error * 1e3 << " mm\n"
            << "Algorithm 2: " << dhik::to_string(multi.status) << " in " << multi.iterations << " iterations, "
            << multi.position_error * 1e3 << " mm\n";
  return single.ok() && multi.ok() ? 0 : 1;
}
