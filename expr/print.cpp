// Infix printing of expressions, iterative (no deep recursion), linear in the output.
#include <cmath>
#include <sstream>
#include <vector>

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

// One step of the printer: a piece of literal text, or a node to print with at least the
// given binding strength (parenthesised when it binds more loosely).
struct Task {
  const Node* node;  // null: emit `text`
  int min_prec;
  const char* text;
};

}  // namespace

// An explicit stack of tasks writes the text left to right into one string, so time and memory
// are linear in the output (building each node's text from its children's copies every prefix
// once per level: quadratic in depth), and no depth makes the call stack deeper. A
// subexpression shared by several parents is printed at each place it occurs, as infix must.
std::string to_string(const Expr& e) {
  std::string out;
  std::vector<Task> stack{{e.node(), 0, nullptr}};
  const auto push_node = [&](const Node* n, int min_prec) {
    stack.push_back({n, min_prec, nullptr});
  };
  const auto push_text = [&](const char* text) { stack.push_back({nullptr, 0, text}); };
  while (!stack.empty()) {
    const Task t = stack.back();
    stack.pop_back();
    const Node* n = t.node;
    if (!n) {
      out += t.text;
      continue;
    }
    if (n->op == Op::constant) {  // a negative number binds as a negation
      const bool paren = n->value < 0 && 3 < t.min_prec;
      if (paren) out += '(';
      out += number(n->value);
      if (paren) out += ')';
      continue;
    }
    if (n->op == Op::variable || n->op == Op::parameter) {
      out += n->name;  // atoms bind tightest
      continue;
    }
    const int prec = precedence(n->op);
    const bool paren = prec < t.min_prec;
    // Pushed in reverse: the last pushed is printed first.
    if (paren) push_text(")");
    switch (n->op) {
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
        push_node(right, strict ? prec + 1 : prec);
        push_text(sym[k]);
        push_node(left, prec);
        break;
      }
      case Op::neg:
        push_node(n->a, prec + 1);
        push_text("-");
        break;
      case Op::pow:
        push_node(n->b, prec);
        push_text("^");
        push_node(n->a, prec + 1);
        break;
      default:  // function calls
        push_text(")");
        push_node(n->a, 0);
        push_text("(");
        push_text(op_name(n->op));
        break;
    }
    if (paren) push_text("(");
  }
  return out;
}

}  // namespace isac::expr
