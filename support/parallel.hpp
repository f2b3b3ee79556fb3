// Monte Carlo plumbing: a small thread pool over task indices, per-task seeds, and a progress
// reporter.
//
// Contract
//  - run_parallel(n_tasks, n_threads, task, progress) calls task(i) once for every i in
//    [0, n_tasks), on min(n_threads, n_tasks) std::threads that take indices from a shared
//    atomic counter (so the order and the thread of each task vary from run to run).
//    n_threads <= 0 means std::thread::hardware_concurrency() (1 if that is unknown).
//  - Results do not depend on the thread count as long as task(i) depends on i only: give each
//    task its own generator, e.g. std::mt19937_64 rng(task_seed(base_seed, i)), and write its
//    result to slot i of a vector sized beforehand (distinct elements; no locking needed).
//  - Exceptions: the first exception a task throws (first in time) is kept; no task starts
//    after it, running tasks finish, all threads are joined, then it is rethrown. Later
//    exceptions are dropped.
//  - progress (may be null) gets advance() after each task that returns normally and
//    finish() once all threads have joined (also when an exception is about to be rethrown).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <mutex>
#include <string>
#include <string_view>

namespace isac {

// The seed of task `task` of a run seeded with `base_seed`: the SplitMix64 output for the
// counter base_seed + (task + 1) * 0x9E3779B97F4A7C15 (Steele, Lea and Flood, 2014). Distinct
// tasks get distinct seeds (the map from task to seed is a bijection for a fixed base seed), and
// the mixing makes neighbouring tasks' seeds unrelated, so std::mt19937_64 streams seeded
// with them do not overlap in practice.
std::uint64_t task_seed(std::uint64_t base_seed, int task);

// The base seed of one point of a sweep (isac sweep), from which its runs take
// task_seed(point_seed, r): task_seed(base_seed ^ h, 0), h the FNV-1a 64 hash of
//   "<key>=<value>;approach=<approach>"
// with <value> the shortest decimal that reads back to the value as a double (so "10000",
// "1e4" and "10000.0" are one point). The seed depends on the point alone, not on its index,
// the other values or the shard that runs it: a local and a sharded sweep give the same
// numbers, and a point keeps its numbers when the sweep gains or loses values. Different
// points (another value or another approach) get unrelated seeds, so their Monte Carlo samples
// are independent. The method and other scenario keys are not part of the point: two sweeps of
// the same points with different solvers see the same noise (a paired comparison); give a
// different --seed for independent sweeps.
std::uint64_t point_seed(std::uint64_t base_seed, std::string_view key, double value,
                         std::string_view approach);

struct ProgressOptions {
  std::string label = "progress";  // printed before the counts
  bool quiet = false;              // print nothing at all
  double plain_interval_s = 10.0;  // not a terminal: at most one line per this many seconds
};

// Thread-safe progress of `total` units of work, on stderr.
//  - stderr a terminal (isatty(2)): one bar line redrawn in place with '\r' (at most every
//    0.1 s), "label [#####-----]  50% 50/100 ETA 12 s", ended with a newline by finish().
//  - otherwise (a log file, CI): a plain line "label: 50/100 (50%), 6 s elapsed, ETA 6 s" at
//    most every plain_interval_s seconds, and one at the end.
class ProgressReporter {
 public:
  explicit ProgressReporter(int total, ProgressOptions options = {});
  // For tests and embedding: write to `out`, drawing a bar when `terminal` is true.
  ProgressReporter(int total, ProgressOptions options, std::ostream& out, bool terminal);
  ~ProgressReporter();  // finish() if not done yet
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  void advance(int units = 1);  // `units` more done
  void finish();                // the final line; later calls do nothing
  int done() const;

 private:
  using Clock = std::chrono::steady_clock;
  void print_locked(bool final_line);
  std::string eta_text(double elapsed_s) const;

  mutable std::mutex mutex_;
  std::ostream* out_;
  bool terminal_;
  ProgressOptions options_;
  int total_;
  int done_ = 0;
  bool finished_ = false;
  Clock::time_point start_;
  Clock::time_point last_print_;
};

void run_parallel(int n_tasks, int n_threads, const std::function<void(int task)>& task,
                  ProgressReporter* progress = nullptr);

}  // namespace isac
