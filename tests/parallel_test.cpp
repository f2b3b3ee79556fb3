// The Monte Carlo runner: every task once, results independent of the thread count, the first
// exception rethrown, well-separated task seeds, and the progress reporter's output.
#include "isac/support/parallel.hpp"
#include "fixtures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "isac/estimation/measurements.hpp"
#include "isac/estimation/mle.hpp"
#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac {
namespace {

using test::default_constants;

// A seeded random task: its result depends on the task index only.
std::vector<double> random_results(int n_tasks, int n_threads) {
  std::vector<double> out(n_tasks);
  run_parallel(n_tasks, n_threads, [&](int i) {
    std::mt19937_64 rng(task_seed(2024, i));
    std::normal_distribution<double> normal;
    double s = 0;
    for (int j = 0; j < 1000 + i % 17; ++j) s += normal(rng);  // uneven task lengths
    out[i] = s;
  });
  return out;
}

TEST(RunParallel, ResultsDoNotDependOnTheThreadCount) {
  const std::vector<double> one = random_results(300, 1);
  EXPECT_EQ(one, random_results(300, 2));
  EXPECT_EQ(one, random_results(300, 5));
  EXPECT_EQ(one, random_results(300, 0));  // hardware_concurrency()
}

TEST(RunParallel, MleMonteCarloDoesNotDependOnTheThreadCount) {
  const ModelConstants k = default_constants();
  const std::vector<Vec2> hs = {{300, 300}, {1200, 250}, {1250, 1200}, {250, 1150}, {760, 740}};
  auto run = [&](int n_threads) {
    std::vector<Vec2> est(40);
    run_parallel(40, n_threads, [&](int i) {
      std::mt19937_64 rng(task_seed(9, i));
      est[i] = estimate_target(k, measure_ranges(k, hs, {200, 1300}, rng)).estimate;
    });
    return est;
  };
  EXPECT_EQ(run(1), run(2));
}

TEST(RunParallel, EveryTaskRunsOnce) {
  std::vector<std::atomic<int>> calls(1000);
  run_parallel(1000, 3, [&](int i) { ++calls[i]; });
  for (const auto& c : calls) EXPECT_EQ(c.load(), 1);
  run_parallel(0, 4, [](int) { FAIL() << "no task to run"; });
}

TEST(RunParallel, TheFirstExceptionIsRethrown) {
  for (int n_threads : {1, 2, 4}) {
    std::atomic<int> started{0};
    try {
      run_parallel(100, n_threads, [&](int i) {
        ++started;
        if (i == 5) throw std::runtime_error("task 5 failed");
      });
      ADD_FAILURE() << "no exception with " << n_threads << " threads";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "task 5 failed");
    }
    // Tasks start in index order: on one thread nothing starts after the failing task.
    if (n_threads == 1) {
      EXPECT_EQ(started.load(), 6);
    }
  }
}

TEST(RunParallel, RunningTasksFinishBeforeTheRethrow) {
  std::atomic<bool> slow_task_done{false};
  EXPECT_THROW(run_parallel(2, 2,
                            [&](int i) {
                              if (i == 1) throw std::logic_error("fails at once");
                              std::this_thread::sleep_for(std::chrono::milliseconds(50));
                              slow_task_done = true;
                            }),
               std::logic_error);
  EXPECT_TRUE(slow_task_done.load());  // the threads were joined first
}

TEST(TaskSeed, DistinctAndWellMixed) {
  std::set<std::uint64_t> seeds;
  for (std::uint64_t base : {0ULL, 1ULL, 2ULL}) {
    for (int i = 0; i < 10000; ++i) seeds.insert(task_seed(base, i));
  }
  EXPECT_EQ(seeds.size(), 30000u);
  // Neighbouring tasks differ in about half of their 64 bits.
  int bits = 0;
  for (int i = 0; i < 1000; ++i)
    bits += __builtin_popcountll(task_seed(1, i) ^ task_seed(1, i + 1));
  EXPECT_NEAR(bits / 1000.0, 32.0, 1.0);
  EXPECT_EQ(task_seed(1, 7), task_seed(1, 7));
}

TEST(ProgressReporter, PlainLinesWhenNotATerminal) {
  std::ostringstream out;
  {
    ProgressReporter p(4, {"mc", false, 0.0}, out, false);  // a line per advance
    run_parallel(
        4, 2, [](int) {}, &p);
    EXPECT_EQ(p.done(), 4);
  }
  const std::string text = out.str();
  EXPECT_EQ(text.find('\r'), std::string::npos);
  EXPECT_NE(text.find("mc: 1/4 (25%)"), std::string::npos) << text;
  EXPECT_NE(text.find("mc: 4/4 (100%)"), std::string::npos) << text;
  EXPECT_NE(text.find("done in"), std::string::npos) << text;
  EXPECT_EQ(text.back(), '\n');
}

TEST(ProgressReporter, PlainLinesAreThrottled) {
  std::ostringstream out;
  ProgressReporter p(1000, {"mc", false, 3600.0}, out, false);
  run_parallel(
      1000, 4, [](int) {}, &p);
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;  // only the final line
  EXPECT_NE(text.find("1000/1000"), std::string::npos);
}

TEST(ProgressReporter, BarOnATerminal) {
  std::ostringstream out;
  ProgressReporter p(10, {"runs", false, 10.0}, out, true);
  p.advance(5);
  p.advance(5);
  p.finish();
  p.finish();  // once only
  const std::string text = out.str();
  EXPECT_EQ(text.front(), '\r');
  EXPECT_NE(text.find("runs ["), std::string::npos) << text;
  EXPECT_NE(text.find("100% 10/10"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);
}

TEST(ProgressReporter, QuietPrintsNothing) {
  std::ostringstream out;
  ProgressReporter p(10, {"q", true, 0.0}, out, false);
  run_parallel(
      10, 2, [](int) {}, &p);
  EXPECT_TRUE(out.str().empty());
  EXPECT_EQ(p.done(), 10);
}

}  // namespace
}  // namespace isac
