// One side of the A/B benchmark: see ab_case.hpp. Uses only interfaces that exist in every
// version compared (DirectStageNlp, CompiledNlp, hessian_lagrangian, Function).
#include "bench/ab/ab_case.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "bench/derivative_bench_common.hpp"
#include "expr/derivatives.hpp"
#include "expr/function.hpp"
#include "problems/direct_stage_nlp.hpp"
#include "problems/isac_model.hpp"
#include "problems/nlp.hpp"
#include "problems/scenario.hpp"
#include "problems/stage.hpp"

namespace isac {
namespace {

using isac_bench::loop_path;

struct Case {
  ModelConstants k;
  StageSetup setup;
  std::vector<Vec2> path;
  std::unique_ptr<DirectStageNlp> problem;
  std::unique_ptr<CompiledNlp> compiled;
  std::vector<double> x, lambda, grad, hess;
  double sigma = 1.0;
};

std::shared_ptr<Case> make_case(int n) {
  auto c = std::make_shared<Case>();
  const Scenario sc = default_scenario();
  c->k = ModelConstants::from(sc);
  c->path = loop_path(n);
  StageSetup& s = c->setup;
  s.start = sc.uav.base;
  s.n_waypoints = n;
  s.target_estimate = {1200.0, 700.0};
  s.eta = sc.design.eta;
  s.scaling = "paper";
  s.vstr_mps = sc.uav.vstr_mps;
  const int n_hover = static_cast<int>(hover_indices(n, c->k.mu).size());
  s.energy_budget_j = 1.1 * path_energy_j(c->k, s.start, c->path, n_hover);
  s.initial_waypoints = c->path;
  c->problem = std::make_unique<DirectStageNlp>(c->k, c->setup, c->path);
  c->compiled = std::make_unique<CompiledNlp>(c->problem->nlp());
  c->x = c->problem->variables(c->path);
  for (int i = 0; i < c->compiled->m(); ++i) c->lambda.push_back(0.01 * (1 + i % 7));
  c->lambda.back() = 0.3;
  c->grad.resize(c->x.size());
  c->hess.resize(static_cast<std::size_t>(c->compiled->hessian_nnz()));
  return c;
}

double count(const expr::Function& fn) { return static_cast<double>(fn.instructions().size()); }

}  // namespace

std::vector<isac_ab::Kernel> ab_kernels(int n) {
  std::shared_ptr<Case> c = make_case(n);
  std::vector<isac_ab::Kernel> k;
  k.push_back({"f", [c] { benchmark::DoNotOptimize(c->compiled->objective(c->x.data())); }, false,
               count(c->compiled->objective_function())});
  k.push_back({"grad",
               [c] {
                 c->compiled->objective_gradient(c->x.data(), c->grad.data());
                 benchmark::DoNotOptimize(c->grad.data());
                 benchmark::ClobberMemory();
               },
               false, count(c->compiled->gradient_function())});
  k.push_back({"hess",
               [c] {
                 c->compiled->hessian_values(c->x.data(), c->sigma, c->lambda.data(),
                                             c->hess.data());
                 benchmark::DoNotOptimize(c->hess.data());
                 benchmark::ClobberMemory();
               },
               false, count(c->compiled->hessian_function())});
  // Set-up: the stage graphs and every compiled function (f, grad, g, jac, Hessian), as a
  // solver builds them; and the Hessian's two halves.
  k.push_back({"setup",
               [c] {
                 DirectStageNlp p(c->k, c->setup, c->path);
                 CompiledNlp compiled(p.nlp());
                 benchmark::DoNotOptimize(&compiled);
               },
               true, 0});
  k.push_back({"setup_hess_diff",
               [c] {
                 const Nlp& nlp = c->problem->nlp();
                 const auto sigma = expr::Expr::parameter("sigma");
                 const auto lambda = expr::parameters("lambda", nlp.n_constraints());
                 const expr::SparseExpr hs = expr::hessian_lagrangian(
                     nlp.objective(), nlp.constraints(), nlp.variables(), sigma, lambda);
                 benchmark::DoNotOptimize(&hs);
               },
               true, 0});
  {
    const Nlp& nlp = c->problem->nlp();
    const auto sigma = expr::Expr::parameter("sigma");
    const auto lambda = expr::parameters("lambda", nlp.n_constraints());
    auto hs = std::make_shared<expr::SparseExpr>(expr::hessian_lagrangian(
        nlp.objective(), nlp.constraints(), nlp.variables(), sigma, lambda));
    k.push_back({"setup_hess_compile",
                 [c, hs, sigma, lambda] {
                   const Nlp& nl = c->problem->nlp();
                   expr::Function fn("hess",
                                     {{"x", nl.variables()},
                                      {"p", nl.parameters()},
                                      {"sigma", {sigma}},
                                      {"lambda", lambda}},
                                     {expr::FunctionOutput::sparse_matrix("h", *hs)});
                   benchmark::DoNotOptimize(&fn);
                 },
                 true, 0});
  }
  return k;
}

isac_ab::Hessian ab_hessian(int n) {
  std::shared_ptr<Case> c = make_case(n);
  c->compiled->hessian_values(c->x.data(), c->sigma, c->lambda.data(), c->hess.data());
  return {c->compiled->hessian_rows(),
          c->compiled->hessian_cols(),
          c->hess,
          count(c->compiled->hessian_function()),
          static_cast<double>(c->compiled->hessian_function().work_size()),
          c->problem->symbols().length_scale_m()};
}

}  // namespace isac
