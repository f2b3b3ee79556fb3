#include "isac/expr/checker.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace isac::expr {

const char* reference_name(Reference reference) {
  return reference == Reference::finite_differences ? "finite differences" : "AutoDiff";
}

double default_tolerance(Reference reference) {
  return reference == Reference::finite_differences ? 1e-5 : 1e-9;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Directions seeded per AutoDiff sweep: bounds the work vector's memory to
// work_size * kDirections numbers while the total work stays O(instructions * n).
constexpr int kDirections = 32;

// Accumulates entry errors into a report.
class ReportBuilder {
 public:
  ReportBuilder(std::string what, double tolerance) {
    report_.what = std::move(what);
    report_.tolerance = tolerance;
  }

  // `uncertainty`: how far the reference itself may be off (0 for AutoDiff); only the part of
  // the error beyond it counts against the claimed value.
  void add(int row, int col, double value, double reference, bool in_pattern, double uncertainty) {
    double abs_error = std::abs(value - reference);
    if (std::isnan(abs_error)) abs_error = kInf;  // a NaN on either side never passes
    // (An uncertainty that is not finite allows nothing: a NaN reference never passes.)
    const double excess =
        std::isfinite(uncertainty) ? std::max(0.0, abs_error - uncertainty) : abs_error;
    const double rel_error =
        std::isfinite(excess) ? excess / std::max(1.0, std::abs(reference)) : kInf;
    ++report_.entries_checked;
    report_.max_abs_error = std::max(report_.max_abs_error, abs_error);
    if (report_.worst.row < 0 || rel_error > report_.max_rel_error) {
      report_.max_rel_error = rel_error;
      report_.worst = {row, col, value, reference, abs_error, rel_error, in_pattern};
    }
    if (!(rel_error <= report_.tolerance)) {
      report_.passed = false;
      if (!in_pattern) ++report_.pattern_errors;
    }
  }

  CheckReport finish() { return std::move(report_); }

 private:
  CheckReport report_;
};

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double a) { return std::isfinite(a); });
}

// Calls use(j, column j of dF/dx, its uncertainty) for j = 0 .. n-1, by central differences at
// h and h/2 combined by Richardson extrapolation. The uncertainty of entry i bounds the
// reference's own error: |D(h/2) - D(h)| (the extrapolation's correction, three times the
// usual estimate of the extrapolated error: it also catches the rounding noise of y, which
// differs between the two steps) plus 4 eps |y_i| / h (rounding of the differences: the
// extrapolation combines them into about 3 eps |y_i| / h). It is negligible for a well-scaled y
// (1.5e-10 for |y| = 1) and matters where y is large and its variation small: a stage CRB of one
// hovering point is the prior's 1/p ~ 2e6 m^2 plus a variation of order 1, and differences of it
// carry 4e-5 of rounding.
template <class Use>
void finite_difference_columns(const VectorMap& map, const std::vector<double>& x, Use&& use) {
  const double eps = std::numeric_limits<double>::epsilon();
  const double root = std::cbrt(eps);
  std::vector<double> xs = x, y_up(map.m), y_down(map.m), coarse(map.m), column(map.m);
  std::vector<double> y0(map.m), uncertainty(map.m);
  map.eval(x.data(), y0.data());
  const bool finite_at_x = all_finite(y0);
  // (y(x + h e_j) - y(x - h e_j)) / step into `d`, where the step is the distance between the
  // two representable points actually evaluated. Returns whether both values are finite.
  const auto central = [&](int j, double h, std::vector<double>& d) {
    const double up = xs[j] = x[j] + h;
    map.eval(xs.data(), y_up.data());
    const double down = xs[j] = x[j] - h;
    map.eval(xs.data(), y_down.data());
    xs[j] = x[j];
    for (int i = 0; i < map.m; ++i) d[i] = (y_up[i] - y_down[i]) / (up - down);
    return all_finite(y_up) && all_finite(y_down);
  };
  for (int j = 0; j < map.n; ++j) {
    double h = root * std::max(1.0, std::abs(x[j]));
    // Near the edge of a domain (sqrt or log at 1e-6) x +- h may leave it: shrink h by 10
    // until both points are inside, then by 1000 more, so that the distance to the edge
    // exceeds 1000 h.
    if (!central(j, h, coarse) && finite_at_x) {
      for (int k = 0; k < 40 && !central(j, h, coarse); ++k) h /= 10.0;
      h /= 1000.0;
      central(j, h, coarse);
    }
    central(j, h / 2.0, column);
    // D(h) = y' + c h^2 + O(h^4), so (4 D(h/2) - D(h)) / 3 = y' + O(h^4).
    for (int i = 0; i < map.m; ++i) {
      uncertainty[i] = std::abs(column[i] - coarse[i]) + 4.0 * eps * std::abs(y0[i]) / h;
      column[i] = (4.0 * column[i] - coarse[i]) / 3.0;
    }
    use(j, column, uncertainty);
  }
}

