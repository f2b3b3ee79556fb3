// IpoptSolver's use of the project's KKT factorisation (linear_solver "ldl"): it agrees with
// MUMPS, a failed attempt is solved again with MUMPS and counted, this solver's own options
// (ldl_attempt_max_iter, ldl_max_kkt_rows) are checked by name, and KKT systems above
// ldl_max_kkt_rows run on MUMPS. (Moved from tests/solve_engine_speed_test.cpp, issue 20.)
#include <gtest/gtest.h>

#include <cmath>

#include <string>

#include "fixtures.hpp"
#include "isac/solvers/ipopt_solver.hpp"
#include "isac/solvers/ldl_kkt/ldl_kkt.h"
#include "test_problems.hpp"

namespace isac {
namespace {

namespace tp = test_problems;

using test::ldl_factorisations;

TEST(LdlKkt, IsLinkedAndAgreesWithMumpsOnHs071) {
  ASSERT_TRUE(IpoptSolver::ldl_available());
  const CompiledNlp nlp(tp::hs071());
  const long long before = ldl_factorisations();
  const SolveResult ldl = IpoptSolver({{"linear_solver", std::string("ldl")}}).solve(nlp, {});
  EXPECT_GT(ldl_factorisations(), before);
  const SolveResult mumps = IpoptSolver({{"linear_solver", std::string("mumps")}}).solve(nlp, {});
  ASSERT_TRUE(ldl.success) << describe(ldl);
  ASSERT_TRUE(mumps.success) << describe(mumps);
  EXPECT_EQ(ldl.status, "Solve_Succeeded");
  EXPECT_EQ(ldl.iterations, mumps.iterations);
  for (std::size_t i = 0; i < ldl.x.size(); ++i) EXPECT_NEAR(ldl.x[i], mumps.x[i], 1e-7) << i;
  EXPECT_NEAR(ldl.objective, 17.0140173, 1e-6);
  EXPECT_LE(ldl.max_violation, 1e-6);  // Ipopt's default constr_viol_tol is 1e-4
}

TEST(LdlKkt, AFailedAttemptIsSolvedAgainWithMumpsAndCounted) {
  const CompiledNlp nlp(tp::hs071());
  const IpoptSolver::MumpsRetries before = IpoptSolver::mumps_retries();
  const IpoptSolver::MumpsRetries mine = IpoptSolver::thread_mumps_retries();
  const SolveResult r = IpoptSolver({{"ldl_attempt_max_iter", 2}}).solve(nlp, {});
  ASSERT_TRUE(r.success) << describe(r);
  EXPECT_NE(r.status.find("(MUMPS, after Maximum_Iterations_Exceeded with the LDL^T)"),
            std::string::npos)
      << r.status;
  EXPECT_GT(r.iterations, 2);  // both runs counted
  EXPECT_NEAR(r.objective, 17.0140173, 1e-6);
  const IpoptSolver::MumpsRetries after = IpoptSolver::mumps_retries();
  EXPECT_EQ(after.after_failure - before.after_failure, 1);
  EXPECT_EQ(after.after_inaccurate_success, before.after_inaccurate_success);
  EXPECT_EQ(IpoptSolver::thread_mumps_retries().after_failure - mine.after_failure, 1);
  // The caller's own limit is not the attempt's: no retry, Ipopt's status as it is.
  const SolveResult limited =
      IpoptSolver({{"ldl_attempt_max_iter", 2}, {"max_iter", 2}}).solve(nlp, {});
  EXPECT_EQ(limited.status, "Maximum_Iterations_Exceeded");
  EXPECT_EQ(limited.iterations, 2);
  EXPECT_EQ(IpoptSolver::mumps_retries().after_failure, after.after_failure);
}

// The inaccurate-success path: with ldl_inaccurate_above far below any backward error that
// refinement reaches, hs071 still succeeds on the LDL^T (its solves are fine), but its last
// factorisation counts inaccurate solves, so the solve is run again with MUMPS, says why, and is
// counted apart from the retries after a failure. The limit is the attempt's alone.
TEST(LdlKkt, AnInaccurateSuccessIsSolvedAgainWithMumpsAndCounted) {
  const CompiledNlp nlp(tp::hs071());
  const IpoptSolver::MumpsRetries before = IpoptSolver::mumps_retries();
  const IpoptSolver::MumpsRetries mine = IpoptSolver::thread_mumps_retries();
  const SolveResult r = IpoptSolver({{"ldl_inaccurate_above", 1e-300}}).solve(nlp, {});
  ASSERT_TRUE(r.success) << describe(r);
  EXPECT_EQ(r.status.rfind("Solve_Succeeded (MUMPS, after Solve_Succeeded (inaccurate: ", 0), 0u)
      << r.status;
  EXPECT_NE(r.status.find("solves of the last factorisation above 1e-300) with the LDL^T)"),
            std::string::npos)
      << r.status;
  EXPECT_NEAR(r.objective, 17.0140173, 1e-6);
  const IpoptSolver::MumpsRetries after = IpoptSolver::mumps_retries();
  EXPECT_EQ(after.after_inaccurate_success - before.after_inaccurate_success, 1);
  EXPECT_EQ(after.after_failure, before.after_failure);
  EXPECT_EQ(
      IpoptSolver::thread_mumps_retries().after_inaccurate_success - mine.after_inaccurate_success,
      1);
  // The default limit is back for the next solve: no retry.
  const SolveResult plain = IpoptSolver().solve(nlp, {});
  EXPECT_EQ(plain.status, "Solve_Succeeded");
  EXPECT_EQ(IpoptSolver::mumps_retries().after_inaccurate_success, after.after_inaccurate_success);
  for (const OptionValue& bad : {OptionValue(0.0), OptionValue(-1e-10), OptionValue(std::nan("")),
                                 OptionValue(std::string("x"))}) {
    const SolveResult refused = IpoptSolver({{"ldl_inaccurate_above", bad}}).solve(nlp, {});
    EXPECT_FALSE(refused.success);
    EXPECT_EQ(refused.status.rfind("Invalid_Option: ldl_inaccurate_above = ", 0), 0u)
        << refused.status;
    EXPECT_NE(refused.status.find("takes a finite number > 0"), std::string::npos)
        << refused.status;
  }
  EXPECT_TRUE(IpoptSolver::is_option("ldl_inaccurate_above"));
}

TEST(LdlKkt, BadValuesOfItsOwnOptionsAreRejectedByName) {
  const CompiledNlp nlp(tp::hs071());
  for (const char* option : {"ldl_attempt_max_iter", "ldl_max_kkt_rows"}) {
    for (const OptionValue& bad :
         {OptionValue(-1), OptionValue(2.5), OptionValue(std::string("x"))}) {
      const SolveResult r = IpoptSolver({{option, bad}}).solve(nlp, {});
      EXPECT_FALSE(r.success);
      EXPECT_EQ(r.status.rfind("Invalid_Option: " + std::string(option) + " = ", 0), 0u)
          << r.status;
      EXPECT_EQ(r.x, nlp.nlp().x_start());
    }
    EXPECT_TRUE(IpoptSolver::is_option(option));
  }
}

TEST(LdlKkt, SystemsAboveTheRowLimitRunOnMumps) {
  // HS071's KKT system: 4 variables + 2 constraints + 1 inequality = 7 rows.
  const CompiledNlp nlp(tp::hs071());
  long long before = ldl_factorisations();
  const SolveResult small = IpoptSolver({{"ldl_max_kkt_rows", 7}}).solve(nlp, {});
  ASSERT_TRUE(small.success) << small.status;
  EXPECT_GT(ldl_factorisations(), before) << "7 rows <= 7: the factorisation";
  before = ldl_factorisations();
  const SolveResult large = IpoptSolver({{"ldl_max_kkt_rows", 6}}).solve(nlp, {});
  ASSERT_TRUE(large.success) << large.status;
  EXPECT_EQ(ldl_factorisations(), before) << "7 rows > 6: MUMPS";
  EXPECT_EQ(large.status, "Solve_Succeeded");
  EXPECT_EQ(large.iterations, small.iterations);
}

}  // namespace
}  // namespace isac
