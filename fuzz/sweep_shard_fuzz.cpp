// Fuzzes the sweep shard CSV reader through `isac merge`, the command that reads shards: the
// input is written to a shard file and merged, as `isac merge FILE --out DIR` would. The
// errors the program reports as bad input (UsageError, std::invalid_argument) are expected;
// anything else, a crash, a hang or a leak is a finding. A thin wrapper on purpose: when the
// reader becomes a function of its own, call that instead of the command.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "cli_common.hpp"

namespace {
namespace fs = std::filesystem;

const fs::path& work_dir() {
  static const fs::path dir = [] {
    const fs::path d =
        fs::temp_directory_path() / ("isac-fuzz-shard-" + std::to_string(::getpid()));
    fs::create_directories(d / "out");
    ::setenv("PATH", "/nonexistent", 1);  // no gnuplot: the plot step is not under test
    return d;
  }();
  return dir;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fs::path shard = work_dir() / "shard.csv";
  {
    std::ofstream out(shard, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  CLI::App root;
  const isac::app::Command merge = isac::app::add_merge_command(root);
  const std::string out_dir = (work_dir() / "out").string();
  std::vector<std::string> args{out_dir, "--out", shard.string(), "merge"};  // reversed argv
  root.parse(args);
  try {
    merge.run();
  } catch (const isac::app::UsageError&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
