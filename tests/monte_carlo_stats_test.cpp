// Monte Carlo records and statistics (estimation/monte_carlo.hpp): the run-row column table
// round-trips every field through a worker's record and runs.csv; the summary counts failed
// and infeasible runs apart, gives means over all and over the successful runs, and bootstrap
// intervals; sweep points get their own seeds; and the estimator check: on the straight path
// the MLE's MSE comes close to the CRB.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "isac/estimation/monte_carlo.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/support/parallel.hpp"

namespace isac {
namespace {

RunRow sample_row(int run) {
  RunRow r;
  r.run = run;
  r.seed = 18446744073709551615ULL - run;
  r.error_sq_m2 = 0.1 * (run + 1) + 1e-17;  // not a short decimal: tests the exact writer
  r.grid_error_sq_m2 = 1.0 / 3.0;
  r.crb_m2 = 0.05 + 0.01 * run;
  r.rate_avg_bps = 9.377e6 + run;
  r.energy_j = 29999.75;
  r.waypoints = 300;
  r.hover_points = 60;
  r.stages = 12;
  r.iterations = 1234;
  r.solve_s = 5e-324;  // the least subnormal
  r.solver_failure = run % 3 == 1;
  r.infeasible = run % 4 == 2;
  r.crb_worst_m2 = 0.04 + 0.01 * run;
  r.rate_sum_bps = 2 * 9.377e6 + run;
  r.min_distance_m = run == 0 ? std::numeric_limits<double>::infinity() : 87.5 + 1e-13;
  r.uav_rates_bps = {9.377e6 + run, 9.377e6 + 1.0 / 3.0};  // a list cell, ';'-joined
  r.user_rates_bps = {2 * 9.377e6 + run};
  r.target_crbs_m2 = run == 1 ? std::vector<double>{} : std::vector<double>{0.01, 0.04 + 1e-17};
  r.mumps_retries_failure = run % 2;
  r.mumps_retries_inaccurate = run;
  r.clipped_stages = run % 5 == 3 ? 2 : 0;
  r.charged_energy_j = 9876.5 + run / 7.0;
  r.posterior_crb_m2 = 0.0123 + run / 11.0;
  return r;
}

void expect_same(const RunRow& a, const RunRow& b) {
  EXPECT_EQ(serialise(a), serialise(b));
  EXPECT_EQ(a.run, b.run);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.error_sq_m2, b.error_sq_m2);
  EXPECT_EQ(a.grid_error_sq_m2, b.grid_error_sq_m2);
  EXPECT_EQ(a.crb_m2, b.crb_m2);
  EXPECT_EQ(a.rate_avg_bps, b.rate_avg_bps);
  EXPECT_EQ(a.energy_j, b.energy_j);
  EXPECT_EQ(a.waypoints, b.waypoints);
  EXPECT_EQ(a.hover_points, b.hover_points);
  EXPECT_EQ(a.stages, b.stages);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.solve_s, b.solve_s);
  EXPECT_EQ(a.solver_failure, b.solver_failure);
  EXPECT_EQ(a.infeasible, b.infeasible);
  EXPECT_EQ(a.crb_worst_m2, b.crb_worst_m2);
  EXPECT_EQ(a.rate_sum_bps, b.rate_sum_bps);
  EXPECT_EQ(a.min_distance_m, b.min_distance_m);
  EXPECT_EQ(a.uav_rates_bps, b.uav_rates_bps);
  EXPECT_EQ(a.user_rates_bps, b.user_rates_bps);
  EXPECT_EQ(a.target_crbs_m2, b.target_crbs_m2);
  EXPECT_EQ(a.mumps_retries_failure, b.mumps_retries_failure);
  EXPECT_EQ(a.mumps_retries_inaccurate, b.mumps_retries_inaccurate);
  EXPECT_EQ(a.clipped_stages, b.clipped_stages);
  EXPECT_EQ(a.charged_energy_j, b.charged_energy_j);
  EXPECT_EQ(a.posterior_crb_m2, b.posterior_crb_m2);
}

