// Infix printing of expressions, iterative (no deep recursion), linear in the output.
#include <cmath>
#include <sstream>
#include <vector>

#include "isac/expr/expr.hpp"

namespace isac::expr {
namespace {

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
    const OpInfo& info = op_info(n->op);
    const int prec = info.precedence;
    // The operands' binding strengths: at equal precedence, the right operand of a
    // left-associative op and the left one of a right-associative op need parentheses.
    const int left = info.notation == Notation::infix_right ? prec + 1 : prec;
    const int right = info.notation == Notation::infix_left ? prec + 1 : prec;
    switch (info.notation) {
      case Notation::atom:
        if (n->op == Op::constant) {  // a negative number binds as a negation
          const bool paren = n->value < 0 && op_info(Op::neg).precedence < t.min_prec;
          if (paren) out += '(';
          out += number(n->value);
          if (paren) out += ')';
        } else {
          out += n->name;  // atoms bind tightest
        }
        continue;
      case Notation::infix:
      case Notation::infix_left:
      case Notation::infix_right: {
        // A sum reads better with its constant last (x + 1); operands are stored by creation
        // order, which puts long-lived constants first.
        const bool swap = n->op == Op::add && n->a->op == Op::constant && n->b->op != Op::constant;
        // Pushed in reverse: the last pushed is printed first.
        const bool paren = prec < t.min_prec;
        if (paren) push_text(")");
        push_node(swap ? n->a : n->b, right);
        push_text(info.symbol);
        push_node(swap ? n->b : n->a, left);
        if (paren) push_text("(");
        continue;
      }
      case Notation::prefix: {
        const bool paren = prec < t.min_prec;
        if (paren) push_text(")");
        push_node(n->a, prec + 1);
        push_text(info.symbol);
        if (paren) push_text("(");
        continue;
      }
      case Notation::call:  // binds tightest; the arguments need no parentheses
        push_text(")");
        if (info.arity == 2) {
          push_node(n->b, 0);
          push_text(", ");
        }
        push_node(n->a, 0);
        push_text("(");
        push_text(info.name);
        continue;
      case Notation::none:  // not an expression (Expr::make makes no such node)
        throw_wrong_op(n->op, "to_string prints expressions");
    }
  }
  return out;
}

}  // namespace isac::expr
