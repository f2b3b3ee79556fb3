#include "isac/support/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>

namespace isac {

namespace fs = std::filesystem;

namespace {

// The paths a signal must remove, in static storage so that the handler reads them without
// allocating or locking. A slot goes free -> filling (the owner writes the path) -> live (the
// handler may unlink it) -> free; only a live slot of this process is touched.
constexpr int kSlots = 256;
constexpr std::size_t kPathBytes = 4096;
enum SlotState : int { kFree = 0, kFilling = 1, kLive = 2 };
struct Slot {
  std::atomic<int> state{kFree};
  std::atomic<pid_t> pid{0};
  char path[kPathBytes];
};
Slot g_slots[kSlots];

// A slot holding `path`, or -1 when the table is full or the path too long (then only the
// exception path removes it).
int claim_slot(const fs::path& path) {
  const std::string& text = path.native();
  if (text.size() + 1 > kPathBytes) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (g_slots[i].state.compare_exchange_strong(expected, kFilling)) {
      std::memcpy(g_slots[i].path, text.c_str(), text.size() + 1);
      g_slots[i].pid.store(::getpid());
      g_slots[i].state.store(kLive);
      return i;
    }
  }
  return -1;
}

void release_slot(int& slot) {
  if (slot >= 0) g_slots[slot].state.store(kFree);
  slot = -1;
}

extern "C" void cleanup_and_die(int sig) {
  const int saved = errno;
  const pid_t self = ::getpid();
  for (Slot& s : g_slots) {
    if (s.state.load() == kLive && s.pid.load() == self) ::unlink(s.path);
  }
  errno = saved;
  // The default action, so that the exit status says which signal ended the process. The
  // signal is blocked while its handler runs; it is delivered again when this returns.
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

fs::path temporary_for(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  return target.parent_path() /
         (target.filename().string() + ".tmp-" + std::to_string(static_cast<long>(::getpid())) +
          "-" + std::to_string(counter++));
}

}  // namespace

AtomicFile::AtomicFile(fs::path target) : target_(std::move(target)) {
  if (target_.filename().empty()) fail("the path names a folder, not a file");
  std::error_code ec;
  if (target_.has_parent_path()) {
    fs::create_directories(target_.parent_path(), ec);
    if (ec)
      fail("cannot create the folder " + target_.parent_path().string() + ": " + ec.message());
  }
  tmp_ = temporary_for(target_);
  // Listed before it exists: a signal between open and the listing would leave it behind.
  slot_ = claim_slot(tmp_);
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd_ < 0) {
    const int e = errno;
    tmp_.clear();  // nothing of ours to remove
    fail(std::strerror(e));
  }
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !tmp_.empty()) ::unlink(tmp_.c_str());
  release_slot(slot_);
}

void AtomicFile::fail(const std::string& reason) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  tmp_.clear();
  release_slot(slot_);
  throw OutputError("cannot write " + target_.string() + ": " + reason);
}

void AtomicFile::write(std::string_view data) {
  if (fd_ < 0) fail("the file is already closed");
  while (!data.empty()) {
    const ssize_t w = ::write(fd_, data.data(), data.size());
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) fail(w < 0 ? std::strerror(errno) : "no space written");
    data.remove_prefix(static_cast<std::size_t>(w));
  }
}

void AtomicFile::commit() {
  if (fd_ < 0) fail("the file is already closed");
  // fsync before the rename: after a crash the target is the old file or the whole new one.
  if (::fsync(fd_) != 0) fail(std::strerror(errno));
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail(std::strerror(errno));
  if (::rename(tmp_.c_str(), target_.c_str()) != 0) fail(std::strerror(errno));
  committed_ = true;
  release_slot(slot_);
}

void write_file_atomically(const fs::path& path, std::string_view content) {
  AtomicFile file(path);
  file.write(content);
  file.commit();
}

void install_signal_cleanup() {
  struct sigaction action {};
  action.sa_handler = cleanup_and_die;
  sigemptyset(&action.sa_mask);
  // The other two are blocked while one runs: one cleanup, then the first signal's end.
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&action.sa_mask, sig);
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) ::sigaction(sig, &action, nullptr);
}

ResultFiles::ResultFiles(std::vector<fs::path> files) : files_(std::move(files)) {
  for (const fs::path& f : files_) slots_.push_back(claim_slot(f));
}

ResultFiles::~ResultFiles() {
  if (!committed_) {
    // Files only, as the signal handler's unlink: a folder in a result file's place is the
    // user's, and the reason the write failed.
    for (const fs::path& f : files_) ::unlink(f.c_str());
  }
  for (int& slot : slots_) release_slot(slot);
}

void ResultFiles::write(const fs::path& path, std::string_view content) {
  if (std::find(files_.begin(), files_.end(), path) == files_.end())
    throw std::logic_error("ResultFiles::write: " + path.string() + " is not in the set");
  write_file_atomically(path, content);
}

void ResultFiles::commit() {
  committed_ = true;
  for (int& slot : slots_) release_slot(slot);
}

}  // namespace isac