// Calls use(j, column j of dF/dx) for j = 0 .. n-1, by forward-mode AutoDiff, kDirections
// columns per sweep. Unseeded inputs carry empty derivative vectors, which Eigen treats as 0.
template <class Use>
void autodiff_columns(const VectorMap& map, const std::vector<double>& x, Use&& use) {
  std::vector<AutoDiff> xs(map.n), ys(map.m);
  std::vector<double> column(map.m);
  const std::vector<double> exact(map.m, 0.0);  // no uncertainty beyond rounding
  for (int j = 0; j < map.n; ++j) xs[j] = AutoDiff(x[j]);
  for (int first = 0; first < map.n; first += kDirections) {
    const int k = std::min(kDirections, map.n - first);
    // Every input gets a derivative vector of this sweep's width (zero when unseeded). With
    // empty vectors for the unseeded inputs, the second sweep of a 50-variable stage problem
    // lost Hessian entries (Eigen reconciles an empty derivative vector with a full one only
    // in some of its operations); explicit zeros leave nothing to reconcile.
    for (int j = 0; j < map.n; ++j) xs[j] = AutoDiff(x[j], Eigen::VectorXd::Zero(k));
    for (int d = 0; d < k; ++d) xs[first + d] = AutoDiff(x[first + d], k, d);
    map.eval_autodiff(xs.data(), ys.data());
    for (int d = 0; d < k; ++d) {
      for (int i = 0; i < map.m; ++i) {
        const Eigen::VectorXd& der = ys[i].derivatives();
        column[i] = der.size() == 0 ? 0.0 : der[d];
      }
      use(first + d, column, exact);
    }
    for (int d = 0; d < k; ++d) xs[first + d] = AutoDiff(x[first + d]);
  }
}

std::string describe_input(const Function& f, int input) {
  return "input '" + f.input_name(input) + "' (" + std::to_string(f.input_size(input)) +
         " entries)";
}

std::string describe_output(const Function& f, int output) {
  return "output '" + f.output_name(output) + "' of '" + f.name() + "' (" +
         std::to_string(f.output_size(output)) + " entries)";
}

// Both Functions take `inputs`; wrt and the outputs exist.
void check_arguments(const Function& f, const Function& d, int wrt,
                     const std::vector<std::vector<double>>& inputs, const CheckOptions& options) {
  for (const Function* fn : {&f, &d}) {
    if (fn->n_inputs() != static_cast<int>(inputs.size())) {
      throw std::invalid_argument("derivative check: Function '" + fn->name() + "' takes " +
                                  std::to_string(fn->n_inputs()) + " inputs, but the point has " +
                                  std::to_string(inputs.size()));
    }
    for (int i = 0; i < fn->n_inputs(); ++i) {
      if (fn->input_size(i) != static_cast<int>(inputs[i].size())) {
        throw std::invalid_argument("derivative check: " + describe_input(*fn, i) +
                                    " of Function '" + fn->name() + "' gets a point with " +
                                    std::to_string(inputs[i].size()) + " entries");
      }
    }
  }
  if (wrt < 0 || wrt >= f.n_inputs()) {
    throw std::invalid_argument("derivative check: Function '" + f.name() + "' has no input " +
                                std::to_string(wrt) + " to differentiate with respect to");
  }
  if (options.output < 0 || options.output >= f.n_outputs()) {
    throw std::invalid_argument("derivative check: Function '" + f.name() + "' has no output " +
                                std::to_string(options.output));
  }
  if (options.derivative_output < 0 || options.derivative_output >= d.n_outputs()) {
    throw std::invalid_argument("derivative check: Function '" + d.name() + "' has no output " +
                                std::to_string(options.derivative_output));
  }
}

