#include "isac/solvers/nlp_solver.hpp"

#include <sstream>
#include <stdexcept>

namespace isac {

void check_warm_start(const CompiledNlp& nlp, const WarmStart& start, const std::string& who,
                      bool allow_empty) {
  if (allow_empty && start.lambda.empty() && start.z_lower.empty() && start.z_upper.empty()) {
    return;
  }
  const struct {
    const char* what;
    const std::vector<double>& values;
    int size;
  } parts[] = {{"lambda", start.lambda, nlp.m()},
               {"z_lower", start.z_lower, nlp.n()},
               {"z_upper", start.z_upper, nlp.n()}};
  for (const auto& part : parts) {
    if (part.values.size() != static_cast<std::size_t>(part.size)) {
      throw std::invalid_argument(who + ": the warm start's " + std::string(part.what) + " has " +
                                  std::to_string(part.values.size()) + " entries, but Nlp '" +
                                  nlp.nlp().name() + "' needs " + std::to_string(part.size));
    }
  }
}

SolveResult NlpSolver::solve_warm(const CompiledNlp& nlp, const WarmStart& start) const {
  check_warm_start(nlp, start, name(), false);
  SolveRequest r;
  r.start = start;
  return solve_request(nlp, r);
}

std::string describe(const SolveResult& r) {
  std::ostringstream os;
  os.precision(9);
  os << r.status << ": f = " << r.objective << ", " << r.iterations << " iterations";
  os.precision(2);
  os << ", max violation " << r.max_violation;
  os.precision(3);
  os << ", " << r.wall_s << " s (evaluations: f " << r.evaluations.objective << ", grad "
     << r.evaluations.gradient << ", g " << r.evaluations.constraints << ", jac "
     << r.evaluations.jacobian << ", hess " << r.evaluations.hessian << ")";
  return os.str();
}

}  // namespace isac
