// DesignCache: memoises stage designs, which are deterministic functions of their inputs.
//
// In a Monte Carlo over missions every run designs the same first stage (same start, energy
// and initial estimate), and an approach whose design ignores the estimate (comm-only) designs
// the same stages in every run. The cache returns the stored design for a stage it has seen,
// bit for bit the same as a new design would be. Keys hold every number of the stage and of
// the model constants in hexadecimal floating point (exact), plus the method's name; one cache
// serves a single UAV and a fleet alike.
// Thread-safe. A design returned from the cache has `from_cache` set; its solve_s is the
// time of the original design.
#pragma once

#include <map>
#include <mutex>
#include <string>

#include "isac/design/stage_design.hpp"

namespace isac {

class DesignCache {
 public:
  StageDesign design(const StageDesigner& designer, const MultiUavStage& stage);
  std::size_t size() const;
  int hits() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, StageDesign> designs_;
  int hits_ = 0;
};

// Every number of the model constants that shapes a design, exact (part of the keys here and of
// the compiled-problem cache of design/stage_nlp_cache.hpp): the fields listed by
// SceneConstants::for_each_field and UavConstants::for_each_design_field, beside the fields
// they list (base and energy_j are not: a stage takes its start and budget from the setup).
std::string model_key(const ModelConstants& k);

// The exact key of a design problem (exposed for tests): the method's name, the stage's shape
// and every number of the stage (starts, budgets, estimates, weights, bounds, earlier data,
// tracks, start paths).
std::string design_key(const std::string& method, const MultiUavStage& stage);

}  // namespace isac
