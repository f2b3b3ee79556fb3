// Files the `isac` program writes: every file goes to a temporary name first and is renamed
// into place, so an interrupted run never leaves a half-written result.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "isac/estimation/mission.hpp"

namespace isac::app {

// Writes `content` to `path` through `path.tmp-<pid>` and a rename; creates parent folders.
// Throws std::runtime_error naming the path when the file cannot be written.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

// Runs gnuplot on `script` (which must write its PNG to `png_tmp`), then renames png_tmp to
// png. Returns false (and prints a warning) when gnuplot is missing or fails.
bool run_gnuplot(const std::string& script, const std::filesystem::path& png);

// The mission map: area, base, user, true target, estimates after each stage, the path and
// its hovering points.
bool plot_mission(const MissionResult& r, const Scenario& s, const std::filesystem::path& png);

// Lines y(x) for named series; several panels stacked in one PNG.
struct Series {
  std::string name;
  std::vector<double> x, y;
};
struct Panel {
  std::string title;
  std::string ylabel;
  bool log_y = false;
  std::vector<Series> series;
};
bool plot_panels(const std::vector<Panel>& panels, const std::string& xlabel,
                 const std::filesystem::path& png);

}  // namespace isac::app
