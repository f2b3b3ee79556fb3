// How Ipopt reaches the linear solvers (issue 20, item 1): the project's factorisation under its
// own name, a real HSL under HSL's.
//  - With a stand-in "real HSL" (tests/standin_hsl/: a libhsl.so exporting MA27's routines
//    under HSL's names, with a dense LAPACK factorisation behind them, counting its calls) on
//    the library path, `linear_solver = ma27` runs that library, before and after solves with
//    the project's factorisation in the same process, and `linear_solver = ldl` runs
//    libisac_ldl_kkt.so, not the stand-in. The library path is read when a process starts, so
//    this runs in a child process (this test program again, with LD_LIBRARY_PATH set).
//  - Without any libhsl.so, "ma27" is an error naming libhsl.so, and "ldl" still works.
//  - The project's library exports no HSL name.
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "fixtures.hpp"
#include "isac/solvers/ipopt_solver.hpp"
#include "isac/solvers/ldl_kkt/ldl_kkt.h"
#include "isac/support/subprocess.hpp"
#include "test_problems.hpp"

namespace isac {
namespace {

namespace tp = test_problems;

using test::ldl_factorisations;

// The stand-in's call counter, or -1 when no libhsl.so is loaded in this process.
long long standin_calls() {
  void* handle = dlopen("libhsl.so", RTLD_LAZY | RTLD_NOLOAD);
  if (!handle) return -1;
  const auto count = reinterpret_cast<long long (*)()>(dlsym(handle, "standin_hsl_calls"));
  const long long calls = count ? count() : -2;  // -2: a libhsl.so that is not the stand-in
  dlclose(handle);
  return calls;
}

SolveResult solve_hs071(const std::string& linear_solver) {
  const CompiledNlp nlp(tp::hs071());
  return IpoptSolver({{"linear_solver", linear_solver}}).solve(nlp, {});
}

// The child's part: runs only with the stand-in on the library path.
TEST(IpoptHslLoading, ChildWithTheStandInOnTheLibraryPath) {
  if (!std::getenv("ISAC_HSL_LOADING_CHILD")) GTEST_SKIP() << "run by the parent test";
  ASSERT_TRUE(IpoptSolver::ldl_available());
  for (int round = 0; round < 2; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    const long long ldl_before = ldl_factorisations();
    const long long hsl_before = std::max(standin_calls(), 0LL);
    const SolveResult ma27 = solve_hs071("ma27");
    ASSERT_TRUE(ma27.success) << ma27.status;
    EXPECT_NEAR(ma27.objective, tp::kHs071Objective, 1e-6);
    EXPECT_GT(standin_calls(), hsl_before) << "linear_solver = ma27 did not run the stand-in HSL";
    EXPECT_EQ(ldl_factorisations(), ldl_before) << "ma27 ran the project's factorisation";

    const long long hsl_between = standin_calls();
    const SolveResult ldl = solve_hs071("ldl");
    ASSERT_TRUE(ldl.success) << ldl.status;
    EXPECT_NEAR(ldl.objective, tp::kHs071Objective, 1e-6);
    EXPECT_GT(ldl_factorisations(), ldl_before) << "ldl did not run libisac_ldl_kkt.so";
    EXPECT_EQ(standin_calls(), hsl_between) << "ldl ran the stand-in HSL";
  }
  // The stand-in Ipopt loaded is the test's, from the folder on the library path.
  void* handle = dlopen("libhsl.so", RTLD_LAZY | RTLD_NOLOAD);
  ASSERT_NE(handle, nullptr);
  Dl_info where{};
  ASSERT_NE(dladdr(dlsym(handle, "ma27bd_"), &where), 0);
  EXPECT_NE(std::string(where.dli_fname).find(ISAC_STANDIN_HSL_DIR), std::string::npos)
      << where.dli_fname;
  dlclose(handle);
}

TEST(IpoptHslLoading, RealHslKeepsItsIpoptNameAndTheLdlItsOwn) {
  if (std::getenv("ISAC_HSL_LOADING_CHILD")) GTEST_SKIP() << "the child runs the other test";
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  ProgramOptions options;
  options.timeout_s = 120;
  const ProgramResult child = run_program(
      {"env", "LD_LIBRARY_PATH=" + std::string(ISAC_STANDIN_HSL_DIR), "ISAC_HSL_LOADING_CHILD=1",
       self, "--gtest_filter=IpoptHslLoading.ChildWithTheStandInOnTheLibraryPath"},
      options);
  EXPECT_TRUE(child.succeeded()) << child.status_text() << "\n"
                                 << child.stdout_text << child.stderr_text;
  EXPECT_NE(child.stdout_text.find("[  PASSED  ] 1 test"), std::string::npos) << child.stdout_text;
}

TEST(IpoptHslLoading, WithoutHslMa27IsAnErrorAndLdlStillWorks) {
  if (std::getenv("ISAC_HSL_LOADING_CHILD")) GTEST_SKIP() << "the child runs the other test";
  if (standin_calls() != -1 || dlopen("libhsl.so", RTLD_LAZY | RTLD_NOLOAD)) {
    GTEST_SKIP() << "a libhsl.so is loaded in this process";
  }
  void* probe = dlopen("libhsl.so", RTLD_LAZY);
  if (probe) {
    dlclose(probe);
    GTEST_SKIP() << "this machine has a libhsl.so on its library path";
  }
  const SolveResult ma27 = solve_hs071("ma27");
  EXPECT_FALSE(ma27.success);
  EXPECT_NE(ma27.status.find("libhsl.so"), std::string::npos) << ma27.status;
  const SolveResult ldl = solve_hs071("ldl");
  EXPECT_TRUE(ldl.success) << ldl.status;
  EXPECT_NEAR(ldl.objective, tp::kHs071Objective, 1e-6);
}

TEST(IpoptHslLoading, TheProjectsLibraryExportsNoHslName) {
  void* handle = dlopen("libisac_ldl_kkt.so", RTLD_LAZY | RTLD_NOLOAD);
  ASSERT_NE(handle, nullptr) << "libisac_ldl_kkt.so is not loaded by its own name";
  for (const char* name : {"ma27ad_", "ma27bd_", "ma27cd_", "ma27id_", "ma57ad_", "mc19ad_"}) {
    // dlsym on a handle also searches the library's dependencies; none of them is HSL either.
    EXPECT_EQ(dlsym(handle, name), nullptr) << name;
  }
  EXPECT_NE(dlsym(handle, "isac_ldl_kkt_ma27bd"), nullptr);
  dlclose(handle);
}

}  // namespace
}  // namespace isac
