// The `isac` program end to end: help, exit codes, the files each subcommand writes (the
// result.json schema of MODEL.md, the CSVs), error messages that name the culprit, no
// half-written files after a failure, Monte Carlo independent of the worker count, and a
// sharded sweep that merges to the unsharded one.
//
// The binary is ISAC_BINARY (tests/CMakeLists.txt), run with an argument vector and an explicit
// environment (support/subprocess.hpp): no shell between a test and the program. Every test
// writes to its own temporary folder. Scenarios are small (uav.energy_j = 12 kJ, stages of 10
// waypoints) to stay fast.
#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "isac/estimation/studies/sweep_file.hpp"
#include "isac/problems/model/propulsion.hpp"
#include "isac/problems/scenario/scenario.hpp"
#include "isac/problems/scenario/scenario_io.hpp"
#include "isac/solvers/solver_registry.hpp"
#include "isac/support/parallel.hpp"
#include "isac/support/subprocess.hpp"

#ifndef ISAC_BINARY
#error "ISAC_BINARY (the path of the isac program) must be defined by the build"
#endif

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Args = std::vector<std::string>;

// `args` followed by `more`.
Args with(Args args, const Args& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

struct RunResult {
  int rc = -1;         // exit status; -1 when a signal or the time limit ended it
  int signal = 0;      // the signal that ended it, else 0
  std::string output;  // stdout and stderr together, interleaved as a terminal shows them
};

// How the child runs: its working folder (empty: the test's), the variables set in its
// environment ("NAME=value", handed over as data: no shell reads them), its time limit.
struct Child {
  fs::path cwd = {};
  Args env = {};
  double timeout_s = 240;
};

// `isac <args>` with an argument vector (support/subprocess.hpp): no shell between the test and
// the program, so every argument arrives as written, with no quoting.
RunResult isac(const Args& args, const Child& child = {}) {
  isac::ProgramOptions o;
  o.cwd = child.cwd.string();
  o.environment = child.env;
  o.timeout_s = child.timeout_s;
  o.stderr_to_stdout = true;
  const isac::ProgramResult p = isac::run_program(with({ISAC_BINARY}, args), o);
  return {p.signal == 0 && !p.timed_out ? p.exit_code : -1, p.signal, p.stdout_text};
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

bool has_gnuplot() { return isac::run_program({"gnuplot", "--version"}).succeeded(); }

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
  // A folder inside the test's temporary folder.
  std::string out(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// ---- help and listings -------------------------------------------------------------------

const std::vector<std::string> kSubcommands{"solve", "mission", "montecarlo", "sweep",   "merge",
                                            "check", "keys",    "pareto",     "solvers", "compare"};

TEST_F(Cli, HelpListsTheSubcommands) {
  const RunResult r = isac({"--help"});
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
      {"sweep",
       {"--key", "--values", "--approaches", "--runs", "--threads", "--shard", "--common-noise",
        "--out"}},
      {"merge", {"--out"}},
      {"check", {"--scenario", "--set", "--points", "--tol"}},
      {"keys", {}},
      {"pareto",
       {"--scenario", "--set", "--method", "--solver", "--n", "--scope", "--fronts", "--points",
        "--etas", "--runs", "--seed", "--threads", "--out"}},

      {"compare",
       {"--problems", "--solvers", "--starts", "--time-limit", "--max-evaluations", "--list",
        "--out"}}};
  for (const auto& [command, expected] : flags) {
    const RunResult r = isac({command, "--help"});
    EXPECT_EQ(r.rc, 0) << command << ":\n" << r.output;
    for (const std::string& f : expected) {
      EXPECT_NE(r.output.find(f), std::string::npos) << command << " --help lacks " << f;
    }
  }
}

TEST_F(Cli, KeysListsEveryScenarioKey) {
  const RunResult r = isac({"keys"});
  EXPECT_EQ(r.rc, 0) << r.output;
  for (const std::string& k : isac::scenario_keys()) {
    EXPECT_NE(r.output.find(k), std::string::npos) << k;
  }
}

TEST_F(Cli, UsageErrorsExitWithTwo) {
  EXPECT_EQ(isac({}).rc, 2);
  EXPECT_EQ(isac({"fly"}).rc, 2);
  EXPECT_EQ(isac({"mission", "--no-such-flag"}).rc, 2);
}

// ---- mission -----------------------------------------------------------------------------

void expect_point(const json& p) {
  ASSERT_TRUE(p.is_array());
  ASSERT_EQ(p.size(), 2u);
  EXPECT_TRUE(p[0].is_number());
  EXPECT_TRUE(p[1].is_number());
}

TEST_F(Cli, MissionWritesTheResultFiles) {
  const RunResult r = isac(
      {"mission", "--set", "uav.energy_j=12000", "--set", "design.n_stage=10", "--out", out("m")});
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

  // trajectory.csv: one row per waypoint (of UAV 0, the only one), one range per target.
  const auto csv = lines_of(read_text(m / "trajectory.csv"));
  ASSERT_EQ(csv.size(), waypoints.size() + 1);
  EXPECT_EQ(csv[0], "uav,index,x_m,y_m,stage,hover,range_target0_m");
  int hover_rows = 0;
  for (std::size_t i = 1; i < csv.size(); ++i) {
    const auto c = cells_of(csv[i]);
    ASSERT_EQ(c.size(), 7u) << csv[i];
    EXPECT_EQ(c[0], "0");
    EXPECT_EQ(std::stoul(c[1]), i);
    if (c[5] == "1") {
      ++hover_rows;
      EXPECT_FALSE(c[6].empty());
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
  const RunResult r =
      isac({"solve", "--n", "10", "--set", "uav.energy_j=12000", "--out", file.string()});
  ASSERT_EQ(r.rc, 0) << r.output;
  const json j = json::parse(read_text(file));
  EXPECT_EQ(j.at("waypoints").size(), 10u);
  EXPECT_EQ(j.at("stages").size(), 1u);
  EXPECT_EQ(j.at("hover_indices"), json::array({5, 10}));
}

// ---- output files: no shell, no script text, no half file --------------------------------

// This process's file-size limit (RLIMIT_FSIZE) lowered to `kib` KiB while the object lives,
// so that a child started meanwhile inherits it, as `ulimit -f` in a shell would hand it on.
// The test writes no file of its own meanwhile (it only reads the child's output), and it is
// single-threaded, so nothing else of it meets the limit.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t kib) {
    EXPECT_EQ(::getrlimit(RLIMIT_FSIZE, &old_), 0);
    rlimit lower = old_;
    lower.rlim_cur = kib * 1024;
    EXPECT_EQ(::setrlimit(RLIMIT_FSIZE, &lower), 0);
  }
  ~FileSizeLimit() { ::setrlimit(RLIMIT_FSIZE, &old_); }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;

 private:
  rlimit old_{};
};

std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> tmp;
  if (!fs::exists(dir)) return tmp;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos)
      tmp.push_back(e.path().string());
  }
  return tmp;
}

const std::vector<std::string> kSmallMission{"mission", "--set", "uav.energy_j=8000"};

// Issue 12: --out "x'$(touch INJECTED)'y" created ./INJECTED (the path went through
// std::system and into gnuplot's `set output '...'`). Output folders with quotes, shell
// syntax, spaces and a newline are now plain names.
TEST_F(Cli, OutputPathsReachNoShellNorScript) {
  const std::vector<std::string> names{"x'$(touch INJECTED)'y", "a b\"c`touch INJECTED2`",
                                       "new\nline; touch INJECTED3"};
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    std::vector<std::string> args = kSmallMission;
    args.insert(args.end(), {"--out", name});
    const RunResult r = isac(args, {dir_});
    ASSERT_EQ(r.rc, 0) << r.output;
    const fs::path out_dir = dir_ / name;
    EXPECT_TRUE(fs::exists(out_dir / "result.json")) << r.output;
    EXPECT_TRUE(fs::exists(out_dir / "trajectory.csv")) << r.output;
    if (has_gnuplot()) {
      EXPECT_TRUE(is_png(out_dir / "trajectory.png")) << r.output;
    }
    EXPECT_TRUE(leftovers(dir_).empty());
  }
  for (const char* f : {"INJECTED", "INJECTED2", "INJECTED3"}) {
    EXPECT_FALSE(fs::exists(dir_ / f)) << f << " was created: a shell ran";
    EXPECT_FALSE(fs::exists(fs::current_path() / f)) << f;
  }
}

// A result that cannot be written (a full disk, simulated by a file-size limit: result.json
// and trajectory.csv fit in 20 KiB, the 38 kB PNG does not) is an error naming the file, with
// exit 2, and leaves neither a temporary nor a cut PNG.
TEST_F(Cli, AFullDiskLeavesNoHalfFile) {
  if (!has_gnuplot()) GTEST_SKIP() << "needs gnuplot for the PNG";
  std::vector<std::string> args = kSmallMission;
  args.insert(args.end(), {"--out", "full"});
  const RunResult r = [&] {
    const FileSizeLimit limit(20);
    return isac(args, {dir_});
  }();
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("cannot write full/trajectory.png"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "full" / "trajectory.png"));
  // Issue 23: the result folder is all or nothing; result.json, written before the plot, is
  // removed with the rest when the plot cannot be written.
  EXPECT_FALSE(fs::exists(dir_ / "full" / "result.json"));
  EXPECT_FALSE(fs::exists(dir_ / "full" / "trajectory.csv"));
  EXPECT_TRUE(leftovers(dir_).empty());

  const RunResult tiny = [&] {
    const FileSizeLimit limit(1);  // not even result.json
    return isac(args, {dir_});
  }();
  EXPECT_EQ(tiny.rc, 2) << tiny.output;
  EXPECT_NE(tiny.output.find("result.json"), std::string::npos) << tiny.output;
  EXPECT_TRUE(leftovers(dir_).empty());
}

