// The `isac` program end to end: help, exit codes, the files each subcommand writes (the
// result.json schema of MODEL.md, the CSVs), error messages that name the culprit, no
// half-written files after a failure, Monte Carlo independent of the worker count, and a
// sharded sweep that merges to the unsharded one.
//
// The binary is ISAC_BINARY (tests/CMakeLists.txt); every test writes to its own temporary
// folder. Scenarios are small (uav.energy_j = 12 kJ, stages of 10 waypoints) to stay fast.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "isac/problems/propulsion.hpp"
#include "isac/problems/scenario.hpp"
#include "isac/problems/scenario_io.hpp"
#include "isac/solvers/solver_registry.hpp"

#ifndef ISAC_BINARY
#error "ISAC_BINARY (the path of the isac program) must be defined by the build"
#endif

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct RunResult {
  int rc = -1;
  std::string output;  // stdout and stderr together
};

// Runs `isac <args>` through the shell; args are passed as written (quote as needed).
RunResult isac(const std::string& args) {
  const std::string cmd = std::string("'") + ISAC_BINARY + "' " + args + " 2>&1";
  RunResult r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) r.output.append(buf, n);
  const int status = ::pclose(pipe);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream is(text);
  for (std::string l; std::getline(is, l);) {
    if (!l.empty()) lines.push_back(l);
  }
  return lines;
}

std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

// The CSV without the columns named in `drop` (wall times), one string per line.
std::vector<std::string> csv_without(const std::string& text,
                                     const std::vector<std::string>& drop) {
  const auto lines = lines_of(text);
  if (lines.empty()) return {};
  const auto header = cells_of(lines[0]);
  std::vector<std::string> out;
  for (const std::string& line : lines) {
    const auto c = cells_of(line);
    std::string kept;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (i < header.size() && std::find(drop.begin(), drop.end(), header[i]) != drop.end())
        continue;
      kept += c[i] + ",";
    }
    out.push_back(kept);
  }
  return out;
}

bool has_gnuplot() { return std::system("gnuplot --version > /dev/null 2>&1") == 0; }

bool is_png(const fs::path& p) {
  const std::string head = read_text(p).substr(0, 8);
  return head == "\x89PNG\r\n\x1a\n";
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "isac-cli-test-XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  // A folder inside the test's temporary folder, quoted for the shell.
  std::string out(const std::string& name) const {
    return fmt::format("'{}'", (dir_ / name).string());
  }
  fs::path dir_;
};

// ---- help and listings -------------------------------------------------------------------

const std::vector<std::string> kSubcommands{"solve", "mission", "montecarlo", "sweep",
                                            "merge", "check",   "keys",       "solvers"};

TEST_F(Cli, HelpListsTheSubcommands) {
  const RunResult r = isac("--help");
  EXPECT_EQ(r.rc, 0) << r.output;
  for (const std::string& c : kSubcommands) {
    EXPECT_NE(r.output.find(c), std::string::npos) << c << " missing from:\n" << r.output;
  }
}

TEST_F(Cli, EverySubcommandHasHelp) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> flags{
      {"solve",
       {"--scenario", "--set", "--eta", "--method", "--solver", "--seed", "--n", "--out",
        "--certify"}},
      {"mission",
       {"--scenario", "--set", "--approach", "--eta", "--method", "--seed", "--n-total", "--out"}},
      {"montecarlo", {"--scenario", "--set", "--approach", "--runs", "--threads", "--out"}},
      {"sweep", {"--key", "--values", "--approaches", "--runs", "--threads", "--shard", "--out"}},
      {"merge", {"--out"}},
      {"check", {"--scenario", "--set", "--points", "--tol"}},
      {"keys", {}}};
  for (const auto& [command, expected] : flags) {
    const RunResult r = isac(command + " --help");
    EXPECT_EQ(r.rc, 0) << command << ":\n" << r.output;
    for (const std::string& f : expected) {
      EXPECT_NE(r.output.find(f), std::string::npos) << command << " --help lacks " << f;
    }
  }
}

