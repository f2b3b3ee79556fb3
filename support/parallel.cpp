#include "isac/support/parallel.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <iostream>
#include <sstream>
#include <system_error>
#include <thread>
#include <vector>

namespace isac {

std::uint64_t task_seed(std::uint64_t base_seed, int task) {
  std::uint64_t z = base_seed + (static_cast<std::uint64_t>(task) + 1) * 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::uint64_t point_seed(std::uint64_t base_seed, std::string_view key, double value,
                         std::string_view approach) {
  const std::string label = fmt::format("{}={};approach={}", key, value, approach);
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a 64
  for (const char c : label) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return task_seed(base_seed ^ h, 0);
}

// ---- ProgressReporter -------------------------------------------------------------------------

namespace {

std::string duration_text(double s) {
  const long t = std::lround(s);
  std::ostringstream os;
  if (t >= 3600)
    os << t / 3600 << " h " << (t % 3600) / 60 << " min";
  else if (t >= 60)
    os << t / 60 << " min " << t % 60 << " s";
  else
    os << t << " s";
  return os.str();
}

constexpr double kBarRedrawS = 0.1;  // a terminal redraw rate the eye can follow
constexpr int kBarWidth = 30;

}  // namespace

ProgressReporter::ProgressReporter(int total, ProgressOptions options)
    : ProgressReporter(total, std::move(options), std::cerr, isatty(2) != 0) {}

ProgressReporter::ProgressReporter(int total, ProgressOptions options, std::ostream& out,
                                   bool terminal)
    : out_(&out),
      terminal_(terminal),
      options_(std::move(options)),
      total_(std::max(total, 0)),
      start_(Clock::now()),
      last_print_(start_) {}

ProgressReporter::~ProgressReporter() { finish(); }

int ProgressReporter::done() const {
  std::lock_guard lock(mutex_);
  return done_;
}

void ProgressReporter::advance(int units) {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  done_ = std::min(done_ + units, total_);
  const double since = std::chrono::duration<double>(Clock::now() - last_print_).count();
  if (since >= (terminal_ ? kBarRedrawS : options_.plain_interval_s)) print_locked(false);
}

void ProgressReporter::finish() {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  print_locked(true);
}

std::string ProgressReporter::eta_text(double elapsed_s) const {
  if (done_ >= total_) return "done in " + duration_text(elapsed_s);
  if (done_ == 0) return "ETA unknown";
  return "ETA " + duration_text(elapsed_s * (total_ - done_) / done_);
}

void ProgressReporter::print_locked(bool final_line) {
  last_print_ = Clock::now();
  if (options_.quiet) return;
  const double elapsed = std::chrono::duration<double>(last_print_ - start_).count();
  const int percent = total_ > 0 ? static_cast<int>(100.0 * done_ / total_) : 100;
  std::ostringstream os;
  if (terminal_) {
    const int filled = total_ > 0 ? kBarWidth * done_ / total_ : kBarWidth;
    os << '\r' << options_.label << " [" << std::string(filled, '#')
       << std::string(kBarWidth - filled, '-') << "] "
       << (percent < 10    ? "  "
           : percent < 100 ? " "
                           : "")
       << percent << "% " << done_ << '/' << total_ << ' ' << eta_text(elapsed) << "\x1b[K";
    if (final_line) os << '\n';
  } else {
    os << options_.label << ": " << done_ << '/' << total_ << " (" << percent << "%), "
       << duration_text(elapsed) << " elapsed, " << eta_text(elapsed) << '\n';
  }
  *out_ << os.str() << std::flush;  // one write per line: lines of two reporters do not mix
}

// ---- run_parallel -------------------------------------------------------------------------------

namespace {

int thread_count(int n_tasks, int n_threads) {
  if (n_threads <= 0) n_threads = static_cast<int>(std::thread::hardware_concurrency());
  return std::clamp(n_threads, 1, std::max(n_tasks, 1));
}

}  // namespace

void run_parallel(int n_tasks, int n_threads, const std::function<void(int task)>& task,
                  ProgressReporter* progress) {
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr first_error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (int i = next++; i < n_tasks && !failed; i = next++) {
      try {
        task(i);
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!first_error) first_error = std::current_exception();
        failed = true;
        break;
      }
      if (progress) progress->advance();
    }
  };
  const int n = thread_count(n_tasks, n_threads);
  std::vector<std::thread> threads;
  try {
    for (int t = 1; t < n; ++t) threads.emplace_back(worker);
  } catch (const std::system_error&) {
    // Out of threads: the ones running (and this one) share the work; results do not change.
  }
  worker();  // the calling thread works too
  for (std::thread& t : threads) t.join();
  if (progress) progress->finish();
  if (first_error) std::rethrow_exception(first_error);
}

}  // namespace isac
