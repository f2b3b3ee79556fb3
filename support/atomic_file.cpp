#include "isac/support/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace isac {

namespace fs = std::filesystem;

namespace {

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
}

void AtomicFile::fail(const std::string& reason) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  tmp_.clear();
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
}

void write_file_atomically(const fs::path& path, std::string_view content) {
  AtomicFile file(path);
  file.write(content);
  file.commit();
}

}  // namespace isac
