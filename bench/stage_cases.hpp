// The cases of the stage-solve benchmarks (bench/stage_solve_bench.cpp and
// bench/ab/ab_stage_bench.cpp): every case is a stage problem (MultiUavStage, one UAV) plus the
// scenario it belongs to and, for the A/B harness (which rebuilds the stage in an older
// version's terms), the waypoints and hovering points flown before it.
//  - "first":   stage 1 from the base on the default scenario, N = --sizes, eta = 0, 0.5, 1,
//               budgets 1.1 E_min(N) (tight) and 1.6 E_min(N).
//  - "mission": every stage of greedy missions (design.horizon = "stage") flown with `sca` on the
//               default scenario at E_tot = 10, 20 and 35 kJ, approaches tradeoff (eta 0.8),
//               comm-only and sensing-only, seeds 1..--seeds: late, energy-tight stages included.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "isac/estimation/mission.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/propulsion.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/support/atomic_file.hpp"

namespace isac_bench {

struct Case {
  std::string family;
  std::string label;
  isac::Scenario scenario;
  isac::MultiUavStage stage;
  std::vector<isac::Vec2> earlier_waypoints, earlier_hover_points;  // m
};

inline std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

inline std::vector<Case> first_stage_cases(const std::vector<int>& sizes) {
  using namespace isac;
  std::vector<Case> cases;
  for (int n : sizes) {
    for (double eta : {0.0, 0.5, 1.0}) {
      for (double factor : {1.1, 1.6}) {
        Scenario sc = default_scenario();
        sc.design.n_stage = n;
        sc.design.eta = eta;
        sc.uav.energy_j = factor * least_stage_energy_j(sc.uav, n);
        char label[96];
        std::snprintf(label, sizeof label, "N=%d eta=%.1f E=%.1fxEmin", n, eta, factor);
        cases.push_back({"first", label, sc, first_fleet_stage(sc), {}, {}});
      }
    }
  }
  return cases;
}

inline std::vector<Case> mission_cases(int seeds) {
  using namespace isac;
  std::vector<Case> cases;
  for (double energy : {10000.0, 20000.0, 35000.0}) {
    for (const Approach approach :
         {Approach::tradeoff, Approach::comm_only, Approach::sensing_only}) {
      for (int seed = 1; seed <= seeds; ++seed) {
        Scenario sc = default_scenario();
        sc.uav.energy_j = energy;
        // Algorithm 1's stages, each flown whole (the walk below counts flown waypoints by the
        // stage's length), as every figure of the bench was measured.
        sc.design.horizon = DesignHorizon::stage;
        MissionOptions o;
        o.approach = approach;
        o.eta = sc.design.eta;
        o.method = "sca";
        o.seed = static_cast<std::uint64_t>(seed);
        const MissionResult r = run_mission(sc, o);
        const std::vector<MultiUavStage> stages = stage_problems_of(sc, r);
        const std::vector<Vec2>& flown = r.uavs[0].waypoints;
        std::size_t before = 0;
        for (std::size_t m = 0; m < stages.size(); ++m) {
          const std::vector<Vec2> earlier(flown.begin(),
                                          flown.begin() + static_cast<std::ptrdiff_t>(before));
          std::vector<Vec2> hovers;
          for (int i : r.uavs[0].hover_indices)
            if (static_cast<std::size_t>(i) <= before) hovers.push_back(flown[i - 1]);
          before += static_cast<std::size_t>(stages[m].n_waypoints);
          // Stage 1 is the same problem in every seed: keep it once.
          if (m == 0 && seed > 1) continue;
          const std::string label = fmt::format(
              "E={:.0f}J {} seed={} stage={}/{} (N={}, E_m={:.0f}J)", energy, approach, seed, m + 1,
              stages.size(), stages[m].n_waypoints, stages[m].energy_budgets_j[0]);
          cases.push_back({"mission", label, sc, stages[m], earlier, hovers});
        }
      }
    }
  }
  return cases;
}

// The cases of the given families ("first", "mission"), in that order.
inline std::vector<Case> stage_cases(const std::vector<std::string>& families,
                                     const std::vector<int>& sizes, int seeds) {
  std::vector<Case> cases;
  for (const std::string& f : families) {
    std::vector<Case> more = f == "first" ? first_stage_cases(sizes) : mission_cases(seeds);
    cases.insert(cases.end(), more.begin(), more.end());
  }
  return cases;
}

// Writes a file through `write(FILE*)` (into memory) and isac::write_file_atomically, so no
// half file is left. Prints why and returns false when it cannot.
template <class Write>
bool write_file(const std::string& path, const char* program, Write&& write) {
  char* data = nullptr;
  std::size_t size = 0;
  std::FILE* f = ::open_memstream(&data, &size);
  if (!f) {
    std::fprintf(stderr, "%s: cannot write %s: out of memory\n", program, path.c_str());
    return false;
  }
  write(f);
  std::fclose(f);
  const std::string content(data, size);
  std::free(data);
  try {
    isac::write_file_atomically(path, content);
  } catch (const isac::OutputError& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    return false;
  }
  return true;
}

// The command-line flags both stage benchmarks share.
struct CaseFlags {
  std::vector<std::string> methods{"sca", "direct", "sca+direct"};
  std::vector<std::string> families{"first", "mission"};
  int seeds = 3;
  std::vector<int> sizes{25, 80, 400};
  std::string only;  // keep the cases whose label contains this
  std::string csv;   // also write one row per solve here
  static constexpr const char* kUsage =
      "[--methods sca,direct,sca+direct] [--families first,mission] [--seeds S] "
      "[--sizes 25,80,400] [--only TEXT] [--csv FILE]";

  // Takes flag `a` when it is one of these (reading its value with `value()`); false if not.
  template <class Value>
  bool parse(const std::string& a, Value&& value) {
    if (a == "--methods") {
      methods = split(value());
    } else if (a == "--families") {
      families = split(value());
    } else if (a == "--seeds") {
      seeds = std::atoi(value().c_str());
    } else if (a == "--sizes") {
      sizes.clear();
      for (const std::string& v : split(value())) sizes.push_back(std::atoi(v.c_str()));
    } else if (a == "--only") {
      only = value();
    } else if (a == "--csv") {
      csv = value();
    } else {
      return false;
    }
    return true;
  }

  // The cases of these flags (stage_cases, then the --only filter).
  std::vector<Case> cases() const {
    std::vector<Case> all = stage_cases(families, sizes, seeds);
    if (!only.empty()) {
      std::erase_if(all, [&](const Case& c) { return c.label.find(only) == std::string::npos; });
    }
    return all;
  }
};

}  // namespace isac_bench
