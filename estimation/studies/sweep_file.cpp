#include "isac/estimation/studies/sweep_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <variant>

#include "isac/design/stage_design.hpp"
#include "isac/estimation/mission.hpp"

namespace isac {

namespace {

// ---- the column table ----------------------------------------------------------------------

using FieldRef = std::variant<int*, std::uint64_t*, double*, std::string*, Approach*>;

enum class Text { kAny, kMethod, kNumber };  // what a text field must hold

struct Column {
  const char* name;
  FieldRef (*field)(SweepRow&);
  int digits = 0;  // real fields: significant digits written (0: shortest exact)
  Text text = Text::kAny;
};

const std::vector<Column>& columns() {
  static const std::vector<Column> table{
      {"point", [](SweepRow& r) -> FieldRef { return &r.point; }},
      {"key", [](SweepRow& r) -> FieldRef { return &r.key; }},
      {"value", [](SweepRow& r) -> FieldRef { return &r.value; }, 0, Text::kNumber},
      {"approach", [](SweepRow& r) -> FieldRef { return &r.approach; }},
      {"method", [](SweepRow& r) -> FieldRef { return &r.method; }, 0, Text::kMethod},
      {"eta", [](SweepRow& r) -> FieldRef { return &r.eta; }},
      {"runs", [](SweepRow& r) -> FieldRef { return &r.summary.runs; }},
      {"seed", [](SweepRow& r) -> FieldRef { return &r.seed; }},
      {"mse_m2", [](SweepRow& r) -> FieldRef { return &r.summary.mse_m2; }, 10},
      {"grid_mse_m2", [](SweepRow& r) -> FieldRef { return &r.summary.grid_mse_m2; }, 10},
      {"crb_m2_mean", [](SweepRow& r) -> FieldRef { return &r.summary.crb_m2_mean; }, 10},
      {"rate_avg_bps_mean", [](SweepRow& r) -> FieldRef { return &r.summary.rate_avg_bps_mean; },
       10},
      {"energy_j_mean", [](SweepRow& r) -> FieldRef { return &r.summary.energy_j_mean; }, 10},
      {"hover_points_mean", [](SweepRow& r) -> FieldRef { return &r.summary.hover_points_mean; },
       10},
      {"waypoints_mean", [](SweepRow& r) -> FieldRef { return &r.summary.waypoints_mean; }, 10},
      {"solve_s_mean", [](SweepRow& r) -> FieldRef { return &r.summary.solve_s_mean; }, 6},
      {"solver_failures", [](SweepRow& r) -> FieldRef { return &r.summary.solver_failures; }},
      {"infeasible_runs", [](SweepRow& r) -> FieldRef { return &r.summary.infeasible_runs; }},
      {"successful_runs", [](SweepRow& r) -> FieldRef { return &r.summary.successful_runs; }},
      {"mse_over_crb", [](SweepRow& r) -> FieldRef { return &r.summary.mse_over_crb; }, 10},
      // 95% percentile bootstrap intervals over all runs (nan: fewer than 2 runs)
      {"mse_m2_ci_lo", [](SweepRow& r) -> FieldRef { return &r.summary.mse_m2_ci.lo; }, 10},
      {"mse_m2_ci_hi", [](SweepRow& r) -> FieldRef { return &r.summary.mse_m2_ci.hi; }, 10},
      {"crb_m2_mean_ci_lo", [](SweepRow& r) -> FieldRef { return &r.summary.crb_m2_mean_ci.lo; },
       10},
      {"crb_m2_mean_ci_hi", [](SweepRow& r) -> FieldRef { return &r.summary.crb_m2_mean_ci.hi; },
       10},
      {"mse_over_crb_ci_lo", [](SweepRow& r) -> FieldRef { return &r.summary.mse_over_crb_ci.lo; },
       10},
      {"mse_over_crb_ci_hi", [](SweepRow& r) -> FieldRef { return &r.summary.mse_over_crb_ci.hi; },
       10},
      {"rate_avg_bps_mean_ci_lo",
       [](SweepRow& r) -> FieldRef { return &r.summary.rate_avg_bps_mean_ci.lo; }, 10},
      {"rate_avg_bps_mean_ci_hi",
       [](SweepRow& r) -> FieldRef { return &r.summary.rate_avg_bps_mean_ci.hi; }, 10},
      // means over the successful runs (nan: none)
      {"mse_m2_successful", [](SweepRow& r) -> FieldRef { return &r.summary.mse_m2_successful; },
       10},
      {"crb_m2_mean_successful",
       [](SweepRow& r) -> FieldRef { return &r.summary.crb_m2_mean_successful; }, 10},
      {"mse_over_crb_successful",
       [](SweepRow& r) -> FieldRef { return &r.summary.mse_over_crb_successful; }, 10},
      {"rate_avg_bps_mean_successful",
       [](SweepRow& r) -> FieldRef { return &r.summary.rate_avg_bps_mean_successful; }, 10},
      {"crb_worst_m2_mean", [](SweepRow& r) -> FieldRef { return &r.summary.crb_worst_m2_mean; },
       10},
      {"rate_sum_bps_mean", [](SweepRow& r) -> FieldRef { return &r.summary.rate_sum_bps_mean; },
       10},
      {"min_distance_m", [](SweepRow& r) -> FieldRef { return &r.summary.min_distance_m; }, 10},
      {"clipped_runs", [](SweepRow& r) -> FieldRef { return &r.summary.clipped_runs; }},
      {"gross_error_runs", [](SweepRow& r) -> FieldRef { return &r.summary.gross_error_runs; }},
      {"mse_m2_without_gross",
       [](SweepRow& r) -> FieldRef { return &r.summary.mse_m2_without_gross; }, 10},
  };
  return table;
}

constexpr std::string_view kRecordTag = "#isac-sweep-shard";

bool plain_text(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u > 0x20 && u < 0x7f && c != ',' && c != '"';
  });
}

