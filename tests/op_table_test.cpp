// Every op of the table (expr/ops.hpp) through every dispatch that applies to it: its row,
// value (double, AutoDiff, constant folding), partials (finite differences, AutoDiff, symbolic
// and derivatives.cpp), the interpreter (both ways of writing a result), generated C, and both
// printers (to_string read back by a parser built from the table; Function::print). Nothing here
// lists ops: the loops run over Op(0) .. Op(kOpCount - 1), and what applies to an op comes from
// its row (kind, arity, notation, precedence, symbol, C spelling).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "isac/expr/checker.hpp"
#include "isac/expr/codegen.hpp"
#include "isac/expr/derivatives.hpp"
#include "isac/expr/function.hpp"

namespace isac::expr {
namespace {

std::vector<Op> all_ops() {
  std::vector<Op> ops;
  for (int i = 0; i < kOpCount; ++i) ops.push_back(static_cast<Op>(i));
  return ops;
}

std::vector<Op> ops_of(OpKind kind) {
  std::vector<Op> ops;
  for (Op op : all_ops()) {
    if (op_info(op).kind == kind) ops.push_back(op);
  }
  return ops;
}

bool is_infix(Notation n) {
  return n == Notation::infix || n == Notation::infix_left || n == Notation::infix_right;
}

// Equal bits, or both NaN (a NaN's sign and payload may differ between libm and the CPU).
bool same_bits(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) ||
         std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// Sample points of both signs, away from 0 (where abs and sign have no derivative). An op is
// checked where its value (and, for derivatives, its neighbourhood) is finite.
constexpr double kA[] = {-1.7, -0.6, 0.35, 0.8, 1.9, 2.6};
constexpr double kB[] = {-1.3, 0.45, 1.6, 2.2};

std::string where(Op op, double a, double b) {
  std::ostringstream os;
  os << op_name(op) << " at a = " << a;
  if (op_arity(op) == 2) os << ", b = " << b;
  return os.str();
}

// The second argument of an op over (x, y): y for binary ops, unused otherwise.
Expr make_op(Op op, const Expr& x, const Expr& y) {
  return op_arity(op) == 2 ? Expr::make(op, x, y) : Expr::make(op, x);
}

TEST(OpTable, EveryRowDescribesItsOp) {
  std::set<std::string> names, infix_symbols, prefix_symbols;
  std::set<OpKind> kinds;
  for (Op op : all_ops()) {
    const OpInfo& info = op_info(op);
    SCOPED_TRACE(info.name);
    EXPECT_EQ(info.op, op);
    ASSERT_NE(info.name, nullptr);
    EXPECT_NE(std::string(info.name), "");
    EXPECT_EQ(op_name(op), std::string(info.name));
    EXPECT_TRUE(names.insert(info.name).second) << "two ops named " << info.name;
    EXPECT_EQ(op_arity(op), info.arity);
    EXPECT_EQ(op_is_commutative(op), info.commutative);
    kinds.insert(info.kind);
    switch (info.kind) {
      case OpKind::constant:
      case OpKind::symbol:
        EXPECT_EQ(info.arity, 0);
        EXPECT_EQ(info.c_spelling, nullptr);
        break;
      case OpKind::operation:
        EXPECT_TRUE(info.arity == 1 || info.arity == 2);
        ASSERT_NE(info.c_spelling, nullptr);
        break;
      case OpKind::fused:
        EXPECT_GE(info.arity, 3);
        ASSERT_NE(info.c_spelling, nullptr);
        break;
      case OpKind::output:
        EXPECT_EQ(info.c_spelling, nullptr);
        break;
    }
    if (info.c_spelling) {
      const std::string c = info.c_spelling;
      for (int k = 0; k < 4; ++k) {
        const std::string operand = std::string("$") + static_cast<char>('a' + k);
        EXPECT_EQ(c.find(operand) != std::string::npos, k < info.arity) << c;
      }
    }
    if (is_infix(info.notation)) {
      EXPECT_TRUE(infix_symbols.insert(info.symbol).second) << info.symbol;
    } else if (info.notation == Notation::prefix) {
      EXPECT_TRUE(prefix_symbols.insert(info.symbol).second) << info.symbol;
    } else {
      EXPECT_STREQ(info.symbol, "");
    }
  }
  EXPECT_EQ(static_cast<int>(names.size()), kOpCount);
  EXPECT_EQ(kinds.size(), 5u);  // every kind has an op
}

TEST(OpTable, OnlyOperationsMakeNodesAndHaveValuesOfTwoArguments) {
  const Expr x = Expr::variable("x"), y = Expr::variable("y");
  for (Op op : all_ops()) {
    SCOPED_TRACE(op_name(op));
    const OpKind kind = op_info(op).kind;
    if (kind == OpKind::operation) {
      const Expr e = make_op(op, x, y);
      EXPECT_EQ(e.op(), op);  // fresh symbols: no identity applies
    } else {
      EXPECT_THROW(Expr::make(op, x, y), std::invalid_argument);
      double da = 0.0, db = 0.0;
      EXPECT_THROW(op_partials<double>(op, 1.0, 2.0, 3.0, da, db), std::invalid_argument);
      if (kind != OpKind::fused) {
        EXPECT_THROW(op_value<double>(op, 1.0, 2.0, 3.0, 4.0), std::invalid_argument);
      }
      EXPECT_THROW(op_value<double>(op, 1.0, 2.0), std::invalid_argument);
    }
  }
  // The leaves are what Expr's factories make.
  std::set<Op> leaves;
  for (Op op : ops_of(OpKind::constant)) leaves.insert(op);
  for (Op op : ops_of(OpKind::symbol)) leaves.insert(op);
  EXPECT_EQ(leaves,
            (std::set<Op>{Expr(1.5).op(), Expr::variable("v").op(), Expr::parameter("p").op()}));
}

// Constant folding and AutoDiff compute what the double table computes, bit for bit.
TEST(OpTable, ValuesAgreeAcrossScalarTypes) {
  int checked = 0;
  for (Op op : ops_of(OpKind::operation)) {
    for (double a : kA) {
      for (double b : kB) {
        const double r = op_value<double>(op, a, b);
        const Expr folded = make_op(op, Expr(a), Expr(b));
        ASSERT_TRUE(folded.is_constant()) << where(op, a, b);
        EXPECT_TRUE(same_bits(folded.constant_value(), r)) << where(op, a, b);
        const AutoDiff ad = op_value<AutoDiff>(op, AutoDiff(a, 2, 0), AutoDiff(b, 2, 1));
        EXPECT_TRUE(same_bits(ad.value(), r)) << where(op, a, b);
        ++checked;
      }
    }
  }
  for (Op op : ops_of(OpKind::fused)) {
    const AutoDiff x[] = {AutoDiff(0.7, 4, 0), AutoDiff(-1.3, 4, 1), AutoDiff(2.1, 4, 2),
                          AutoDiff(0.45, 4, 3)};
    const double r = op_value<double>(op, 0.7, -1.3, 2.1, 0.45);
    EXPECT_TRUE(same_bits(op_value<AutoDiff>(op, x[0], x[1], x[2], x[3]).value(), r))
        << op_name(op);
  }
  EXPECT_GT(checked, 0);
}

// op_partials<double> against central differences of op_value<double> and against AutoDiff of
// op_value<AutoDiff>; op_partials<Expr> (the rules derivatives.cpp applies) and gradient()
// compiled and evaluated give op_partials<double>.
TEST(OpTable, PartialsMatchFiniteDifferencesAndAutoDiff) {
  const Expr x = Expr::variable("x"), y = Expr::variable("y");
  int fd_checks = 0;
  for (Op op : ops_of(OpKind::operation)) {
    const bool binary = op_arity(op) == 2;
    const Expr r = make_op(op, x, y);
    Expr da_sym, db_sym;
    op_partials<Expr>(op, x, y, r, da_sym, db_sym, binary);
    const std::vector<Expr> grad = gradient(r, {x, y});
    std::vector<Expr> outputs{da_sym, grad[0]};
    if (binary) outputs.insert(outputs.end(), {db_sym, grad[1]});
    const Function partials("partials", {{"x", {x, y}}},
                            {FunctionOutput::dense("d", std::move(outputs))});
    for (double a : kA) {
      for (double b : kB) {
        const double value = op_value<double>(op, a, b);
        double da = 0.0, db = 0.0;
        op_partials<double>(op, a, b, value, da, db, binary);
        // Finite differences, where the op is finite around the point.
        const auto f = [&](double s, double t) { return op_value<double>(op, s, t); };
        const double ha = 1e-5 * std::max(1.0, std::abs(a)), hb = 1e-5 * std::max(1.0, std::abs(b));
        const double fa[] = {f(a + ha, b), f(a - ha, b), f(a, b + hb), f(a, b - hb)};
        const bool finite =
            std::isfinite(value) && std::isfinite(da) &&
            std::all_of(std::begin(fa), std::end(fa), [](double v) { return std::isfinite(v); }) &&
            (!binary || std::isfinite(db));
        if (!finite) continue;
        const double fd_a = (fa[0] - fa[1]) / (2 * ha), fd_b = (fa[2] - fa[3]) / (2 * hb);
        EXPECT_NEAR(da, fd_a, 1e-6 * std::max(1.0, std::abs(fd_a))) << where(op, a, b);
        if (binary) {
          EXPECT_NEAR(db, fd_b, 1e-6 * std::max(1.0, std::abs(fd_b))) << where(op, a, b);
        }
        ++fd_checks;
        // AutoDiff of the value.
        const AutoDiff ad = op_value<AutoDiff>(op, AutoDiff(a, 2, 0), AutoDiff(b, 2, 1));
        EXPECT_NEAR(da, ad.derivatives()[0], 1e-13 * std::max(1.0, std::abs(da)))
            << where(op, a, b);
        if (binary) {
          EXPECT_NEAR(db, ad.derivatives()[1], 1e-13 * std::max(1.0, std::abs(db)))
              << where(op, a, b);
        }
        // The symbolic partials and the gradient, compiled.
        const std::vector<double> d = partials({{a, b}})[0];
        EXPECT_TRUE(same_bits(d[0], da)) << where(op, a, b) << ": " << d[0] << " vs " << da;
        EXPECT_TRUE(same_bits(d[1], da)) << where(op, a, b) << ": " << d[1] << " vs " << da;
        if (binary) {
          EXPECT_TRUE(same_bits(d[2], db)) << where(op, a, b) << ": " << d[2] << " vs " << db;
          EXPECT_TRUE(same_bits(d[3], db)) << where(op, a, b) << ": " << d[3] << " vs " << db;
        }
      }
    }
  }
  EXPECT_GT(fd_checks, 100);
}

// The programs of a Function: the ops met, and whether with a direct output write.
std::set<std::pair<Op, bool>> instructions_of(const Function& f) {
  std::set<std::pair<Op, bool>> seen;
  for (const Instruction& ins : f.instructions()) seen.emplace(ins.op, ins.to_output != 0);
  return seen;
}

// The interpreter (eval and eval_generic) computes every operation as the table does, both when
// the instruction writes its output entry itself and when it writes a work slot that an output
// copy reads.
TEST(OpTable, InterpreterComputesEveryOperationAsTheTable) {
  const Expr x = Expr::variable("x"), y = Expr::variable("y");
  for (Op op : ops_of(OpKind::operation)) {
    SCOPED_TRACE(op_name(op));
    const Expr e = make_op(op, x, y);
    const Function direct("direct", {{"x", {x, y}}}, {FunctionOutput::scalar("f", e)});
    const Function copied("copied", {{"x", {x, y}}}, {FunctionOutput::dense("f", {e, e})});
    EXPECT_TRUE(instructions_of(direct).count({op, true}));
    EXPECT_TRUE(instructions_of(copied).count({op, false}));
    for (double a : kA) {
      for (double b : kB) {
        const double r = op_value<double>(op, a, b);
        EXPECT_TRUE(same_bits(direct({{a, b}})[0][0], r)) << where(op, a, b);
        const std::vector<double> two = copied({{a, b}})[0];
        EXPECT_TRUE(same_bits(two[0], r) && same_bits(two[1], r)) << where(op, a, b);
        const AutoDiff in[] = {AutoDiff(a), AutoDiff(b)};
        AutoDiff out[2];
        const AutoDiff* ins[] = {in};
        AutoDiff* outs[] = {out};
        std::vector<AutoDiff> work;
        copied.eval_generic<AutoDiff>(ins, outs, work);
        EXPECT_TRUE(same_bits(out[0].value(), r) && same_bits(out[1].value(), r))
            << where(op, a, b);
      }
    }
  }
}

// Sums of two terms, each a product or a symbol, no product shared between them: what the
// compiler fuses into the instructions of kind fused (every one of them must occur, writing its
// output entry and writing a work slot) and copies with the output instruction.
std::vector<Expr> sums_of_products(const std::vector<Expr>& s) {
  return {s[0] + s[3], s[0] * s[1] + s[2], s[3] + s[1] * s[2], s[0] * s[2] + s[1] * s[3]};
}

// The graph evaluated node by node, one rounding per operation of the table: what a compiled
// program, fused or not, must reproduce bit for bit.
std::vector<double> graph_values(const std::vector<Expr>& roots, const std::vector<Expr>& symbols,
                                 const std::vector<double>& at) {
  std::unordered_map<const Node*, double> value;
  for (std::size_t j = 0; j < symbols.size(); ++j) value[symbols[j].node()] = at[j];
  for (const Node* n : topological_order(roots)) {
    if (n->op == Op::constant) {
      value[n] = n->value;
    } else if (op_info(n->op).kind == OpKind::operation) {
      value[n] = op_value<double>(n->op, value.at(n->a), n->b ? value.at(n->b) : 0.0);
    }
  }
  std::vector<double> out;
  for (const Expr& r : roots) out.push_back(value.at(r.node()));
  return out;
}

TEST(OpTable, InstructionsOfCompiledFunctionsOnlyKeepTheGraphsValues) {
  const std::vector<Expr> s = variables("s", 4);
  const std::vector<Expr> sums = sums_of_products(s);
  std::vector<Expr> twice = sums;
  twice.insert(twice.end(), sums.begin(), sums.end());
  const Function once("once", {{"s", s}}, {FunctionOutput::dense("y", sums)});
  const Function copied("twice", {{"s", s}}, {FunctionOutput::dense("y", twice)});
  std::set<std::pair<Op, bool>> seen = instructions_of(once);
  seen.merge(instructions_of(copied));
  for (Op op : ops_of(OpKind::fused)) {
    EXPECT_TRUE(seen.count({op, true})) << op_name(op) << " writing its output";
    EXPECT_TRUE(seen.count({op, false})) << op_name(op) << " writing a work slot";
  }
  for (Op op : ops_of(OpKind::output)) EXPECT_TRUE(seen.count({op, false})) << op_name(op);
  for (const std::vector<double>& at :
       {std::vector<double>{0.7, -1.3, 2.1, 0.45}, std::vector<double>{1e8, 3.3, -1e-9, 1.0 / 3}}) {
    const std::vector<double> want = graph_values(twice, s, at);
    const std::vector<double> got = copied({at})[0];
    const std::vector<double> got_once = once({at})[0];
    std::vector<AutoDiff> in(at.begin(), at.end()), out(twice.size()), work;
    const AutoDiff* ins[] = {in.data()};
    AutoDiff* outs[] = {out.data()};
    copied.eval_generic<AutoDiff>(ins, outs, work);
    for (std::size_t k = 0; k < twice.size(); ++k) {
      EXPECT_TRUE(same_bits(got[k], want[k])) << k;
      EXPECT_TRUE(same_bits(out[k].value(), want[k])) << k;
      if (k < sums.size()) {
        EXPECT_TRUE(same_bits(got_once[k], want[k])) << k;
      }
    }
  }
}

// One Function holding every arithmetic op, both ways of writing a result: the generated C code
// computes what the interpreter computes, bit for bit, and Function::print writes each
// instruction with its op's notation.
TEST(OpTable, GeneratedCodeAndProgramPrintingCoverEveryOp) {
  const Expr x = Expr::variable("x"), y = Expr::variable("y"), z = Expr::variable("z");
  const std::vector<Expr> s = parameters("s", 4), t = parameters("t", 4);
  std::vector<Expr> direct, copied{Expr(2.5)};
  for (Op op : ops_of(OpKind::operation)) {
    direct.push_back(make_op(op, x, y));
    copied.push_back(make_op(op, y, z));
    copied.push_back(copied.back());
  }
  for (const Expr& e : sums_of_products(s)) direct.push_back(e);
  for (const Expr& e : sums_of_products(t)) {
    copied.push_back(e);
    copied.push_back(e);
  }
  const Function f(
      "every_op", {{"x", {x, y, z}}, {"s", s}, {"t", t}},
      {FunctionOutput::dense("direct", direct), FunctionOutput::dense("copied", copied)});
  std::set<std::pair<Op, bool>> seen = instructions_of(f);
  for (Op op : all_ops()) {
    const OpKind kind = op_info(op).kind;
    EXPECT_TRUE(seen.count({op, false})) << op_name(op);
    if (kind == OpKind::operation || kind == OpKind::fused) {
      EXPECT_TRUE(seen.count({op, true})) << op_name(op) << " writing its output";
    }
  }

  const JitFunction jit(f);
  std::vector<double> a(direct.size()), b(copied.size()), ja(direct.size()), jb(copied.size());
  double* out[] = {a.data(), b.data()};
  double* jout[] = {ja.data(), jb.data()};
  for (double u : kA) {
    for (double v : kB) {
      const double xs[] = {u, v, u - v}, ss[] = {u, v, -v, 0.5 * u}, ts[] = {v, -u, 3.0, u * v};
      const double* in[] = {xs, ss, ts};
      f.eval(in, out);
      jit.eval(in, jout);
      for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_TRUE(same_bits(a[k], ja[k])) << "direct " << k << ": " << to_string(direct[k]);
      }
      for (std::size_t k = 0; k < b.size(); ++k) {
        EXPECT_TRUE(same_bits(b[k], jb[k])) << "copied " << k << ": " << to_string(copied[k]);
      }
    }
  }

