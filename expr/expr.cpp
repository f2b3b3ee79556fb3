#include "expr/expr.hpp"

#include <bit>
#include <cmath>
#include <mutex>
#include <ostream>
#include <unordered_map>

namespace isac::expr {

const char* op_name(Op op) {
  switch (op) {
    case Op::constant:
      return "constant";
    case Op::variable:
      return "variable";
    case Op::parameter:
      return "parameter";
    case Op::add:
      return "add";
    case Op::sub:
      return "sub";
    case Op::mul:
      return "mul";
    case Op::div:
      return "div";
    case Op::neg:
      return "neg";
    case Op::pow:
      return "pow";
    case Op::square:
      return "square";
    case Op::sqrt:
      return "sqrt";
    case Op::exp:
      return "exp";
    case Op::log:
      return "log";
    case Op::log2:
      return "log2";
    case Op::sin:
      return "sin";
    case Op::cos:
      return "cos";
    case Op::tanh:
      return "tanh";
    case Op::abs:
      return "abs";
    case Op::sign:
      return "sign";
    case Op::output:
      return "output";
  }
  return "?";
}

namespace {

// The hash-consing table. A key is an operation with its argument nodes, or a constant's bits.
struct Key {
  Op op;
  const Node* a;
  const Node* b;
  std::uint64_t bits;
  bool operator==(const Key&) const = default;
};

struct KeyHash {
  std::size_t operator()(const Key& k) const {
    std::uint64_t h = static_cast<std::uint64_t>(k.op) * 0x9E3779B97F4A7C15ULL;
    h ^= reinterpret_cast<std::uintptr_t>(k.a) + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
    h ^= reinterpret_cast<std::uintptr_t>(k.b) + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
    h ^= k.bits + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

struct Table {
  std::mutex mutex;
  std::unordered_map<Key, Node*, KeyHash> nodes;
  std::uint64_t next_id = 1;
};

// Leaked on purpose: expressions held in static objects may die after main returns.
Table& table() {
  static Table* t = new Table;
  return *t;
}

Key key_of(const Node* n) {
  if (n->op == Op::constant) {
    return {n->op, nullptr, nullptr, std::bit_cast<std::uint64_t>(n->value)};
  }
  return {n->op, n->a, n->b, 0};
}

void retain(Node* n) { n->refs.fetch_add(1, std::memory_order_relaxed); }

// Drops one reference; frees the node and, iteratively, every node only it kept alive.
void release(Node* n) {
  if (n->refs.fetch_sub(1, std::memory_order_acq_rel) != 1) return;
  Table& t = table();
  std::lock_guard lock(t.mutex);
  std::vector<Node*> dying{n};
  while (!dying.empty()) {
    Node* d = dying.back();
    dying.pop_back();
    if (d->op != Op::variable && d->op != Op::parameter) {
      auto it = t.nodes.find(key_of(d));
      if (it != t.nodes.end() && it->second == d) t.nodes.erase(it);
    }
    for (Node* child : {d->a, d->b}) {
      if (child && child->refs.fetch_sub(1, std::memory_order_acq_rel) == 1) {
        dying.push_back(child);
      }
    }
    delete d;
  }
}

// Returns the unique node for the key, making it if needed; the caller owns one reference.
Node* intern(Op op, Node* a, Node* b, double value) {
  Table& t = table();
  Node probe;
  probe.op = op;
  probe.a = a;
  probe.b = b;
  probe.value = value;
  const Key key = key_of(&probe);
  std::lock_guard lock(t.mutex);
  auto it = t.nodes.find(key);
  if (it != t.nodes.end()) {
    Node* n = it->second;
    // A node whose count already reached zero is being freed by another thread: replace it.
    if (n->refs.fetch_add(1, std::memory_order_acq_rel) > 0) return n;
    n->refs.fetch_sub(1, std::memory_order_acq_rel);
  }
  Node* n = new Node;
  n->op = op;
  n->id = t.next_id++;
  n->value = value;
  n->a = a;
  n->b = b;
  n->refs.store(1, std::memory_order_relaxed);
  if (a) retain(a);
  if (b) retain(b);
  t.nodes[key] = n;
  return n;
}

Node* make_symbol(Op kind, const std::string& name) {
  Table& t = table();
  Node* n = new Node;
  n->op = kind;
  n->name = name;
  n->refs.store(1, std::memory_order_relaxed);
  std::lock_guard lock(t.mutex);
  n->id = t.next_id++;
  return n;
}

Expr constant(double v) { return Expr(v); }

// Identities applied where a node is made. Returns true and sets `out` when one applies.
bool simplify(Op op, const Expr& a, const Expr& b, Expr& out) {
  const int arity = op_arity(op);
  if (a.is_constant() && (arity == 1 || b.is_constant())) {
    out = constant(op_value<double>(op, a.constant_value(), b.constant_value()));
    return true;
  }
  switch (op) {
    case Op::add:
      if (a.is_constant(0.0)) return out = b, true;
      if (b.is_constant(0.0)) return out = a, true;
      if (b.op() == Op::neg) return out = a - b.arg(0), true;  // a + (-c) = a - c
      if (a.same_node(b)) return out = Expr(2.0) * a, true;
      return false;
    case Op::sub:
      if (b.is_constant(0.0)) return out = a, true;
      if (a.is_constant(0.0)) return out = -b, true;
      if (a.same_node(b)) return out = constant(0.0), true;
      if (b.op() == Op::neg) return out = a + b.arg(0), true;  // a - (-c) = a + c
      return false;
    case Op::mul:
      if (a.is_constant(0.0) || b.is_constant(0.0)) return out = constant(0.0), true;
      if (a.is_constant(1.0)) return out = b, true;
      if (b.is_constant(1.0)) return out = a, true;
      if (a.is_constant(-1.0)) return out = -b, true;
      if (b.is_constant(-1.0)) return out = -a, true;
      if (a.same_node(b)) return out = square(a), true;
      return false;
    case Op::div:
      if (b.is_constant(1.0)) return out = a, true;
      if (b.is_constant(-1.0)) return out = -a, true;
      if (a.is_constant(0.0)) return out = constant(0.0), true;
      if (a.same_node(b)) return out = constant(1.0), true;
      return false;
    case Op::neg:
      if (a.op() == Op::neg) return out = a.arg(0), true;
      return false;
    case Op::pow:
      if (b.is_constant(1.0)) return out = a, true;
      if (b.is_constant(0.0)) return out = constant(1.0), true;
      if (b.is_constant(2.0)) return out = square(a), true;
      if (b.is_constant(0.5)) return out = sqrt(a), true;
      return false;
    case Op::sqrt:
      if (a.op() == Op::square) return out = abs(a.arg(0)), true;
      return false;
    case Op::abs:
      if (a.op() == Op::abs || a.op() == Op::square) return out = a, true;
      return false;
    default:
      return false;
  }
}

}  // namespace

namespace {
// The constants 0 and 1 are made very often (default Exprs, partials): keep one reference to
// each for the life of the process so that making them is a reference-count increment.
Node* common_constant(double value) {
  static Node* const zero = intern(Op::constant, nullptr, nullptr, 0.0);
  static Node* const one = intern(Op::constant, nullptr, nullptr, 1.0);
  if (value == 0.0 && !std::signbit(value)) return retain(zero), zero;
  if (value == 1.0) return retain(one), one;
  return nullptr;
}
// Made at start-up, so that live_node_count() does not change when they first appear.
[[maybe_unused]] const bool common_constants_made = (Expr(), true);
}  // namespace

Expr::Expr() : node_(common_constant(0.0)) {}
Expr::Expr(double value) : node_(common_constant(value)) {
  if (!node_) node_ = intern(Op::constant, nullptr, nullptr, value);
}
Expr::Expr(const Expr& other) : node_(other.node_) { retain(node_); }
Expr::Expr(Expr&& other) noexcept : node_(other.node_) { other.node_ = nullptr; }
// Self-assignment is handled: the same node means nothing to do.
Expr& Expr::operator=(const Expr& other) {  // NOLINT(bugprone-unhandled-self-assignment)
  if (node_ != other.node_) {
    retain(other.node_);
    if (node_) release(node_);
    node_ = other.node_;
  }
  return *this;
}
Expr& Expr::operator=(Expr&& other) noexcept {
  if (this != &other) {
    if (node_) release(node_);
    node_ = other.node_;
    other.node_ = nullptr;
  }
  return *this;
}
Expr::~Expr() {
  if (node_) release(node_);
}

Expr Expr::adopt(Node* n) {
  Expr e(0.0);
  release(e.node_);
  e.node_ = n;
  return e;
}

Expr Expr::from_node(const Node* n) {
  Node* m = const_cast<Node*>(n);  // the count is mutable bookkeeping; the node stays immutable
  retain(m);
  return adopt(m);
}

Expr Expr::variable(const std::string& name) { return adopt(make_symbol(Op::variable, name)); }
Expr Expr::parameter(const std::string& name) { return adopt(make_symbol(Op::parameter, name)); }

Expr Expr::arg(int i) const {
  Node* n = i == 0 ? node_->a : node_->b;
  retain(n);
  return adopt(n);
}

Expr Expr::make(Op op, const Expr& a, const Expr& b) {
  const int arity = op_arity(op);
  Expr out;
  if (simplify(op, a, b, out)) return out;
  Node* na = a.node_;
  Node* nb = arity == 2 ? b.node_ : nullptr;
  // Commutative operations keep their arguments in creation order: a+b and b+a are one node.
  if (op_is_commutative(op) && na->id > nb->id) std::swap(na, nb);
  return adopt(intern(op, na, nb, 0.0));
}

namespace {
std::vector<Expr> symbols(Op kind, const std::string& name, int n) {
  std::vector<Expr> v;
  v.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    v.push_back(Expr::adopt(make_symbol(kind, name + "_" + std::to_string(i))));
  }
  return v;
}
}  // namespace

std::vector<Expr> variables(const std::string& name, int n) {
  return symbols(Op::variable, name, n);
}
std::vector<Expr> parameters(const std::string& name, int n) {
  return symbols(Op::parameter, name, n);
}

Expr sum(const std::vector<Expr>& terms) {
  if (terms.empty()) return Expr(0.0);
  std::vector<Expr> level = terms;
  while (level.size() > 1) {
    std::vector<Expr> next;
    next.reserve((level.size() + 1) / 2);
    for (std::size_t i = 0; i + 1 < level.size(); i += 2) next.push_back(level[i] + level[i + 1]);
    if (level.size() % 2 == 1) next.push_back(level.back());
    level = std::move(next);
  }
  return level.front();
}

std::vector<const Node*> topological_order(const std::vector<Expr>& roots) {
  std::vector<const Node*> order;
  std::unordered_map<const Node*, bool> seen;  // false: on the stack, true: emitted
  std::vector<std::pair<const Node*, int>> stack;
  for (const Expr& r : roots) {
    if (seen.count(r.node())) continue;
    stack.emplace_back(r.node(), 0);
    seen[r.node()] = false;
    while (!stack.empty()) {
      auto& [n, next_child] = stack.back();
      const Node* child = nullptr;
      while (next_child < 2 && !child) {
        const Node* c = next_child == 0 ? n->a : n->b;
        ++next_child;
        if (c && !seen.count(c)) child = c;
      }
      if (child) {
        seen[child] = false;
        stack.emplace_back(child, 0);
      } else {
        seen[n] = true;
        order.push_back(n);
        stack.pop_back();
      }
    }
  }
  return order;
}

std::size_t count_nodes(const std::vector<Expr>& roots) { return topological_order(roots).size(); }

std::size_t live_node_count() {
  Table& t = table();
  std::lock_guard lock(t.mutex);
  return t.nodes.size();
}

std::ostream& operator<<(std::ostream& os, const Expr& e) { return os << to_string(e); }

}  // namespace isac::expr