std::string format_row(const SweepRow& row) {
  SweepRow r = row;  // the table hands out mutable references
  std::string line;
  for (const Column& c : columns()) {
    if (&c != &columns().front()) line += ',';
    const FieldRef f = c.field(r);
    if (const auto* i = std::get_if<int*>(&f)) {
      line += fmt::format("{}", **i);
    } else if (const auto* u = std::get_if<std::uint64_t*>(&f)) {
      line += fmt::format("{}", **u);
    } else if (const auto* d = std::get_if<double*>(&f)) {
      line += c.digits > 0 ? fmt::format("{:.{}g}", **d, c.digits) : fmt::format("{}", **d);
    } else if (const auto* a = std::get_if<Approach*>(&f)) {
      line += name_of(**a);
    } else {
      const std::string& s = *std::get<std::string*>(f);
      if (s.empty() || !plain_text(s)) {
        throw std::invalid_argument(fmt::format(
            "sweep file: {} = '{}' cannot be written (empty, or holds a comma, quote, space or "
            "control byte)",
            c.name, s));
      }
      line += s;
    }
  }
  return line + '\n';
}

std::string header_line() {
  std::string h;
  for (const std::string& n : sweep_columns()) h += (h.empty() ? "" : ",") + n;
  return h;
}

// ---- reading -------------------------------------------------------------------------------

// A text split into lines, each checked to end with '\n'.
class Lines {
 public:
  Lines(std::istream& in, const std::string& name) : name_(name) {
    text_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (in.bad()) throw SweepFileError(name + ": cannot be read");
  }
  const std::string& name() const { return name_; }
  int line() const { return line_; }
  bool done() const { return pos_ >= text_.size(); }
  // The next line without its '\n'; throws when the file ends without one.
  std::string_view next() {
    ++line_;
    if (done()) fail(1, "the file ends here (expected another line)");
    const std::size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) {
      fail(static_cast<int>(text_.size() - pos_) + 1,
           "the line is cut short (no newline at the end of the file: truncated?)");
    }
    std::string_view l(text_.data() + pos_, end - pos_);
    pos_ = end + 1;
    return l;
  }
  [[noreturn]] void fail(int column, const std::string& what) const {
    throw SweepFileError(fmt::format("{}:{}:{}: {}", name_, line_, column, what));
  }

 private:
  std::string name_;
  std::string text_;
  std::size_t pos_ = 0;
  int line_ = 0;
};

std::string shown(std::string_view s) {
  std::string out;
  for (const char c : s.substr(0, 40)) {
    const auto u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7f) ? std::string(1, c) : fmt::format("\\x{:02x}", u);
  }
  return s.size() > 40 ? out + "..." : out;
}

template <class T>
bool parse_whole(std::string_view s, T& out) {
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size();
}

