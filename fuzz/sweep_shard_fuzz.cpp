// Fuzzes the sweep shard reader (read_sweep_shard, estimation/studies/sweep_file.hpp: what `isac
// merge` reads) and the merge of the one shard read. Malformed text must throw SweepFileError; a
// shard that reads must survive write -> read unchanged (the writer and the reader are one
// column table), and merging it must either give its rows or name what is missing.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "isac/estimation/studies/sweep_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  isac::SweepShardFile shard;
  try {
    shard = isac::read_sweep_shard(in, "fuzz.csv");
  } catch (const isac::SweepFileError&) {
    return 0;
  }
  const std::string written = isac::sweep_shard_csv(shard.record, shard.rows);
  std::istringstream back_in(written);
  const isac::SweepShardFile back = isac::read_sweep_shard(back_in, "written.csv");
  if (isac::sweep_shard_csv(back.record, back.rows) != written) std::abort();
  try {
    const std::vector<std::pair<std::string, isac::SweepShardFile>> files{{"fuzz.csv", shard}};
    const std::vector<isac::SweepRow> rows = isac::merge_sweep_shards(files);
    if (rows.size() != shard.rows.size()) std::abort();  // one complete shard: all its rows
  } catch (const isac::SweepFileError&) {
  }
  return 0;
}
