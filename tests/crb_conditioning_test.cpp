// The CRB of a stage with a single hovering point (n_stage < 2 mu): its FIM is one rank-1 term
// plus the weak prior, and a b - c^2 cancelled to rounding noise. `isac check` reported its
// derivatives as wrong (AutoDiff 3e-4, finite differences order 1) on valid settings.
#include <gtest/gtest.h>

#include <cmath>

#include "fixtures.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/multi_uav_sca_problem.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/model/start_paths.hpp"
#include "isac/problems/nlp/nlp_checker.hpp"
#include "isac/problems/scenario/scenario_io.hpp"

namespace isac {
namespace {

using test::default_constants;

// One point plus the prior p I: det = p (a + b) + p^2 and CRB = (w |v|^2 + 2p) / (p (w |v|^2 +
// p)) in closed form, to rounding.
TEST(CrbConditioning, OnePointAndThePriorMatchTheClosedForm) {
  const ModelConstants k = default_constants();
  const double p = k.prior_information;
  const Vec2 t{700.0, 800.0};
  for (const Vec2& h : {Vec2{900.0, 950.0}, Vec2{100.0, 1400.0}, Vec2{701.0, 799.0}}) {
    const Fim<double> one = fim_of_points(k, {h}, t);
    EXPECT_EQ(one.det, 0.0);  // rank 1, exactly
    const Fim<double> f = with_design_prior(k, one);
    const double s = one.a + one.b;  // w |v|^2
    EXPECT_NEAR(f.det, p * s + p * p, 1e-14 * (p * s + p * p));
    const double exact = (s + 2.0 * p) / (p * (s + p));
    EXPECT_NEAR(crb_of_fim(f), exact, 1e-13 * exact) << h[0] << ", " << h[1];
  }
}

// The checker's command on the first stage, n_stage = 5 .. 9 (one hovering point, mu = 5) and
// 10 (two), eta > 0: every derivative of both problems agrees with finite differences and
// AutoDiff at the start and at perturbed points, at the default tolerance (1e-5).
TEST(CrbConditioning, StageDerivativesCheckWithOneHoveringPoint) {
  for (int n_stage = 5; n_stage <= 10; ++n_stage) {
    for (const char* eta : {"0.8", "1"}) {
      const Scenario sc = load_scenario(
          "", {"design.n_stage=" + std::to_string(n_stage), std::string("design.eta=") + eta});
      const MultiUavStage setup = first_fleet_stage(sc);
      const MultiUavStage stage = setup;
      const MultiUavStageNlp direct(stage, {test::straight_path(setup)});
      const MultiUavScaProblem sca(stage, {test::straight_path(setup)});
      for (const Nlp* nlp : {&direct.nlp(), &sca.subproblem()}) {
        const CompiledNlp compiled(*nlp);
        std::vector<double> x = nlp->x_start();
        for (int point = 0; point < 2; ++point) {
          if (point == 1) {
            for (std::size_t i = 0; i < x.size(); ++i) x[i] += 1e-3 * std::sin(1.0 + i);
          }
          std::vector<double> lambda(static_cast<std::size_t>(nlp->n_constraints()));
          for (std::size_t i = 0; i < lambda.size(); ++i) lambda[i] = std::cos(2.0 + i);
          for (const CheckReport& r : check_nlp(compiled, x, lambda, 1.0, 1e-5)) {
            EXPECT_TRUE(r.passed) << "n_stage = " << n_stage << ", eta = " << eta << ", point "
                                  << point << ": " << r.what << ": max rel error "
                                  << r.max_rel_error << " at (" << r.worst.row << ", "
                                  << r.worst.col << "): " << r.worst.value << " vs "
                                  << r.worst.reference << " at x = " << x[r.worst.col];
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace isac