TEST_F(Cli, ADirectoryInPlaceOfAResultFileIsNamed) {
  fs::create_directories(dir_ / "m" / "trajectory.csv");
  const RunResult r = isac(
      {"mission", "--set", "uav.energy_j=8000", "--set", "design.n_stage=10", "--out", out("m")});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("cannot write " + (dir_ / "m" / "trajectory.csv").string()),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::is_directory(dir_ / "m" / "trajectory.csv"));
  EXPECT_TRUE(leftovers(dir_).empty());

  std::ofstream(dir_ / "plain") << "a file";  // an output folder below a file
  const RunResult below =
      isac({"solve", "--n", "5", "--set", "uav.energy_j=8000", "--out", out("plain/r.json")});
  EXPECT_EQ(below.rc, 2) << below.output;
  EXPECT_NE(below.output.find("plain/r.json"), std::string::npos) << below.output;
}

// gnuplot that fails, or exits 0 with a cut PNG: no PNG is kept (an older one is removed, so it
// cannot pass for this run's), a warning says why, and the results stand (exit 0).
TEST_F(Cli, AFailedPlotKeepsNoPngAndSaysSo) {
  const fs::path bin = dir_ / "bin";
  fs::create_directories(bin);
  const fs::path fake = bin / "gnuplot";
  for (const std::string& body :
       {std::string("printf '\\211PNG\\r\\n\\032\\n'; exit 0"),
        std::string("cat > /dev/null; echo 'line 3: boom' >&2; exit 1")}) {
    SCOPED_TRACE(body);
    std::ofstream(fake) << "#!/bin/sh\n" << body << "\n";
    fs::permissions(fake, fs::perms::owner_all);
    fs::create_directories(dir_ / "p");
    std::ofstream(dir_ / "p" / "trajectory.png") << "an older plot";
    std::vector<std::string> args = kSmallMission;
    args.insert(args.end(), {"--out", "p"});
    std::string path = "PATH=" + bin.string();  // the fake first, then this process's PATH
    if (const char* inherited = std::getenv("PATH")) path.append(":").append(inherited);
    const RunResult r = isac(args, {dir_, {path}});
    EXPECT_EQ(r.rc, 0) << r.output;
    EXPECT_NE(r.output.find("warning: p/trajectory.png not drawn"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "p" / "trajectory.png"));
    EXPECT_TRUE(fs::exists(dir_ / "p" / "result.json"));
    EXPECT_TRUE(leftovers(dir_).empty());
  }
}

// A constrained stage that cannot meet its floor exits with 3 and says so; one that can
// reports the floor met; pareto writes its CSV and plot.
TEST_F(Cli, ConstrainedSolveAndPareto) {
  const RunResult ok = isac({"solve", "--method", "direct", "--set", "design.objective=rate-floor",
                             "--set", "design.rate_floor_bps=6.58e6"});
  EXPECT_EQ(ok.rc, 0) << ok.output;
  EXPECT_NE(ok.output.find("mean rate 6.58e+06 bit/s"), std::string::npos) << ok.output;
  const RunResult bad = isac({"solve", "--method", "sca", "--set", "design.objective=rate-floor",
                              "--set", "design.rate_floor_bps=8e6"});
  EXPECT_EQ(bad.rc, 3) << bad.output;
  EXPECT_NE(bad.output.find("infeasible stage 1: Infeasible_Constraint: rate floor 8e+06"),
            std::string::npos)
      << bad.output;
  const RunResult p = isac(
      {"pareto", "--method", "direct", "--points", "3", "--etas", "0.5", "--out", out("pareto")});
  ASSERT_EQ(p.rc, 0) << p.output;
  const std::string csv = read_text(dir_ / "pareto" / "pareto.csv");
  EXPECT_EQ(csv.rfind("kind,eta,rate_floor_bps,rate_avg_bps,crb_m2,", 0), 0u) << csv;
  EXPECT_NE(csv.find("\nweighted:paper,0.5,"), std::string::npos) << csv;
  EXPECT_NE(p.output.find("knee:"), std::string::npos) << p.output;
}

// Mission fronts: Monte Carlo points with the MSE and its interval beside the mean CRB, and
// both fronts (the crb-cap one too) in one file.
TEST_F(Cli, ParetoOfWholeMissions) {
  const RunResult p = isac({"pareto", "--scope", "mission", "--runs", "2", "--points", "3",
                            "--etas", "0.5", "--method", "direct", "--set", "uav.energy_j=12000",
                            "--set", "design.n_stage=10", "--out", out("pm")});
  ASSERT_TRUE(p.rc == 0 || p.rc == 3) << p.output;
  EXPECT_NE(p.output.find("rate-floor front of whole missions (2 runs a point, direct)"),
            std::string::npos)
      << p.output;
  EXPECT_NE(p.output.find("crb-cap front of whole missions"), std::string::npos) << p.output;
  const std::vector<std::string> rows = lines_of(read_text(dir_ / "pm" / "pareto.csv"));
  ASSERT_EQ(rows.size(), 1u + 3 + 3 + 3) << read_text(dir_ / "pm" / "pareto.csv");
  EXPECT_NE(rows[0].find(",scope,bound,crb_cap_m2,runs,mse_m2,mse_ci_low_m2,mse_ci_high_m2,"),
            std::string::npos)
      << rows[0];
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_NE(rows[i].find(",mission,"), std::string::npos) << rows[i];
  }
  if (has_gnuplot()) {
    EXPECT_TRUE(is_png(dir_ / "pm" / "pareto.png"));
  }
  // One row per mission (2 runs x 9 points, the shared ends listed per front), then a stage
  // front into the same folder takes the mission's pareto_runs.csv with it.
  EXPECT_EQ(lines_of(read_text(dir_ / "pm" / "pareto_runs.csv")).size(), 1u + 2 * 9);
  const RunResult st =
      isac({"pareto", "--points", "3", "--etas", "0.5", "--method", "direct", "--set",
            "uav.energy_j=12000", "--set", "design.n_stage=10", "--out", out("pm")});
  ASSERT_TRUE(st.rc == 0 || st.rc == 3) << st.output;
  EXPECT_FALSE(fs::exists(dir_ / "pm" / "pareto_runs.csv"));
}

TEST_F(Cli, SolversListsOneNameALineFirstWord) {
  const RunResult r = isac({"solvers"});
  ASSERT_EQ(r.rc, 0) << r.output;
  std::vector<std::string> names;
  for (const std::string& line : lines_of(r.output)) {
    names.push_back(line.substr(0, line.find(' ')));
  }
  EXPECT_EQ(names, isac::solver_names()) << r.output;
  // Only a build without NLopt marks its solvers.
  EXPECT_EQ(r.output.find("not in this build") == std::string::npos, ISAC_TEST_WITH_NLOPT == 1);
}

TEST_F(Cli, CompareWritesTheTableAndTheProfiles) {
  const RunResult r = isac({"compare", "--problems", "hs035,hs071", "--solvers",
                            "ipopt,ipopt-lbfgs", "--starts", "2", "--quiet", "--out", out("cmp")});
  ASSERT_EQ(r.rc, 0) << r.output;
  const std::vector<std::string> rows = lines_of(read_text(dir_ / "cmp" / "compare.csv"));
  ASSERT_EQ(rows.size(), 9u);  // 2 problems x 2 starts x 2 solvers
  EXPECT_EQ(rows[0].rfind("problem,solver,start,status,objective,verdict,iterations,evaluations,"
                          "wall_s,",
                          0),
            0u)
      << rows[0];
  EXPECT_EQ(rows[1].rfind("hs035,ipopt,0,Solve_Succeeded,", 0), 0u) << rows[1];
  const std::string profiles = read_text(dir_ / "cmp" / "profiles.csv");
  EXPECT_EQ(profiles.rfind("family,metric,solver,instances,tau,fraction\n", 0), 0u) << profiles;
  EXPECT_NE(profiles.find("hock-schittkowski,evaluations,ipopt,4,"), std::string::npos);
  EXPECT_NE(r.output.find("ipopt          solved 4 of 4"), std::string::npos) << r.output;
}

TEST_F(Cli, CompareRefusesUnknownNamesListingTheAllowedOnes) {
  RunResult r = isac({"compare", "--problems", "hs071,hs999", "--out", out("bad")});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("--problems: unknown name 'hs999'; allowed: hs001, hs005"),
            std::string::npos)
      << r.output;
  r = isac({"compare", "--problems", "hs071", "--solvers", "ipopt,snopt", "--out", out("bad")});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("--solvers: unknown name 'snopt'; allowed: ipopt, ipopt-lbfgs"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(", sca"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));  // refused before anything ran
  r = isac({"compare", "--starts", "0"});
  EXPECT_EQ(r.rc, 2) << r.output;
  r = isac({"compare", "--list"});
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_EQ(lines_of(r.output).front().rfind("hs001 ", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("\nstage-n400-eta0.8 "), std::string::npos) << r.output;
}

TEST_F(Cli, SolveWithAnotherSolverCertifiesTheDesign) {
  const fs::path file = dir_ / "solve.json";
  const RunResult r =
      isac({"solve", "--n", "10", "--set", "uav.energy_j=12000", "--method", "direct", "--solver",
            "ipopt-lbfgs", "--certify", "--out", file.string()});
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("certificate: strict-local-minimum"), std::string::npos) << r.output;
  const json j = json::parse(read_text(file));
  EXPECT_EQ(j.at("solver"), "ipopt-lbfgs");
  // --solver is a key flag (as --eta, --method): the scenario records the solver that ran.
  EXPECT_EQ(j.at("scenario").at("design").at("solver"), "ipopt-lbfgs");
  const json& c = j.at("certificate");
  EXPECT_EQ(c.at("verdict"), "strict-local-minimum");
  EXPECT_LT(c.at("stationarity").get<double>(), 1e-6);
  EXPECT_GT(c.at("min_reduced_eigenvalue").get<double>(), 0.0);
  // Without --certify there is none.
  ASSERT_EQ(isac({"solve", "--n", "10", "--set", "uav.energy_j=12000", "--out", file.string()}).rc,
            0);
  EXPECT_FALSE(json::parse(read_text(file)).contains("certificate"));
}