  // One line per instruction after the header; an arithmetic one spells its op.
  std::ostringstream os;
  f.print(os);
  std::istringstream lines(os.str());
  std::string line;
  std::getline(lines, line);
  for (const Instruction& ins : f.instructions()) {
    ASSERT_TRUE(std::getline(lines, line));
    const OpInfo& info = op_info(ins.op);
    SCOPED_TRACE(line);
    if (is_infix(info.notation)) {
      const std::size_t at = line.find(std::string(info.symbol) + "w");
      ASSERT_NE(at, std::string::npos);
      EXPECT_TRUE(std::isdigit(static_cast<unsigned char>(line[at - 1])));  // w3 + w4
    } else if (info.notation == Notation::prefix) {
      EXPECT_NE(line.find(std::string("= ") + info.symbol + "w"), std::string::npos);
    } else if (info.notation == Notation::call) {
      EXPECT_NE(line.find(std::string("= ") + info.name + "(w"), std::string::npos);
    } else {
      EXPECT_EQ(line.find('('), std::string::npos);
    }
  }
  EXPECT_FALSE(std::getline(lines, line)) << line;
}

// A reader of to_string's output built from the table alone: infix symbols with their
// precedence and associativity, prefix symbols, calls by name, parentheses, names and numbers.
class Reader {
 public:
  Reader(std::string text, std::map<std::string, Expr> symbols)
      : text_(std::move(text)), symbols_(std::move(symbols)) {}

