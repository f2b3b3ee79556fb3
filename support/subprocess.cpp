#include "isac/support/subprocess.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

extern char** environ;

namespace isac {
namespace {

// A file descriptor closed when it goes out of scope.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(Fd&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  Fd& operator=(Fd&&) = delete;
  ~Fd() { reset(); }
  int get() const { return fd_; }
  void reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  int* out() { return &fd_; }

 private:
  int fd_ = -1;
};

struct Pipe {
  Fd read, write;
};

Pipe make_pipe() {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("run_program: pipe failed: ") + std::strerror(errno));
  Pipe p;
  *p.read.out() = fds[0];
  *p.write.out() = fds[1];
  return p;
}

// Spawn attributes and file actions, released however run_program leaves.
struct SpawnSetup {
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attr;
  SpawnSetup() {
    posix_spawn_file_actions_init(&actions);
    posix_spawnattr_init(&attr);
  }
  ~SpawnSetup() {
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
  }
  SpawnSetup(const SpawnSetup&) = delete;
  SpawnSetup& operator=(const SpawnSetup&) = delete;
};

// Blocks SIGPIPE in this thread for its lifetime and swallows a SIGPIPE raised meanwhile, so a
// write to a child that has gone gives EPIPE instead of ending this process.
class SigpipeBlock {
 public:
  SigpipeBlock() {
    sigset_t pipe_set;
    sigemptyset(&pipe_set);
    sigaddset(&pipe_set, SIGPIPE);
    sigset_t pending;
    sigpending(&pending);
    was_pending_ = sigismember(&pending, SIGPIPE) == 1;
    pthread_sigmask(SIG_BLOCK, &pipe_set, &old_);
  }
  ~SigpipeBlock() {
    sigset_t pending;
    sigpending(&pending);
    if (!was_pending_ && sigismember(&pending, SIGPIPE) == 1) {
      sigset_t pipe_set;
      sigemptyset(&pipe_set);
      sigaddset(&pipe_set, SIGPIPE);
      const timespec zero{0, 0};
      while (sigtimedwait(&pipe_set, nullptr, &zero) < 0 && errno == EINTR) {
      }
    }
    pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }
  SigpipeBlock(const SigpipeBlock&) = delete;
  SigpipeBlock& operator=(const SigpipeBlock&) = delete;

 private:
  sigset_t old_;
  bool was_pending_ = false;
};

// Appends what `fd` has to `text` (up to `limit` bytes); false at end of file or error.
bool drain(int fd, std::string& text, bool& truncated, std::size_t limit) {
  char buf[65536];
  const ssize_t n = ::read(fd, buf, sizeof buf);
  if (n < 0 && (errno == EINTR || errno == EAGAIN)) return true;
  if (n <= 0) return false;
  const std::size_t room = text.size() < limit ? limit - text.size() : 0;
  const auto got = static_cast<std::size_t>(n);
  text.append(buf, std::min(room, got));
  if (got > room) truncated = true;
  return true;
}

// This process's environment with each "NAME=value" of `set` in it (replacing NAME).
std::vector<std::string> child_environment(const std::vector<std::string>& set) {
  const auto name_of = [](const std::string& entry) { return entry.substr(0, entry.find('=')); };
  std::vector<std::string> names;
  for (const std::string& e : set) {
    const std::size_t eq = e.find('=');
    if (eq == 0 || eq == std::string::npos)
      throw std::invalid_argument("run_program: environment entry '" + e + "' is not NAME=value");
    names.push_back(name_of(e));
  }
  std::vector<std::string> env;
  for (char** v = environ; *v != nullptr; ++v) {
    const std::string entry = *v;
    if (std::find(names.begin(), names.end(), name_of(entry)) == names.end()) env.push_back(entry);
  }
  env.insert(env.end(), set.begin(), set.end());
  return env;
}

}  // namespace

std::string ProgramResult::status_text() const {
  if (!started) return error;
  if (timed_out) return "timed out after " + std::to_string(std::lround(timeout_s)) + " s";
  if (signal != 0)
    return "killed by signal " + std::to_string(signal) + " (" + ::strsignal(signal) + ")";
  return "exit status " + std::to_string(exit_code);
}