// y = output `output` of f as a function of input `wrt`, the other inputs held at `inputs`.
VectorMap function_map(const Function& f, int output, int wrt,
                       const std::vector<std::vector<double>>& inputs) {
  VectorMap map;
  map.n = f.input_size(wrt);
  map.m = f.output_size(output);
  map.eval = [&f, output, wrt, &inputs](const double* x, double* y) {
    std::vector<const double*> in;
    for (const auto& v : inputs) in.push_back(v.data());
    in[wrt] = x;
    std::vector<double*> out(f.n_outputs(), nullptr);
    out[output] = y;
    f.eval(in.data(), out.data());
  };
  // Constant inputs as AutoDiff numbers, and the work vector, made once and shared.
  auto constants = std::make_shared<std::vector<std::vector<AutoDiff>>>();
  for (const auto& v : inputs) constants->emplace_back(v.begin(), v.end());
  auto work = std::make_shared<std::vector<AutoDiff>>();
  map.eval_autodiff = [&f, output, wrt, constants, work](const AutoDiff* x, AutoDiff* y) {
    std::vector<const AutoDiff*> in;
    for (const auto& v : *constants) in.push_back(v.data());
    in[wrt] = x;
    std::vector<AutoDiff*> out(f.n_outputs(), nullptr);
    out[output] = y;
    f.eval_generic<AutoDiff>(in.data(), out.data(), *work);
  };
  return map;
}

enum class Layout { gradient, jacobian, hessian };

// The claimed derivative: d's output evaluated at `inputs`, as an m x n matrix.
Triplets claimed_matrix(const Function& d, int output,
                        const std::vector<std::vector<double>>& inputs, int m, int n, Layout layout,
                        const std::string& expected) {
  Triplets t;
  t.n_rows = m;
  t.n_cols = n;
  t.values = d(inputs)[output];
  const auto fail = [&](const std::string& shape) {
    throw std::invalid_argument("derivative check: output '" + d.output_name(output) + "' of '" +
                                d.name() + "' is " + shape + ", but " + expected);
  };
  if (d.output_is_sparse(output)) {
    const int r = d.output_n_rows(output), c = d.output_n_cols(output);
    const std::string shape =
        "a " + std::to_string(r) + " x " + std::to_string(c) + " sparse matrix";
    const std::vector<int>& rows = d.output_rows(output);
    const std::vector<int>& cols = d.output_cols(output);
    if (layout == Layout::gradient) {
      if (r * c != n) fail(shape);
      t.rows.assign(rows.size(), 0);
      for (std::size_t k = 0; k < rows.size(); ++k) t.cols.push_back(rows[k] * c + cols[k]);
      return t;
    }
    if (r != m || c != n) fail(shape);
    t.rows = rows;
    t.cols = cols;
    return layout == Layout::hessian ? mirror_lower_triangle(t, "output '" + d.output_name(output) +
                                                                    "' of '" + d.name() + "'")
                                     : t;
  }
  const int size = static_cast<int>(t.values.size());
  if (size != m * n) fail("dense with " + std::to_string(size) + " values");
  for (int k = 0; k < size; ++k) {
    t.rows.push_back(k / n);  // row-major; a gradient is one row
    t.cols.push_back(k % n);
  }
  return t;
}

double tolerance_of(const CheckOptions& options) {
  return options.tolerance.value_or(default_tolerance(options.reference));
}

