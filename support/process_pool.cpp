#include "isac/support/process_pool.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace isac {
namespace {

// Messages are framed: int32 task (or -1: stop / error), uint64 length, payload.
bool write_all(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

bool read_all(int fd, void* data, std::size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

bool send_message(int fd, std::int32_t task, const std::string& payload) {
  const std::uint64_t n = payload.size();
  return write_all(fd, &task, sizeof task) && write_all(fd, &n, sizeof n) &&
         write_all(fd, payload.data(), payload.size());
}

bool receive_message(int fd, std::int32_t& task, std::string& payload) {
  std::uint64_t n = 0;
  if (!read_all(fd, &task, sizeof task) || !read_all(fd, &n, sizeof n)) return false;
  payload.resize(n);
  return n == 0 || read_all(fd, payload.data(), n);
}

struct Worker {
  pid_t pid = -1;
  int to_worker = -1;    // parent writes task indices
  int from_worker = -1;  // parent reads results
  bool busy = false;
};

// The worker's loop: read a task index, run it, send the result; -1 ends it.
[[noreturn]] void worker_main(int in, int out, const std::function<std::string(int)>& task) {
  for (;;) {
    std::int32_t t = -1;
    std::string unused;
    if (!receive_message(in, t, unused) || t < 0) ::_exit(0);
    try {
      const std::string result = task(t);
      if (!send_message(out, t, result)) ::_exit(1);
    } catch (const std::exception& e) {
      send_message(out, -1, "task " + std::to_string(t) + ": " + e.what());
      ::_exit(1);
    } catch (...) {
      send_message(out, -1, "task " + std::to_string(t) + ": unknown exception");
      ::_exit(1);
    }
  }
}

// Starts a worker. Its pipes are close-on-exec (a program a task starts gets none of them), and
// the child closes the parent's ends of the workers started before it: a worker holding another
// worker's pipe ends would keep that worker's input open after the parent closes it, and (with
// exec) hide its death from the parent.
Worker start_worker(const std::function<std::string(int)>& task,
                    const std::vector<Worker>& earlier) {
  int down[2], up[2];
  if (::pipe2(down, O_CLOEXEC) != 0) {
    throw std::runtime_error(std::string("run_in_processes: pipe failed: ") + std::strerror(errno));
  }
  if (::pipe2(up, O_CLOEXEC) != 0) {
    const int e = errno;
    ::close(down[0]);
    ::close(down[1]);
    throw std::runtime_error(std::string("run_in_processes: pipe failed: ") + std::strerror(e));
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    for (int fd : {down[0], down[1], up[0], up[1]}) ::close(fd);
    throw std::runtime_error(std::string("run_in_processes: fork failed: ") + std::strerror(e));
  }
  if (pid == 0) {
    ::close(down[1]);
    ::close(up[0]);
    for (const Worker& w : earlier) {
      ::close(w.to_worker);
      ::close(w.from_worker);
    }
    worker_main(down[0], up[1], task);
  }
  ::close(down[0]);
  ::close(up[1]);
  return {pid, down[1], up[0], false};
}

void stop_workers(std::vector<Worker>& workers, bool kill) {
  for (Worker& w : workers) {
    if (w.pid < 0) continue;
    if (kill) {
      ::kill(w.pid, SIGKILL);
    } else {
      send_message(w.to_worker, -1, "");
    }
    ::close(w.to_worker);
    ::close(w.from_worker);
    int status = 0;
    ::waitpid(w.pid, &status, 0);
    w.pid = -1;
  }
}

}  // namespace

std::vector<std::string> run_in_processes(int n_tasks, int n_workers,
                                          const std::function<std::string(int)>& task,
                                          ProgressReporter* progress) {
  if (n_workers <= 0)
    n_workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::string> results(static_cast<std::size_t>(std::max(0, n_tasks)));
  if (n_workers == 1 || n_tasks <= 1) {
    for (int t = 0; t < n_tasks; ++t) {
      results[t] = task(t);
      if (progress) progress->advance();
    }
    if (progress) progress->finish();
    return results;
  }
  // A worker that exits early must not kill the parent with SIGPIPE.
  struct sigaction ignore {
  }, old{};
  ignore.sa_handler = SIG_IGN;
  ::sigaction(SIGPIPE, &ignore, &old);
  std::vector<Worker> workers;
  std::string error;
  try {
    for (int i = 0; i < std::min(n_workers, n_tasks); ++i)
      workers.push_back(start_worker(task, workers));
    int next = 0, done = 0;
    for (Worker& w : workers) {
      if (next < n_tasks && send_message(w.to_worker, next, "")) ++next, w.busy = true;
    }
    while (done < n_tasks && error.empty()) {
      std::vector<pollfd> fds;
      for (const Worker& w : workers) fds.push_back({w.from_worker, POLLIN, 0});
      if (::poll(fds.data(), fds.size(), -1) < 0) {
        if (errno == EINTR) continue;
        error = std::string("poll failed: ") + std::strerror(errno);
        break;
      }
      for (std::size_t i = 0; i < workers.size() && error.empty(); ++i) {
        if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        std::int32_t t = -1;
        std::string payload;
        if (!receive_message(workers[i].from_worker, t, payload)) {
          error = "a worker process died unexpectedly";
        } else if (t < 0) {
          error = payload;
        } else {
          results[t] = std::move(payload);
          ++done;
          if (progress) progress->advance();
          workers[i].busy = false;
          if (next < n_tasks && send_message(workers[i].to_worker, next, "")) {
            ++next;
            workers[i].busy = true;
          }
        }
      }
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  stop_workers(workers, !error.empty());
  ::sigaction(SIGPIPE, &old, nullptr);
  if (progress) progress->finish();
  if (!error.empty()) throw std::runtime_error(error);
  return results;
}

}  // namespace isac