// Splits on ',' keeping empty fields; `starts` receives each field's 1-based byte column.
std::vector<std::string_view> split(std::string_view line, std::vector<int>& starts) {
  std::vector<std::string_view> cells;
  starts.clear();
  std::size_t from = 0;
  while (true) {
    const std::size_t comma = line.find(',', from);
    starts.push_back(static_cast<int>(from) + 1);
    cells.push_back(line.substr(from, comma == std::string_view::npos ? comma : comma - from));
    if (comma == std::string_view::npos) break;
    from = comma + 1;
  }
  return cells;
}

bool member(const std::vector<std::string>& names, std::string_view s) {
  return std::find(names.begin(), names.end(), s) != names.end();
}

void read_header(Lines& in) {
  const std::string_view h = in.next();
  if (h != header_line()) {
    std::vector<int> starts;
    const auto cells = split(h, starts);
    const auto& want = sweep_columns();
    for (std::size_t i = 0; i < std::max(cells.size(), want.size()); ++i) {
      if (i >= cells.size() || i >= want.size() || cells[i] != want[i]) {
        const int col = i < starts.size() ? starts[i] : static_cast<int>(h.size()) + 1;
        in.fail(col, fmt::format("not a sweep header: column {} is '{}', isac sweep writes '{}'",
                                 i + 1, i < cells.size() ? shown(cells[i]) : "(missing)",
                                 i < want.size() ? want[i] : "(nothing)"));
      }
    }
    in.fail(1, "not a sweep header");
  }
}

SweepRow read_row(Lines& in, std::string_view line) {
  static const std::vector<std::string> methods = stage_designer_names();
  std::vector<int> starts;
  const auto cells = split(line, starts);
  const auto& cols = columns();
  if (cells.size() != cols.size()) {
    in.fail(cells.size() < cols.size() ? static_cast<int>(line.size()) + 1 : starts[cols.size()],
            fmt::format("{} columns, a sweep row has {} ({})", cells.size(), cols.size(),
                        cells.size() < cols.size() ? "cut short?" : "extra fields"));
  }
  SweepRow r;
  for (std::size_t i = 0; i < cols.size(); ++i) {
    const Column& c = cols[i];
    const std::string_view s = cells[i];
    const auto bad = [&](const char* expected) {
      in.fail(starts[i],
              fmt::format("column {} ({}) = '{}': expected {}", i + 1, c.name, shown(s), expected));
    };
    const FieldRef f = c.field(r);
    if (auto* const* ip = std::get_if<int*>(&f)) {
      if (!parse_whole(s, **ip) || **ip < 0) bad("a non-negative integer");
    } else if (auto* const* up = std::get_if<std::uint64_t*>(&f)) {
      if (!parse_whole(s, **up)) bad("an integer from 0 to 2^64 - 1");
    } else if (auto* const* dp = std::get_if<double*>(&f)) {
      if (!parse_whole(s, **dp)) bad("a number");
    } else if (auto* const* ap = std::get_if<Approach*>(&f)) {
      const std::optional<Approach> a = enum_named<Approach>(s);
      if (!a) bad("an isac sweep approach");
      **ap = *a;
    } else {
      if (s.empty() || !plain_text(s)) bad("a name without spaces, commas or quotes");
      double number = 0.0;
      if (c.text == Text::kNumber && !parse_whole(s, number)) bad("a number");
      if (c.text == Text::kMethod && !member(methods, s)) bad("a stage design method");
      *std::get<std::string*>(f) = std::string(s);
    }
  }
  // Columns found by name, not by position.
  const auto index_of = [&](std::string_view name) {
    return static_cast<std::size_t>(
        std::find_if(cols.begin(), cols.end(),
                     [&](const Column& c) { return std::string_view(c.name) == name; }) -
        cols.begin());
  };
  if (r.summary.runs < 1) {
    const std::size_t at = index_of("runs");
    in.fail(starts[at], fmt::format("column {} (runs) must be at least 1", at + 1));
  }
  // Counts of runs cannot exceed the runs.
  for (const auto& counted : {std::pair{"solver_failures", r.summary.solver_failures},
                              std::pair{"infeasible_runs", r.summary.infeasible_runs},
                              std::pair{"successful_runs", r.summary.successful_runs},
                              std::pair{"clipped_runs", r.summary.clipped_runs},
                              std::pair{"gross_error_runs", r.summary.gross_error_runs}}) {
    const std::string_view name = counted.first;
    const int count = counted.second;
    if (count <= r.summary.runs) continue;
    const std::size_t at = index_of(name);
    in.fail(starts[at], fmt::format("column {} ({}) = {} exceeds runs = {}", at + 1, name, count,
                                    r.summary.runs));
  }
  return r;
}

