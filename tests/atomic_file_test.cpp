// write_file_atomically and AtomicFile (support/atomic_file.hpp): the target is whole or
// absent (an older one untouched), and no temporary is left after any failure: a directory in
// place of the target, a folder that cannot be made or written, a full disk (simulated by a
// file-size limit), and a file abandoned without commit.
#include "isac/support/atomic_file.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using isac::AtomicFile;
using isac::OutputError;
using isac::write_file_atomically;

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "isac-atomic-test-XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_ / "ro", fs::perms::owner_all, ec);
    fs::remove_all(dir_, ec);
  }
  // The error of `f`, which must throw OutputError.
  template <class F>
  std::string error_of(F&& f) {
    try {
      f();
    } catch (const OutputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no OutputError";
    return {};
  }
  fs::path dir_;
};

TEST_F(AtomicFileTest, WritesTheWholeFileAndCreatesFolders) {
  const fs::path p = dir_ / "a" / "b" / "out.csv";
  write_file_atomically(p, "x,y\n1,2\n");
  EXPECT_EQ(read_text(p), "x,y\n1,2\n");
  write_file_atomically(p, "replaced\n");
  EXPECT_EQ(read_text(p), "replaced\n");
  EXPECT_EQ(names_in(p.parent_path()), std::vector<std::string>{"out.csv"});
}

TEST_F(AtomicFileTest, ADirectoryInPlaceOfTheTargetLeavesNoTemporary) {
  fs::create_directory(dir_ / "result.json");
  const std::string e = error_of([&] { write_file_atomically(dir_ / "result.json", "{}"); });
  EXPECT_NE(e.find("cannot write " + (dir_ / "result.json").string()), std::string::npos) << e;
  EXPECT_NE(e.find("directory"), std::string::npos) << e;
  EXPECT_EQ(names_in(dir_), std::vector<std::string>{"result.json"});
  EXPECT_TRUE(fs::is_directory(dir_ / "result.json"));
}

TEST_F(AtomicFileTest, AFolderThatCannotBeMadeIsNamed) {
  std::ofstream(dir_ / "plain") << "a file, not a folder";
  const std::string e = error_of([&] { write_file_atomically(dir_ / "plain" / "sub" / "x", "1"); });
  EXPECT_NE(e.find((dir_ / "plain" / "sub" / "x").string()), std::string::npos) << e;
  EXPECT_NE(e.find("Not a directory"), std::string::npos) << e;
  EXPECT_EQ(names_in(dir_), std::vector<std::string>{"plain"});
}

TEST_F(AtomicFileTest, AFolderWithoutWritePermissionIsNamed) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes into read-only folders";
  fs::create_directory(dir_ / "ro");
  fs::permissions(dir_ / "ro", fs::perms::owner_read | fs::perms::owner_exec);
  const std::string e = error_of([&] { write_file_atomically(dir_ / "ro" / "x.csv", "1"); });
  EXPECT_NE(e.find("Permission denied"), std::string::npos) << e;
  fs::permissions(dir_ / "ro", fs::perms::owner_all);
  EXPECT_TRUE(names_in(dir_ / "ro").empty());
}

// A full disk, simulated by a file-size limit (write fails with EFBIG instead of ENOSPC; the
// code path is the same): the old file stays, no temporary is left.
TEST_F(AtomicFileTest, AFullDiskKeepsTheOldFileAndLeavesNoTemporary) {
  const fs::path p = dir_ / "trajectory.png";
  write_file_atomically(p, "old");
  rlimit old_limit{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old_limit;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string e;
  try {
    write_file_atomically(p, std::string(100000, 'x'));
  } catch (const OutputError& err) {
    e = err.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_NE(e.find("cannot write " + p.string()), std::string::npos) << e;
  EXPECT_NE(e.find("File too large"), std::string::npos) << e;
  EXPECT_EQ(read_text(p), "old");
  EXPECT_EQ(names_in(dir_), std::vector<std::string>{"trajectory.png"});
}

TEST_F(AtomicFileTest, AFileAbandonedBeforeCommitLeavesNothing) {
  fs::path tmp;
  {
    AtomicFile f(dir_ / "runs.csv");
    f.write("half a ro");
    tmp = f.temporary();
    EXPECT_TRUE(fs::exists(tmp));
    EXPECT_EQ(tmp.parent_path(), dir_);
  }
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_TRUE(names_in(dir_).empty());
}

TEST_F(AtomicFileTest, TwoWritersOfOnePathUseDistinctTemporaries) {
  AtomicFile a(dir_ / "x"), b(dir_ / "x");
  EXPECT_NE(a.temporary(), b.temporary());
  a.write("a");
  b.write("b");
  a.commit();
  b.commit();
  EXPECT_EQ(read_text(dir_ / "x"), "b");
  EXPECT_EQ(names_in(dir_), std::vector<std::string>{"x"});
}

// ResultFiles (issue 23): a result set abandoned before commit() takes every file of it with it,
// an older file of one of its names too; committed, they stay.
TEST_F(AtomicFileTest, AResultSetIsAllOrNothing) {
  std::ofstream(dir_ / "c") << "an older c";
  {
    isac::ResultFiles files({dir_ / "a", dir_ / "b", dir_ / "c"});
    files.write(dir_ / "a", "new a");
    files.write(dir_ / "b", "new b");
    EXPECT_THROW(files.write(dir_ / "other", "x"), std::logic_error);
  }  // no commit: a later file failed
  EXPECT_TRUE(names_in(dir_).empty());
  {
    isac::ResultFiles files({dir_ / "a", dir_ / "b"});
    files.write(dir_ / "a", "new a");
    files.write(dir_ / "b", "new b");
    files.commit();
  }
  EXPECT_EQ(names_in(dir_), (std::vector<std::string>{"a", "b"}));
  // A folder in a file's place is the user's: not removed.
  fs::create_directories(dir_ / "d");
  { isac::ResultFiles files({dir_ / "d"}); }
  EXPECT_TRUE(fs::is_directory(dir_ / "d"));
}

// The signal cleanup: SIGTERM in a process with a live temporary and an uncommitted result set
// leaves neither, and ends the process of SIGTERM; a forked worker that gets the signal removes
// nothing of its parent's.
TEST_F(AtomicFileTest, ASignalRemovesTheTemporariesAndTheUnfinishedResult) {
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    isac::install_signal_cleanup();
    isac::ResultFiles files({dir_ / "r1", dir_ / "r2"});
    files.write(dir_ / "r1", "written");
    AtomicFile half(dir_ / "r2");
    half.write("half");
    // A worker forked now: its own SIGTERM must not touch the parent's files.
    const pid_t worker = ::fork();
    if (worker == 0) ::raise(SIGTERM);
    int status = 0;
    ::waitpid(worker, &status, 0);
    const bool kept = fs::exists(dir_ / "r1") && fs::exists(half.temporary());
    if (!kept) ::_exit(7);
    ::raise(SIGTERM);
    ::_exit(8);  // not reached
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit " << WEXITSTATUS(status);
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_TRUE(names_in(dir_).empty()) << names_in(dir_).size();
}

}  // namespace
