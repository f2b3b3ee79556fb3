// Fuzzes the reader of Monte Carlo run rows (deserialise_run_row, estimation/monte_carlo.hpp:
// the record a worker process sends back, and the only reader of run results in C++; the
// result.json files are read by scripts/, not by the program). Malformed text must throw
// std::runtime_error; a row that reads must survive serialise -> deserialise unchanged.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "isac/estimation/monte_carlo.hpp"

namespace {
bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  isac::RunRow r;
  try {
    r = isac::deserialise_run_row(text);
  } catch (const std::runtime_error&) {
    return 0;
  }
  const isac::RunRow back = isac::deserialise_run_row(isac::serialise(r));
  const bool equal =
      back.run == r.run && back.seed == r.seed && same(back.error_sq_m2, r.error_sq_m2) &&
      same(back.grid_error_sq_m2, r.grid_error_sq_m2) && same(back.crb_m2, r.crb_m2) &&
      same(back.rate_avg_bps, r.rate_avg_bps) && same(back.energy_j, r.energy_j) &&
      back.waypoints == r.waypoints && back.hover_points == r.hover_points &&
      back.stages == r.stages && back.iterations == r.iterations && same(back.solve_s, r.solve_s) &&
      back.solver_failure == r.solver_failure && back.infeasible == r.infeasible;
  if (!equal) std::abort();  // the writer and the reader disagree
  return 0;
}