ProgramResult run_program(const std::vector<std::string>& argv, const ProgramOptions& options) {
  if (argv.empty() || argv.front().empty())
    throw std::invalid_argument("run_program: no program given");
  ProgramResult result;
  result.timeout_s = options.timeout_s;
  const std::vector<std::string> env_entries = options.environment.empty()
                                                   ? std::vector<std::string>{}
                                                   : child_environment(options.environment);
  Pipe in = make_pipe(), out = make_pipe(), err = make_pipe();

  SpawnSetup spawn;
  // dup2 clears close-on-exec on the target; every other fd of ours is closed in the child.
  posix_spawn_file_actions_adddup2(&spawn.actions, in.read.get(), STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&spawn.actions, out.write.get(), STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(
      &spawn.actions, options.stderr_to_stdout ? out.write.get() : err.write.get(), STDERR_FILENO);
  posix_spawn_file_actions_addclosefrom_np(&spawn.actions, STDERR_FILENO + 1);
  if (!options.cwd.empty())
    posix_spawn_file_actions_addchdir_np(&spawn.actions, options.cwd.c_str());
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  sigaddset(&defaults, SIGXFSZ);
  posix_spawnattr_setsigmask(&spawn.attr, &none);
  posix_spawnattr_setsigdefault(&spawn.attr, &defaults);
  posix_spawnattr_setflags(&spawn.attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);

  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<char*> envp;
  for (const std::string& e : env_entries) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  pid_t pid = -1;
  const int rc = ::posix_spawnp(&pid, args[0], &spawn.actions, &spawn.attr, args.data(),
                                options.environment.empty() ? environ : envp.data());
  if (rc != 0) {
    result.error = "cannot run '" + argv.front() + "': " + std::strerror(rc);
    return result;
  }
  result.started = true;
  in.read.reset();
  out.write.reset();
  err.write.reset();
  ::fcntl(in.write.get(), F_SETFL, ::fcntl(in.write.get(), F_GETFL) | O_NONBLOCK);
  if (options.stdin_text.empty()) in.write.reset();

  const SigpipeBlock sigpipe_blocked;
  using Clock = std::chrono::steady_clock;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(std::max(0.0, options.timeout_s)));
  std::size_t written = 0;
  bool out_open = true, err_open = true;
  while (out_open || err_open || in.write.get() >= 0) {
    int wait_ms = -1;
    if (options.timeout_s > 0) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
      if (left.count() <= 0) {
        ::kill(pid, SIGKILL);
        result.timed_out = true;
        break;
      }
      wait_ms = static_cast<int>(std::min<long long>(left.count(), 1 << 30));
    }
    pollfd fds[3] = {{out_open ? out.read.get() : -1, POLLIN, 0},
                     {err_open ? err.read.get() : -1, POLLIN, 0},
                     {in.write.get(), POLLOUT, 0}};
    if (::poll(fds, 3, wait_ms) < 0) {
      if (errno == EINTR) continue;
      ::kill(pid, SIGKILL);
      result.error = std::string("poll failed: ") + std::strerror(errno);
      break;
    }
    if (fds[0].revents != 0)
      out_open = drain(out.read.get(), result.stdout_text, result.stdout_truncated,
                       options.capture_limit_bytes);
    if (fds[1].revents != 0)
      err_open = drain(err.read.get(), result.stderr_text, result.stderr_truncated,
                       options.capture_limit_bytes);
    if (fds[2].revents & POLLOUT) {
      const ssize_t w = ::write(in.write.get(), options.stdin_text.data() + written,
                                options.stdin_text.size() - written);
      if (w > 0) written += static_cast<std::size_t>(w);
      if ((w < 0 && errno != EINTR && errno != EAGAIN) || written == options.stdin_text.size())
        in.write.reset();
    } else if (fds[2].revents & (POLLERR | POLLHUP)) {
      in.write.reset();  // the child closed its input
    }
  }
  in.write.reset();
  out.read.reset();
  err.read.reset();
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status) && !result.timed_out) result.signal = WTERMSIG(status);
  return result;
}

}  // namespace isac
