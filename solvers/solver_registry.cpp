#include "isac/solvers/solver_registry.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "isac/solvers/ipopt_solver.hpp"
#include "isac/solvers/nlopt_solver.hpp"
#include "isac/solvers/solver_catalog.hpp"

namespace isac {
namespace {

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

bool is_ipopt(const std::string& name) { return name == "ipopt" || name == "ipopt-lbfgs"; }

void check_known(const std::string& name) {
  const std::vector<std::string> names = solver_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    throw std::invalid_argument("unknown solver '" + name + "'; valid: " + join(names));
  }
}

}  // namespace

std::vector<std::string> solver_names() {
  std::vector<std::string> names;
  for (const SolverEntry& e : solver_catalog()) names.emplace_back(e.name);
  return names;
}

bool solver_available(const std::string& name) {
  check_known(name);
  return is_ipopt(name) || nlopt_available();
}

const std::vector<std::string>& solver_generic_options() {
  static const std::vector<std::string> names = {"tolerance", "constraint_tolerance",
                                                 "max_iterations"};
  return names;
}

std::vector<std::string> solver_option_names(const std::string& name) {
  check_known(name);
  std::vector<std::string> names = solver_generic_options();
  if (is_ipopt(name)) {
    names.emplace_back("any Ipopt option");
  } else {
    for (const std::string& o : NloptSolver::own_option_names()) names.push_back(o);
  }
  return names;
}

std::string solver_time_limit_option(const std::string& name) {
  check_known(name);
  return is_ipopt(name) ? "max_cpu_time" : "max_time_s";
}

std::unique_ptr<NlpSolver> make_solver(const std::string& name, const SolverOptions& given) {
  check_known(name);
  SolverOptions options = given;
  options.try_emplace(solver_time_limit_option(name), kDefaultSolveTimeLimitS);
  if (!solver_available(name)) {
    throw std::invalid_argument("solver '" + name +
                                "' needs NLopt, and this build has none (configure with "
                                "-DISAC_WITH_NLOPT=ON and Debian's libnlopt-cxx-dev)");
  }
  const std::vector<std::string> allowed = solver_option_names(name);
  for (const auto& [option, value] : options) {
    const bool ok = is_ipopt(name)
                        ? IpoptSolver::is_option(option)
                        : std::find(allowed.begin(), allowed.end(), option) != allowed.end();
    if (!ok) {
      throw std::invalid_argument(
          fmt::format("solver '{}' has no option '{}'; allowed: {}", name, option, join(allowed)));
    }
  }
  if (name == "ipopt") return std::make_unique<IpoptSolver>(options);
  if (name == "ipopt-lbfgs") {
    SolverOptions o = options;
    if (o.count("hessian_approximation")) {
      throw std::invalid_argument(
          "solver 'ipopt-lbfgs' fixes hessian_approximation = \"limited-memory\"; use 'ipopt' "
          "to choose it");
    }
    o["hessian_approximation"] = std::string("limited-memory");
    return std::make_unique<IpoptSolver>(std::move(o), "ipopt-lbfgs");
  }
  return std::make_unique<NloptSolver>(name, options);
}

}  // namespace isac
