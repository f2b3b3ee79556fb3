#include "output.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "isac/estimation/subprocess.hpp"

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

bool plot_mission(const MissionResult& r, const Scenario& s, const fs::path& png) {
  std::ostringstream gp;
  gp.precision(10);
  gp << "set title "
     << gnuplot_quoted(
            fmt::format("ISAC-UAV mission: {}, eta = {}, {}", r.approach, r.eta, r.method))
     << "\n"
     << "set xrange [0:" << s.area.lx_m << "]\nset yrange [0:" << s.area.ly_m << "]\n"
     << "set size ratio -1\nset xlabel 'x (m)'\nset ylabel 'y (m)'\nset key below font ',9'\n"
     << "set grid\n";
  gp << "$path << EOD\n" << s.uav.base[0] << " " << s.uav.base[1] << "\n";
  for (const Vec2& p : r.waypoints) gp << p[0] << " " << p[1] << "\n";
  gp << "EOD\n$hover << EOD\n";
  for (int i : r.hover_indices) gp << r.waypoints[i - 1][0] << " " << r.waypoints[i - 1][1] << "\n";
  gp << "EOD\n$est << EOD\n" << s.scene.target_guess[0] << " " << s.scene.target_guess[1] << "\n";
  for (const StageRecord& st : r.stages) {
    gp << st.target_estimate_after[0] << " " << st.target_estimate_after[1] << "\n";
  }
  gp << "EOD\n";
  gp << "plot $path with linespoints lw 1.5 pt 7 ps 0.4 lc rgb '#1f77b4' title 'path', "
     << "$hover with points pt 6 ps 1.6 lc rgb '#d62728' title 'hovering points', "
     << "$est with linespoints pt 2 ps 1.5 dt 2 lc rgb '#9467bd' title 'estimate (initial, after "
        "each stage)', "
     << "'-' with points pt 5 ps 2 lc rgb 'black' title 'base', "
     << "'-' with points pt 9 ps 2.5 lc rgb '#2ca02c' title 'user', "
     << "'-' with points pt 3 ps 2.5 lw 2 lc rgb '#ff7f0e' title 'true target'\n"
     << s.uav.base[0] << " " << s.uav.base[1] << "\ne\n"
     << s.scene.user[0] << " " << s.scene.user[1] << "\ne\n"
     << s.scene.target[0] << " " << s.scene.target[1] << "\ne\n";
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