TEST_F(Cli, KeysListsEveryScenarioKey) {
  const RunResult r = isac("keys");
  EXPECT_EQ(r.rc, 0) << r.output;
  for (const std::string& k : isac::scenario_keys()) {
    EXPECT_NE(r.output.find(k), std::string::npos) << k;
  }
}

TEST_F(Cli, UsageErrorsExitWithTwo) {
  EXPECT_EQ(isac("").rc, 2);
  EXPECT_EQ(isac("fly").rc, 2);
  EXPECT_EQ(isac("mission --no-such-flag").rc, 2);
}

// ---- mission -----------------------------------------------------------------------------

void expect_point(const json& p) {
  ASSERT_TRUE(p.is_array());
  ASSERT_EQ(p.size(), 2u);
  EXPECT_TRUE(p[0].is_number());
  EXPECT_TRUE(p[1].is_number());
}

TEST_F(Cli, MissionWritesTheResultFiles) {
  const RunResult r =
      isac("mission --set uav.energy_j=12000 --set design.n_stage=10 --out " + out("m"));
  ASSERT_EQ(r.rc, 0) << r.output;
  const fs::path m = dir_ / "m";
  ASSERT_TRUE(fs::exists(m / "result.json")) << r.output;
  const json j = json::parse(read_text(m / "result.json"));

  EXPECT_EQ(j.at("approach"), "tradeoff");
  EXPECT_EQ(j.at("eta"), 0.8);

  // scenario: every key of the table, with the values used.
  const json& sc = j.at("scenario");
  for (const char* section : {"channel", "uav", "area", "scene", "design", "estimation"}) {
    EXPECT_TRUE(sc.contains(section)) << section;
  }
  for (const std::string& key : isac::scenario_keys()) {
    const json* node = &sc;
    std::stringstream ss(key);
    for (std::string part; std::getline(ss, part, '.');) {
      ASSERT_TRUE(node->contains(part)) << "scenario lacks " << key;
      node = &node->at(part);
    }
  }
  EXPECT_EQ(sc.at("uav").at("energy_j"), 12000.0);
  EXPECT_EQ(sc.at("design").at("n_stage"), 10);

  const json& waypoints = j.at("waypoints");
  ASSERT_TRUE(waypoints.is_array());
  ASSERT_FALSE(waypoints.empty());
  for (const json& p : waypoints) expect_point(p);
  const json& hovers = j.at("hover_indices");
  const json& measurements = j.at("measurements");
  ASSERT_FALSE(hovers.empty());
  EXPECT_EQ(measurements.size(), hovers.size());
  for (const json& h : hovers) {
    EXPECT_GE(h.get<int>(), 1);
    EXPECT_LE(h.get<std::size_t>(), waypoints.size());
  }
  for (const json& d : measurements) EXPECT_GT(d.get<double>(), 200.0);  // >= altitude
  expect_point(j.at("target_true"));
  EXPECT_EQ(j.at("target_true"), json::array({200.0, 1300.0}));
  expect_point(j.at("target_estimate"));

  const json& stages = j.at("stages");
  ASSERT_FALSE(stages.empty());
  std::size_t n = 0, k = 0;
  double energy = 0;
  for (const json& s : stages) {
    n += s.at("waypoints").get<std::size_t>();
    k += s.at("hover_points").get<std::size_t>();
    expect_point(s.at("target_estimate_before"));
    expect_point(s.at("target_estimate_after"));
    energy += s.at("energy_j").get<double>();
    EXPECT_GE(s.at("iterations").get<int>(), 0);
    ASSERT_TRUE(s.at("objective_history").is_array());
    EXPECT_FALSE(s.at("objective_history").empty());
    EXPECT_GE(s.at("solve_s").get<double>(), 0.0);
  }
  EXPECT_EQ(n, waypoints.size());
  EXPECT_EQ(k, hovers.size());
  EXPECT_EQ(stages.front().at("target_estimate_before"), json::array({1200.0, 700.0}));
  EXPECT_EQ(stages.back().at("target_estimate_after"), j.at("target_estimate"));

  const json& metrics = j.at("metrics");
  EXPECT_GT(metrics.at("crb_m2").get<double>(), 0.0);
  EXPECT_GT(metrics.at("rate_avg_bps").get<double>(), 0.0);
  EXPECT_NEAR(metrics.at("energy_j").get<double>(), energy, 1e-9 * energy);
  EXPECT_LE(metrics.at("energy_j").get<double>(), 12000.0);
  EXPECT_GE(metrics.at("estimate_error_m").get<double>(), 0.0);

  // trajectory.csv: one row per waypoint.
  const auto csv = lines_of(read_text(m / "trajectory.csv"));
  ASSERT_EQ(csv.size(), waypoints.size() + 1);
  EXPECT_EQ(csv[0], "index,x_m,y_m,stage,hover,range_m");
  int hover_rows = 0;
  for (std::size_t i = 1; i < csv.size(); ++i) {
    const auto c = cells_of(csv[i]);
    ASSERT_EQ(c.size(), 6u) << csv[i];
    EXPECT_EQ(std::stoul(c[0]), i);
    if (c[4] == "1") {
      ++hover_rows;
      EXPECT_FALSE(c[5].empty());
    }
  }
  EXPECT_EQ(hover_rows, static_cast<int>(hovers.size()));

  if (has_gnuplot()) {
    ASSERT_TRUE(fs::exists(m / "trajectory.png"));
    EXPECT_TRUE(is_png(m / "trajectory.png"));
  } else {
    EXPECT_NE(r.output.find("gnuplot"), std::string::npos) << "a missing gnuplot is reported";
  }
  for (const auto& e : fs::directory_iterator(m)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
}

TEST_F(Cli, SolveWritesOneStage) {
  const fs::path file = dir_ / "solve.json";
  const RunResult r = isac("solve --n 10 --set uav.energy_j=12000 --out '" + file.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.output;
  const json j = json::parse(read_text(file));
  EXPECT_EQ(j.at("waypoints").size(), 10u);
  EXPECT_EQ(j.at("stages").size(), 1u);
  EXPECT_EQ(j.at("hover_indices"), json::array({5, 10}));
}

TEST_F(Cli, SolversListsOneNameALineFirstWord) {
  const RunResult r = isac("solvers");
  ASSERT_EQ(r.rc, 0) << r.output;
  std::vector<std::string> names;
  for (const std::string& line : lines_of(r.output)) {
    names.push_back(line.substr(0, line.find(' ')));
  }
  EXPECT_EQ(names, isac::solver_names()) << r.output;
  EXPECT_EQ(r.output.find("not in this build"), std::string::npos);  // NLopt is built
}

TEST_F(Cli, SolveWithAnotherSolverCertifiesTheDesign) {
  const fs::path file = dir_ / "solve.json";
  const RunResult r = isac(
      "solve --n 10 --set uav.energy_j=12000 --method direct --solver "
      "ipopt-lbfgs --certify --out '" +
      file.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("certificate: strict-local-minimum"), std::string::npos) << r.output;
  const json j = json::parse(read_text(file));
  EXPECT_EQ(j.at("solver"), "ipopt-lbfgs");
  EXPECT_EQ(j.at("scenario").at("design").at("solver"), "ipopt");  // the key; --solver won
  const json& c = j.at("certificate");
  EXPECT_EQ(c.at("verdict"), "strict-local-minimum");
  EXPECT_LT(c.at("stationarity").get<double>(), 1e-6);
  EXPECT_GT(c.at("min_reduced_eigenvalue").get<double>(), 0.0);
  // Without --certify there is none.
  ASSERT_EQ(isac("solve --n 10 --set uav.energy_j=12000 --out '" + file.string() + "'").rc, 0);
  EXPECT_FALSE(json::parse(read_text(file)).contains("certificate"));
}

TEST_F(Cli, UnknownSolverIsBadInput) {
  RunResult r = isac("solve --n 10 --solver snopt");
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("--solver"), std::string::npos) << r.output;
  r = isac("solve --n 10 --set design.solver=snopt");
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("design.solver"), std::string::npos) << r.output;
}

