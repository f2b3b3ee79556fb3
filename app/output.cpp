#include "output.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "isac/support/subprocess.hpp"

namespace isac::app {

namespace fs = std::filesystem;

namespace {

// A PNG starts with its 8-byte signature and ends with the IEND chunk (length 0, type, CRC);
// a file cut short lacks the end.
bool is_whole_png(std::string_view bytes) {
  constexpr std::string_view kSignature("\x89PNG\r\n\x1a\n", 8);
  constexpr std::string_view kEnd("\0\0\0\0IEND\xae\x42\x60\x82", 12);
  return bytes.size() >= kSignature.size() + kEnd.size() && bytes.starts_with(kSignature) &&
         bytes.ends_with(kEnd);
}

// The first line of gnuplot's complaint, for the warning.
std::string first_line(const std::string& text) {
  const auto begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return {};
  return text.substr(begin, text.find('\n', begin) - begin);
}

}  // namespace

std::string gnuplot_quoted(std::string_view text) {
  std::string out = "'";
  for (const char c : text) {
    if (c == '\'') {
      out += "''";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "'";
}

bool run_gnuplot(const std::string& script, const fs::path& png) {
  // The output is standard output ("set output" without a file), after the terminal.
  std::string full;
  if (script.rfind("set terminal", 0) == 0) {
    const std::size_t end = script.find('\n') + 1;
    full = script.substr(0, end) + "set output\n" + script.substr(end);
  } else {
    full = "set terminal pngcairo size 900,800 noenhanced\nset output\n" + script;
  }
  ProgramOptions options;
  options.stdin_text = std::move(full);
  options.timeout_s = kGnuplotTimeoutS;
  const ProgramResult r = run_program({"gnuplot"}, options);
  std::string problem;
  if (!r.started) {
    problem = r.error + " (is gnuplot-nox installed? scripts/install-deps.sh installs it)";
  } else if (!r.succeeded()) {
    problem = "gnuplot: " + r.status_text();
    if (const std::string why = first_line(r.stderr_text); !why.empty()) problem += ": " + why;
  } else if (r.stdout_truncated || !is_whole_png(r.stdout_text)) {
    problem = "gnuplot gave no whole PNG (" + std::to_string(r.stdout_text.size()) + " bytes)";
  }
  if (problem.empty()) {
    write_file_atomically(png, r.stdout_text);
    return true;
  }
  std::error_code ec;
  const bool removed = fs::remove(png, ec);
  std::cerr << "isac: warning: " << png.string() << " not drawn: " << problem
            << (removed ? " (the older plot of that name was removed)" : "") << "\n";
  return false;
}

namespace {

const char* const kUavColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                   "#8c564b", "#e377c2", "#17becf", "#bcbd22"};
// Stage m (0-based) of every UAV: dash type m % 5 + 1 and this point type (short segments of
// a slow stage hide a dash, a point type shows).
const int kStagePoints[] = {7, 5, 9, 11, 13};
const char* const kTargetColours[] = {"#ff7f0e", "#7f7f7f", "#000000", "#aa8800"};

template <std::size_t N>
const char* cycle(const char* const (&colours)[N], std::size_t i) {
  return colours[i % N];
}

}  // namespace

bool plot_mission(const MissionResult& r, const Scenario& s, const fs::path& png) {
  const Fleet fleet = fleet_of(s);
  const SceneConstants scene = scene_constants(s, fleet);
  std::ostringstream gp;
  gp.precision(10);
  gp << "set title "
     << gnuplot_quoted(fmt::format("ISAC mission: {} UAV{}, {} target{}; {}, eta = {}, {}",
                                   r.uavs.size(), r.uavs.size() == 1 ? "" : "s", r.targets.size(),
                                   r.targets.size() == 1 ? "" : "s", r.approach, r.eta, r.method))
     << "\n"
     << "set xrange [0:" << s.area.lx_m << "]\nset yrange [0:" << s.area.ly_m << "]\n"
     << "set size ratio -1\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n"
     << "set key below font ',9' maxrows 6\nset grid\n";
  std::vector<std::string> plots;
  // Paths: one block per UAV and stage, from where the stage started; the base labelled.
  for (std::size_t u = 0; u < r.uavs.size(); ++u) {
    const MissionUav& a = r.uavs[u];
    const Vec2 base = fleet.uavs.at(u).base;
    gp << "set label " << gnuplot_quoted(fmt::format("UAV {}", u)) << " at " << base[0] << ","
       << base[1] << " offset char 1.2,-0.6 font ',9' tc rgb '" << cycle(kUavColours, u) << "'\n";
    std::size_t first = 0;
    for (std::size_t m = 0; m < r.stages.size(); ++m) {
      const std::string name = fmt::format("$p{}s{}", u, m);
      gp << name << " << EOD\n";
      const Vec2 start = first == 0 ? base : a.waypoints[first - 1];
      gp << start[0] << " " << start[1] << "\n";
      for (int i = 0; i < r.stages[m].waypoints; ++i)
        gp << a.waypoints[first + i][0] << " " << a.waypoints[first + i][1] << "\n";
      gp << "EOD\n";
      first += static_cast<std::size_t>(r.stages[m].waypoints);
      plots.push_back(
          fmt::format("{} with linespoints lw 1.5 pt {} ps 0.5 dt {} lc rgb '{}' {}", name,
                      kStagePoints[m % 5], m % 5 + 1, cycle(kUavColours, u),
                      m == 0 ? "title " + gnuplot_quoted(fmt::format("UAV {} (user {})", u, a.user))
                             : std::string("notitle")));
    }
    gp << fmt::format("$h{} << EOD\n", u);
    for (int i : a.hover_indices)
      gp << a.waypoints[i - 1][0] << " " << a.waypoints[i - 1][1] << "\n";
    gp << "EOD\n";
    plots.push_back(fmt::format("$h{} with points pt 6 ps 1.4 lc rgb '{}' {}", u,
                                cycle(kUavColours, u),
                                u == 0 ? "title 'hovering points'" : "notitle"));
    plots.push_back(
        fmt::format("'+' using ({}):({}) every ::0::0 with points pt 5 ps 2 lc rgb "
                    "'{}' {}",
                    base[0], base[1], cycle(kUavColours, u), u == 0 ? "title 'bases'" : "notitle"));
  }
  // The stages' styles, in grey, when there are several (after the fifth they repeat).
  for (std::size_t m = 0; r.stages.size() > 1 && m < r.stages.size() && m < 5; ++m) {
    plots.push_back(fmt::format(
        "keyentry with linespoints pt {} ps 0.5 dt {} lw 1.5 lc rgb '#555555' title 'stage {}{}'",
        kStagePoints[m % 5], m % 5 + 1, m + 1,
        r.stages.size() > 5 ? fmt::format(", {}, ...", m + 6) : ""));
  }
  // Users, and the track of a moving one over the mission.
  const int slots = r.uavs.empty() ? 0 : static_cast<int>(r.uavs[0].waypoints.size());
  for (std::size_t i = 0; i < fleet.users.size(); ++i) {
    const UserParams& user = fleet.users[i];
    if (user.velocity_mps[0] != 0.0 || user.velocity_mps[1] != 0.0) {
      gp << fmt::format("$u{} << EOD\n", i);
      for (int n = 0; n <= slots; ++n) {
        const Vec2 p = user_position_at(user, scene, n == 0 ? 0.0 : waypoint_time_s(scene, n));
        gp << p[0] << " " << p[1] << "\n";
      }
      gp << "EOD\n";
      plots.push_back(fmt::format("$u{} with lines lw 1 dt 3 lc rgb '#2ca02c' notitle", i));
    }
    plots.push_back(fmt::format(
        "'+' using ({}):({}) every ::0::0 with points pt 9 ps 2.5 lc rgb '#2ca02c' {}",
        user.position[0], user.position[1],
        i == 0 ? std::string("title 'users (moving: dotted track)'") : std::string("notitle")));
    gp << "set label " << gnuplot_quoted(fmt::format("user {}", i)) << " at " << user.position[0]
       << "," << user.position[1] << " offset char 1.2,0.6 font ',9' tc rgb '#2ca02c'\n";
  }
  // Targets: the true position, and the guess then every stage's estimate.
  for (std::size_t j = 0; j < r.targets.size(); ++j) {
    const MissionTarget& t = r.targets[j];
    gp << fmt::format("$e{} << EOD\n", j) << t.guess[0] << " " << t.guess[1] << "\n";
    for (const StageRecord& st : r.stages)
      gp << st.target_estimates_after[j][0] << " " << st.target_estimates_after[j][1] << "\n";
    gp << "EOD\n";
    plots.push_back(fmt::format("$e{} with linespoints pt 2 ps 1.5 dt 2 lc rgb '{}' title {}", j,
                                cycle(kTargetColours, j),
                                gnuplot_quoted(fmt::format("target {}: guess, estimates", j))));
    plots.push_back(
        fmt::format("'+' using ({}):({}) every ::0::0 with points pt 3 ps 2.5 lw 2 "
                    "lc rgb '{}' title {}",
                    t.true_position[0], t.true_position[1], cycle(kTargetColours, j),
                    gnuplot_quoted(fmt::format("target {}: true", j))));
  }
  gp << "plot ";
  for (std::size_t i = 0; i < plots.size(); ++i) gp << (i ? ", \\\n  " : "") << plots[i];
  gp << "\n";
  return run_gnuplot(gp.str(), png);
}

bool plot_panels(const std::vector<Panel>& panels, const std::string& xlabel, const fs::path& png) {
  std::ostringstream gp;
  gp.precision(10);
  int block = 0;
  for (const Panel& p : panels) {
    for (const Series& s : p.series) {
      gp << "$s" << block++ << " << EOD\n";
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (std::isfinite(s.y[i]) && (!p.log_y || s.y[i] > 0))
          gp << s.x[i] << " " << s.y[i] << "\n";
      }
      gp << "EOD\n";
    }
  }
  gp << "set multiplot layout " << panels.size() << ",1\nset grid\nset key outside right\n"
     << "set xlabel " << gnuplot_quoted(xlabel) << "\n";
  block = 0;
  for (const Panel& p : panels) {
    gp << "set title " << gnuplot_quoted(p.title) << "\nset ylabel " << gnuplot_quoted(p.ylabel)
       << "\n"
       << (p.log_y ? "set logscale y\nset format y '%.0e'\n"
                   : "unset logscale y\nset format y '%g'\n")
       << "plot ";
    for (std::size_t k = 0; k < p.series.size(); ++k) {
      gp << (k ? ", " : "") << "$s" << block++ << " with linespoints lw 1.5 pt " << (k % 12) + 1
         << " title " << gnuplot_quoted(p.series[k].name);
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";
  const std::string size = "set terminal pngcairo size 900," +
                           std::to_string(300 * panels.size() + 100) + " noenhanced\n";
  return run_gnuplot(size + gp.str(), png);
}

}  // namespace isac::app
