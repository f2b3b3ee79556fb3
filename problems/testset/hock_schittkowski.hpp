// Hock-Schittkowski test problems with their published optima, written with the Nlp API: the
// golden problems of the solver conformance tests and of `isac compare`.
//
// Reference: W. Hock, K. Schittkowski, Test Examples for Nonlinear Programming Codes, Lecture
// Notes in Economics and Mathematical Systems 187, Springer 1981 (and K. Schittkowski's
// electronic edition of the collection). Every problem is stated in hock_schittkowski.cpp next
// to its builder: the problem, the standard start x0, and the published f* and x*.
//
// Contract
//  - One table, hock_schittkowski_problems(), in the collection's order; each entry builds a
//    fresh Nlp named as the entry ("hs071") that starts at the standard x0. The collection
//    writes inequalities as c(x) >= 0; here they are constraints with lower bound 0 (or the
//    equivalent upper bound), and bounds on single variables are variable bounds.
//  - f_star is the published optimal value; x_star the published minimiser, to the digits
//    published (empty when the collection states none worth checking). Where the collection
//    knows several local minima (HS044), f_star is the global one it states.
#pragma once

#include <string_view>
#include <vector>

#include "isac/problems/nlp/nlp.hpp"

namespace isac {

struct HsProblem {
  std::string_view name;         // "hs071"
  std::string_view description;  // sizes and constraint kinds
  Nlp (*build)();
  double f_star;               // published optimum
  std::vector<double> x_star;  // published minimiser (empty: not checked)
};

const std::vector<HsProblem>& hock_schittkowski_problems();
// The entry of that name; throws std::invalid_argument naming the valid ones.
const HsProblem& hock_schittkowski_problem(std::string_view name);

// HS071's multipliers at x* (Ipopt 3.11, tol 1e-8; L = f + lambda^T g, nlp_solver.hpp):
// lambda for (product >= 25, sum of squares = 40) and z_lower of x1.
inline constexpr double kHs071Lambda[2] = {-0.55229366, 0.16146857};
inline constexpr double kHs071ZLower1 = 1.0878712;

}  // namespace isac