TEST_F(Cli, UnknownSolverIsBadInput) {
  RunResult r = isac({"solve", "--n", "10", "--solver", "snopt"});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("--solver"), std::string::npos) << r.output;
  r = isac({"solve", "--n", "10", "--set", "design.solver=snopt"});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("design.solver"), std::string::npos) << r.output;
}

// ---- bad input ---------------------------------------------------------------------------

// ---- bad input ---------------------------------------------------------------------------

// Each bad input exits with 2, says what is wrong, and leaves no result (nor a temporary).
TEST_F(Cli, BadInputIsNamedAndLeavesNoFiles) {
  const fs::path toml = dir_ / "bad.toml";
  std::ofstream(toml) << "[uav]\nenergy_j = 12000\nmu = = 3\n";
  const double needed = isac::least_stage_energy_j(isac::default_scenario().uav, 15);

  struct Case {
    Args args;
    std::vector<std::string> message;  // substrings the error must contain
    std::string pattern = ".";         // and a regular expression it must match
  };
  const std::vector<Case> cases{
      {{"--set", "uav.enrgy_j=12000"}, {"uav.enrgy_j", "did you mean", "uav.energy_j"}},
      {{"--set", "uav.mu=0"}, {"uav.mu", "0"}},
      {{"--set", "scene.user=[1600,0]"}, {"scene.user", "1600", "outside"}},
      {{"--scenario", toml.string()}, {"bad.toml"}, "bad\\.toml:3:[0-9]+: "},
      {{"--eta", "2"}, {"--eta", "2"}},
      {{"--method", "foo"}, {"--method", "foo"}},
      {{"--n-total", "1000", "--set", "uav.energy_j=12000"},
       {"total waypoints = 1000", "uav.energy_j"}},
      {{"--set", "uav.energy_j=3000"},
       {"uav.energy_j", "3000", "3 hovering points", fmt::format("{:.1f} J", needed)}},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string name = "bad" + std::to_string(i++);
    const RunResult r = isac(with(with({"mission"}, c.args), {"--out", out(name)}));
    SCOPED_TRACE(fmt::format("{}", fmt::join(c.args, " ")));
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

// Text read from a file reaches gnuplot only as a quoted string: a shard's key with a quote
// and a backquote command is the x label, not a command.
TEST_F(Cli, TextFromAShardIsQuotedForGnuplot) {
  if (!has_gnuplot()) GTEST_SKIP() << "needs gnuplot";
  // The intervals (none: nan), the means over the successful runs, the fleet's numbers of a
  // row (one UAV: no distance), the clipped and gross-error counts and the MSE without them.
  const std::string stats = ",nan,nan,nan,nan,nan,nan,nan,nan,1,1,1,1000000,1,1000000,inf,0,0,1\n";
  const auto write_shard = [&](const std::string& key) {
    std::ofstream(dir_ / "shard.csv")
        << "#isac-sweep-shard,index=1,count=1,points=2,sweep=0123456789abcdef\n"
        << fmt::format("{}\n", fmt::join(isac::sweep_columns(), ",")) << "0," << key
        << ",1,straight,sca,0.8,2,7,1,1,1,1000000,1,1,1,0.1,0,0,2,1" << stats << "1," << key
        << ",2,straight,sca,0.8,2,8,2,2,2,2000000,2,2,2,0.1,0,0,2,1" << stats;
  };
  const auto no_injection = [&] {
    for (const char* f : {"INJECTED5", "INJECTED6"}) {
      EXPECT_FALSE(fs::exists(dir_ / f)) << f;
      EXPECT_FALSE(fs::exists(dir_ / "merged" / f)) << f;
    }
  };
  // Quotes and spaces never get as far as a plot: the shard reader refuses such a key.
  write_shard("k'`touch INJECTED5`'; system('touch INJECTED6') #");
  RunResult r = isac({"merge", "shard.csv", "--out", "merged"}, {dir_});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("column 2 (key)"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "merged" / "sweep.csv"));
  no_injection();
  // A key the reader takes, with gnuplot's backquote substitution and system() in it, becomes
  // a plain label.
  write_shard("k`touch${IFS}INJECTED5`system(touch${IFS}INJECTED6)");
  r = isac({"merge", "shard.csv", "--out", "merged"}, {dir_});
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_TRUE(is_png(dir_ / "merged" / "sweep.png")) << r.output;
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
  no_injection();
}

// ---- budgets and progress ----------------------------------------------------------------

// Issue 12: `mission --approach tradeoff --set uav.energy_j=1e308` ran forever with no output
// (the energy left never dropped below a stage's least energy in doubles); a sweep range with
// billions of values allocated until killed. Each is refused up front, naming the culprit and
// the limit, in well under the test timeout.
TEST_F(Cli, UnboundedValuesAreRefusedUpFront) {
  struct Case {
    Args args;
    std::vector<std::string> message;
  };
  const std::vector<Case> cases{
      {{"mission", "--approach", "tradeoff", "--set", "uav.energy_j=1e308"},
       {"uav.energy_j = 1e+308 must be <= 1e+09"}},
      {{"mission", "--set", "uav.energy_j=5e6"},
       {"uav.energy_j = 5000000", "more than 5000 waypoints"}},
      {{"mission", "--approach", "one-stage", "--set", "uav.energy_j=300000"},
       {"one-stage", "waypoints at once", "1000"}},
      {{"mission", "--n-total", "1000000"}, {"--n-total", "1000000", "5000"}},
      {{"solve", "--n", "100000"}, {"--n", "100000", "1000"}},
      {{"montecarlo", "--runs", "100000000"}, {"--runs", "100000000"}},
      {{"montecarlo", "--threads", "1000000"}, {"--threads", "1000000"}},
      {{"mission", "--set", "area.lx_m=1e7"}, {"area.lx_m = 10000000 must be <= 20000"}},
      {{"mission", "--set", "design.n_stage=100000"}, {"design.n_stage = 100000 must be <= 1000"}},
      {{"sweep", "--key", "design.eta", "--values", "0:1e18:1e-9"},
       {"--values", "1e+27 values", "1000"}},
      {{"sweep", "--values", "10000:40000:1", "--runs", "1"}, {"30001 values", "limit of 1000"}},
      {{"sweep", "--values", "10000:40000:100", "--runs", "1000"},
       {"301 values x 4 approaches x 1000 runs", "1.204e+06", "work budget of 1e+06"}},
  };
  int i = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(fmt::format("{}", fmt::join(c.args, " ")));
    const std::string name = "big" + std::to_string(i++);
    const RunResult r = isac(with(c.args, {"--out", out(name)}));
    EXPECT_EQ(r.rc, 2) << r.output;
    for (const std::string& m : c.message)
      EXPECT_NE(r.output.find(m), std::string::npos) << "'" << m << "' missing from " << r.output;
    EXPECT_FALSE(fs::exists(dir_ / name)) << "nothing is written";
  }
}

// docs/CLI.md's table of ranges says what `isac keys` (the key table) enforces, for every key.
TEST_F(Cli, TheDocumentedRangesAreTheKeyTables) {
  const RunResult keys = isac({"keys"});
  ASSERT_EQ(keys.rc, 0) << keys.output;
  const std::string doc = read_text(fs::path(ISAC_SOURCE_DIR) / "docs" / "CLI.md");
  const std::regex range(", range ([\\[(][^ ]+, [^ \\])]+[\\])])");
  for (const std::string& key : isac::scenario_keys()) {
    SCOPED_TRACE(key);
    const std::size_t at = keys.output.find("\n" + key + " ");
    ASSERT_NE(at, std::string::npos);
    const std::string line = keys.output.substr(at + 1, keys.output.find('\n', at + 1) - at - 1);
    std::smatch m;
    const std::string row = "| `" + key + "` | ";
    const std::size_t doc_at = doc.find(row);
    ASSERT_NE(doc_at, std::string::npos) << "docs/CLI.md has no range row for " << key;
    const std::string cell =
        doc.substr(doc_at + row.size(), doc.find(" |", doc_at + row.size()) - doc_at - row.size());
    if (std::regex_search(line, m, range)) {
      EXPECT_EQ(cell, m[1].str()) << line;
    } else {
      EXPECT_TRUE(cell == "in the area" || cell.rfind("a ", 0) == 0) << cell;
    }
  }
}

TEST_F(Cli, MissionPrintsALinePerStageUnlessQuiet) {
  const Args args{"mission", "--set", "uav.energy_j=12000", "--set", "design.n_stage=10",
                  "--out",   out("m")};
  const RunResult loud = isac(args);
  ASSERT_EQ(loud.rc, 0) << loud.output;
  const json j = json::parse(read_text(dir_ / "m" / "result.json"));
  const std::size_t stages = j.at("stages").size();
  ASSERT_GE(stages, 2u);
  std::size_t lines = 0;
  for (const std::string& l : lines_of(loud.output)) lines += l.rfind("mission: stage ", 0) == 0;
  EXPECT_EQ(lines, stages) << loud.output;
  EXPECT_NE(loud.output.find(fmt::format("mission: stage {} flown", stages)), std::string::npos);
  const RunResult quiet = isac(with(args, {"--quiet"}));
  ASSERT_EQ(quiet.rc, 0) << quiet.output;
  EXPECT_EQ(quiet.output.find("mission: stage"), std::string::npos) << quiet.output;
}

