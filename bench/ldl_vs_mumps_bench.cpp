// Every problem of the problem set (`isac compare --list`) solved by Ipopt on the project's KKT
// factorisation and on MUMPS, side by side in one run (issue 20, item 3): how often each solves
// it, Ipopt iterations and time, and how often a solve on the factorisation went to MUMPS.
// "Solved" as in `isac compare` (docs/SOLVERS.md): the certificate's verdict is
// strict-local-minimum or first-order-point at scaled KKT residuals <= 1e-4, and
// |f - f*| <= 1e-5 max(1, |f*|) where f* is published. Starts: the standard one and
// --starts - 1 deterministic perturbations (each coordinate moved by up to 10% of
// max(1, |x0_i|), clamped into the bounds). Limits per solve: 3000 iterations, 10 s CPU.
//   build/release/bench/ldl_vs_mumps_bench [--starts 2] [--only TEXT]
// Configurations: "ldl" (the default: the factorisation up to ldl_max_kkt_rows = 1000 rows,
// MUMPS above), "ldl-all" (the factorisation at every size, ldl_max_kkt_rows = 10^9), "mumps".
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "isac/problems/testset/problem_set.hpp"
#include "isac/solvers/ipopt_solver.hpp"
#include "isac/solvers/kkt_certificate.hpp"

namespace {

std::vector<double> perturbed(const isac::Nlp& nlp, const std::string& name, int start) {
  std::vector<double> x = nlp.x_start();
  if (start == 0) return x;
  std::mt19937_64 rng(std::hash<std::string>{}(name) + 7919u * static_cast<unsigned>(start));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] += 0.1 * std::max(1.0, std::abs(x[i])) * unit(rng);
    x[i] = std::clamp(x[i], nlp.x_lower()[i], nlp.x_upper()[i]);
  }
  return x;
}

struct Tally {
  int solves = 0, solved = 0, iterations = 0;
  double seconds = 0.0;
  long long retries = 0;
};

}  // namespace

int main(int argc, char** argv) {
  int starts = 2;
  std::string only;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--starts")) starts = std::max(1, std::atoi(argv[i + 1]));
    if (!std::strcmp(argv[i], "--only")) only = argv[i + 1];
  }
  struct Config {
    const char* name;
    isac::SolverOptions options;
  };
  const std::vector<Config> configs = {
      {"ldl", {{"linear_solver", std::string("ldl")}}},
      {"ldl-all", {{"linear_solver", std::string("ldl")}, {"ldl_max_kkt_rows", 1000000000}}},
      {"mumps", {{"linear_solver", std::string("mumps")}}}};
  std::printf(
      "| problem | ldl solved | ldl-all solved | mumps solved | Ipopt it. ldl / ldl-all / "
      "mumps | s ldl / ldl-all / mumps | MUMPS retries ldl / ldl-all |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  std::vector<Tally> total(configs.size());
  int problems_worse = 0;
  for (const auto& entry : isac::problem_set()) {
    if (!only.empty() && entry.name.find(only) == std::string::npos) continue;
    std::vector<Tally> tally(configs.size());
    for (int s = 0; s < starts; ++s) {
      const isac::CompiledNlp nlp(entry.build());
      const std::vector<double> x0 = perturbed(nlp.nlp(), entry.name, s);
      for (std::size_t c = 0; c < configs.size(); ++c) {
        isac::SolverOptions options = configs[c].options;
        options["max_iter"] = 3000;
        options["max_cpu_time"] = 10.0;
        const isac::IpoptSolver solver(options);
        isac::SolveRequest request;
        request.start.x = x0;
        request.hints.objective_scale = entry.objective_scale;
        const auto before = isac::IpoptSolver::mumps_retries();
        const auto t0 = std::chrono::steady_clock::now();
        const isac::SolveResult r = solver.solve_request(nlp, request);
        const double sec =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const auto after = isac::IpoptSolver::mumps_retries();
        isac::CertificateOptions co;
        co.objective_scale = entry.objective_scale;
        co.kkt_tolerance = 1e-4;
        const isac::Certificate cert = isac::certify(nlp, r, co);
        bool solved = cert.verdict != "not-kkt";
        if (!std::isnan(entry.f_star)) {
          solved = solved && std::abs(r.objective - entry.f_star) <=
                                 1e-5 * std::max(1.0, std::abs(entry.f_star));
        }
        Tally& t = tally[c];
        ++t.solves;
        t.solved += solved;
        t.iterations += r.iterations;
        t.seconds += sec;
        t.retries += (after.after_failure - before.after_failure) +
                     (after.after_inaccurate_success - before.after_inaccurate_success);
      }
    }
    for (std::size_t c = 0; c < configs.size(); ++c) {
      total[c].solves += tally[c].solves;
      total[c].solved += tally[c].solved;
      total[c].iterations += tally[c].iterations;
      total[c].seconds += tally[c].seconds;
      total[c].retries += tally[c].retries;
    }
    problems_worse += tally[0].solved < tally[2].solved || tally[1].solved < tally[2].solved;
    std::printf(
        "| %s | %d / %d | %d / %d | %d / %d | %d / %d / %d | %.3f / %.3f / %.3f | %lld / %lld |\n",
        entry.name.c_str(), tally[0].solved, tally[0].solves, tally[1].solved, tally[1].solves,
        tally[2].solved, tally[2].solves, tally[0].iterations, tally[1].iterations,
        tally[2].iterations, tally[0].seconds, tally[1].seconds, tally[2].seconds, tally[0].retries,
        tally[1].retries);
  }
  std::printf(
      "| all | %d / %d | %d / %d | %d / %d | %d / %d / %d | %.2f / %.2f / %.2f | %lld / %lld |\n",
      total[0].solved, total[0].solves, total[1].solved, total[1].solves, total[2].solved,
      total[2].solves, total[0].iterations, total[1].iterations, total[2].iterations,
      total[0].seconds, total[1].seconds, total[2].seconds, total[0].retries, total[1].retries);
  std::printf("problems where ldl or ldl-all solves fewer starts than mumps: %d\n", problems_worse);
  return problems_worse == 0 ? 0 : 1;
}
