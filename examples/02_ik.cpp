// One inverse-kinematics solve with the default solver, allocation-free once the workspace exists.
#include <dhik/dhik.hpp>
#include <iostream>

int main() {
  const dhik::Robot robot = dhik::io::load_robot("iiwa7");
  const dhik::LmSolver solver;         // const, thread-safe, keeps no state between calls
  dhik::IkWorkspace workspace(robot);  // all buffers; one per thread, reused

  dhik::IkRequest request;
  request.target = dhik::transform_from_xyz_abc({0.4, 0.2, 0.6}, {0.0, M_PI / 2, 0.0});
  request.position_tolerance = 1e-6;     // m
  request.orientation_tolerance = 1e-6;  // rad
  request.time_budget_s = 0;             // no wall-clock limit here (a 1 kHz loop would give 5e-4)...
  request.max_iterations = 100000;       // ...an iteration budget instead, the same on any machine
  request.random_seed = 42;              // restarts are reproducible

  const dhik::IkResult result = solver.solve(robot, request, workspace);
  std::cout << "status " << dhik::to_string(result.status) << ", " << result.iterations << " iterations, "
            << result.position_error << " m, " << result.orientation_error << " rad, " << result.time_us << " us\n"
            << "q = " << result.q.transpose() << " rad\n";
  return result.ok() ? 0 : 1;
}
