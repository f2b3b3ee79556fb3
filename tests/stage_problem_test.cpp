// The two formulations of a stage of one UAV (the U = T = 1 case of the one stage model), P2(m)
// as one NLP (MultiUavStageNlp) and the SCA subproblem P2'''(m) (MultiUavScaProblem): every
// derivative through the checker (finite differences and AutoDiff) at seeded random feasible
// points, with and without earlier stages; the exactness of the Hessian and Jacobian patterns;
// the subproblem's tightness at its own linearisation (eqs. 51a, 51b) and its inner
// approximation of the energy constraint (eq. 44). The fleet cases are in
// tests/multi_uav_stage_test.cpp and tests/fleet_sca_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "fixtures.hpp"
#include "isac/design/stage_design.hpp"
#include "isac/problems/model/fleet_stage.hpp"
#include "isac/problems/model/multi_uav_sca_problem.hpp"
#include "isac/problems/model/multi_uav_stage_nlp.hpp"
#include "isac/problems/model/propulsion.hpp"
#include "isac/problems/nlp/nlp_checker.hpp"
#include "isac/solvers/ipopt_solver.hpp"

namespace isac {
namespace {
using test::first_stage;

using test::default_constants;

// Stage 2 after a straight first stage of 25 waypoints: earlier waypoints and hovers as data.
MultiUavStage second_stage(int n, double eta) {
  const ModelConstants k = default_constants();
  const MultiUavStage first = first_stage(25, eta);
  const std::vector<Vec2> path = test::straight_path(first);
  MultiUavStage setup = first;
  setup.target_estimates[0] = {1000.0, 900.0};  // as if the MLE had moved it
  setup = test::after_flight(setup, path);
  setup.n_waypoints = n;
  setup.energy_budgets_j[0] =
      first.energy_budgets_j[0] - path_energy_j(k, first.starts[0], path, 5);
  return setup;
}

// The stage with UAV 0's constants those of k (the cases vary the parasite exponent).
MultiUavStage stage_of(const ModelConstants& k, MultiUavStage setup) {
  setup.uavs = {k.uav()};
  return setup;
}

// The straight path with every waypoint moved by N(0, sigma^2) per coordinate, drawn again
// until the path is feasible under the exact model (speed, box, energy).
std::vector<Vec2> perturbed_path(const ModelConstants& k, const MultiUavStage& setup,
                                 std::mt19937_64& rng, double sigma_m) {
  const MultiUavStage stage = stage_of(k, setup);
  std::vector<Vec2> straight = test::straight_path(stage);
  std::normal_distribution<double> noise(0.0, sigma_m);
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::vector<Vec2> path = straight;
    for (Vec2& s : path) {
      s = {std::clamp(s[0] + noise(rng), 0.0, k.lx), std::clamp(s[1] + noise(rng), 0.0, k.ly)};
    }
    if (evaluate_multi_uav_stage(stage, {path}).feasible) return path;
  }
  ADD_FAILURE() << "no feasible perturbation of the straight path";
  return straight;
}

// The same path with every waypoint moved by N(0, sigma^2) (no feasibility asked).
std::vector<Vec2> jittered(std::vector<Vec2> path, std::mt19937_64& rng, double sigma_m) {
  std::normal_distribution<double> noise(0.0, sigma_m);
  for (Vec2& s : path) s = {s[0] + noise(rng), s[1] + noise(rng)};
  return path;
}

std::vector<double> random_multipliers(int m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> lambda(static_cast<std::size_t>(m));
  for (double& l : lambda) l = u(rng);
  return lambda;
}

// check_nlp's reports all pass, the AutoDiff ones to round-off, and no entry lies outside the
// claimed patterns.
void expect_derivatives_pass(const CompiledNlp& nlp, const std::vector<double>& x,
                             const std::vector<double>& lambda, double sigma,
                             const std::string& where) {
  // 1e-4 against finite differences (errors of ~2e-5 seen on the SCA subproblem's Hessian,
  // whose AutoDiff check agrees to 1e-12); AutoDiff is held to 1e-9 below.
  const std::vector<CheckReport> reports = check_nlp(nlp, x, lambda, sigma, 1e-4);
  ASSERT_EQ(reports.size(), nlp.has_hessian() ? 6u : 4u) << where;
  for (const CheckReport& r : reports) {
    EXPECT_TRUE(r.passed) << where << ": " << r.what << ", max rel error " << r.max_rel_error
                          << " at (" << r.worst.row << ", " << r.worst.col << "): " << r.worst.value
                          << " vs " << r.worst.reference;
    EXPECT_EQ(r.pattern_errors, 0) << where << ": " << r.what;
    EXPECT_GT(r.entries_checked, 0) << where << ": " << r.what;
    if (r.what.find("AutoDiff") != std::string::npos) {
      EXPECT_LT(r.max_rel_error, 1e-9) << where << ": " << r.what;
    }
  }
}

struct Case {
  std::string name;
  MultiUavStage setup;
  int parasite_exponent = 3;  // uav.power.parasite_exponent
};

ModelConstants constants_of(const Case& c) {
  ModelConstants k = default_constants();
  k.power.parasite_exponent = c.parasite_exponent;
  return k;
}

// The direct NLP and the SCA subproblem of the stage, from its straight path.
MultiUavStageNlp direct_of(const ModelConstants& k, const MultiUavStage& setup) {
  return MultiUavStageNlp(stage_of(k, setup), {test::straight_path(stage_of(k, setup))});
}
MultiUavScaProblem sca_of(const ModelConstants& k, const MultiUavStage& setup,
                          MultiUavScaOptions options = {}) {
  return MultiUavScaProblem(stage_of(k, setup), {test::straight_path(stage_of(k, setup))}, options);
}

// The exact energy of one UAV's path in the stage, J.
double exact_energy_j(const ModelConstants& k, const MultiUavStage& setup,
                      const std::vector<Vec2>& path) {
  return evaluate_multi_uav_stage(stage_of(k, setup), {path}).energy_j[0];
}

std::vector<Case> cases() {
  std::vector<Case> c;
  c.push_back({"stage 1, eta 0.8", first_stage(25, 0.8)});
  c.push_back({"stage 1, eta 0.3, 12 waypoints", first_stage(12, 0.3)});
  c.push_back({"stage 2, eta 0.8", second_stage(10, 0.8)});
  MultiUavStage ref = second_stage(7, 0.5);
  ref.scaling = ObjectiveScaling::reference;
  c.push_back({"stage 2, eta 0.5, reference scaling", ref});
  c.push_back({"stage 1, eta 0.8, parasite V^2", first_stage(12, 0.8), 2});
  c.push_back({"stage 2, eta 0.5, parasite V^2", second_stage(7, 0.5), 2});
  return c;
}

// ---------------------------------------------------------------------------------------------
// Derivatives.

TEST(DirectStageNlpOfOneUav, DerivativesPassTheCheckerAtRandomFeasiblePoints) {
  std::mt19937_64 rng(2024);
  for (const Case& c : cases()) {
    const ModelConstants k = constants_of(c);
    const MultiUavStageNlp problem = direct_of(k, c.setup);
    const CompiledNlp nlp(problem.nlp());
    for (int trial = 0; trial < 3; ++trial) {
      const std::vector<Vec2> path = perturbed_path(k, c.setup, rng, 4.0);
      ASSERT_TRUE(evaluate_multi_uav_stage(stage_of(k, c.setup), {path}).feasible) << c.name;
      const double sigma = trial == 0 ? 1.0 : 0.37 * trial;
      expect_derivatives_pass(nlp, problem.variables({path}), random_multipliers(nlp.m(), rng),
                              sigma, c.name + ", trial " + std::to_string(trial));
    }
  }
}

TEST(ScaSubproblemOfOneUav, SubproblemDerivativesPassTheCheckerAtRandomPoints) {
  std::mt19937_64 rng(99);
  for (const Case& c : cases()) {
    const ModelConstants k = constants_of(c);
    const MultiUavScaProblem sca = sca_of(k, c.setup);
    CompiledNlp nlp(sca.subproblem());
    for (int trial = 0; trial < 3; ++trial) {
      // Linearise at one feasible path, check at another (delta and xi moved off the curve).
      const std::vector<double> z_lin = sca.point_of({perturbed_path(k, c.setup, rng, 4.0)});
      nlp.set_parameters(sca.subproblem_parameters(z_lin));
      std::vector<double> x = sca.point_of({perturbed_path(k, c.setup, rng, 4.0)});
      std::uniform_real_distribution<double> stretch(1.0, 1.2);
      const int n = c.setup.n_waypoints;
      for (int i = 2 * n; i < 4 * n; ++i) x[i] *= stretch(rng);
      expect_derivatives_pass(nlp, x, random_multipliers(nlp.m(), rng), 1.0,
                              c.name + ", trial " + std::to_string(trial));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Pattern exactness. The checker finds entries missing from a pattern (pattern_errors above);
// here every structural entry must be nonzero at a generic point (no pattern is too dense),
// and the direct problem's Hessian pattern must be exactly the one the model implies.

using Pattern = std::set<std::pair<int, int>>;

Pattern pattern_of(const std::vector<int>& rows, const std::vector<int>& cols) {
  Pattern p;
  for (std::size_t i = 0; i < rows.size(); ++i) p.insert({rows[i], cols[i]});
  return p;
}

// Structural entries whose value is exactly zero at x (with the multipliers given).
int zero_hessian_entries(const CompiledNlp& nlp, const std::vector<double>& x,
                         const std::vector<double>& lambda) {
  std::vector<double> h(static_cast<std::size_t>(nlp.hessian_nnz()));
  nlp.hessian_values(x.data(), 1.0, lambda.data(), h.data());
  return static_cast<int>(std::count(h.begin(), h.end(), 0.0));
}
int zero_jacobian_entries(const CompiledNlp& nlp, const std::vector<double>& x) {
  std::vector<double> j(static_cast<std::size_t>(nlp.jacobian_nnz()));
  nlp.jacobian_values(x.data(), j.data());
  return static_cast<int>(std::count(j.begin(), j.end(), 0.0));
}

TEST(DirectStageNlpOfOneUav, HessianPatternIsExact) {
  std::mt19937_64 rng(5);
  for (const Case& c : cases()) {
    const ModelConstants k = constants_of(c);
    const MultiUavStageNlp problem = direct_of(k, c.setup);
    const CompiledNlp nlp(problem.nlp());
    const int n = c.setup.n_waypoints;
    // Variables 2i, 2i + 1 are waypoint i. The speed and energy terms couple neighbours, the
    // rate couples x_i and y_i, and the CRB couples all hovering coordinates.
    std::set<int> hover;
    for (int i : hover_indices(n, k.mu)) hover.insert(i);
    Pattern expected;
    for (int r = 0; r < 2 * n; ++r) {
      for (int col = 0; col <= r; ++col) {
        const int wr = r / 2, wc = col / 2;
        if (wr - wc <= 1 || (hover.count(wr) && hover.count(wc))) expected.insert({r, col});
      }
    }
    EXPECT_EQ(pattern_of(nlp.hessian_rows(), nlp.hessian_cols()), expected) << c.name;
    const std::vector<double> x = problem.variables({perturbed_path(k, c.setup, rng, 4.0)});
    EXPECT_EQ(zero_hessian_entries(nlp, x, random_multipliers(nlp.m(), rng)), 0) << c.name;
    EXPECT_EQ(zero_jacobian_entries(nlp, x), 0) << c.name;
    // Jacobian: speed i touches waypoints i - 1 and i, energy touches all.
    EXPECT_EQ(nlp.jacobian_nnz(), (4 * n - 2) + 2 * n) << c.name;
  }
}

TEST(ScaSubproblemOfOneUav, SubproblemPatternsHaveNoStructuralZeros) {
  std::mt19937_64 rng(6);
  for (const Case& c : cases()) {
    const ModelConstants k = constants_of(c);
    for (const bool curvature : {false, true}) {
      const MultiUavScaProblem sca = sca_of(k, c.setup, {.crb_curvature = curvature});
      CompiledNlp nlp(sca.subproblem());
      const std::vector<double> z_lin = sca.point_of({perturbed_path(k, c.setup, rng, 4.0)});
      nlp.set_parameters(sca.subproblem_parameters(z_lin));
      const std::vector<double> x = sca.point_of({perturbed_path(k, c.setup, rng, 4.0)});
      EXPECT_EQ(zero_hessian_entries(nlp, x, random_multipliers(nlp.m(), rng)), 0) << c.name;
      EXPECT_EQ(zero_jacobian_entries(nlp, x), 0) << c.name;
      // The paper's objective is linear in the hovering points (eq. 53) and the rate bound
      // separable, so the waypoint block of the Hessian is that of the energy (neighbours
      // only), and delta's block is diagonal (from 1 / delta^2 in 51a); xi enters linearly.
      // The CRB curvature adds exactly the block of the hovering points' coordinates.
      const int n = c.setup.n_waypoints;
      const auto is_hover = [&](int var) { return var < 2 * n && (var / 2 + 1) % k.mu == 0; };
      int far = 0;  // waypoint entries beyond neighbours
      for (const auto& [r, col] : pattern_of(nlp.hessian_rows(), nlp.hessian_cols())) {
        far += r < 2 * n && r / 2 - col / 2 > 1;
        const std::string where = c.name + (curvature ? " (curvature)" : "") + ": (" +
                                  std::to_string(r) + ", " + std::to_string(col) + ")";
        if (r < 2 * n) {
          EXPECT_TRUE(r / 2 - col / 2 <= 1 || (curvature && is_hover(r) && is_hover(col))) << where;
        } else {
          EXPECT_TRUE(r == col && r < 3 * n) << where;
        }
      }
      if (curvature && n / k.mu >= 2) {
        EXPECT_GT(far, 0) << c.name;
      } else {
        EXPECT_EQ(far, 0) << c.name;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The SCA subproblem around its linearisation point.

struct Rows {
  std::vector<int> speed, lift_a, lift_b;
  int energy = -1;
};

Rows rows_of(const Nlp& nlp) {
  Rows r;
  const std::vector<std::string>& names = nlp.constraint_names();
  for (int i = 0; i < static_cast<int>(names.size()); ++i) {
    if (names[i].rfind("speed_", 0) == 0) r.speed.push_back(i);
    if (names[i].rfind("lifting_51a_", 0) == 0) r.lift_a.push_back(i);
    if (names[i].rfind("lifting_51b_", 0) == 0) r.lift_b.push_back(i);
    if (names[i] == "energy") r.energy = i;
  }
  return r;
}

TEST(ScaSubproblemOfOneUav, PointOfAPathIsTightAtItsOwnLinearisation) {
  std::mt19937_64 rng(17);
  for (const Case& c : cases()) {
    const ModelConstants k = constants_of(c);
    const MultiUavScaProblem sca = sca_of(k, c.setup);
    CompiledNlp nlp(sca.subproblem());
    const Rows rows = rows_of(sca.subproblem());
    const int n = c.setup.n_waypoints;
    ASSERT_EQ(static_cast<int>(rows.speed.size()), n);
    ASSERT_EQ(static_cast<int>(rows.lift_a.size()), n);
    ASSERT_EQ(static_cast<int>(rows.lift_b.size()), n);
    ASSERT_GE(rows.energy, 0);
    for (int trial = 0; trial < 3; ++trial) {
      const std::vector<Vec2> path = perturbed_path(k, c.setup, rng, 4.0);
      const std::vector<double> z = sca.point_of({path});
      ASSERT_EQ(static_cast<int>(z.size()), nlp.n());
      const std::vector<Vec2> back = sca.waypoints(z)[0];
      for (int i = 0; i < n; ++i) {
        EXPECT_NEAR(back[i][0], path[i][0], 1e-9);
        EXPECT_NEAR(back[i][1], path[i][1], 1e-9);
      }
      nlp.set_parameters(sca.subproblem_parameters(z));
      std::vector<double> g(static_cast<std::size_t>(nlp.m()));
      nlp.constraints(z.data(), g.data());
      // 51a: ||v||^2 / v0^2 - 1/delta^2 + delta^2 = 0 on the curve delta = delta(V) (eq. 41);
      // 51b: delta^2 - xi = 0 with xi = delta^2.
      for (int i = 0; i < n; ++i) {
        EXPECT_NEAR(g[rows.lift_a[i]], 0.0, 1e-9) << c.name << ", waypoint " << i + 1;
        EXPECT_NEAR(g[rows.lift_b[i]], 0.0, 1e-12) << c.name << ", waypoint " << i + 1;
      }
      EXPECT_LE(nlp.max_violation(z.data()), 1e-9) << c.name;
      // The lifted energy (eq. 44) at a tight point is the exact energy (up to the V^3
      // smoothing of clarification 5, an upper bound).
      const double exact = exact_energy_j(k, c.setup, path);
      const double lifted = g[rows.energy] * kEnergyScaleJ + c.setup.energy_budgets_j[0];
      EXPECT_GE(lifted, exact - 1e-9) << c.name;
      EXPECT_LT(lifted - exact, 1e-3) << c.name;
      // The subproblem's objective at its own linearisation point is the true objective:
      // the CRB's linearisation and the rate's lower bound are tight there.
      EXPECT_NEAR(nlp.objective(z.data()), sca.objective(z),
                  1e-10 * std::max(1.0, std::abs(sca.objective(z))))
          << c.name;
    }
  }
}

TEST(ScaSubproblemOfOneUav, LiftedEnergyBoundsTheExactEnergyOnTheFeasibleSet) {
  // Any (S, delta, xi) that satisfies 51a and 51b at any linearisation point has
  // delta >= delta(V) (the constraints are inner approximations), so the lifted energy is at
  // least the exact energy: a subproblem-feasible point is feasible for P2(m).
  const ModelConstants k = default_constants();
  std::mt19937_64 rng(23);
  const MultiUavStage setup = second_stage(10, 0.8);
  const MultiUavScaProblem sca = sca_of(k, setup);
  CompiledNlp nlp(sca.subproblem());
  const Rows rows = rows_of(sca.subproblem());
  const int n = setup.n_waypoints;
  int feasible_points = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const std::vector<Vec2> path = perturbed_path(k, setup, rng, 6.0);
    // The linearisation point, whose delta is the subproblem's delta' (variables: waypoints,
    // then delta, then xi, of the one UAV).
    const std::vector<double> z_lin = sca.point_of({jittered(path, rng, 0.5)});
    nlp.set_parameters(sca.subproblem_parameters(z_lin));
    std::vector<double> z = sca.point_of({path});
    // Raise delta a little; xi as large as 51b allows (the best choice for 51a).
    std::uniform_real_distribution<double> raise(1.0, 1.05);
    for (int i = 0; i < n; ++i) {
      const double d_lin = z_lin[2 * n + i];
      z[2 * n + i] *= raise(rng);
      z[3 * n + i] = std::max(0.0, d_lin * d_lin + 2.0 * d_lin * (z[2 * n + i] - d_lin));
    }
    std::vector<double> g(static_cast<std::size_t>(nlp.m()));
    nlp.constraints(z.data(), g.data());
    bool lifting_ok = true;
    for (int i = 0; i < n; ++i) lifting_ok = lifting_ok && g[rows.lift_a[i]] >= 0.0;
    if (!lifting_ok) continue;
    ++feasible_points;
    for (int i = 0; i < n; ++i) {
      const Vec2 prev = i == 0 ? setup.starts[0] : path[i - 1];
      const double vx = (path[i][0] - prev[0]) / k.flight_s,
                   vy = (path[i][1] - prev[1]) / k.flight_s;
      EXPECT_GE(z[2 * n + i], induced_factor(k.power, vx * vx + vy * vy) * (1.0 - 1e-12));
    }
    const double lifted = g[rows.energy] * kEnergyScaleJ + setup.energy_budgets_j[0];
    EXPECT_GE(lifted, exact_energy_j(k, setup, path) - 1e-9);
  }
  EXPECT_GE(feasible_points, 10);
}

TEST(ScaSubproblemOfOneUav, SubproblemSolutionIsFeasibleForTheExactProblem) {
  // With a tight budget (the energy constraint active), one subproblem solved by Ipopt from
  // the straight path: its waypoints keep the exact energy within the budget.
  const ModelConstants k = default_constants();
  MultiUavStage setup = first_stage(25, 0.8);
  const std::vector<Vec2> straight = test::straight_path(setup);
  setup.energy_budgets_j[0] = path_energy_j(k, setup.starts[0], straight, 5) + 200.0;
  const MultiUavScaProblem sca = sca_of(k, setup);
  CompiledNlp nlp(sca.subproblem());
  const std::vector<double> z0 = sca.initial_point();
  nlp.set_parameters(sca.subproblem_parameters(z0));
  const SolveResult s = IpoptSolver(DesignOptions::default_ipopt_options()).solve(nlp, z0);
  ASSERT_TRUE(s.success) << describe(s);
  EXPECT_LE(nlp.objective(s.x.data()), nlp.objective(z0.data()));
  const MultiUavStageMetrics m = evaluate_multi_uav_stage(stage_of(k, setup), sca.waypoints(s.x));
  EXPECT_TRUE(m.feasible) << "violation " << m.max_relative_violation;
  EXPECT_LE(m.energy_j[0], setup.energy_budgets_j[0] * (1.0 + 1e-9));
}

}  // namespace
}  // namespace isac
