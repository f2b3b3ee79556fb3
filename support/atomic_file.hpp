// Output files that are either complete or absent: written under a temporary name next to the
// target and renamed into place (rename(2) replaces the target in one step).
//
// Contract
//  - write_file_atomically(path, content) creates the parent folders, writes `content` to
//    "<path>.tmp-<pid>-<n>" (created exclusively, in the target's folder so the rename stays on
//    one file system), flushes it to disk (fsync), and renames it to `path`.
//  - On any failure (folder not creatable or not writable, disk full or a file-size limit,
//    a directory in place of the target) it removes its temporary, leaves an existing `path`
//    untouched, and throws OutputError: "cannot write <path>: <reason>".
//  - AtomicFile is the same for content written in pieces: commit() does the rename; a file
//    destroyed without a successful commit() (an exception, a failed write) removes its
//    temporary. write() and commit() throw OutputError as above.
//  - Thread- and process-safe: two writers of one path never share a temporary; the last
//    rename wins.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace isac {

class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();  // removes the temporary unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(std::string_view data);
  void commit();

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temporary() const { return tmp_; }

 private:
  [[noreturn]] void fail(const std::string& reason);
  std::filesystem::path target_;
  std::filesystem::path tmp_;
  int fd_ = -1;
  bool committed_ = false;
};

void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace isac
