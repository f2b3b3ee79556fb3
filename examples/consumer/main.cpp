// Smallest user of the installed isac package.
// TODO(lead): exercise the isac::expr API here once it has settled.
#include <expr/expr.hpp>

#include <iostream>

int main() {
  std::cout << "consumer ok\n";
  return 0;
}
