#include "output.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace isac::app {

namespace fs = std::filesystem;

namespace {

fs::path temporary_for(const fs::path& path) {
  return path.parent_path() /
         (path.filename().string() + ".tmp-" + std::to_string(static_cast<long>(::getpid())));
}

}  // namespace

void write_file_atomically(const fs::path& path, std::string_view content) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = temporary_for(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot write " + path.string());
    }
  }
  fs::rename(tmp, path);
}

bool run_gnuplot(const std::string& script, const fs::path& png) {
  if (png.has_parent_path()) fs::create_directories(png.parent_path());
  const fs::path script_path = temporary_for(png.string() + ".gp");
  const fs::path png_tmp = temporary_for(png);
  {
    std::ofstream out(script_path);
    // A script may set its own terminal size first; the output always goes to png_tmp.
    if (script.rfind("set terminal", 0) != 0)
      out << "set terminal pngcairo size 900,800 noenhanced\n";
    const auto first_line_end = script.rfind("set terminal", 0) == 0 ? script.find('\n') + 1 : 0;
    out << script.substr(0, first_line_end) << "set output '" << png_tmp.string() << "'\n"
        << script.substr(first_line_end);
  }
  const std::string cmd = "gnuplot '" + script_path.string() + "' 2>/dev/null";
  const int rc = std::system(cmd.c_str());
  std::error_code ec;
  fs::remove(script_path, ec);
  if (rc != 0 || !fs::exists(png_tmp)) {
    fs::remove(png_tmp, ec);
    std::cerr << "isac: warning: gnuplot could not draw " << png.string()
              << " (is gnuplot-nox installed? scripts/install-deps.sh installs it)\n";
    return false;
  }
  fs::rename(png_tmp, png);
  return true;
}

bool plot_mission(const MissionResult& r, const Scenario& s, const fs::path& png) {
  std::ostringstream gp;
  gp.precision(10);
  gp << "set title 'ISAC-UAV mission: " << r.approach << ", eta = " << r.eta << ", " << r.method
     << "'\n"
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
     << "set xlabel '" << xlabel << "'\n";
  block = 0;
  for (const Panel& p : panels) {
    gp << "set title '" << p.title << "'\nset ylabel '" << p.ylabel << "'\n"
       << (p.log_y ? "set logscale y\nset format y '%.0e'\n"
                   : "unset logscale y\nset format y '%g'\n")
       << "plot ";
    for (std::size_t k = 0; k < p.series.size(); ++k) {
      gp << (k ? ", " : "") << "$s" << block++ << " with linespoints lw 1.5 pt " << (k % 12) + 1
         << " title '" << p.series[k].name << "'";
    }
    gp << "\n";
  }
  gp << "unset multiplot\n";
  const std::string size = "set terminal pngcairo size 900," +
                           std::to_string(300 * panels.size() + 100) + " noenhanced\n";
  return run_gnuplot(size + gp.str(), png);
}

}  // namespace isac::app