std::vector<SweepRow> read_rows(Lines& in) {
  std::vector<SweepRow> rows;
  while (!in.done()) {
    const std::string_view line = in.next();
    SweepRow r = read_row(in, line);
    if (!rows.empty() && r.key != rows.front().key) {
      in.fail(static_cast<int>(line.find(',')) + 2,
              fmt::format("column 2 (key) = '{}', the rows above sweep '{}'", shown(r.key),
                          rows.front().key));
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

// A record field "name=<value>" at the 1-based byte column `col`.
std::string_view record_field(Lines& in, std::string_view cell, int col, std::string_view name) {
  if (cell.substr(0, name.size()) != name || cell.size() <= name.size() ||
      cell[name.size()] != '=') {
    in.fail(col, fmt::format("shard record: expected '{}=...', found '{}'", name, shown(cell)));
  }
  return cell.substr(name.size() + 1);
}

ShardRecord read_record(Lines& in, std::string& rows_id) {
  const std::string_view line = in.next();
  std::vector<int> starts;
  const auto cells = split(line, starts);
  if (cells.front() != kRecordTag) {
    in.fail(1, fmt::format("not a sweep shard: the first line is '{}', isac sweep --shard writes "
                           "'{},index=<i>,count=<n>,points=<P>,sweep=<id>' (a merged sweep.csv "
                           "is not a shard)",
                           shown(line), kRecordTag));
  }
  if (cells.size() != 5 && cells.size() != 6) {
    in.fail(1, fmt::format("shard record: {} fields, expected 6", cells.size()));
  }
  ShardRecord r;
  const auto integer = [&](int i, std::string_view name, int& out) {
    const std::string_view v = record_field(in, cells[i], starts[i], name);
    if (!parse_whole(v, out) || out < 1) {
      in.fail(starts[i],
              fmt::format("shard record: {} = '{}': expected a positive integer", name, shown(v)));
    }
  };
  integer(1, "index", r.shard.index);
  integer(2, "count", r.shard.count);
  integer(3, "points", r.points);
  if (r.shard.index > r.shard.count) {
    in.fail(starts[1],
            fmt::format("shard record: index {} exceeds count {}", r.shard.index, r.shard.count));
  }
  const auto hex_id = [&](int i, std::string_view name) {
    const std::string_view id = record_field(in, cells[i], starts[i], name);
    if (id.size() != 16 || !std::all_of(id.begin(), id.end(), [](char c) {
          return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
        })) {
      in.fail(starts[i],
              fmt::format("shard record: {} = '{}': expected 16 hex digits", name, shown(id)));
    }
    return std::string(id);
  };
  r.sweep_id = hex_id(4, "sweep");
  if (cells.size() == 6) rows_id = hex_id(5, "rows");
  return r;
}

}  // namespace

bool in_shard(int point, SweepShard shard) { return point % shard.count == shard.index - 1; }

std::string shard_file_name(SweepShard shard) {
  return fmt::format("sweep-shard-{}-of-{}.csv", shard.index, shard.count);
}

std::string sweep_rows_id(const std::vector<SweepRow>& rows) {
  std::string text;
  for (const SweepRow& r : rows) text += format_row(r);
  return sweep_id(text);
}

std::string sweep_id(std::string_view description) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a 64
  for (const char c : description) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return fmt::format("{:016x}", h);
}

const std::vector<std::string>& sweep_columns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Column& c : columns()) n.emplace_back(c.name);
    return n;
  }();
  return names;
}

std::string sweep_csv(const std::vector<SweepRow>& rows) {
  std::string csv = header_line() + '\n';
  for (const SweepRow& r : rows) csv += format_row(r);
  return csv;
}

std::string sweep_shard_csv(const ShardRecord& record, const std::vector<SweepRow>& rows) {
  return fmt::format("{},index={},count={},points={},sweep={},rows={}\n", kRecordTag,
                     record.shard.index, record.shard.count, record.points, record.sweep_id,
                     sweep_rows_id(rows)) +
         sweep_csv(rows);
}

std::vector<SweepRow> read_sweep_csv(std::istream& in, const std::string& name) {
  Lines lines(in, name);
  read_header(lines);
  return read_rows(lines);
}