std::string what_of(const Function& f, const Function& d, Reference reference) {
  return d.name() + " vs " + reference_name(reference) + " of " + f.name();
}

}  // namespace

Triplets mirror_lower_triangle(const Triplets& lower, const std::string& what) {
  Triplets full = lower;
  for (std::size_t k = 0; k < lower.values.size(); ++k) {
    const int r = lower.rows[k], c = lower.cols[k];
    if (r < c) {
      throw std::invalid_argument("derivative check: " + what + " holds the entry (" +
                                  std::to_string(r) + ", " + std::to_string(c) +
                                  ") above the diagonal; a Hessian is given by its lower "
                                  "triangle (row >= col)");
    }
    if (r != c) {
      full.rows.push_back(c);
      full.cols.push_back(r);
      full.values.push_back(lower.values[k]);
    }
  }
  return full;
}

CheckReport check_derivative(std::string what, const VectorMap& map, const std::vector<double>& x,
                             const Triplets& claimed, Reference reference, double tolerance) {
  if (static_cast<int>(x.size()) != map.n || claimed.n_rows != map.m || claimed.n_cols != map.n) {
    throw std::invalid_argument(
        "derivative check '" + what + "': a " + std::to_string(claimed.n_rows) + " x " +
        std::to_string(claimed.n_cols) + " derivative of a map from " + std::to_string(map.n) +
        " to " + std::to_string(map.m) + " numbers, at a point of " + std::to_string(x.size()));
  }
  const std::size_t nnz = claimed.values.size();
  if (claimed.rows.size() != nnz || claimed.cols.size() != nnz) {
    throw std::invalid_argument("derivative check '" + what +
                                "': the pattern does not match the values");
  }
  // The claimed entries by column.
  std::vector<std::vector<std::pair<int, double>>> by_column(map.n);
  for (std::size_t k = 0; k < nnz; ++k) {
    const int r = claimed.rows[k], c = claimed.cols[k];
    if (r < 0 || r >= map.m || c < 0 || c >= map.n) {
      throw std::invalid_argument("derivative check '" + what + "': entry (" + std::to_string(r) +
                                  ", " + std::to_string(c) + ") lies outside the " +
                                  std::to_string(map.m) + " x " + std::to_string(map.n) +
                                  " matrix");
    }
    by_column[c].emplace_back(r, claimed.values[k]);
  }
  ReportBuilder builder(std::move(what), tolerance);
  std::vector<double> value(map.m, 0.0);
  std::vector<char> in_pattern(map.m, 0);
  const auto compare = [&](int j, const std::vector<double>& column,
                           const std::vector<double>& uncertainty) {
    for (const auto& [r, v] : by_column[j]) {
      value[r] += v;
      in_pattern[r] = 1;
    }
    for (int i = 0; i < map.m; ++i) {
      builder.add(i, j, value[i], column[i], in_pattern[i] != 0, uncertainty[i]);
    }
    for (const auto& [r, v] : by_column[j]) value[r] = 0.0, in_pattern[r] = 0;
  };
  if (reference == Reference::finite_differences) {
    finite_difference_columns(map, x, compare);
  } else {
    autodiff_columns(map, x, compare);
  }
  return builder.finish();
}

CheckReport check_gradient(const Function& f, const Function& grad, int wrt,
                           const std::vector<std::vector<double>>& inputs,
                           const CheckOptions& options) {
  check_arguments(f, grad, wrt, inputs, options);
  if (f.output_size(options.output) != 1) {
    throw std::invalid_argument("check_gradient: " + describe_output(f, options.output) +
                                " is not a scalar; use check_jacobian");
  }
  const VectorMap map = function_map(f, options.output, wrt, inputs);
  const Triplets claimed =
      claimed_matrix(grad, options.derivative_output, inputs, 1, map.n, Layout::gradient,
                     "the gradient with respect to " + describe_input(f, wrt) + " has " +
                         std::to_string(map.n) + " entries");
  return check_derivative(what_of(f, grad, options.reference), map, inputs[wrt], claimed,
                          options.reference, tolerance_of(options));
}