// ---- bad input ---------------------------------------------------------------------------

// Each bad input exits with 2, says what is wrong, and leaves no result (nor a temporary).
TEST_F(Cli, BadInputIsNamedAndLeavesNoFiles) {
  const fs::path toml = dir_ / "bad.toml";
  std::ofstream(toml) << "[uav]\nenergy_j = 12000\nmu = = 3\n";
  const double needed = isac::least_stage_energy_j(isac::default_scenario().uav, 15);

  struct Case {
    std::string args;
    std::vector<std::string> message;  // substrings the error must contain
    std::string pattern = ".";         // and a regular expression it must match
  };
  const std::vector<Case> cases{
      {"--set uav.enrgy_j=12000", {"uav.enrgy_j", "did you mean", "uav.energy_j"}},
      {"--set uav.mu=0", {"uav.mu", "0"}},
      {"--set 'scene.user=[1600,0]'", {"scene.user", "1600", "outside"}},
      {"--scenario '" + toml.string() + "'", {"bad.toml"}, "bad\\.toml:3:[0-9]+: "},
      {"--eta 2", {"--eta", "2"}},
      {"--method foo", {"--method", "foo"}},
      {"--n-total 1000 --set uav.energy_j=12000", {"total waypoints = 1000", "uav.energy_j"}},
      {"--set uav.energy_j=3000",
       {"uav.energy_j", "3000", "3 hovering points", fmt::format("{:.1f} J", needed)}},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string name = "bad" + std::to_string(i++);
    const RunResult r = isac("mission " + c.args + " --out " + out(name));
    SCOPED_TRACE(c.args);
    EXPECT_EQ(r.rc, 2) << r.output;
    for (const std::string& s : c.message) {
      EXPECT_NE(r.output.find(s), std::string::npos) << "'" << s << "' missing from: " << r.output;
    }
    EXPECT_TRUE(std::regex_search(r.output, std::regex(c.pattern)))
        << c.pattern << ": " << r.output;
    const fs::path d = dir_ / name;
    EXPECT_FALSE(fs::exists(d / "result.json"));
    if (fs::exists(d)) {
      for (const auto& e : fs::directory_iterator(d)) {
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
      }
    }
  }
}