// Flags and --set values as a demanding new user types them (issue 12): each is refused with
// exit 2 (3 for an output folder that cannot be made), by name, with the allowed range, without
// a raw standard-library text, a raw control byte or a flood of echoed input, and no result.
TEST_F(Cli, FlagAndValueErrorsNameTheCulpritAndTheRange) {
  const fs::path file = dir_ / "a-file";
  std::ofstream(file) << "x";
  const fs::path big_toml = dir_ / "big.toml";
  std::ofstream(big_toml) << "[design]\nmethod = \"" << std::string(2 << 20, 'x') << "\"\n";
  const std::string long_value(100000, 'x');
  const std::string esc = "\x1b[2J";  // ESC [ 2 J
  struct Case {
    Args args;                         // after the subcommand
    std::vector<std::string> message;  // substrings the error must contain
    int rc = 2;
  };
  const Args small{"--set", "uav.energy_j=12000"};
  const std::vector<std::pair<std::string, Case>> cases{
      // seeds are uint64: no wrap-around of negatives, no silent reading of "1.5" or 2^64
      {"solve", {{"--seed", "-1"}, {"--seed", "'-1'", "from 0 to 18446744073709551615"}}},
      {"solve", {{"--seed", "1.5"}, {"--seed", "'1.5'", "18446744073709551615"}}},
      {"montecarlo", {{"--seed", "18446744073709551616"}, {"--seed", "18446744073709551615"}}},
      {"mission", {{"--seed", ""}, {"--seed", "''"}}},
      {"check", {{"--seed", "-5"}, {"--seed", "'-5'"}}},
      // --n is design.n_stage: the same rules
      {"solve", {{"--n", "2"}, {"--n 2", "design.n_stage = 2", "uav.mu = 5"}}},
      {"solve", {{"--n", "0"}, {"--n 0", "design.n_stage = 0", ">= 1"}}},
      // The key's own range (issue 23), not the int type's.
      {"solve", {{"--n", "99999999999"}, {"--n 99999999999", "from 1 to 1000"}}},
      {"solve", {with({"--n", "1000"}, small), {"--n:", "total waypoints = 1000", "at most 54"}}},
      // --tol: positive, finite, at most 1
      // The floor where finite differences still pass correct derivatives (issue 23: 1e-15
      // failed them).
      {"check", {{"--tol", "-1"}, {"--tol", "'-1'", "from 1e-06 to 1"}}},
      {"check", {{"--tol", "0"}, {"--tol", "'0'", "from 1e-06 to 1"}}},
      {"check", {{"--tol", "1e-15"}, {"--tol", "'1e-15'", "from 1e-06 to 1"}}},
      {"check", {{"--tol", "nan"}, {"--tol", "'nan'"}}},
      {"check", {{"--tol", "1e999"}, {"--tol", "'1e999'"}}},
      {"check", {{"--tol", "2"}, {"--tol", "'2'"}}},
      {"check", {{"--tol", "1e-6x"}, {"--tol", "'1e-6x'"}}},
      // counts: a named integer range, not "Could not convert" or 1.8e308 in 300 digits
      {"check", {{"--points", "0"}, {"--points", "from 1 to 100"}}},
      {"montecarlo", {{"--runs", "1e3"}, {"--runs", "'1e3'", "from 1 to 100000"}}},
      {"montecarlo", {{"--runs", "-1"}, {"--runs", "'-1'"}}},
      {"montecarlo", {{"--threads", "-1"}, {"--threads", "from 0 to 256"}}},
      {"mission", {{"--n-total", "-1"}, {"--n-total", "from 0 to 5000"}}},
      {"mission", {{"--n-total", "0x10"}, {"--n-total", "'0x10'"}}},
      // flags that stand for keys are blamed by name, with the key's rule
      {"mission", {{"--eta", "nan"}, {"--eta nan", "design.eta", "finite"}}},
      {"mission", {{"--eta", "0.5abc"}, {"--eta 0.5abc", "design.eta", "expected a number"}}},
      {"mission", {{"--eta", "2"}, {"--eta 2", "design.eta = 2", "[0, 1]"}}},
      {"mission", {{"--method", "foo"}, {"--method foo", "design.method", "\"sca\""}}},
      // pareto: the design flags are key flags too; mission-only flags are refused for a stage
      {"pareto", {{"--method", "foo"}, {"--method foo", "design.method", "\"sca\""}}},
      {"pareto", {{"--solver", "nope"}, {"--solver nope", "design.solver", "\"ipopt\""}}},
      {"pareto", {{"--n", "2"}, {"--n 2", "design.n_stage = 2"}}},
      {"pareto", {{"--runs", "3"}, {"--runs 3", "needs --scope mission"}}},
      {"pareto", {{"--seed", "5"}, {"--seed 5", "needs --scope mission"}}},
      {"pareto", {{"--scope", "galaxy"}, {"--scope", "galaxy"}}},
      {"pareto", {{"--fronts", "rate-floor,knee"}, {"--fronts", "knee"}}},
      {"pareto", {{"--points", "1"}, {"--points", "from 2 to 1000"}}},
      {"pareto", {{"--scope", "mission", "--runs", "0"}, {"--runs", "from 1 to 100000"}}},
      {"mission",
       {{"--set", "uav.power.parasite_exponent=4"},
        {"uav.power.parasite_exponent = 4 must be 2 or 3"}}},
      // N_tot that the energy cannot fly: refused before the workers start (was exit 3)
      {"montecarlo",
       {with({"--n-total", "1000", "--runs", "2", "--threads", "2", "--quiet"}, small),
        {"--n-total:", "at most 54"}}},
      {"sweep",
       {{"--n-total", "1000", "--values", "12000", "--approaches", "tradeoff", "--runs", "1",
         "--quiet"},
        {"--n-total:", "total waypoints = 1000"}}},
      // suggestions that know sections and prefixes
      {"mission",
       {{"--set", "energy_j=1"}, {"unknown key 'energy_j'", "did you mean 'uav.energy_j'"}}},
      {"mission", {{"--set", "uav.energy=1"}, {"did you mean 'uav.energy_j'"}}},
      {"mission", {{"--set", "vmax=30"}, {"did you mean 'uav.vmax_mps'"}}},
      {"mission", {{"--set", "uav=1"}, {"'uav' is a section", "uav.altitude_m"}}},
      {"mission", {{"--set", "no.such=1"}, {"unknown key 'no.such'", "isac keys"}}},
      // echoed input: control bytes escaped, long values cut with their length
      {"mission", {{"--set", esc + "=1"}, {"unknown key '\\x1b[2J'"}}},
      {"mission",
       {{"--set", "design.method=" + esc}, {"design.method = \"\\x1b[2J\"", "not allowed"}}},
      {"mission", {{"--approach", esc}, {"--approach", "\\x1b[2J"}}},
      {"mission", {{"--set", "design.method=" + long_value}, {"design.method", "(100000 bytes)"}}},
      {"mission", {{"--set", "uav.energy_j=" + long_value}, {"uav.energy_j", "(100000 bytes)"}}},
      {"mission", {{"--set", "uav.energy_j=1e999"}, {"uav.energy_j = 1e999", "largest double"}}},
      {"mission",
       {{"--set", "estimation.seed=9223372036854775808"},
        {"estimation.seed", "from 0 to 9223372036854775807"}}},
      {"mission", {{"--scenario", big_toml.string()}, {"big.toml", "larger than 1048576 bytes"}}},
      // sweep's own flags
      {"sweep", {{"--values", "1:2:0.5junk"}, {"--values = '1:2:0.5junk'", "first:last:step"}}},
      {"sweep", {{"--values", "nan:1:1"}, {"--values = 'nan:1:1'", "finite"}}},
      {"sweep",
       {{"--key", "energy_j", "--values", "1"}, {"--key:", "did you mean 'uav.energy_j'"}}},
      {"sweep", {{"--values", "12000abc"}, {"--values", "'12000abc'", "not a finite number"}}},
      {"sweep",
       {{"--key", "design.eta", "--values", "0,1", "--eta", "0.5"},
        {"--eta sets design.eta", "--key"}}},
      {"mission", {{"--out", ""}, {"--out", "expected a path"}}},
      {"montecarlo", {{"--out", ""}, {"--out", "expected a path"}}},
      {"solve", {{"--out", ""}, {"--out", "expected a path"}}},
      // an output folder below a file: named, without the "filesystem error:" text
      {"mission",
       {{"--set", "uav.energy_j=5000", "--set", "design.n_stage=10", "--n-total", "5", "--out",
         (file / "x").string()},
        {"cannot write", "Not a directory", "a-file"},
        2}},
  };
  int i = 0;
  for (const auto& [command, c] : cases) {
    const std::string name = "flag" + std::to_string(i++);
    const bool has_out =
        command != "check" && std::find(c.args.begin(), c.args.end(), "--out") == c.args.end();
    const RunResult r =
        isac(with(with({command}, c.args), has_out ? Args{"--out", out(name)} : Args{}));
    SCOPED_TRACE((command + " " + fmt::format("{}", fmt::join(c.args, " "))).substr(0, 120));
    EXPECT_EQ(r.rc, c.rc) << r.output;
    for (const std::string& m : c.message) {
      EXPECT_NE(r.output.find(m), std::string::npos) << "'" << m << "' missing from: " << r.output;
    }
    EXPECT_NE(r.output.find("isac: error: "), std::string::npos) << r.output;
    for (const char* raw : {"Could not convert", "179769313", "filesystem error", "stoi", "stod",
                            "_M_range_check", "bad_alloc", "basic_string", "terminate"}) {
      EXPECT_EQ(r.output.find(raw), std::string::npos) << raw << " in: " << r.output;
    }
    EXPECT_EQ(r.output.find('\x1b'), std::string::npos) << "a raw ESC reached the terminal";
    EXPECT_LT(r.output.size(), 1000u) << "the echoed input is not cut";
    const fs::path d = dir_ / name;
    EXPECT_FALSE(fs::exists(d / "result.json"));
    EXPECT_FALSE(fs::exists(d / "summary.json"));
    EXPECT_FALSE(fs::exists(d / "sweep.csv"));
  }
}

// ---- montecarlo --------------------------------------------------------------------------