SweepShardFile read_sweep_shard(std::istream& in, const std::string& name) {
  Lines lines(in, name);
  SweepShardFile f;
  f.record = read_record(lines, f.rows_id);
  read_header(lines);
  const int first_row_line = lines.line() + 1;
  f.rows = read_rows(lines);
  // Rows belong to this shard, each point once, all of the shard's points present.
  std::set<int> seen;
  for (std::size_t i = 0; i < f.rows.size(); ++i) {
    const int p = f.rows[i].point;
    const int line = first_row_line + static_cast<int>(i);
    const auto fail = [&](const std::string& what) {
      throw SweepFileError(fmt::format("{}:{}:1: {}", name, line, what));
    };
    if (p >= f.record.points) {
      fail(fmt::format("point {} beyond the sweep's {} points", p, f.record.points));
    }
    if (!in_shard(p, f.record.shard)) {
      fail(fmt::format("point {} does not belong to shard {}/{}", p, f.record.shard.index,
                       f.record.shard.count));
    }
    if (!seen.insert(p).second) fail(fmt::format("point {} appears twice", p));
  }
  for (int p = f.record.shard.index - 1; p < f.record.points; p += f.record.shard.count) {
    if (!seen.count(p)) {
      throw SweepFileError(
          fmt::format("{}:{}:1: shard {}/{} lacks point {} (the file is "
                      "incomplete: rerun this shard)",
                      name, lines.line() + 1, f.record.shard.index, f.record.shard.count, p));
    }
  }
  if (!f.rows_id.empty() && f.rows_id != sweep_rows_id(f.rows)) {
    throw SweepFileError(fmt::format(
        "{}:1:1: the rows do not match the shard record (rows = {}, the rows read give {}): "
        "a row was edited after isac sweep wrote it; rerun shard {}/{}",
        name, f.rows_id, sweep_rows_id(f.rows), f.record.shard.index, f.record.shard.count));
  }
  return f;
}

std::vector<SweepRow> merge_sweep_shards(
    const std::vector<std::pair<std::string, SweepShardFile>>& files) {
  if (files.empty()) throw SweepFileError("merge: no shard files");
  const auto& [first_name, first] = files.front();
  std::map<int, std::string> by_index;  // shard index -> file name
  std::vector<SweepRow> rows;
  for (const auto& [name, f] : files) {
    const ShardRecord& r = f.record;
    if (r.shard.count != first.record.shard.count || r.points != first.record.points ||
        r.sweep_id != first.record.sweep_id) {
      throw SweepFileError(fmt::format(
          "{}: shard {}/{} of sweep {} ({} points), but {} is shard {}/{} of sweep {} ({} "
          "points): the shards come from different sweeps",
          name, r.shard.index, r.shard.count, r.sweep_id, r.points, first_name,
          first.record.shard.index, first.record.shard.count, first.record.sweep_id,
          first.record.points));
    }
    const auto [it, fresh] = by_index.emplace(r.shard.index, name);
    if (!fresh) {
      throw SweepFileError(fmt::format("{}: shard {}/{} given twice (also {})", name, r.shard.index,
                                       r.shard.count, it->second));
    }
    for (const SweepRow& row : f.rows) {
      const SweepRow& model = first.rows.empty() ? row : first.rows.front();
      if (row.key != model.key || row.summary.runs != model.summary.runs) {
        throw SweepFileError(fmt::format(
            "{}: point {} has key {} and {} runs, but point {} of {} has key {} and {} runs: "
            "every point of a sweep has one key and one run count",
            name, row.point, row.key, row.summary.runs, model.point, first_name, model.key,
            model.summary.runs));
      }
    }
    rows.insert(rows.end(), f.rows.begin(), f.rows.end());
  }
  const int count = first.record.shard.count;
  const auto n_missing = count - static_cast<long>(by_index.size());
  if (n_missing > 0) {
    // The first few missing names: a record may claim a huge count (this loop stops after
    // by_index.size() + 5 steps at most).
    std::string list;
    int listed = 0;
    for (int i = 1; i <= count && listed < 5; ++i) {
      if (by_index.count(i)) continue;
      list += (listed++ == 0 ? "" : ", ") + shard_file_name({i, count});
    }
    if (n_missing > listed) list += fmt::format(" and {} more", n_missing - listed);
    throw SweepFileError(fmt::format(
        "merge: sweep {} has {} shards, {} missing: {} (no sweep.csv written: rerun the "
        "missing shards, then merge all {})",
        first.record.sweep_id, count, n_missing, list, count));
  }
  std::sort(rows.begin(), rows.end(),
            [](const SweepRow& a, const SweepRow& b) { return a.point < b.point; });
  return rows;
}

}  // namespace isac
