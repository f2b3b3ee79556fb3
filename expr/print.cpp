// Infix printing of expressions, iterative over a topological order (no deep recursion).
#include <cmath>
#include <sstream>
#include <unordered_map>

#include "isac/expr/expr.hpp"

namespace isac::expr {
namespace {

// Binding strength: higher binds tighter.
int precedence(Op op) {
  switch (op) {
    case Op::add:
    case Op::sub:
      return 1;
    case Op::mul:
    case Op::div:
      return 2;
    case Op::neg:
      return 3;
    case Op::pow:
      return 4;
    default:
      return 5;  // atoms and function calls
  }
}

std::string number(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  std::string s = os.str();
  // Shortest form that reads back exactly.
  for (int p = 1; p <= 17; ++p) {
    std::ostringstream t;
    t.precision(p);
    t << v;
    if (std::stod(t.str()) == v || std::isnan(v)) return t.str();
  }
  return s;
}

struct Printed {
  std::string text;
  int prec;
};

std::string wrap(const Printed& p, int min_prec) {
  return p.prec < min_prec ? "(" + p.text + ")" : p.text;
}

}  // namespace

std::string to_string(const Expr& e) {
  std::unordered_map<const Node*, Printed> done;
  for (const Node* n : topological_order({e})) {
    Printed out;
    const int prec = precedence(n->op);
    out.prec = prec;
    switch (n->op) {
      case Op::constant:
        out.text = number(n->value);
        if (n->value < 0) out.prec = 3;
        break;
      case Op::variable:
      case Op::parameter:
        out.text = n->name;
        break;
      case Op::add:
      case Op::sub:
      case Op::mul:
      case Op::div: {
        static const char* sym[] = {" + ", " - ", " * ", " / "};
        const int k = static_cast<int>(n->op) - static_cast<int>(Op::add);
        // Left-associative: the right operand of - and / needs parentheses at equal precedence.
        const bool strict = n->op == Op::sub || n->op == Op::div;
        // A sum reads better with its constant last (x + 1); operands are stored by creation
        // order, which puts long-lived constants first.
        const bool swap = n->op == Op::add && n->a->op == Op::constant && n->b->op != Op::constant;
        const Node* left = swap ? n->b : n->a;
        const Node* right = swap ? n->a : n->b;
        out.text = wrap(done[left], prec) + sym[k] + wrap(done[right], strict ? prec + 1 : prec);
        break;
      }
      case Op::neg:
        out.text = "-";  // (appending avoids a GCC 12 -Wrestrict false positive on "-" + s)
        out.text += wrap(done[n->a], prec + 1);
        break;
      case Op::pow:
        out.text = wrap(done[n->a], prec + 1) + "^" + wrap(done[n->b], prec);
        break;
      default:
        out.text = std::string(op_name(n->op)) + "(" + done[n->a].text + ")";
        break;
    }
    done[n] = std::move(out);
  }
  return done[e.node()].text;
}

}  // namespace isac::expr