TEST_F(Cli, MonteCarloWritesSummaryAndRunsIndependentOfThreads) {
  const Args common{
      "montecarlo",        "--runs", "3", "--quiet", "--set", "uav.energy_j=12000", "--set",
      "design.n_stage=10", "--seed", "5"};
  const RunResult two = isac(with(common, {"--threads", "2", "--out", out("mc2")}));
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

  const RunResult one = isac(with(common, {"--threads", "1", "--out", out("mc1")}));
  ASSERT_EQ(one.rc, 0) << one.output;
  EXPECT_EQ(csv_without(read_text(dir_ / "mc1" / "runs.csv"), {"solve_s"}),
            csv_without(runs, {"solve_s"}));
}

// ---- sweep, shards and merge -------------------------------------------------------------

TEST_F(Cli, ShardedSweepMergesToTheUnshardedOne) {
  const Args sweep{"sweep",
                   "--key",
                   "uav.energy_j",
                   "--values",
                   "10000,12000",
                   "--approaches",
                   "straight,tradeoff",
                   "--runs",
                   "2",
                   "--quiet",
                   "--set",
                   "design.n_stage=10"};
  const RunResult whole = isac(with(sweep, {"--out", out("whole")}));
  ASSERT_EQ(whole.rc, 0) << whole.output;
  const RunResult s1 = isac(with(sweep, {"--shard", "1/2", "--out", out("s1")}));
  ASSERT_EQ(s1.rc, 0) << s1.output;
  const RunResult s2 = isac(with(sweep, {"--shard", "2/2", "--out", out("s2")}));
  ASSERT_EQ(s2.rc, 0) << s2.output;
  const std::string shard1 = (dir_ / "s1" / "sweep-shard-1-of-2.csv").string();
  const std::string shard2 = (dir_ / "s2" / "sweep-shard-2-of-2.csv").string();
  ASSERT_TRUE(fs::exists(shard1)) << s1.output;
  ASSERT_TRUE(fs::exists(shard2)) << s2.output;
  const RunResult merged = isac({"merge", shard2, shard1, "--out", out("merged")});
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
  const RunResult twice = isac({"merge", shard1, shard1, "--out", out("twice")});
  EXPECT_EQ(twice.rc, 2) << twice.output;
  EXPECT_FALSE(fs::exists(dir_ / "twice" / "sweep.csv"));
  const RunResult bad = isac(with(sweep, {"--shard", "3/2", "--out", out("bad")}));
  EXPECT_EQ(bad.rc, 2) << bad.output;
  EXPECT_NE(bad.output.find("3/2"), std::string::npos) << bad.output;
}

// Each point takes its own seed (point_seed of the base seed, the key, the value and the
// approach): distinct between the points, the same when the sweep has other values, and the
// base seed itself with --common-noise (common random numbers, as before issue 9).
TEST_F(Cli, SweepPointsTakeTheirOwnSeeds) {
  const Args sweep{"sweep", "--key",   "uav.energy_j", "--approaches",      "straight", "--runs",
                   "2",     "--quiet", "--set",        "design.n_stage=10", "--seed",   "4"};
  ASSERT_EQ(isac(with(sweep, {"--values", "10000,12000", "--out", out("own")})).rc, 0);
  ASSERT_EQ(isac(with(sweep, {"--values", "12000", "--out", out("alone")})).rc, 0);
  ASSERT_EQ(
      isac(with(sweep, {"--values", "10000,12000", "--common-noise", "--out", out("common")})).rc,
      0);
  // Column `name` of the data rows of a sweep.csv (found by the header).
  const auto column = [&](const std::string& folder, const std::string& name) {
    const auto lines = lines_of(read_text(dir_ / folder / "sweep.csv"));
    const auto header = cells_of(lines.at(0));
    const auto at = std::find(header.begin(), header.end(), name) - header.begin();
    std::vector<std::string> cells;
    for (std::size_t i = 1; i < lines.size(); ++i) cells.push_back(cells_of(lines[i]).at(at));
    return cells;
  };
  const auto own = column("own", "seed");
  ASSERT_EQ(own.size(), 2u);
  EXPECT_EQ(own[0], std::to_string(isac::point_seed(4, "uav.energy_j", 10000, "straight")));
  EXPECT_EQ(own[1], std::to_string(isac::point_seed(4, "uav.energy_j", 12000, "straight")));
  EXPECT_NE(column("own", "mse_m2")[0], column("own", "mse_m2")[1]);
  EXPECT_EQ(column("alone", "seed"), std::vector<std::string>{own[1]});
  EXPECT_EQ(column("alone", "mse_m2"), std::vector<std::string>{column("own", "mse_m2")[1]});
  EXPECT_EQ(column("common", "seed"), (std::vector<std::string>{"4", "4"}));
  for (const char* c :
       {"successful_runs", "mse_m2_ci_lo", "rate_avg_bps_mean_ci_hi", "mse_over_crb_successful"}) {
    EXPECT_EQ(column("own", c).size(), 2u) << c;
  }
  EXPECT_EQ(column("own", "successful_runs")[0], "2");
}

// The shard from a Slurm job array's variables; an explicit --shard wins (and says so); the
// three array tasks merge to the unsharded sweep.
TEST_F(Cli, SweepTakesItsShardFromASlurmJobArray) {
  const Args sweep{"sweep",
                   "--key",
                   "uav.energy_j",
                   "--values",
                   "10000,12000",
                   "--approaches",
                   "straight,comm-only",
                   "--runs",
                   "1",
                   "--quiet",
                   "--set",
                   "design.n_stage=10"};
  const RunResult whole = isac(with(sweep, {"--out", out("whole")}));
  ASSERT_EQ(whole.rc, 0) << whole.output;
  Args shards;
  for (int id = 4; id <= 6; ++id) {  // --array=4-6: tasks 4, 5, 6 are shards 1..3 of 3
    const RunResult r = isac(with(sweep, {"--out", out("array")}),
                             {{},
                              {fmt::format("SLURM_ARRAY_TASK_ID={}", id), "SLURM_ARRAY_TASK_MIN=4",
                               "SLURM_ARRAY_TASK_MAX=6", "SLURM_ARRAY_TASK_COUNT=3"}});
    ASSERT_EQ(r.rc, 0) << r.output;
    EXPECT_NE(r.output.find(fmt::format("shard {}/3 from the Slurm job array", id - 3)),
              std::string::npos)
        << r.output;
    shards.push_back((dir_ / "array" / fmt::format("sweep-shard-{}-of-3.csv", id - 3)).string());
  }
  const RunResult merged = isac(with(with({"merge"}, shards), {"--out", out("merged")}));
  ASSERT_EQ(merged.rc, 0) << merged.output;
  EXPECT_EQ(csv_without(read_text(dir_ / "merged" / "sweep.csv"), {"solve_s_mean"}),
            csv_without(read_text(dir_ / "whole" / "sweep.csv"), {"solve_s_mean"}));

  const RunResult wins =
      isac(with(sweep, {"--shard", "2/2", "--out", out("wins")}),
           {{}, {"SLURM_ARRAY_TASK_ID=1", "SLURM_ARRAY_TASK_MIN=1", "SLURM_ARRAY_TASK_MAX=3"}});
  ASSERT_EQ(wins.rc, 0) << wins.output;
  EXPECT_NE(wins.output.find("--shard 2/2 given"), std::string::npos) << wins.output;
  EXPECT_TRUE(fs::exists(dir_ / "wins" / "sweep-shard-2-of-2.csv"));

  const RunResult odd = isac(with(sweep, {"--out", out("odd")}),
                             {{},
                              {"SLURM_ARRAY_TASK_ID=4", "SLURM_ARRAY_TASK_MIN=1",
                               "SLURM_ARRAY_TASK_MAX=9", "SLURM_ARRAY_TASK_COUNT=3"}});
  EXPECT_EQ(odd.rc, 2) << odd.output;
  EXPECT_NE(odd.output.find("pass --shard"), std::string::npos) << odd.output;
  EXPECT_FALSE(fs::exists(dir_ / "odd"));
  const RunResult junk = isac(with(sweep, {"--out", out("junk")}), {{}, {"SLURM_ARRAY_TASK_ID=x"}});
  EXPECT_EQ(junk.rc, 2) << junk.output;
  EXPECT_NE(junk.output.find("SLURM_ARRAY_TASK_ID = 'x'"), std::string::npos) << junk.output;
  const RunResult junk_wins = isac(with(sweep, {"--shard", "1/2", "--out", out("junk_wins")}),
                                   {{}, {"SLURM_ARRAY_TASK_ID=x"}});
  EXPECT_EQ(junk_wins.rc, 0) << junk_wins.output;
  EXPECT_TRUE(fs::exists(dir_ / "junk_wins" / "sweep-shard-1-of-2.csv"));
}