  Expr read() {
    Expr e = expression(0);
    skip_blanks();
    if (pos_ != text_.size()) fail("trailing text");
    return e;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(what + " at " + std::to_string(pos_) + " of '" + text_ + "'");
  }
  void skip_blanks() {
    while (pos_ < text_.size() && text_[pos_] == ' ') ++pos_;
  }
  // The op of notation class `infix` (any infix notation) or prefix whose symbol (blanks
  // trimmed) comes next; consumes it when found.
  bool next_symbol(bool infix, Op& found) {
    skip_blanks();
    std::size_t best = 0;
    for (Op op : all_ops()) {
      const OpInfo& info = op_info(op);
      if (infix ? !is_infix(info.notation) : info.notation != Notation::prefix) continue;
      std::string sym = info.symbol;
      sym.erase(std::remove(sym.begin(), sym.end(), ' '), sym.end());
      if (sym.size() > best && text_.compare(pos_, sym.size(), sym) == 0) {
        best = sym.size();
        found = op;
      }
    }
    pos_ += best;
    return best > 0;
  }
  Expr expression(int min_prec) {
    Expr lhs = primary();
    for (;;) {
      const std::size_t before = pos_;
      Op op{};
      if (!next_symbol(true, op) || op_info(op).precedence < min_prec) {
        pos_ = before;
        return lhs;
      }
      const OpInfo& info = op_info(op);
      const Expr rhs = expression(info.notation == Notation::infix_right ? info.precedence
                                                                         : info.precedence + 1);
      lhs = Expr::make(op, lhs, rhs);
    }
  }
  Expr primary() {
    Op op{};
    if (next_symbol(false, op)) return Expr::make(op, expression(op_info(op).precedence + 1));
    skip_blanks();
    if (pos_ >= text_.size()) fail("end of text");
    if (text_[pos_] == '(') {
      ++pos_;
      Expr e = expression(0);
      expect(')');
      return e;
    }
    if (std::isdigit(static_cast<unsigned char>(text_[pos_]))) {
      const char* begin = text_.c_str() + pos_;
      char* end = nullptr;
      const double v = std::strtod(begin, &end);
      pos_ += static_cast<std::size_t>(end - begin);
      return Expr(v);
    }
    const std::size_t start = pos_;
    while (pos_ < text_.size() &&
           (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_')) {
      ++pos_;
    }
    const std::string name = text_.substr(start, pos_ - start);
    if (name.empty()) fail("unexpected character");
    if (pos_ < text_.size() && text_[pos_] == '(') {
      ++pos_;
      for (Op f : ops_of(OpKind::operation)) {
        if (op_info(f).notation != Notation::call || name != op_name(f)) continue;
        const Expr a = expression(0);
        Expr b;
        if (op_arity(f) == 2) {
          expect(',');
          b = expression(0);
        }
        expect(')');
        return Expr::make(f, a, b);
      }
      fail("no function " + name);
    }
    const auto it = symbols_.find(name);
    if (it == symbols_.end()) fail("no symbol " + name);
    return it->second;
  }
  void expect(char c) {
    skip_blanks();
    if (pos_ >= text_.size() || text_[pos_] != c) fail(std::string("expected '") + c + "'");
    ++pos_;
  }

  std::string text_;
  std::map<std::string, Expr> symbols_;
  std::size_t pos_ = 0;
};

// The node that building e's structure again, bottom-up in its stored argument order, makes.
// It is e, except where an identity applies in one argument order only: add(-y, x) is stored as
// add(x, -y) (commutative arguments in creation order), which made again is x - y.
Expr rebuilt(const Expr& e) {
  const int arity = op_arity(e.op());
  if (arity == 0) return e;
  return Expr::make(e.op(), rebuilt(e.arg(0)), arity == 2 ? rebuilt(e.arg(1)) : Expr());
}

// to_string of every operation, and of every operation with every operation as each of its
// arguments, reads back as the node of the structure printed: the table's precedences and
// notations put exactly the parentheses needed. The one exception is regrouping by an
// associative op: a + (b - c) prints as a + b - c, which reads as (a + b) - c, a different node
// of the same value.
TEST(OpTable, PrintedExpressionsReadBackAsTheSameNode) {
  const Expr x = Expr::variable("x"), y = Expr::variable("y"), z = Expr::variable("z");
  const std::map<std::string, Expr> symbols{{"x", x}, {"y", y}, {"z", z}};
  const auto value_at = [&](const Expr& e) {
    return Function("v", {{"xyz", {x, y, z}}},
                    {FunctionOutput::scalar("v", e)})({{0.7, 1.9, 2.3}})[0][0];
  };
  std::set<std::string> printed;
  int exact = 0, regrouped = 0;
  for (Op outer : ops_of(OpKind::operation)) {
    const Expr alone = make_op(outer, x, y);
    const std::string text = to_string(alone);
    EXPECT_TRUE(printed.insert(text).second) << text << " printed for two ops";
    EXPECT_TRUE(Reader(text, symbols).read().same_node(alone)) << text;
    const OpInfo& o = op_info(outer);
    for (Op inner : ops_of(OpKind::operation)) {
      const Expr arg = make_op(inner, y, z);
      for (int pos = 0; pos < o.arity; ++pos) {
        const Expr e = o.arity == 1
                           ? Expr::make(outer, arg)
                           : (pos == 0 ? Expr::make(outer, arg, x) : Expr::make(outer, x, arg));
        const std::string s = to_string(e);
        SCOPED_TRACE(std::string(op_name(outer)) + " of " + op_name(inner) + " at " +
                     std::to_string(pos) + ": " + s);
        const Expr back = Reader(s, symbols).read();
        // The argument on the right of an associative op, at its precedence, regroups.
        const OpInfo& i = op_info(inner);
        const Expr want = rebuilt(e);
        const bool regroups = o.notation == Notation::infix && is_infix(i.notation) &&
                              i.precedence == o.precedence && !want.same_node(back);
        if (regroups) {
          EXPECT_NEAR(value_at(back), value_at(e), 1e-12 * std::max(1.0, std::abs(value_at(e))));
          ++regrouped;
        } else {
          EXPECT_TRUE(back.same_node(want)) << "read back as " << to_string(back);
          ++exact;
        }
      }
    }
  }
  EXPECT_GT(exact, 10 * regrouped);
}

}  // namespace
}  // namespace isac::expr
