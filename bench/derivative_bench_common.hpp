// What the derivative benchmarks (objective_bench and ab/ab_bench) share: the evaluation point
// and the command-line flags they read before Google Benchmark sees the rest.
#pragma once

#include <array>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

namespace isac_bench {

// A smooth loop from the base out past the user and back, inside the area:
//   s(theta) = (100 + 375 (1 - cos theta) + 190 sin theta, 100 + 800 sin(theta / 2)),
// theta_i = 2 pi i / N, in m. Below Vmax at N = 80; hovering points spread around the loop.
inline std::vector<std::array<double, 2>> loop_path(int n) {
  std::vector<std::array<double, 2>> path;
  for (int i = 1; i <= n; ++i) {
    const double t = 2.0 * M_PI * i / n;
    path.push_back({100.0 + 375.0 * (1.0 - std::cos(t)) + 190.0 * std::sin(t),
                    100.0 + 800.0 * std::sin(t / 2.0)});
  }
  return path;
}

// --profile=<name> and --profile_iterations=K (our own flags: Google Benchmark rejects unknown
// ones); `rest` keeps every other argument, argv[0] included, for benchmark::Initialize.
struct ProfileFlags {
  std::string profile;
  long iterations = 1;
  std::vector<char*> rest;

  ProfileFlags(int argc, char** argv) {
    for (int i = 0; i < argc; ++i) {
      const std::string a = argv[i];
      if (a.rfind("--profile=", 0) == 0) {
        profile = a.substr(10);
      } else if (a.rfind("--profile_iterations=", 0) == 0) {
        iterations = std::atol(a.c_str() + 21);
      } else {
        rest.push_back(argv[i]);
      }
    }
  }
};

}  // namespace isac_bench
