// The files of a sweep (`isac sweep`, `isac merge`): sweep.csv and the shard files
// sweep-shard-<i>-of-<n>.csv. One column table (sweep_file.cpp) drives the writer and the
// reader, so a column is added, renamed or reformatted in one place.
//
// sweep.csv:   the header line (sweep_columns() joined by ','), then one row per point.
// shard file:  a record line first, naming which shard of which sweep the file holds,
//                #isac-sweep-shard,index=<i>,count=<n>,points=<P>,sweep=<16 hex digits>,
//                rows=<16 hex digits>
//              then the header and the rows of the points p with p % n == i - 1. `rows` is the
//              FNV-1a 64 of the rows' text as written (sweep_rows_id): a row edited after isac
//              sweep wrote it (its value, runs, seed, any number) no longer matches its record
//              and the reader refuses the file. A record without `rows=` (hand-made) is read
//              unchecked; the writer always writes it.
// Every line ends with '\n' (a missing final newline is how a cut-off file shows); fields
// hold no ',' or quote (values are numbers, keys and names are identifiers), so no quoting.
//
// The readers are strict: exact column count, every numeric field parsed whole, known
// approaches and methods, a complete last line. They throw SweepFileError, whose message
// starts "<name>:<line>:<column>:" (line and column 1-based; the column also by name).
#pragma once

#include <cstdint>
#include <istream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "isac/estimation/approach.hpp"
#include "isac/estimation/monte_carlo.hpp"

namespace isac {

// One point of a sweep: the swept value, the approach and its Monte Carlo summary.
struct SweepRow {
  int point = 0;  // index in value-major, approach-minor order
  std::string key;
  std::string value;  // as the user gave it (a number)
  Approach approach = Approach::tradeoff;
  std::string method;
  double eta = 0.0;
  std::uint64_t seed = 0;  // the point's base seed: run r took task_seed(seed, r)
  MonteCarloSummary summary;
};

// Part i of n (1-based, as in --shard i/n): the points p with p % n == i - 1.
struct SweepShard {
  int index = 1;
  int count = 1;
};
bool in_shard(int point, SweepShard shard);
std::string shard_file_name(SweepShard shard);  // "sweep-shard-<i>-of-<n>.csv"

// What a shard file records besides its rows.
struct ShardRecord {
  SweepShard shard;
  int points = 0;        // points of the whole sweep
  std::string sweep_id;  // sweep_id() of the sweep's configuration
};

struct SweepShardFile {
  ShardRecord record;
  std::vector<SweepRow> rows;
  // The record's rows= as read (empty when absent), checked against `rows` by the reader. The
  // writer writes the digest of the rows it is given.
  std::string rows_id;
};

// Bad sweep or shard file (bad input: exit 2 in the CLI).
struct SweepFileError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// 16 hex digits identifying a sweep's configuration (FNV-1a 64 of `description`, which the
// caller builds from everything that changes the results: scenario, key, values, runs, ...).
std::string sweep_id(std::string_view description);

const std::vector<std::string>& sweep_columns();

// Writers. Throw std::invalid_argument if a text field holds ',', a quote or a control byte.
std::string sweep_csv(const std::vector<SweepRow>& rows);
std::string sweep_shard_csv(const ShardRecord& record, const std::vector<SweepRow>& rows);

// Readers: `name` (a file name) only labels the errors.
std::vector<SweepRow> read_sweep_csv(std::istream& in, const std::string& name);
SweepShardFile read_sweep_shard(std::istream& in, const std::string& name);

// The digest of a shard's rows for its record: FNV-1a 64 of their text as sweep_csv writes it.
std::string sweep_rows_id(const std::vector<SweepRow>& rows);

// Joins shard files (name, contents) into the whole sweep's rows, by point. Throws
// SweepFileError naming the file when shards belong to different sweeps, when a shard is given
// twice or is missing, when a shard lacks one of its points or holds a foreign one, or when a
// row's key or runs differ from the sweep's (every point of a sweep has the one key and the
// one --runs): a partial or mixed sweep is never returned.
std::vector<SweepRow> merge_sweep_shards(
    const std::vector<std::pair<std::string, SweepShardFile>>& files);

}  // namespace isac