// isac merge on a cut-off shard once read past the row's end (SIGSEGV) or merged the broken
// row silently; missing and duplicate shards went unnoticed. Now: exit 2, the file and line
// named, no sweep.csv.
TEST_F(Cli, MergeRefusesCutMissingAndDuplicateShards) {
  const Args sweep{"sweep",
                   "--key",
                   "uav.energy_j",
                   "--values",
                   "10000,11000,12000",
                   "--approaches",
                   "straight",
                   "--runs",
                   "1",
                   "--quiet",
                   "--set",
                   "design.n_stage=10",
                   "--out",
                   out("s"),
                   "--shard"};
  std::vector<std::string> files;
  for (int i = 1; i <= 2; ++i) {
    const RunResult r = isac(with(sweep, {fmt::format("{}/2", i)}));
    ASSERT_EQ(r.rc, 0) << r.output;
    files.push_back((dir_ / "s" / fmt::format("sweep-shard-{}-of-2.csv", i)).string());
  }
  const std::string full = read_text(files[0]);  // points 0 and 2
  const std::size_t last = full.rfind('\n', full.size() - 2) + 1;
  for (const std::size_t cut :
       {last + 1, last + 3, last + 20, last + 40, last + 60, full.size() - 3, full.size() - 1}) {
    std::ofstream(dir_ / "cut.csv", std::ios::binary) << full.substr(0, cut);
    const RunResult r = isac({"merge", (dir_ / "cut.csv").string(), files[1], "--out", out("m")});
    EXPECT_EQ(r.rc, 2) << "cut at " << cut << ": " << r.output;
    EXPECT_NE(r.output.find("cut.csv:4:"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "m")) << "cut at " << cut;
  }
  const RunResult missing = isac({"merge", files[0], "--out", out("m")});
  EXPECT_EQ(missing.rc, 2) << missing.output;
  EXPECT_NE(missing.output.find("missing: sweep-shard-2-of-2.csv"), std::string::npos)
      << missing.output;
  const RunResult twice = isac({"merge", files[0], files[1], files[1], "--out", out("m")});
  EXPECT_EQ(twice.rc, 2) << twice.output;
  EXPECT_NE(twice.output.find("shard 2/2 given twice"), std::string::npos) << twice.output;
  const RunResult other = isac({"sweep", "--key", "uav.energy_j", "--values", "10000,11000,12000",
                                "--approaches", "straight", "--runs", "2", "--quiet", "--set",
                                "design.n_stage=10", "--out", out("o"), "--shard", "2/2"});
  ASSERT_EQ(other.rc, 0) << other.output;
  const RunResult mixed = isac(
      {"merge", files[0], (dir_ / "o" / "sweep-shard-2-of-2.csv").string(), "--out", out("m")});
  EXPECT_EQ(mixed.rc, 2) << mixed.output;
  EXPECT_NE(mixed.output.find("different sweeps"), std::string::npos) << mixed.output;
  EXPECT_FALSE(fs::exists(dir_ / "m"));
}

// A sweep once wrote sweep.csv and then failed on a value it could not parse: now every value
// is checked before the first run, and nothing is written.
TEST_F(Cli, SweepChecksItsValuesBeforeWritingAnything) {
  const RunResult r =
      isac({"sweep", "--key", "design.method", "--values", "sca,direct", "--approaches", "straight",
            "--runs", "1", "--quiet", "--out", out("v")});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("'sca' for design.method is not a finite number"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "v"));
}

// A range first:last:step gives first + i step, written cleanly (no drift from summing
// steps: 0.1 + 0.1 + 0.1 once gave 0.30000000000000004 and the last value 0.9999999999999999).
TEST_F(Cli, SweepRangeValuesDoNotDrift) {
  const RunResult r = isac({"sweep", "--key", "design.eta", "--values", "0:1:0.1", "--approaches",
                            "straight", "--runs", "1", "--quiet", "--out", out("range")});
  ASSERT_EQ(r.rc, 0) << r.output;
  const auto rows = lines_of(read_text(dir_ / "range" / "sweep.csv"));
  std::vector<std::string> values;
  for (std::size_t i = 1; i < rows.size(); ++i) values.push_back(cells_of(rows[i]).at(2));
  EXPECT_EQ(values, (std::vector<std::string>{"0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7",
                                              "0.8", "0.9", "1"}));
}

// ---- check -------------------------------------------------------------------------------

TEST_F(Cli, CheckPassesAndPrintsATable) {
  const RunResult r = isac({"check", "--set", "design.n_stage=10"});
  EXPECT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("max rel err"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("passed"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("FAILED"), std::string::npos) << r.output;
}

// ---- fleets (issue 10) -------------------------------------------------------------------

// scenarios/two-uav.toml with small batteries: two stages of 10 waypoints per UAV.
Args small_fleet() {
  return {"--scenario", (fs::path(ISAC_SOURCE_DIR) / "scenarios" / "two-uav.toml").string(),
          "--set",      "uav[0].energy_j=8000",
          "--set",      "uav[1].energy_j=8000",
          "--set",      "design.n_stage=10",
          "--method",   "direct"};
}

// The greedy stage horizon, whose stages are exactly two of 10 waypoints per UAV.
TEST_F(Cli, FleetMissionWritesEveryUav) {
  const RunResult r = isac(with(with({"mission", "--quiet"}, small_fleet()),
                                {"--set", "design.horizon=stage", "--out", out("f")}));
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("2 UAVs, 1 target, 2 stages"), std::string::npos) << r.output;
  const json j = json::parse(read_text(dir_ / "f" / "result.json"));
  EXPECT_EQ(j.at("schema_version"), 2);
  ASSERT_EQ(j.at("uavs").size(), 2u);
  EXPECT_EQ(j.at("uavs")[1].at("user"), 1);
  EXPECT_EQ(j.at("uavs")[0].at("waypoints").size(), 20u);
  EXPECT_EQ(j.at("targets").size(), 1u);
  EXPECT_GE(j.at("metrics").at("min_distance_m").get<double>(), 50.0 * (1 - 1e-6));
  const auto lines = lines_of(read_text(dir_ / "f" / "trajectory.csv"));
  ASSERT_EQ(lines.size(), 41u);  // header, 20 rows per UAV
  EXPECT_EQ(lines[0], "uav,index,x_m,y_m,stage,hover,range_target0_m");
  EXPECT_EQ(cells_of(lines[21])[0], "1");
  EXPECT_EQ(cells_of(lines[21])[1], "1");
  if (has_gnuplot()) {
    EXPECT_TRUE(is_png(dir_ / "f" / "trajectory.png"));
  }
}

// Every command runs a fleet (one stack: a single UAV is the fleet of one), and the Monte Carlo
// outputs carry the fleet's numbers.
TEST_F(Cli, EveryCommandRunsAFleet) {
  const Args fleet = small_fleet();
  const RunResult mc =
      isac(with(with({"montecarlo", "--runs", "2", "--threads", "1", "--quiet"}, fleet),
                {"--out", out("montecarlo")}));
  ASSERT_EQ(mc.rc, 0) << mc.output;
  const auto runs = lines_of(read_text(dir_ / "montecarlo" / "runs.csv"));
  ASSERT_EQ(runs.size(), 3u);
  const auto header = cells_of(runs[0]);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  };
  const auto row = cells_of(runs[1]);
  // Per UAV and per user: two each (UAV u serves user u); per target: one.
  EXPECT_EQ(
      std::count(row[column("uav_rates_bps")].begin(), row[column("uav_rates_bps")].end(), ';'), 1)
      << runs[1];
  EXPECT_EQ(
      std::count(row[column("user_rates_bps")].begin(), row[column("user_rates_bps")].end(), ';'),
      1);
  EXPECT_GE(std::stod(row[column("min_distance_m")]), 50.0 * (1 - 1e-6));
  EXPECT_EQ(std::stod(row[column("crb_worst_m2")]), std::stod(row[column("crb_m2")]));
  const json summary = json::parse(read_text(dir_ / "montecarlo" / "summary.json"));
  EXPECT_EQ(summary.at("fleet").at("uav_rates_bps_mean").size(), 2u);
  EXPECT_GT(summary.at("fleet").at("rate_sum_bps_mean").get<double>(),
            summary.at("rate_avg_bps_mean").get<double>());

  const RunResult sweep =
      isac(with(with({"sweep", "--key", "design.eta", "--values", "0.5,0.8", "--approaches",
                      "tradeoff", "--runs", "1", "--threads", "1", "--quiet"},
                     fleet),
                {"--out", out("sweep")}));
  ASSERT_EQ(sweep.rc, 0) << sweep.output;
  const auto points = lines_of(read_text(dir_ / "sweep" / "sweep.csv"));
  ASSERT_EQ(points.size(), 3u);
  EXPECT_NE(points[0].find("min_distance_m"), std::string::npos);

  const RunResult pareto =
      isac(with(with({"pareto", "--points", "3", "--etas", "0.5"}, fleet), {"--out", out("p")}));
  ASSERT_EQ(pareto.rc, 0) << pareto.output;
  EXPECT_TRUE(fs::exists(dir_ / "p" / "pareto.csv"));

  const RunResult solve = isac(with(with({"solve", "--certify"}, fleet), {"--out", out("s.json")}));
  ASSERT_EQ(solve.rc, 0) << solve.output;
  const json s = json::parse(read_text(dir_ / "s.json"));
  EXPECT_EQ(s.at("uavs").size(), 2u);
  EXPECT_EQ(s.at("uavs")[0].at("waypoints").size(), 10u);
  EXPECT_TRUE(s.contains("certificate"));

  const RunResult n =
      isac(with(with({"mission", "--quiet", "--n-total", "15"}, fleet), {"--out", out("n")}));
  ASSERT_EQ(n.rc, 0) << n.output;
  const json m = json::parse(read_text(dir_ / "n" / "result.json"));
  EXPECT_EQ(m.at("uavs")[0].at("waypoints").size(), 15u);
  EXPECT_EQ(m.at("uavs")[1].at("waypoints").size(), 15u);
  ASSERT_EQ(m.at("stages").size(), 2u);  // 10 + 5
  EXPECT_EQ(m.at("stages")[1].at("waypoints"), 5);
}

// ---- issue 23: hardening, second pass ------------------------------------------------------
// Every case runs isac with an argument vector (support/subprocess.hpp; environment variables
// as data): no shell sees any of it.

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A bad-input case: exit 2, each of `message` in the error, no raw control byte echoed, and no
// file written (the folder `out` absent or empty).
struct BadInput {
  std::vector<std::string> args;
  std::vector<std::string> message;
  std::vector<std::string> env = {};
};

void expect_refused(const BadInput& c, const fs::path& cwd, const fs::path& out) {
  SCOPED_TRACE(fmt::format("{}", fmt::join(c.args, " ")));
  const auto start = std::chrono::steady_clock::now();
  const RunResult r = isac(c.args, {cwd, c.env, 60});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_EQ(r.signal, 0) << r.output;
  for (const std::string& m : c.message) EXPECT_TRUE(has(r.output, m)) << m << " in: " << r.output;
  EXPECT_FALSE(has(r.output, "\x1b[")) << "a raw escape sequence was echoed: " << r.output;
  EXPECT_TRUE(!fs::exists(out) || fs::is_empty(out)) << out;
  // Refused before anything runs: well under a design's time.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 20);
}

