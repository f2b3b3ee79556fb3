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
//  - Signals: after install_signal_cleanup(), SIGINT, SIGTERM and SIGHUP remove every live
//    temporary of this process before the process ends of that signal (see below).
//
// A result folder is all or nothing (ResultFiles): a command names the files of its result up
// front, writes them, and commits. Until commit(), a failure (an exception, or one of the signals
// above) removes every file of the set: those this run wrote and any older file of those names,
// which would otherwise sit beside this run's as if they were one result. A folder therefore
// holds a whole result of one run or none of these files.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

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
  int slot_ = -1;  // its entry in the signal cleanup's table
  bool committed_ = false;
};

void write_file_atomically(const std::filesystem::path& path, std::string_view content);

// Installs handlers of SIGINT, SIGTERM and SIGHUP that unlink (async-signal-safe) every live
// AtomicFile temporary and every file of an uncommitted ResultFiles of this process (a forked
// worker removes nothing of its parent's), then end the process of that signal as the default
// action does (the exit status still says which signal). Idempotent. Paths longer than 4095
// bytes, or beyond 256 live at once, are not removed on a signal (they still are on an
// exception).
void install_signal_cleanup();

class ResultFiles {
 public:
  // `files` are the result's files (the paths the command will write, plots included).
  explicit ResultFiles(std::vector<std::filesystem::path> files);
  ~ResultFiles();  // not committed: removes every file of the set
  ResultFiles(const ResultFiles&) = delete;
  ResultFiles& operator=(const ResultFiles&) = delete;

  // write_file_atomically; `path` must be one of the set's files (std::logic_error otherwise).
  void write(const std::filesystem::path& path, std::string_view content);
  // The result is whole: the files stay.
  void commit();

 private:
  std::vector<std::filesystem::path> files_;
  std::vector<int> slots_;  // their entries in the signal cleanup's table
  bool committed_ = false;
};

}  // namespace isac
