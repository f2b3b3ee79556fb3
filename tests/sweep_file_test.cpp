// The sweep and shard files (estimation/studies/sweep_file.hpp): what the writer writes the reader
// reads back; the reader refuses every cut of the last row (isac merge once crashed on one and
// merged others silently), wrong column counts, unparsable numbers and foreign headers, naming
// file, line and column; merge names a missing or duplicate shard and shards of another sweep.
#include "isac/estimation/studies/sweep_file.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace isac {
namespace {

using ::testing::HasSubstr;

SweepRow row(int point) {
  SweepRow r;
  r.point = point;
  r.key = "uav.energy_j";
  r.value = std::to_string(10000 + 1000 * (point / 2));
  r.approach = point % 2 == 0 ? Approach::straight : Approach::tradeoff;
  r.method = "sca";
  r.eta = 0.8;
  r.seed = 1000 + point;
  r.summary.runs = 3;
  r.summary.mse_m2 = 0.125 + point;
  r.summary.grid_mse_m2 = 0.5;
  r.summary.crb_m2_mean = point == 1 ? INFINITY : 1.5;
  r.summary.rate_avg_bps_mean = 6.25e6;
  r.summary.energy_j_mean = 9999.5;
  r.summary.hover_points_mean = 4;
  r.summary.waypoints_mean = 25;
  r.summary.solve_s_mean = 0.75;
  r.summary.solver_failures = point == 2 ? 1 : 0;
  return r;
}

constexpr int kPoints = 7;
const std::string kId = sweep_id("a sweep");

// Shard i of n of the kPoints-point sweep, as isac sweep --shard writes it.
std::string shard_text(int i, int n, const std::string& id = kId, int points = kPoints) {
  std::vector<SweepRow> rows;
  for (int p = 0; p < points; ++p) {
    if (in_shard(p, {i, n})) rows.push_back(row(p));
  }
  return sweep_shard_csv({{i, n}, points, id}, rows);
}

SweepShardFile read_shard(const std::string& text, const std::string& name = "s.csv") {
  std::istringstream in(text);
  return read_sweep_shard(in, name);
}

std::string error_of(const std::string& text, const std::string& name = "s.csv") {
  try {
    read_shard(text, name);
  } catch (const SweepFileError& e) {
    return e.what();
  }
  return "(no error)";
}

std::vector<std::pair<std::string, SweepShardFile>> shards(const std::vector<int>& indices, int n) {
  std::vector<std::pair<std::string, SweepShardFile>> out;
  for (const int i : indices) {
    const std::string name = shard_file_name({i, n});
    out.emplace_back(name, read_shard(shard_text(i, n), name));
  }
  return out;
}

std::string merge_error(const std::vector<std::pair<std::string, SweepShardFile>>& files) {
  try {
    merge_sweep_shards(files);
  } catch (const SweepFileError& e) {
    return e.what();
  }
  return "(no error)";
}

bool same(const SweepRow& a, const SweepRow& b) { return sweep_csv({a}) == sweep_csv({b}); }

TEST(SweepFile, ShardRoundTrips) {
  const SweepShardFile f = read_shard(shard_text(2, 3));
  EXPECT_EQ(f.record.shard.index, 2);
  EXPECT_EQ(f.record.shard.count, 3);
  EXPECT_EQ(f.record.points, kPoints);
  EXPECT_EQ(f.record.sweep_id, kId);
  ASSERT_EQ(f.rows.size(), 2u);  // points 1 and 4
  EXPECT_EQ(f.rows[0].point, 1);
  EXPECT_EQ(f.rows[1].point, 4);
  EXPECT_TRUE(std::isinf(f.rows[0].summary.crb_m2_mean));
  EXPECT_TRUE(same(f.rows[1], row(4)));
  EXPECT_EQ(f.rows[1].approach, Approach::straight);
  EXPECT_DOUBLE_EQ(f.rows[1].summary.mse_m2, 4.125);
}

TEST(SweepFile, HeaderIsTheColumnTable) {
  const std::string csv = sweep_csv({});
  EXPECT_EQ(csv,
            "point,key,value,approach,method,eta,runs,seed,mse_m2,grid_mse_m2,crb_m2_mean,"
            "rate_avg_bps_mean,energy_j_mean,hover_points_mean,waypoints_mean,solve_s_mean,"
            "solver_failures,infeasible_runs,successful_runs,mse_over_crb,mse_m2_ci_lo,"
            "mse_m2_ci_hi,crb_m2_mean_ci_lo,crb_m2_mean_ci_hi,mse_over_crb_ci_lo,"
            "mse_over_crb_ci_hi,rate_avg_bps_mean_ci_lo,rate_avg_bps_mean_ci_hi,"
            "mse_m2_successful,crb_m2_mean_successful,mse_over_crb_successful,"
            "rate_avg_bps_mean_successful,crb_worst_m2_mean,rate_sum_bps_mean,min_distance_m,"
            "clipped_runs,gross_error_runs,mse_m2_without_gross\n");
  std::istringstream in(sweep_csv({row(0), row(1)}));
  const auto rows = read_sweep_csv(in, "sweep.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_TRUE(same(rows[1], row(1)));
}

// Every byte cut of the last row (and of the line before it) is refused, naming the file and
// the line; a cut at a line end leaves a shard that lacks a point, refused as well.
TEST(SweepFile, EveryCutOfTheLastRowsIsRefused) {
  const std::string full = shard_text(1, 2);  // points 0, 2, 4, 6: rows on lines 3-6
  ASSERT_NO_THROW(read_shard(full));
  const std::size_t last_rows = full.rfind('\n', full.rfind('\n', full.size() - 2) - 1) + 1;
  for (std::size_t cut = full.find('\n') + 1; cut < full.size(); ++cut) {
    const std::string e = error_of(full.substr(0, cut), "cut.csv");
    EXPECT_THAT(e, HasSubstr("cut.csv:")) << "cut at byte " << cut;
    if (cut >= last_rows) {
      const bool at_line_end = full[cut - 1] == '\n';
      EXPECT_THAT(e, HasSubstr(at_line_end ? "lacks point" : "cut short"))
          << "cut at byte " << cut << ": " << e;
    }
  }
}

TEST(SweepFile, BadFieldsNameLineAndColumn) {
  const std::string full = shard_text(1, 2);
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = full;
    const std::size_t at = t.find(from, t.find("\n0,"));
    t.replace(at, from.size(), to);
    return t;
  };
  // Line 3 is point 0: 0,uav.energy_j,10000,straight,sca,0.8,3,1000,0.125,...
  EXPECT_THAT(error_of(replaced(",0.8,", ",0.8x,")),
              HasSubstr("s.csv:3:35: column 6 (eta) = '0.8x': expected a number"));
  EXPECT_THAT(error_of(replaced(",3,1000,0.125,", ",3.5,1000,0.125,")),
              HasSubstr("s.csv:3:39: column 7 (runs) = '3.5'"));
  EXPECT_THAT(error_of(replaced(",3,1000,", ",3,-1000,")),
              HasSubstr("s.csv:3:41: column 8 (seed) = '-1000': expected an integer from 0"));
  EXPECT_THAT(error_of(replaced(",10000,", ",1e4e,")), HasSubstr("column 3 (value) = '1e4e'"));
  EXPECT_THAT(error_of(replaced(",straight,", ",walking,")), HasSubstr("column 4 (approach)"));
  EXPECT_THAT(error_of(replaced(",sca,", ",scb,")), HasSubstr("column 5 (method) = 'scb'"));
  EXPECT_THAT(error_of(replaced(",0.125,", ",,")), HasSubstr("column 9 (mse_m2) = ''"));
  EXPECT_THAT(error_of(replaced(",0.125,", ",0.125,9,")), HasSubstr("s.csv:3:"));
  const std::size_t n = sweep_columns().size();  // the table, pinned in HeaderIsTheColumnTable
  EXPECT_THAT(error_of(replaced(",0.125,", ",0.125,9,")),
              HasSubstr(fmt::format("{} columns, a sweep row has {}", n + 1, n)));
  EXPECT_THAT(error_of(replaced(",0.125,0.5,", ",0.5,")),
              HasSubstr(fmt::format("{} columns, a sweep row has {}", n - 1, n)));
  EXPECT_THAT(error_of(replaced("0,uav.energy_j", "-1,uav.energy_j")),
              HasSubstr("column 1 (point) = '-1'"));
  EXPECT_THAT(
      error_of(replaced("uav.energy_j", "uav.eta")),
      HasSubstr("s.csv:4:3: column 2 (key) = 'uav.energy_j', the rows above sweep 'uav.eta'"));
  EXPECT_THAT(error_of(replaced("\n0,", "\n1,")),
              HasSubstr("point 1 does not belong to shard 1/2"));
  EXPECT_THAT(error_of(replaced("\n0,", "\n8,")), HasSubstr("point 8 beyond the sweep's 7"));
  EXPECT_THAT(error_of(replaced("\n0,", "\n2,")), HasSubstr("point 2 appears twice"));
}

TEST(SweepFile, HeaderAndRecordAreChecked) {
  const std::string full = shard_text(1, 2);
  std::string t = full;
  t.replace(t.find("grid_mse_m2"), 4, "GRID");
  EXPECT_THAT(error_of(t), HasSubstr("s.csv:2:54: not a sweep header: column 10 is 'GRID_mse_m2'"));
  EXPECT_THAT(error_of(full.substr(full.find('\n') + 1)),
              HasSubstr("s.csv:1:1: not a sweep shard"));
  EXPECT_THAT(error_of(""), HasSubstr("s.csv:1:1: the file ends here"));
  t = full;
  t.replace(t.find("count=2"), 7, "count=x");
  EXPECT_THAT(error_of(t), HasSubstr("count = 'x'"));
  t = full;
  t.replace(t.find("index=1"), 7, "index=3");
  EXPECT_THAT(error_of(t), HasSubstr("index 3 exceeds count 2"));
  t = full;
  t.replace(t.find("sweep="), 8, "sweep=zz");
  EXPECT_THAT(error_of(t), HasSubstr("16 hex digits"));
}

TEST(SweepFile, MergeJoinsAllShardsInPointOrder) {
  auto files = shards({3, 1, 2}, 3);
  const auto rows = merge_sweep_shards(files);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kPoints));
  for (int p = 0; p < kPoints; ++p) EXPECT_TRUE(same(rows[p], row(p))) << p;
  // More shards than points: the empty shards still count.
  const auto many = merge_sweep_shards(shards({1, 2, 3, 4, 5, 6, 7, 8, 9}, 9));
  EXPECT_EQ(many.size(), static_cast<std::size_t>(kPoints));
}

