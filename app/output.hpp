// Files the `isac` program writes: every file goes through isac::write_file_atomically
// (support/atomic_file.hpp), so a failed or interrupted run never leaves a half-written
// result; the plots are drawn by gnuplot, started through isac::run_program (no shell).
//
// Plots: gnuplot gets its script on standard input and writes the PNG to its standard output;
// no path and no user text other than quoted titles (gnuplot_quoted) is in the script. The PNG
// is checked to be whole (signature and final IEND chunk) and written atomically. When gnuplot
// is missing, fails, times out or gives a broken PNG, no PNG is kept (an older one of that name
// is removed, so it cannot pass for this run's), a warning goes to stderr and the plot function
// returns false; the command's exit code does not change (the plot is a view of the CSV/JSON
// results, which are complete). A PNG that cannot be written (disk full) throws OutputError
// like every other output file (exit 2).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "isac/estimation/mission.hpp"
#include "isac/support/atomic_file.hpp"

namespace isac::app {

// `text` as a gnuplot single-quoted string: quotes doubled, control characters (which would
// end the command) replaced by spaces. Single-quoted strings get no backquote, macro or escape
// processing, so the text is shown as it is.
std::string gnuplot_quoted(std::string_view text);

// Runs gnuplot on `script` (which sets no output: the PNG goes to standard output) and writes
// the PNG to `png`. See the top of the file for failures; `script` may start with its own
// "set terminal" line.
bool run_gnuplot(const std::string& script, const std::filesystem::path& png);

// How long gnuplot may take for one plot before it is killed, s.
constexpr double kGnuplotTimeoutS = 120.0;

// The map of a mission (any fleet; a single UAV is the fleet of one): every UAV's path in its own
// colour (one line per stage, the stages told apart by dash type: solid, dashed, dotted, ...; a
// grey key entry per stage), its base and hovering points in that colour; every user (labelled with
// its index and, when it moves, its track); every target's true position and its estimates (the
// guess, then after each stage), one colour per target. All with a legend below the map.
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