CheckReport check_jacobian(const Function& g, const Function& jac, int wrt,
                           const std::vector<std::vector<double>>& inputs,
                           const CheckOptions& options) {
  check_arguments(g, jac, wrt, inputs, options);
  const VectorMap map = function_map(g, options.output, wrt, inputs);
  const Triplets claimed = claimed_matrix(
      jac, options.derivative_output, inputs, map.m, map.n, Layout::jacobian,
      "the Jacobian of " + describe_output(g, options.output) + " with respect to " +
          describe_input(g, wrt) + " is " + std::to_string(map.m) + " x " + std::to_string(map.n));
  return check_derivative(what_of(g, jac, options.reference), map, inputs[wrt], claimed,
                          options.reference, tolerance_of(options));
}

CheckReport check_hessian(const Function& grad, const Function& hess, int wrt,
                          const std::vector<std::vector<double>>& inputs,
                          const CheckOptions& options) {
  check_arguments(grad, hess, wrt, inputs, options);
  const VectorMap map = function_map(grad, options.output, wrt, inputs);
  if (map.m != map.n) {
    throw std::invalid_argument("check_hessian: " + describe_output(grad, options.output) +
                                " is not a gradient with respect to " + describe_input(grad, wrt));
  }
  const Triplets claimed =
      claimed_matrix(hess, options.derivative_output, inputs, map.n, map.n, Layout::hessian,
                     "the Hessian with respect to " + describe_input(grad, wrt) + " is " +
                         std::to_string(map.n) + " x " + std::to_string(map.n));
  return check_derivative(what_of(grad, hess, options.reference), map, inputs[wrt], claimed,
                          options.reference, tolerance_of(options));
}

namespace {

constexpr int kNumberWidth = 11;
constexpr int kWorstWidth = 48;

std::string worst_entry(const CheckEntry& e) {
  if (e.row < 0) return "-";
  std::ostringstream os;
  os << std::scientific << std::setprecision(6) << "(" << e.row << ", " << e.col << ") " << e.value
     << " vs " << e.reference;
  if (!e.in_pattern) os << " [not in pattern]";
  return os.str();
}

void print_row(std::ostream& os, const CheckReport& r, std::size_t what_width) {
  std::ostringstream line;
  line << std::left << std::setw(static_cast<int>(what_width)) << r.what << "  " << std::right
       << std::scientific << std::setprecision(2) << std::setw(kNumberWidth) << r.max_abs_error
       << "  " << std::setw(kNumberWidth) << r.max_rel_error << "  " << std::left
       << std::setw(kWorstWidth) << worst_entry(r.worst) << "  "
       << (r.passed ? "passed" : "FAILED");
  if (r.pattern_errors > 0) line << " (" << r.pattern_errors << " entries outside the pattern)";
  os << line.str() << "\n";
}

}  // namespace

void CheckReport::print(std::ostream& os) const { print_row(os, *this, what.size()); }

void print_reports(std::ostream& os, const std::vector<CheckReport>& reports) {
  std::size_t width = 5;
  int failed = 0;
  for (const CheckReport& r : reports) {
    width = std::max(width, r.what.size());
    failed += r.passed ? 0 : 1;
  }
  std::ostringstream header;
  header << std::left << std::setw(static_cast<int>(width)) << "check"
         << "  " << std::right << std::setw(kNumberWidth) << "max abs err"
         << "  " << std::setw(kNumberWidth) << "max rel err"
         << "  " << std::left << std::setw(kWorstWidth)
         << "worst entry (row, col) value vs reference"
         << "  result";
  os << header.str() << "\n";
  for (const CheckReport& r : reports) print_row(os, r, width);
  if (failed == 0) {
    os << "all " << reports.size() << " checks passed\n";
  } else {
    os << failed << " of " << reports.size() << " checks FAILED\n";
  }
}

}  // namespace isac::expr