// ---- montecarlo --------------------------------------------------------------------------

TEST_F(Cli, MonteCarloWritesSummaryAndRunsIndependentOfThreads) {
  const std::string common =
      "montecarlo --runs 3 --quiet --set uav.energy_j=12000 "
      "--set design.n_stage=10 --seed 5 ";
  const RunResult two = isac(common + "--threads 2 --out " + out("mc2"));
  ASSERT_EQ(two.rc, 0) << two.output;
  const json s = json::parse(read_text(dir_ / "mc2" / "summary.json"));
  EXPECT_EQ(s.at("runs"), 3);
  for (const char* f : {"mse_m2", "crb_m2_mean", "rate_avg_bps_mean", "energy_j_mean"}) {
    ASSERT_TRUE(s.contains(f)) << f;
    EXPECT_GT(s.at(f).get<double>(), 0.0) << f;
  }
  EXPECT_LE(s.at("energy_j_mean").get<double>(), 12000.0);

  const std::string runs = read_text(dir_ / "mc2" / "runs.csv");
  const auto lines = lines_of(runs);
  ASSERT_EQ(lines.size(), 4u) << runs;
  const auto header = cells_of(lines[0]);
  ASSERT_GE(header.size(), 3u);
  EXPECT_EQ(header[0], "run");
  EXPECT_EQ(header[2], "error_sq_m2");
  double mse = 0;
  for (int r = 0; r < 3; ++r) {
    const auto c = cells_of(lines[r + 1]);
    ASSERT_EQ(c.size(), header.size());
    EXPECT_EQ(c[0], std::to_string(r));
    mse += std::stod(c[2]) / 3;
  }
  EXPECT_NEAR(s.at("mse_m2").get<double>(), mse, 1e-8 * mse);

  const RunResult one = isac(common + "--threads 1 --out " + out("mc1"));
  ASSERT_EQ(one.rc, 0) << one.output;
  EXPECT_EQ(csv_without(read_text(dir_ / "mc1" / "runs.csv"), {"solve_s"}),
            csv_without(runs, {"solve_s"}));
}

// ---- sweep, shards and merge -------------------------------------------------------------

