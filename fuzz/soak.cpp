// Soak: many LM solves in one process, watching the resident set size for growth (a leak, or a
// cache that never stops growing). Alternates puma560 and iiwa7, random reachable targets, the
// default request (5 ms budget); every 10th solve goes through the allocating Solver::solve(robot,
// request) overload, the others reuse one IkWorkspace per robot. Prints VmRSS from /proc/self/status
// at 0, 100k, 500k and the last solve, and exits 1 when RSS grew by more than --max-growth-kb.
//
//   soak [solves (default 1000000)] [--max-growth-kb N (default 4096)]
//
// Build (Release, against a build directory's libdhik.a), e.g.:
//   g++ -std=c++20 -O2 -I include -isystem /usr/include/eigen3 fuzz/soak.cpp
//       build-hostile/src/libdhik.a -lyaml-cpp -lfmt -pthread -o build-hostile/soak

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "dhik/dhik.hpp"

namespace {

long vm_rss_kb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  long total = 1000000;
  long max_growth_kb = 4096;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--max-growth-kb") == 0 && i + 1 < argc)
      max_growth_kb = std::atol(argv[++i]);
    else
      total = std::atol(argv[i]);
  }
  const dhik::Robot robots[2] = {dhik::io::load_robot("puma560"), dhik::io::load_robot("iiwa7")};
  dhik::IkWorkspace spaces[2] = {dhik::IkWorkspace(robots[0]), dhik::IkWorkspace(robots[1])};
  const dhik::LmSolver lm;
  dhik::Rng rng(2026);
  dhik::JointVector q;

  long converged = 0, other = 0;
  const long rss0 = vm_rss_kb();
  long rss_after_first = rss0;
  std::printf("%10s %10s %12s %10s\n", "solves", "VmRSS_kB", "converged", "seconds");
  std::printf("%10d %10ld %12d %10.1f\n", 0, rss0, 0, 0.0);
  const auto start = std::chrono::steady_clock::now();
  for (long k = 1; k <= total; ++k) {
    const int r = static_cast<int>(k & 1);
    dhik::random_configuration(robots[r], rng, q);
    dhik::IkRequest req;
    req.target = dhik::fk(robots[r], q);
    req.random_seed = static_cast<std::uint64_t>(k);
    const dhik::IkResult res = (k % 10 == 0) ? lm.solve(robots[r], req) : lm.solve(robots[r], req, spaces[r]);
    if (res.ok())
      ++converged;
    else
      ++other;
    if (k == 1000) rss_after_first = vm_rss_kb();  // after warm-up: first-touch of the allocator's pages
    if (k == 100000 || k == 500000 || k == total) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::printf("%10ld %10ld %12ld %10.1f\n", k, vm_rss_kb(), converged, s);
      std::fflush(stdout);
    }
  }
  const long growth = vm_rss_kb() - rss_after_first;
  std::printf("not converged: %ld; RSS growth after the first 1000 solves: %ld kB (limit %ld)\n", other, growth,
              max_growth_kb);
  return growth > max_growth_kb ? 1 : 0;
}
