#pragma once
// Shared by the benchmark programs: the machine's name, percentiles, the robot list option.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace dhik::bench {

/// The CPU's model name from /proc/cpuinfo, or "unknown".
inline std::string cpu_model() {
  FILE* f = std::fopen("/proc/cpuinfo", "r");
  if (!f) return "unknown";
  char line[512];
  std::string model = "unknown";
  while (std::fgets(line, sizeof line, f)) {
    if (std::strncmp(line, "model name", 10) != 0) continue;
    if (const char* colon = std::strchr(line, ':')) {
      model = colon + 1;
      model.erase(0, model.find_first_not_of(" \t"));
      while (!model.empty() && (model.back() == '\n' || model.back() == ' ')) model.pop_back();
    }
    break;
  }
  std::fclose(f);
  return model;
}

/// Nearest-rank percentile of a sorted vector, p in [0, 1].
inline double percentile_sorted(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const double rank = p * static_cast<double>(sorted.size() - 1);
  return sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(rank + 0.5))];
}
inline double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return percentile_sorted(v, p);
}

/// The robots of the IK protocol (issue 4), as a comma-separated option.
inline void add_robots_option(CLI::App& app, std::vector<std::string>& robots) {
  robots = {"puma560", "ur5", "iiwa7", "panda", "stanford"};
  app.add_option("--robots", robots, "Robots, comma-separated")->delimiter(',');
}

}  // namespace dhik::bench