TEST_F(Cli, ShardedSweepMergesToTheUnshardedOne) {
  const std::string sweep =
      "sweep --key uav.energy_j --values 10000,12000 --approaches straight,tradeoff --runs 2 "
      "--quiet --set design.n_stage=10 ";
  const RunResult whole = isac(sweep + "--out " + out("whole"));
  ASSERT_EQ(whole.rc, 0) << whole.output;
  const RunResult s1 = isac(sweep + "--shard 1/2 --out " + out("s1"));
  ASSERT_EQ(s1.rc, 0) << s1.output;
  const RunResult s2 = isac(sweep + "--shard 2/2 --out " + out("s2"));
  ASSERT_EQ(s2.rc, 0) << s2.output;
  const std::string shard1 = (dir_ / "s1" / "sweep-shard-1-of-2.csv").string();
  const std::string shard2 = (dir_ / "s2" / "sweep-shard-2-of-2.csv").string();
  ASSERT_TRUE(fs::exists(shard1)) << s1.output;
  ASSERT_TRUE(fs::exists(shard2)) << s2.output;
  const RunResult merged = isac("merge '" + shard2 + "' '" + shard1 + "' --out " + out("merged"));
  ASSERT_EQ(merged.rc, 0) << merged.output;

  const std::string whole_csv = read_text(dir_ / "whole" / "sweep.csv");
  const auto rows = lines_of(whole_csv);
  ASSERT_EQ(rows.size(), 5u) << whole_csv;  // header + 2 values x 2 approaches
  const std::vector<std::pair<std::string, std::string>> points{
      {"10000", "straight"}, {"10000", "tradeoff"}, {"12000", "straight"}, {"12000", "tradeoff"}};
  for (std::size_t p = 0; p < points.size(); ++p) {
    const auto c = cells_of(rows[p + 1]);
    ASSERT_GE(c.size(), 7u);
    EXPECT_EQ(c[0], std::to_string(p));
    EXPECT_EQ(c[1], "uav.energy_j");
    EXPECT_EQ(c[2], points[p].first);
    EXPECT_EQ(c[3], points[p].second);
    EXPECT_EQ(c[6], "2");
  }
  EXPECT_EQ(csv_without(read_text(dir_ / "merged" / "sweep.csv"), {"solve_s_mean"}),
            csv_without(whole_csv, {"solve_s_mean"}));
  if (has_gnuplot()) {
    EXPECT_TRUE(is_png(dir_ / "whole" / "sweep.png"));
    EXPECT_TRUE(is_png(dir_ / "merged" / "sweep.png"));
  }

  // A point in two shards, a bad shard spec: bad input.
  const RunResult twice = isac("merge '" + shard1 + "' '" + shard1 + "' --out " + out("twice"));
  EXPECT_EQ(twice.rc, 2) << twice.output;
  EXPECT_FALSE(fs::exists(dir_ / "twice" / "sweep.csv"));
  const RunResult bad = isac(sweep + "--shard 3/2 --out " + out("bad"));
  EXPECT_EQ(bad.rc, 2) << bad.output;
  EXPECT_NE(bad.output.find("3/2"), std::string::npos) << bad.output;
}

// A range first:last:step gives first + i step, written cleanly (no drift from summing
// steps: 0.1 + 0.1 + 0.1 once gave 0.30000000000000004 and the last value 0.9999999999999999).
TEST_F(Cli, SweepRangeValuesDoNotDrift) {
  const RunResult r =
      isac("sweep --key design.eta --values 0:1:0.1 --approaches straight --runs 1 --quiet --out " +
           out("range"));
  ASSERT_EQ(r.rc, 0) << r.output;
  const auto rows = lines_of(read_text(dir_ / "range" / "sweep.csv"));
  std::vector<std::string> values;
  for (std::size_t i = 1; i < rows.size(); ++i) values.push_back(cells_of(rows[i]).at(2));
  EXPECT_EQ(values, (std::vector<std::string>{"0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7",
                                              "0.8", "0.9", "1"}));
}

// ---- check -------------------------------------------------------------------------------

TEST_F(Cli, CheckPassesAndPrintsATable) {
  const RunResult r = isac("check --set design.n_stage=10");
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("max rel err"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("passed"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("FAILED"), std::string::npos) << r.output;
}

}  // namespace