TEST(RunRows, RecordAndCsvRoundTripEveryFieldExactly) {
  for (int run = 0; run < 5; ++run) {
    const RunRow r = sample_row(run);
    expect_same(deserialise_run_row(serialise(r)), r);
  }
  RunRow odd = sample_row(0);
  odd.crb_m2 = std::numeric_limits<double>::infinity();
  odd.error_sq_m2 = std::numeric_limits<double>::quiet_NaN();
  const RunRow back = deserialise_run_row(serialise(odd));
  EXPECT_TRUE(std::isinf(back.crb_m2));
  EXPECT_TRUE(std::isnan(back.error_sq_m2));

  // runs.csv: the header is the column table, each row the record with commas.
  const std::vector<RunRow> rows{sample_row(0), sample_row(1)};
  const std::string csv = runs_csv(rows);
  std::string header;
  for (const std::string& c : run_columns()) header += (header.empty() ? "" : ",") + c;
  EXPECT_EQ(csv.substr(0, csv.find('\n')), header);
  EXPECT_EQ(header,
            "run,seed,error_sq_m2,grid_error_sq_m2,crb_m2,rate_avg_bps,energy_j,waypoints,"
            "hover_points,stages,iterations,solve_s,solver_failure,infeasible,crb_worst_m2,"
            "rate_sum_bps,min_distance_m,uav_rates_bps,user_rates_bps,target_crbs_m2,"
            "mumps_retries_failure,mumps_retries_inaccurate,clipped_stages,"
            "charged_energy_j,posterior_crb_m2");
  std::string line = csv.substr(csv.find('\n') + 1);
  line = line.substr(0, line.find('\n'));
  for (char& c : line) c = c == ',' ? ' ' : c;
  expect_same(deserialise_run_row(line), rows[0]);
}

