// The solver-independent certificate (solvers/kkt_certificate.hpp) on points whose nature is
// known: strict minima, a saddle, a constrained maximum, a degenerate minimum, a non-KKT point,
// and the stage problem's designs.
#include "fixtures.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/solvers/kkt_certificate.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "isac/design/stage_design.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/model/start_paths.hpp"
#include "isac/problems/scenario/scenario.hpp"
#include "isac/solvers/solver_registry.hpp"
#include "test_problems.hpp"

namespace isac {
namespace {

namespace tp = test_problems;

TEST(Certificate, Hs071FromIpoptIsAStrictLocalMinimumWithTheSolversMultipliers) {
  const CompiledNlp nlp(tp::hs071());
  const SolveResult r = make_solver("ipopt")->solve(nlp, {});
  ASSERT_TRUE(r.success);
  const Certificate c = certify(nlp, r);
  EXPECT_EQ(c.verdict, "strict-local-minimum") << describe(c);
  EXPECT_FALSE(c.multipliers_estimated);
  EXPECT_LT(c.stationarity, 1e-7) << describe(c);
  // Active: x1 >= 1, the product and the sphere; the null space of their Jacobian is 1-D.
  EXPECT_EQ(c.active_constraints, 3);
  EXPECT_EQ(c.null_space_dimension, 1);
  EXPECT_GT(c.min_reduced_eigenvalue, 0.1);
}

TEST(Certificate, Hs071FromSlsqpGetsLeastSquaresMultipliersOfTheRightSign) {
  if (!solver_available("nlopt-slsqp")) GTEST_SKIP() << "built without NLopt";
  const std::unique_ptr<NlpSolver> s = make_solver("nlopt-slsqp");
  const CompiledNlp nlp(tp::hs071(), {.hessian = false});  // the certificate compiles its own
  const SolveResult r = s->solve(nlp, {});
  ASSERT_TRUE(r.success);
  const Certificate c = certify(nlp, r);
  EXPECT_TRUE(c.multipliers_estimated);
  EXPECT_EQ(c.verdict, "strict-local-minimum") << describe(c);
  EXPECT_LT(c.dual_feasibility, 1e-8);
}

TEST(Certificate, NonKktPointsAreNamedByTheResidualThatFails) {
  // HS071's start (1, 5, 5, 1): every bound is active (so least squares makes it stationary),
  // but the sphere sum is 52, not 40: primal infeasible by 12 / (1 + 40).
  const CompiledNlp hs(tp::hs071());
  const Certificate c = certify(hs, hs.nlp().x_start(), {}, {}, {});
  EXPECT_EQ(c.verdict, "not-kkt") << describe(c);
  EXPECT_NEAR(c.primal_feasibility, 12.0 / 41.0, 1e-12);
  // Rosenbrock's start: feasible (no constraints), gradient (-215.6, -88): not stationary.
  const CompiledNlp rb(tp::rosenbrock());
  const Certificate r = certify(rb, rb.nlp().x_start(), {}, {}, {});
  EXPECT_EQ(r.verdict, "not-kkt") << describe(r);
  EXPECT_NEAR(r.stationarity, 1.0, 1e-12);  // ||grad||_inf / max(1, ||grad||_inf)
  EXPECT_EQ(r.primal_feasibility, 0.0);
}

TEST(Certificate, ASaddleIsAFirstOrderPoint) {
  Nlp nlp("saddle");
  const expr::Expr x = nlp.add_variable("x", -kInfinity, kInfinity, 0.0);
  const expr::Expr y = nlp.add_variable("y", -kInfinity, kInfinity, 0.0);
  nlp.minimize(square(x) - square(y));
  const Certificate c = certify(CompiledNlp(nlp), {0.0, 0.0}, {}, {}, {});
  EXPECT_EQ(c.verdict, "first-order-point") << describe(c);
  EXPECT_EQ(c.null_space_dimension, 2);
  EXPECT_NEAR(c.min_reduced_eigenvalue, -2.0, 1e-12);
}

TEST(Certificate, AMaximumOnAConstraintIsAFirstOrderPoint) {
  // minimise -(x^2 + y^2) on x + y = 1: (0.5, 0.5) is KKT (lambda = 1) and the farthest point
  // of the line from nowhere: along the line the objective falls both ways.
  Nlp nlp("constrained_maximum");
  const expr::Expr x = nlp.add_variable("x", -kInfinity, kInfinity, 0.0);
  const expr::Expr y = nlp.add_variable("y", -kInfinity, kInfinity, 0.0);
  nlp.minimize(-(square(x) + square(y)));
  nlp.add_constraint(x + y, 1.0, 1.0, "line");
  const CompiledNlp compiled(nlp);
  const Certificate c = certify(compiled, {0.5, 0.5}, {}, {}, {});
  EXPECT_EQ(c.verdict, "first-order-point") << describe(c);
  EXPECT_EQ(c.null_space_dimension, 1);
  EXPECT_NEAR(c.min_reduced_eigenvalue, -2.0, 1e-12);
  // The same with the multiplier given, and with a wrong one: not KKT.
  EXPECT_EQ(certify(compiled, {0.5, 0.5}, {1.0}, {0, 0}, {0, 0}).verdict, "first-order-point");
  EXPECT_EQ(certify(compiled, {0.5, 0.5}, {0.0}, {0, 0}, {0, 0}).verdict, "not-kkt");
}

TEST(Certificate, AWrongSignedMultiplierIsDualInfeasible) {
  // minimise x on x >= 0 written as a constraint: at x = 0 the multiplier must be <= 0
  // (lower bound active). At x = 0 for maximise x (minimise -x) the least-squares multiplier
  // is +1: the lower side cannot hold it.
  Nlp nlp("wrong_side");
  const expr::Expr x = nlp.add_variable("x", -kInfinity, kInfinity, 0.0);
  nlp.minimize(-x);
  nlp.add_constraint(x, 0.0, kInfinity, "nonnegative");
  const Certificate c = certify(CompiledNlp(nlp), {0.0}, {}, {}, {});
  EXPECT_EQ(c.verdict, "not-kkt") << describe(c);
  EXPECT_NEAR(c.dual_feasibility, 1.0, 1e-12);
  EXPECT_LT(c.stationarity, 1e-12);
}

TEST(Certificate, AVertexHasAnEmptyNullSpace) {
  // HS035's neighbour: minimise x + y on x, y >= 0: the vertex (0, 0) with both bounds active.
  Nlp nlp("vertex");
  const expr::Expr x = nlp.add_variable("x", 0.0, kInfinity, 1.0);
  const expr::Expr y = nlp.add_variable("y", 0.0, kInfinity, 1.0);
  nlp.minimize(x + y);
  const Certificate c = certify(CompiledNlp(nlp), {0.0, 0.0}, {}, {}, {});
  EXPECT_EQ(c.verdict, "strict-local-minimum") << describe(c);
  EXPECT_EQ(c.null_space_dimension, 0);
  EXPECT_TRUE(std::isinf(c.min_reduced_eigenvalue));
}

TEST(Certificate, DependentActiveConstraintsLeaveTheRightNullSpace) {
  // minimise x^2 + y^2 - z^2 ... on the plane x + y + z = 1 written twice (dependent rows),
  // with z bounded above by 0: at (0.5, 0.5, 0) the bound and the plane are active; the
  // null space is {x + y = 0, z = 0}: 1-D, curvature 2 (x^2 + y^2 along (1, -1)/sqrt 2).
  Nlp nlp("dependent");
  const expr::Expr x = nlp.add_variable("x", -kInfinity, kInfinity, 0.0);
  const expr::Expr y = nlp.add_variable("y", -kInfinity, kInfinity, 0.0);
  const expr::Expr z = nlp.add_variable("z", -kInfinity, 0.0, 0.0);
  nlp.minimize(square(x) + square(y) - square(z) - 2.0 * z);
  nlp.add_constraint(x + y + z, 1.0, 1.0, "plane");
  nlp.add_constraint(2.0 * x + 2.0 * y + 2.0 * z, 2.0, 2.0, "plane_again");
  const Certificate c = certify(CompiledNlp(nlp), {0.5, 0.5, 0.0}, {}, {}, {});
  EXPECT_EQ(c.verdict, "strict-local-minimum") << describe(c);
  EXPECT_EQ(c.null_space_dimension, 1);
  EXPECT_NEAR(c.min_reduced_eigenvalue, 2.0, 1e-10);
}

TEST(Certificate, DegenerateMinimumIsFirstOrderOnly) {
  // minimise x^4: the minimiser 0 has zero curvature (not a strict second-order point).
  Nlp nlp("quartic");
  const expr::Expr x = nlp.add_variable("x", -kInfinity, kInfinity, 0.0);
  nlp.minimize(square(square(x)));
  const Certificate c = certify(CompiledNlp(nlp), {0.0}, {}, {}, {});
  EXPECT_EQ(c.verdict, "first-order-point") << describe(c);
}

TEST(Certificate, WrongSizesThrow) {
  const CompiledNlp nlp(tp::hs071());
  EXPECT_THROW(certify(nlp, {1.0}, {}, {}, {}), std::invalid_argument);
  EXPECT_THROW(certify(nlp, {1, 5, 5, 1}, {1.0}, {0, 0, 0, 0}, {0, 0, 0, 0}),
               std::invalid_argument);
}

// The stage problem P2(m) of the default first stage: the direct design and the SCA design,
// both certified on the exact NLP with least-squares multipliers.
TEST(Certificate, StageDesignsOnTheExactProblem) {
  const Scenario sc = default_scenario();
  const MultiUavStage setup = first_fleet_stage(sc);
  for (const char* method : {"direct", "sca"}) {
    const StageDesign d = make_stage_designer(method)->design(setup);
    ASSERT_TRUE(d.success) << method << ": " << d.status;
    const MultiUavStage stage = setup;
    const MultiUavStageNlp problem(stage, d.paths);
    const CompiledNlp nlp(problem.nlp());
    CertificateOptions o;
    o.objective_scale = 1.0 / objective_magnitude(objective_weights(stage), d.metrics.sensing_m2,
                                                  d.metrics.rate_avg_bps);
    const Certificate c = certify(nlp, problem.variables(d.paths), {}, {}, {}, o);
    SCOPED_TRACE(std::string(method) + ": " + describe(c));
    EXPECT_LT(c.primal_feasibility, 1e-8);
    EXPECT_GT(c.min_reduced_eigenvalue, 0.0);
    if (std::string(method) == "direct") {
      EXPECT_EQ(c.verdict, "strict-local-minimum");
      EXPECT_LT(c.stationarity, 1e-7);
    } else {
      // SCA stops on a relative change of 1e-4 in J: near, not at, a KKT point of P2(m)
      // (measured: stationarity 7.8e-5 at the same active set as direct's minimum).
      EXPECT_EQ(c.verdict, "not-kkt");
      EXPECT_GT(c.stationarity, 1e-6);
      EXPECT_LT(c.stationarity, 1e-3);
    }
  }
}

TEST(Certificate, InteriorPointSlacksOfSmallMultipliersStillCertifyWithoutThem) {
  // N = 80: Ipopt's speed constraints with multipliers down to 5e-5 end with slacks up to
  // 8e-5 (mu / multiplier); at the tightest active tolerance least squares misses them
  // (stationarity 6e-4, once reported not-kkt). The widened tolerance finds them.
  const Scenario sc = default_scenario();
  MultiUavStage setup = first_fleet_stage(sc);
  setup.n_waypoints = 80;
  const std::vector<Vec2> start = test::straight_path(setup);
  const MultiUavStageNlp problem(setup, {start});
  const CompiledNlp nlp(problem.nlp());
  const SolveResult r =
      make_solver("ipopt", DesignOptions::default_solver_options())->solve(nlp, {});
  ASSERT_TRUE(r.success) << describe(r);
  const Certificate with = certify(nlp, r);
  const Certificate without = certify(nlp, r.x, {}, {}, {});
  EXPECT_EQ(with.verdict, "strict-local-minimum") << describe(with);
  EXPECT_EQ(without.verdict, "strict-local-minimum") << describe(without);
  EXPECT_GT(without.active_tolerance, 1e-6);
  EXPECT_EQ(without.active_constraints, with.active_constraints + 4);  // the 4 small ones
}

}  // namespace
// A solver whose success is no first-order test (NLopt: tests on changes of f and x) has its
// stage designs certified before they count: SLSQP's FTOL_REACHED at the start path of the
// default stage (J = 5.855, not moved) is reported as a failure, by both methods.
TEST(Certificate, DesignersDoNotCallAStalledSlsqpStartASuccess) {
  if (!solver_available("nlopt-slsqp")) GTEST_SKIP() << "built without NLopt";
  const Scenario sc = default_scenario();
  const MultiUavStage setup = first_fleet_stage(sc);
  DesignOptions o;
  o.solver = "nlopt-slsqp";
  o.starts = {"straight"};
  o.direct_sca_rescue = false;
  for (const char* method : {"direct", "sca"}) {
    const StageDesign d = make_stage_designer(method, o)->design(setup);
    SCOPED_TRACE(std::string(method) + ": " + d.status);
    EXPECT_FALSE(d.success);
    EXPECT_NE(d.status.find("(not a KKT point: stationarity 1)"), std::string::npos);
  }
  EXPECT_FALSE(make_solver("nlopt-slsqp")->tests_first_order());
  EXPECT_TRUE(make_solver("ipopt")->tests_first_order());
}

}  // namespace isac
