#include "isac/design/stage_nlp_cache.hpp"

#include <cstdio>
#include <map>
#include <memory>
#include <string>

namespace isac {
namespace {

// Shapes kept per thread before the cache starts afresh (a mission uses two or three: the
// stage length and the last, shorter stage; one-stage designs of thousands of waypoints are
// large).
constexpr std::size_t kMaxShapes = 8;

struct Cache {
  std::map<std::string, std::unique_ptr<CachedDirectNlp>> entries;
  int builds = 0;
};

Cache& cache() {
  thread_local Cache c;
  return c;
}

}  // namespace

CachedDirectNlp& direct_stage_nlp(const MultiUavStage& stage, bool hessian) {
  Cache& c = cache();
  const std::string key = multi_uav_shape_key(stage) + (hessian ? "|H" : "|-");
  auto it = c.entries.find(key);
  if (it == c.entries.end()) {
    if (c.entries.size() >= kMaxShapes) c.entries.clear();
    it = c.entries.emplace(key, build_direct_stage_nlp(stage, hessian)).first;
    ++c.builds;
  }
  CachedDirectNlp& entry = *it->second;
  entry.compiled.set_parameters(entry.problem.parameters(stage));
  return entry;
}

std::unique_ptr<CachedDirectNlp> build_direct_stage_nlp(const MultiUavStage& stage, bool hessian) {
  // The start paths only give the Nlp its x_start, which the designers never use (they pass
  // their own start to the solver).
  std::vector<std::vector<Vec2>> start;
  for (const Vec2& s : stage.starts)
    start.emplace_back(static_cast<std::size_t>(stage.n_waypoints), s);
  MultiUavStageNlp problem(stage, start);
  CompiledNlp compiled(problem.nlp(), {.hessian = hessian});
  auto entry =
      std::make_unique<CachedDirectNlp>(CachedDirectNlp{std::move(problem), std::move(compiled)});
  entry->compiled.set_parameters(entry->problem.parameters(stage));
  return entry;
}

int direct_stage_nlp_builds() { return cache().builds; }

namespace {

struct ScaCache {
  std::map<std::string, std::shared_ptr<CachedScaProblem>> entries;
  int builds = 0;
};

ScaCache& sca_cache() {
  thread_local ScaCache c;
  return c;
}

}  // namespace

std::shared_ptr<CachedScaProblem> sca_stage_problem(const MultiUavStage& stage,
                                                    const std::vector<std::vector<Vec2>>& start,
                                                    const MultiUavScaOptions& options,
                                                    bool hessian) {
  ScaCache& c = sca_cache();
  char proximal[32];
  std::snprintf(proximal, sizeof proximal, "%a", options.proximal);
  const std::string key = multi_uav_shape_key(stage) + "|" + proximal + "|" +
                          (options.crb_curvature ? "C" : "-") + (hessian ? "H" : "-");
  auto it = c.entries.find(key);
  if (it != c.entries.end() && it->second.use_count() > 1) {
    return build_sca_stage_problem(stage, start, options, hessian);  // in use up the stack
  }
  if (it == c.entries.end()) {
    if (c.entries.size() >= kMaxShapes) c.entries.clear();
    it = c.entries.emplace(key, build_sca_stage_problem(stage, start, options, hessian)).first;
    return it->second;
  }
  it->second->problem.rebind(stage, start);
  return it->second;
}

std::unique_ptr<CachedScaProblem> build_sca_stage_problem(
    const MultiUavStage& stage, const std::vector<std::vector<Vec2>>& start,
    const MultiUavScaOptions& options, bool hessian) {
  ++sca_cache().builds;
  return std::make_unique<CachedScaProblem>(stage, start, options, hessian);
}

int sca_stage_problem_builds() { return sca_cache().builds; }

}  // namespace isac