TEST(RunRows, MalformedRecordsNameTheField) {
  const std::string good = serialise(sample_row(1));
  const auto error_of = [](const std::string& text) {
    try {
      deserialise_run_row(text);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  // One field short or one too many, named by count against the column table's.
  const std::size_t n = run_columns().size();
  EXPECT_NE(error_of(good.substr(0, good.rfind(' ')))
                .find(fmt::format("{} fields, expected {}", n - 1, n)),
            std::string::npos)
      << error_of(good.substr(0, good.rfind(' ')));
  EXPECT_NE(error_of(good + " 0").find(fmt::format("{} fields", n + 1)), std::string::npos);
  // Field 14 (infeasible), a flag: only 0 or 1.
  std::string bad_flag = good;
  std::size_t at = 0;
  for (int i = 0; i < 13; ++i) at = bad_flag.find(' ', at) + 1;
  bad_flag[at] = '2';
  EXPECT_NE(error_of(bad_flag).find("field 14 (infeasible) = '2'"), std::string::npos);
  // A list cell: every number read whole.
  std::string bad_list = good;
  bad_list.at(bad_list.rfind(';') + 1) = 'z';
  EXPECT_NE(error_of(bad_list).find("(uav_rates_bps)"), std::string::npos) << error_of(bad_list);
  std::string bad_number = good;
  bad_number.at(bad_number.find(' ', bad_number.find(' ') + 1) + 1) = 'x';
  EXPECT_NE(error_of(bad_number).find("(error_sq_m2)"), std::string::npos);
  EXPECT_NE(error_of("").find("1 fields"), std::string::npos);
}

TEST(MonteCarloSummary, FailuresApartMeansOverAllAndSuccessfulRuns) {
  std::vector<RunRow> rows;
  for (int r = 0; r < 8; ++r) rows.push_back(sample_row(r));
  // Failures: runs 1, 4, 7; infeasible: runs 2, 6; successful: 0, 3, 5.
  const MonteCarloSummary s = summarise(rows);
  EXPECT_EQ(s.runs, 8);
  EXPECT_EQ(s.solver_failures, 3);
  EXPECT_EQ(s.infeasible_runs, 2);
  EXPECT_EQ(s.successful_runs, 3);
  EXPECT_EQ(s.clipped_runs, 1);  // run 3: clipped, not infeasible, so still successful
  double mse = 0, crb = 0, ok_mse = 0, ok_crb = 0, ok_rate = 0;
  for (const RunRow& r : rows) {
    mse += r.error_sq_m2 / 8;
    crb += r.crb_m2 / 8;
  }
  for (const int r : {0, 3, 5}) {
    ok_mse += rows[r].error_sq_m2 / 3;
    ok_crb += rows[r].crb_m2 / 3;
    ok_rate += rows[r].rate_avg_bps / 3;
  }
  EXPECT_NEAR(s.mse_m2, mse, 1e-15);
  EXPECT_NEAR(s.mse_over_crb, mse / crb, 1e-12);
  EXPECT_NEAR(s.mse_m2_successful, ok_mse, 1e-15);
  EXPECT_NEAR(s.crb_m2_mean_successful, ok_crb, 1e-15);
  EXPECT_NEAR(s.mse_over_crb_successful, ok_mse / ok_crb, 1e-12);
  EXPECT_NEAR(s.rate_avg_bps_mean_successful, ok_rate, 1e-6);
  // The intervals are over all runs and hold their estimates.
  for (const auto& [ci, value] :
       {std::pair{s.mse_m2_ci, s.mse_m2}, std::pair{s.crb_m2_mean_ci, s.crb_m2_mean},
        std::pair{s.mse_over_crb_ci, s.mse_over_crb},
        std::pair{s.rate_avg_bps_mean_ci, s.rate_avg_bps_mean}}) {
    ASSERT_TRUE(ci.defined());
    EXPECT_TRUE(ci.contains(value)) << ci.lo << " " << value << " " << ci.hi;
    EXPECT_LT(ci.lo, ci.hi);
  }
}

// A run whose squared error passes kGrossErrorFactor x its own CRB is counted apart, and the
// MSE of the other runs is given beside the MSE over all of them; at the factor itself a run
// still counts as an ordinary one.
TEST(MonteCarloSummary, GrossErrorsCountedApart) {
  std::vector<RunRow> rows;
  for (int r = 0; r < 6; ++r) rows.push_back(sample_row(r));
  EXPECT_EQ(summarise(rows).gross_error_runs, 0);            // the sample errors are 2-7 CRBs
  rows[1].error_sq_m2 = 2.67e6;                              // a mirror image (Fig. 8, 10 kJ)
  rows[4].error_sq_m2 = kGrossErrorFactor * rows[4].crb_m2;  // on the factor: ordinary
  rows[5].error_sq_m2 = std::nextafter(kGrossErrorFactor * rows[5].crb_m2, 1e300);
  EXPECT_TRUE(is_gross_error(rows[1]));
  EXPECT_FALSE(is_gross_error(rows[4]));
  EXPECT_TRUE(is_gross_error(rows[5]));
  const MonteCarloSummary s = summarise(rows);
  EXPECT_EQ(s.gross_error_runs, 2);
  double fine = 0.0, all = 0.0;
  for (const int r : {0, 2, 3, 4}) fine += rows[r].error_sq_m2 / 4;
  for (const RunRow& r : rows) all += r.error_sq_m2 / 6;
  EXPECT_NEAR(s.mse_m2_without_gross, fine, 1e-15);
  EXPECT_NEAR(s.mse_m2, all, 1e-9);
  // Every run gross: no MSE without them.
  for (RunRow& r : rows) r.error_sq_m2 = 1e6;
  EXPECT_TRUE(std::isnan(summarise(rows).mse_m2_without_gross));
}

TEST(MonteCarloSummary, DegenerateCases) {
  // One run: means, but no interval.
  const MonteCarloSummary one = summarise({sample_row(0)});
  EXPECT_EQ(one.successful_runs, 1);
  EXPECT_EQ(one.mse_m2, sample_row(0).error_sq_m2);
  EXPECT_FALSE(one.mse_m2_ci.defined());
  EXPECT_FALSE(one.rate_avg_bps_mean_ci.defined());
  // Every run failed: the counts, the means over all runs, none over the successful ones.
  std::vector<RunRow> failed;
  for (int r = 0; r < 4; ++r) {
    failed.push_back(sample_row(r));
    failed.back().solver_failure = true;
  }
  const MonteCarloSummary f = summarise(failed);
  EXPECT_EQ(f.solver_failures, 4);
  EXPECT_EQ(f.successful_runs, 0);
  EXPECT_GT(f.mse_m2, 0.0);
  EXPECT_TRUE(f.mse_m2_ci.defined());
  EXPECT_TRUE(std::isnan(f.mse_m2_successful));
  EXPECT_TRUE(std::isnan(f.mse_over_crb_successful));
  EXPECT_TRUE(std::isnan(f.rate_avg_bps_mean_successful));
}

// A point's seed depends on the point (key, value as a number, approach) and the base seed only.
TEST(PointSeed, DependsOnThePointAlone) {
  const std::uint64_t a = point_seed(1, "uav.energy_j", 10000, "tradeoff");
  EXPECT_EQ(a, point_seed(1, "uav.energy_j", 1e4, "tradeoff"));
  std::set<std::uint64_t> seeds{a};
  seeds.insert(point_seed(2, "uav.energy_j", 10000, "tradeoff"));
  seeds.insert(point_seed(1, "uav.energy_j", 15000, "tradeoff"));
  seeds.insert(point_seed(1, "uav.energy_j", 10000, "straight"));
  seeds.insert(point_seed(1, "design.eta", 10000, "tradeoff"));
  seeds.insert(1);  // nor the base seed itself (the common-noise seed)
  EXPECT_EQ(seeds.size(), 6u);
}

// The estimator check (issue 9): on the straight path (no design to solve) the refined MLE's MSE
// is close to the CRB. At full size (scripts/mle_efficiency.py: 1000 runs, 35 kJ, seeds 11 and
// 12) MSE/CRB is 1.072 [0.994, 1.153] and 1.075 [0.994, 1.160], 3 s each. Here a short mission
// (12 kJ, N_stg = 10: 39 waypoints, 7 hovering points) with 300 runs in this process (0.6 s):
// measured 0.927 [0.807, 1.059]. Its 95% bootstrap interval must be at most 0.5 wide (enough runs
// to say something) and overlap [0.9, 1.2]: an estimator or a CRB off by 30% or more misses that,
// the Monte Carlo noise at this size (half-width about 0.13) does not.
TEST(Estimator, MseOverCrbOfTheStraightPathIsCloseToOne) {
  const Scenario sc = load_scenario("", {"uav.energy_j=12000", "design.n_stage=10"});
  MissionOptions o;
  o.approach = Approach::straight;
  o.seed = 11;
  const MonteCarloResult r = run_monte_carlo(sc, o, 300, 1, nullptr);
  const MonteCarloSummary& s = r.summary;
  EXPECT_EQ(s.solver_failures, 0);
  ASSERT_TRUE(s.mse_over_crb_ci.defined());
  EXPECT_LT(s.mse_over_crb_ci.hi - s.mse_over_crb_ci.lo, 0.5);
  EXPECT_LT(s.mse_over_crb_ci.lo, 1.2) << s.mse_over_crb;
  EXPECT_GT(s.mse_over_crb_ci.hi, 0.9) << s.mse_over_crb;
  EXPECT_TRUE(s.mse_over_crb_ci.contains(s.mse_over_crb));
}

}  // namespace
}  // namespace isac