TEST_F(Cli, SlurmStepZeroAndControlBytesAreNamedNotACrash) {
  const std::vector<std::string> sweep{"sweep",  "--values", "8000",    "--approaches", "straight",
                                       "--runs", "1",        "--quiet", "--out",        "o"};
  const std::vector<BadInput> cases{
      {sweep,
       {"SLURM_ARRAY_TASK_STEP must be at least 1", "_STEP=0"},
       {"SLURM_ARRAY_TASK_ID=1", "SLURM_ARRAY_TASK_COUNT=2", "SLURM_ARRAY_TASK_STEP=0"}},
      {sweep,
       {"SLURM_ARRAY_TASK_STEP must be at least 1"},
       {"SLURM_ARRAY_TASK_ID=1", "SLURM_ARRAY_TASK_MIN=1", "SLURM_ARRAY_TASK_MAX=3",
        "SLURM_ARRAY_TASK_STEP=0"}},
      {sweep, {"SLURM_ARRAY_TASK_ID = '\\x1b[31m'"}, {"SLURM_ARRAY_TASK_ID=\x1b[31m"}},
      {sweep,
       {"SLURM_ARRAY_TASK_STEP = '\\x1b[31m'"},
       {"SLURM_ARRAY_TASK_ID=1", "SLURM_ARRAY_TASK_COUNT=2", "SLURM_ARRAY_TASK_STEP=\x1b[31m"}},
  };
  for (const BadInput& c : cases) expect_refused(c, dir_, dir_ / "o");
  // _COUNT alone with a step: ids 1, 1 + step, ...; id 3 of --array=1-5:2 is shard 2 of 3.
  const RunResult ok = isac(
      {"sweep", "--values", "8000,9000,10000", "--approaches", "straight", "--runs", "1", "--quiet",
       "--out", "s"},
      {dir_, {"SLURM_ARRAY_TASK_ID=3", "SLURM_ARRAY_TASK_COUNT=3", "SLURM_ARRAY_TASK_STEP=2"}});
  ASSERT_EQ(ok.rc, 0) << ok.output;
  EXPECT_TRUE(has(ok.output, "shard 2/3")) << ok.output;
}

TEST_F(Cli, WorkBudgetsAreRefusedUpFrontWithTheProduct) {
  const std::vector<BadInput> cases{
      {{"pareto", "--scope", "mission", "--runs", "100000", "--points", "1000", "--out", "o"},
       {"pareto: ", "1000 points", "100000 runs", "= 2.031e+08", "work budget of 100000"}},
      {{"pareto", "--points", "1000", "--etas", "0,0.5,1", "--scope", "mission", "--runs", "50",
        "--out", "o"},
       {"(2 + 2 fronts x (1000 points - 2) + 3 etas x 3 scalings) x 50 runs = 100350"}},
      {{"compare", "--starts", "100", "--time-limit", "86400", "--max-evaluations", "10000000",
        "--out", "o"},
       {"compare: ", "100 starts", "86400 s", "work budget of 86400"}},
      {{"sweep", "--values", "10000:49000:100", "--runs", "1000", "--out", "o"},
       {"sweep: 391 values x 4 approaches x 1000 runs", "work budget of 1e+06"}},
  };
  for (const BadInput& c : cases) expect_refused(c, dir_, dir_ / "o");
}

// docs/CLI.md "Work budgets" has each command's --help budget line verbatim.
TEST_F(Cli, WorkBudgetsInTheDocsAreTheHelp) {
  const std::string docs = read_text(fs::path(ISAC_SOURCE_DIR) / "docs" / "CLI.md");
  for (const std::string command :
       {"solve", "mission", "montecarlo", "sweep", "pareto", "compare", "check"}) {
    SCOPED_TRACE(command);
    const RunResult help = isac({command, "--help"}, {dir_});
    ASSERT_EQ(help.rc, 0) << help.output;
    std::string line;
    for (const std::string& l : lines_of(help.output)) {
      if (l.rfind("Work budget: ", 0) == 0) line = l;
    }
    ASSERT_FALSE(line.empty()) << help.output;
    EXPECT_TRUE(has(docs, fmt::format("| `{}` | {} |", command, line))) << line;
  }
}

TEST_F(Cli, DerivedQuantitiesNameEveryKeyOfTheProduct) {
  const std::vector<std::string> sensing{"channel.power_dbm",     "channel.processing_gain",
                                         "channel.beta0_db",      "channel.a",
                                         "channel.n0_dbm_per_hz", "channel.bandwidth_hz"};
  const std::vector<std::string> comm{"channel.power_dbm", "channel.alpha0_db",
                                      "channel.n0_dbm_per_hz", "channel.bandwidth_hz"};
  const std::vector<std::string> power{"uav.power.p0", "uav.power.pi", "uav.power.utip",
                                       "uav.power.v0", "uav.vmax_mps"};
  struct Case {
    std::string set;   // the override
    std::string lead;  // the key the error leads with
    std::vector<std::string> keys;
  };
  const std::vector<Case> cases{
      {"uav.power.utip=1e-300", "uav.power.utip = 1e-300 makes the least flying power", power},
      {"uav.power.v0=1e-300", "uav.power.v0 = 1e-300 makes the hovering power", power},
      {"channel.processing_gain=1e-300", "channel.processing_gain = 1e-300 makes", sensing},
      {"channel.beta0_db=-3000", "channel.beta0_db = -3000 makes", sensing},
      {"channel.n0_dbm_per_hz=-3000", "channel.n0_dbm_per_hz = -3000 makes", comm},
      {"channel.a=1e-300", "channel.a = 1e-300 makes", sensing},
      {"channel.a=1e12", "channel.a = 1000000000000 makes the range-noise standard deviation",
       sensing},
  };
  for (const Case& c : cases) {
    BadInput b{{"solve", "--n", "25", "--set", c.set, "--out", "o/r.json"}, {c.lead}};
    for (const std::string& k : c.keys) b.message.push_back(k + " = ");
    expect_refused(b, dir_, dir_ / "o");
    // Never blamed on the energy (the old message for utip) or on the bandwidth.
    const RunResult r = isac(b.args, {dir_});
    EXPECT_FALSE(has(r.output, "uav.energy_j = ")) << r.output;
    EXPECT_FALSE(has(r.output, "nan J")) << r.output;
  }
}

TEST_F(Cli, SilentAcceptanceIsRefusedByName) {
  for (const std::string array : {"uav", "user", "target"}) {
    std::ofstream(dir_ / (array + ".toml")) << array << " = []\n";
  }
  std::ofstream(dir_ / "moving.toml") << "[[user]]\nposition = [100, 100]\n"
                                      << "velocity_mps = [1e308, 0]\n";
  const std::vector<BadInput> cases{
      {{"mission", "--scenario", "uav.toml", "--out", "o"}, {"uav = []", "empty array"}},
      {{"mission", "--scenario", "user.toml", "--out", "o"}, {"user = []", "empty array"}},
      {{"mission", "--scenario", "target.toml", "--out", "o"}, {"target = []", "empty array"}},
      {{"compare", "--problems", "hs071,hs071", "--out", "o"},
       {"--problems", "'hs071' is given twice"}},
      {{"compare", "--solvers", "ipopt,ipopt", "--out", "o"},
       {"--solvers", "'ipopt' is given twice"}},
      {{"compare", "--problems", "\x1b[31mred", "--out", "o"}, {"unknown name '\\x1b[31mred'"}},
      {{"compare", "--solvers", "\x1b[31mred", "--out", "o"}, {"unknown name '\\x1b[31mred'"}},
      {{"sweep", "--values", "8000,8000", "--out", "o"}, {"uav.energy_j = 8000 is given twice"}},
      {{"sweep", "--values", "8000,8000.0", "--out", "o"}, {"is given twice"}},
      {{"sweep", "--values", "8000,,9000", "--out", "o"}, {"item 2 is empty"}},
      {{"sweep", "--values", "\x1b[31m", "--out", "o"}, {"'\\x1b[31m'", "not a finite number"}},
      {{"sweep", "--key", "estimation.runs", "--values", "1,3", "--out", "o"},
       {"--key estimation.runs", "--runs"}},
      {{"sweep", "--key", "estimation.seed", "--values", "1,3", "--seed", "5", "--out", "o"},
       {"--key estimation.seed with --seed 5"}},
      {{"sweep", "--key", "scene.target", "--values", "[200,1300]", "--out", "o"},
       {"'[200,1300]' for scene.target is not a finite number"}},
      {{"pareto", "--etas", "0.5,,0.6", "--out", "o"}, {"--etas 0.5,,0.6", "item 2 is empty"}},
      {{"pareto", "--etas", "0.5,0.5", "--out", "o"}, {"0.5 is given twice"}},
      {{"pareto", "--etas", "0.5,2", "--out", "o"}, {"'2' is not a number in [0, 1]"}},
      {{"pareto", "--fronts", "crb-cap,crb-cap", "--out", "o"}, {"crb-cap is given twice"}},
      {{"mission", "--method", "sca", "--limited-memory", "--out", "o"},
       {"--limited-memory", "design.method = sca"}},
      {{"pareto", "--method", "sca", "--limited-memory", "--out", "o"},
       {"--limited-memory", "design.method = sca"}},
      {{"mission", "--method", "direct", "--solver", "nlopt-slsqp", "--limited-memory", "--out",
        "o"},
       {"--limited-memory", "design.solver = nlopt-slsqp"}},
      {{"mission", "--method", "direct", "--solver", "ipopt-lbfgs", "--limited-memory", "--out",
        "o"},
       {"limited memory already"}},
      {{"mission", "--scenario", "moving.toml", "--out", "o"},
       {"user[0].velocity_mps", "[-10000, 10000]"}},
      {{"mission", "--set", "estimation.seed=9223372036854775808", "--out", "o"},
       {"estimation.seed = 9223372036854775808", "from 0 to 9223372036854775807", "--seed"}},
      {{"mission", "--set", "uav.power.parasite_exponent=1e300", "--out", "o"},
       {"uav.power.parasite_exponent", "expected 2 or 3"}},
      {{"mission", "--set", "\x1b[2Jfoo=1", "--out", "o"}, {"a key name has only"}},
      {{"mission", "--set", "design.crb_cap_factor=1.5", "--out", "o"},
       {"design.crb_cap_factor = 1.5", "applies only with design.objective = \"crb-cap\""}},
      {{"montecarlo", "--set", "design.rate_floor_fraction=0.9", "--out", "o"},
       {"design.rate_floor_fraction = 0.9", "(here \"weighted\")"}},
      {{"solv"}, {"unknown subcommand 'solv'", "did you mean 'solve'"}},
      {{"mission", "--out", "a", "--out", "o"}, {"--out is given 2 times; give it once"}},
  };
  for (const BadInput& c : cases) expect_refused(c, dir_, dir_ / "o");
  EXPECT_FALSE(fs::exists(dir_ / "a"));
}