TEST(SweepFile, MergeNamesMissingDuplicateAndForeignShards) {
  EXPECT_THAT(merge_error(shards({1, 3}, 3)),
              HasSubstr("3 shards, 1 missing: sweep-shard-2-of-3.csv"));
  EXPECT_THAT(merge_error(shards({1}, 3)),
              HasSubstr("2 missing: sweep-shard-2-of-3.csv, sweep-shard-3-of-3.csv"));
  EXPECT_THAT(merge_error(shards({1, 2, 2, 3}, 3)),
              HasSubstr("sweep-shard-2-of-3.csv: shard 2/3 given twice"));
  auto mixed = shards({1, 2}, 3);
  mixed.emplace_back("other.csv", read_shard(shard_text(3, 3, sweep_id("another sweep"))));
  EXPECT_THAT(merge_error(mixed), HasSubstr("other.csv: shard 3/3 of sweep"));
  EXPECT_THAT(merge_error(mixed), HasSubstr("different sweeps"));
  auto counts = shards({1, 2}, 3);
  counts.emplace_back("four.csv", read_shard(shard_text(3, 4)));
  EXPECT_THAT(merge_error(counts), HasSubstr("four.csv: shard 3/4"));
  auto sizes = shards({1, 2}, 3);
  sizes.emplace_back("big.csv", read_shard(shard_text(3, 3, kId, kPoints + 3)));
  EXPECT_THAT(merge_error(sizes), HasSubstr("big.csv: shard 3/3 of sweep " + kId + " (10 points)"));
  EXPECT_THAT(merge_error({}), HasSubstr("no shard files"));
  // A record claiming a huge count: named quickly, the list cut short.
  std::vector<std::pair<std::string, SweepShardFile>> huge;
  huge.emplace_back("huge.csv",
                    read_shard(sweep_shard_csv({{1, 2'000'000'000}, 1, kId}, {row(0)})));
  EXPECT_THAT(merge_error(huge), HasSubstr("1999999999 missing: sweep-shard-2-of-2000000000.csv, "
                                           "sweep-shard-3-of-2000000000.csv"));
  EXPECT_THAT(merge_error(huge), HasSubstr("and 1999999994 more"));
}

// The statistics columns (issue 9) round-trip, nan (no interval) included, and a count of
// successful runs above the runs is refused by name.
TEST(SweepFile, StatisticsColumnsRoundTripAndCountsAreChecked) {
  SweepRow r = row(0);
  r.seed = 18446744073709551615ULL;
  r.summary.successful_runs = 2;
  r.summary.mse_over_crb = 1.0625;
  r.summary.mse_m2_ci = {0.0625, 0.25};
  r.summary.rate_avg_bps_mean_ci = {6.0e6, 6.5e6};
  r.summary.crb_m2_mean_successful = 1.25;
  std::istringstream in(sweep_csv({r}));
  const auto rows = read_sweep_csv(in, "sweep.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_TRUE(same(rows[0], r));
  EXPECT_EQ(rows[0].seed, r.seed);
  EXPECT_EQ(rows[0].summary.mse_m2_ci.hi, 0.25);
  EXPECT_TRUE(std::isnan(rows[0].summary.crb_m2_mean_ci.lo));  // not set: no interval
  EXPECT_EQ(rows[0].summary.successful_runs, 2);
  r.summary.successful_runs = 4;
  std::istringstream bad(sweep_csv({r}));
  try {
    read_sweep_csv(bad, "sweep.csv");
    ADD_FAILURE() << "4 successful runs of 3 were read";
  } catch (const SweepFileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("column 19 (successful_runs) = 4 exceeds runs = 3"));
  }
  // The clipped and gross-error counts (issue 21) are bounded by the runs as well.
  r.summary.successful_runs = 2;
  for (int* count : {&r.summary.clipped_runs, &r.summary.gross_error_runs}) {
    *count = 3;
    std::istringstream fine(sweep_csv({r}));
    EXPECT_NO_THROW(read_sweep_csv(fine, "sweep.csv"));
    *count = 4;
    std::istringstream over(sweep_csv({r}));
    try {
      read_sweep_csv(over, "sweep.csv");
      ADD_FAILURE() << "a count of 4 in 3 runs was read";
    } catch (const SweepFileError& e) {
      EXPECT_THAT(e.what(), HasSubstr(count == &r.summary.clipped_runs
                                          ? "(clipped_runs) = 4 exceeds runs = 3"
                                          : "(gross_error_runs) = 4 exceeds runs = 3"));
    }
    *count = 0;
  }
}

TEST(SweepFile, WriterRefusesFieldsItCouldNotReadBack) {
  SweepRow r = row(0);
  r.value = "1,2";
  EXPECT_THROW(sweep_csv({r}), std::invalid_argument);
  r.value = "";
  EXPECT_THROW(sweep_csv({r}), std::invalid_argument);
}

// Issue 23: a row edited after isac sweep wrote it no longer matches its record's rows= digest
// (merge once took a shard whose value or runs had been changed); a hand-made record without
// rows= is read unchecked; merge refuses rows of another run count.
TEST(SweepShardRows, AnEditedRowIsRefusedByTheRecord) {
  const std::string text = shard_text(1, 1);
  EXPECT_THAT(text.substr(0, text.find('\n')), HasSubstr(",rows="));
  EXPECT_NO_THROW(read_shard(text));
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {",10000,", ",10500,"}, {",0.125,", ",0.5,"}}) {
    std::string edited = text;
    const std::size_t at = edited.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    edited.replace(at, from.size(), to);
    EXPECT_THAT(error_of(edited, "e.csv"), HasSubstr("e.csv:1:1: the rows do not match the shard "
                                                     "record"));
  }
  // Without rows= (hand-made): read as before.
  std::string bare = text;
  bare.erase(bare.find(",rows="), std::string(",rows=").size() + 16);
  EXPECT_NO_THROW(read_shard(bare));
  std::string bad = text;
  bad.replace(bad.find(",rows=") + 6, 16, "zz");
  EXPECT_THAT(error_of(bad), HasSubstr("rows = 'zz': expected 16 hex digits"));
}

TEST(SweepShardRows, MergeRefusesRowsOfAnotherRunCount) {
  std::vector<SweepRow> first{row(0)}, second{row(1)};
  second[0].summary.runs = 5;
  std::vector<std::pair<std::string, SweepShardFile>> files;
  files.emplace_back("one.csv", read_shard(sweep_shard_csv({{1, 2}, 2, kId}, first)));
  files.emplace_back("two.csv", read_shard(sweep_shard_csv({{2, 2}, 2, kId}, second)));
  EXPECT_THAT(merge_error(files), HasSubstr("two.csv: point 1 has key uav.energy_j and 5 runs"));
}

}  // namespace
}  // namespace isac