// The --tol floor passes correct derivatives (1e-15 failed 9 of them on rounding, issue 23).
TEST_F(Cli, CheckAtItsTightestToleranceFailsNoCorrectDerivative) {
  for (const std::string& scenario : {std::string(""), std::string("two-uav.toml")}) {
    std::vector<std::string> args{"check", "--set", "design.n_stage=10", "--points", "3",
                                  "--tol", "1e-6"};
    if (!scenario.empty()) {
      args.push_back("--scenario");
      args.push_back((fs::path(ISAC_SOURCE_DIR) / "scenarios" / scenario).string());
    }
    const RunResult r = isac(args, {dir_});
    EXPECT_EQ(r.rc, 0) << r.output;
    EXPECT_TRUE(has(r.output, "all derivative checks passed")) << r.output;
  }
}

TEST_F(Cli, DeeplyNestedTomlIsToldPlainly) {
  std::ofstream(dir_ / "deep.toml")
      << "x = " << std::string(5000, '[') << std::string(5000, ']') << "\n";
  const RunResult r = isac({"mission", "--scenario", "deep.toml", "--out", "o"}, {dir_});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_TRUE(has(r.output, "nested too deeply")) << r.output;
  EXPECT_FALSE(has(r.output, "TOML_MAX_NESTED_VALUES")) << r.output;
}

// The NLopt solvers that ran for more than 10 minutes stop at the time limit of a solve.
TEST_F(Cli, EverySolveHasATimeLimit) {
  if (!isac::solver_available("nlopt-mma")) GTEST_SKIP() << "needs NLopt";
  const auto start = std::chrono::steady_clock::now();
  const RunResult r = isac({"solve", "--set", "design.n_stage=10", "--set", "uav.energy_j=8000",
                            "--set", "design.starts=straight", "--solver", "nlopt-mma", "--method",
                            "direct", "--time-limit", "0.5", "--out", "s.json"},
                           {dir_, {}, 240});
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(r.rc == 0 || r.rc == 3) << r.output;
  // The direct solve and the rescue from SCA (each SCA iteration a solve) each end at 0.5 s:
  // measured 12 s in all, against more than 10 minutes without a limit.
  EXPECT_LT(s, 60) << r.output;
  const RunResult help = isac({"solvers"}, {dir_});
  for (const std::string& line : lines_of(help.output)) {
    if (line.rfind("nlopt-mma", 0) == 0 || line.rfind("nlopt-ccsaq", 0) == 0) {
      EXPECT_TRUE(has(line, "slow")) << line;
    }
  }
}

// A shard row whose value or runs were edited no longer matches its record.
TEST_F(Cli, MergeRefusesEditedShardRows) {
  for (const std::string shard : {"1/2", "2/2"}) {
    const RunResult r = isac({"sweep", "--values", "8000,9000", "--approaches", "straight",
                              "--runs", "1", "--quiet", "--shard", shard, "--out", "sh"},
                             {dir_});
    ASSERT_EQ(r.rc, 0) << r.output;
  }
  const fs::path one = dir_ / "sh" / "sweep-shard-1-of-2.csv";
  const fs::path two = dir_ / "sh" / "sweep-shard-2-of-2.csv";
  const std::string original = read_text(one);
  const RunResult ok = isac({"merge", one.string(), two.string(), "--out", "m"}, {dir_});
  ASSERT_EQ(ok.rc, 0) << ok.output;
  std::vector<std::string> lines = lines_of(original);
  ASSERT_EQ(lines.size(), 3u);
  auto cells = cells_of(lines[2]);
  const std::vector<std::string> names = isac::sweep_columns();
  const auto column = [&](const std::string& n) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  for (const auto& [name, value] : std::vector<std::pair<std::string, std::string>>{
           {"value", "8500"}, {"runs", "3"}, {"mse_m2", "0.5"}}) {
    SCOPED_TRACE(name);
    auto edited = cells;
    ASSERT_LT(column(name), edited.size());
    edited[column(name)] = value;
    std::string text =
        lines[0] + "\n" + lines[1] + "\n" + fmt::format("{}", fmt::join(edited, ",")) + "\n";
    std::ofstream(one, std::ios::trunc) << text;
    fs::remove_all(dir_ / "m2");
    const RunResult r = isac({"merge", one.string(), two.string(), "--out", "m2"}, {dir_});
    EXPECT_EQ(r.rc, 2) << r.output;
    EXPECT_TRUE(has(r.output, "a row was edited after isac sweep wrote it")) << r.output;
    EXPECT_TRUE(has(r.output, one.string())) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "m2"));
  }
}

// The result folder is all or nothing when a later file fails: the earlier ones go too.
TEST_F(Cli, AFailedLaterFileTakesTheEarlierOnesWithIt) {
  fs::create_directories(dir_ / "m" / "trajectory.csv" / "keep");
  std::ofstream(dir_ / "m" / "result.json") << "an older result";
  RunResult r = isac({"mission", "--set", "uav.energy_j=8000", "--set", "design.n_stage=10",
                      "--quiet", "--out", "m"},
                     {dir_});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "m" / "result.json"));          // this run's and the older one
  EXPECT_TRUE(fs::is_directory(dir_ / "m" / "trajectory.csv"));  // the user's folder stays
  EXPECT_TRUE(leftovers(dir_).empty());

  fs::create_directories(dir_ / "mc" / "runs.csv" / "keep");
  r = isac({"montecarlo", "--set", "uav.energy_j=8000", "--set", "design.n_stage=10", "--approach",
            "straight", "--runs", "1", "--threads", "1", "--quiet", "--out", "mc"},
           {dir_});
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "mc" / "summary.json"));
  EXPECT_TRUE(leftovers(dir_).empty());

  if (has_gnuplot()) {
    fs::create_directories(dir_ / "p" / "pareto.png" / "keep");
    r = isac({"pareto", "--points", "2", "--etas", "0.5", "--fronts", "rate-floor", "--set",
              "design.n_stage=10", "--set", "uav.energy_j=8000", "--out", "p"},
             {dir_});
    EXPECT_EQ(r.rc, 2) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "p" / "pareto.csv"));
    EXPECT_TRUE(leftovers(dir_).empty());
  }
}

// SIGINT, SIGTERM or SIGHUP at 20 random times of a mission: never a temporary, and the result
// is all three files or none.
TEST_F(Cli, SignalsAtRandomTimesLeaveNoTemporaryAndNoPartResult) {
  const std::vector<std::string> args{"mission", "--set", "uav.energy_j=8000", "--quiet", "--out"};
  const auto spawn = [&](const std::string& out) {
    std::vector<std::string> words{ISAC_BINARY};
    words.insert(words.end(), args.begin(), args.end());
    words.push_back((dir_ / out).string());
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = -1;
    EXPECT_EQ(posix_spawn(&pid, ISAC_BINARY, &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
    return pid;
  };
  // How long the whole run takes, to spread the signals over it.
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  ASSERT_EQ(::waitpid(spawn("timing"), &status, 0) > 0, true);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const double run_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::mt19937_64 rng(std::random_device{}());
  std::uniform_real_distribution<double> when(0.0, 1.1 * run_s);
  const int signals[] = {SIGINT, SIGTERM, SIGHUP};
  int killed = 0;
  for (int i = 0; i < 20; ++i) {
    const std::string out = fmt::format("s{}", i);
    const int sig = signals[i % 3];
    const double delay = when(rng);
    SCOPED_TRACE(fmt::format("signal {} after {:.3f} s of {:.3f} s", sig, delay, run_s));
    const pid_t pid = spawn(out);
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    ::kill(pid, sig);
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    if (WIFSIGNALED(status)) {
      EXPECT_EQ(WTERMSIG(status), sig);
      ++killed;
    } else {
      EXPECT_EQ(WEXITSTATUS(status), 0);
    }
    EXPECT_TRUE(leftovers(dir_ / out).empty())
        << fmt::format("{}", fmt::join(leftovers(dir_ / out), " "));
    int present = 0;
    for (const char* f : {"result.json", "trajectory.csv"})
      present += fs::exists(dir_ / out / f) ? 1 : 0;
    EXPECT_TRUE(present == 0 || present == 2) << present;
    if (present == 2) {
      if (has_gnuplot()) {
        EXPECT_TRUE(fs::exists(dir_ / out / "trajectory.png"));
      }
      EXPECT_TRUE(json::accept(read_text(dir_ / out / "result.json")));
    }
  }
  EXPECT_GT(killed, 0);  // the signals did land during the runs
}

}  // namespace
