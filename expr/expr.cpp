#include "isac/expr/expr.hpp"

#include "isac/expr/graph.hpp"

#include <bit>
#include <cmath>
#include <mutex>
#include <ostream>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace isac::expr {

void throw_wrong_op(Op op, const char* what) {
  throw std::invalid_argument(std::string(what) + ", not '" + op_name(op) + "'");
}

namespace {

// The hash-consing table: every live operation and constant node, found by its key (the
// operation with its argument nodes, or a constant's bits). Open addressing with linear
// probing and backward-shift deletion over an array of node pointers: a look-up is a hash
// and a few pointer comparisons in one array, with no allocation per entry (std::unordered_map
// allocated a list node per entry and was half the cost of building a Hessian).
struct Key {
  Op op;
  const Node* a;
  const Node* b;
  std::uint64_t bits;
};

std::uint64_t hash_of(const Key& k) {
  std::uint64_t h = static_cast<std::uint64_t>(k.op) * 0x9E3779B97F4A7C15ULL;
  h ^= reinterpret_cast<std::uintptr_t>(k.a) + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
  h ^= reinterpret_cast<std::uintptr_t>(k.b) + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
  h ^= k.bits + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
  // The finaliser of MurmurHash3, so that the low bits (the slot) depend on every input bit.
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDULL;
  h ^= h >> 33;
  return h;
}

Key key_of(const Node* n) {
  if (n->op == Op::constant) {
    return {n->op, nullptr, nullptr, std::bit_cast<std::uint64_t>(n->value)};
  }
  return {n->op, n->a, n->b, 0};
}

bool matches(const Node* n, const Key& k) {
  if (n->op != k.op) return false;
  if (k.op == Op::constant) return std::bit_cast<std::uint64_t>(n->value) == k.bits;
  return n->a == k.a && n->b == k.b;
}

class NodeTable {
 public:
  NodeTable() : slots_(1024, nullptr), mask_(1023) {}

  // The slot holding the node of key k, or the empty slot where it would go.
  std::size_t find(const Key& k) const {
    std::size_t h = hash_of(k) & mask_;
    while (slots_[h] && !matches(slots_[h], k)) h = (h + 1) & mask_;
    return h;
  }
  Node* at(std::size_t h) const { return slots_[h]; }
  // Puts n in the empty slot h (from find); may grow the table.
  void put(std::size_t h, Node* n) {
    slots_[h] = n;
    if (2 * ++size_ > slots_.size()) grow();
  }
  // Removes n if the table holds it (and not another node of the same key).
  void erase(const Node* n) {
    std::size_t h = find(key_of(n));
    if (slots_[h] != n) return;
    // Backward-shift deletion: move later entries of the probe run into the hole.
    std::size_t hole = h;
    for (std::size_t j = (h + 1) & mask_; slots_[j]; j = (j + 1) & mask_) {
      const std::size_t home = hash_of(key_of(slots_[j])) & mask_;
      // Entry j may move to the hole when its home is not in (hole, j] cyclically.
      const bool stays = hole <= j ? (home > hole && home <= j) : (home > hole || home <= j);
      if (!stays) {
        slots_[hole] = slots_[j];
        hole = j;
      }
    }
    slots_[hole] = nullptr;
    --size_;
  }
  std::size_t size() const { return size_; }

 private:
  void grow() {
    std::vector<Node*> old(slots_.size() * 2, nullptr);
    old.swap(slots_);
    mask_ = slots_.size() - 1;
    for (Node* n : old) {
      if (!n) continue;
      std::size_t h = hash_of(key_of(n)) & mask_;
      while (slots_[h]) h = (h + 1) & mask_;
      slots_[h] = n;
    }
  }
  std::vector<Node*> slots_;
  std::size_t mask_;
  std::size_t size_ = 0;
};

struct Table {
  std::mutex mutex;
  NodeTable nodes;
  std::uint64_t next_id = 1;
};

// Leaked on purpose: expressions held in static objects may die after main returns.
Table& table() {
  static Table* t = new Table;
  return *t;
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
    if (d->op != Op::variable && d->op != Op::parameter) t.nodes.erase(d);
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
  const Key key = op == Op::constant
                      ? Key{op, nullptr, nullptr, std::bit_cast<std::uint64_t>(value)}
                      : Key{op, a, b, 0};
  std::lock_guard lock(t.mutex);
  std::size_t h = t.nodes.find(key);
  if (Node* n = t.nodes.at(h)) {
    // A node whose count already reached zero is being freed by another thread: replace it.
    if (n->refs.fetch_add(1, std::memory_order_acq_rel) > 0) return n;
    n->refs.fetch_sub(1, std::memory_order_acq_rel);
    t.nodes.erase(n);
    h = t.nodes.find(key);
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
  t.nodes.put(h, n);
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
    case Op::square:  // no identities
    case Op::exp:
    case Op::log:
    case Op::log2:
    case Op::sin:
    case Op::cos:
    case Op::tanh:
    case Op::sign:
      return false;
    case Op::constant:  // not operations: Expr::make refuses them
    case Op::variable:
    case Op::parameter:
    case Op::output:
    case Op::muladd:
    case Op::dot2:
      return false;
  }
  return false;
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
  if (op_info(op).kind != OpKind::operation) {
    throw_wrong_op(op,
                   "Expr::make takes an operation (a leaf is Expr(value), Expr::variable or "
                   "Expr::parameter; fused instructions are made by Function)");
  }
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

namespace detail {

Dag make_dag(const std::vector<const Node*>& roots) {
  Dag g;
  g.position = NodeMap(roots.size() * 4 + 16);
  // A node is in `position` from when it is first pushed: -2 while on the stack, then its
  // position once emitted.
  std::vector<std::pair<const Node*, int>> stack;
  for (const Node* r : roots) {
    if (g.position.find(r) != -1) continue;
    g.position.insert(r, -2);
    stack.emplace_back(r, 0);
    while (!stack.empty()) {
      auto& [n, next_child] = stack.back();
      const Node* child = nullptr;
      while (next_child < 2 && !child) {
        const Node* c = next_child == 0 ? n->a : n->b;
        ++next_child;
        if (c && g.position.find(c) == -1) child = c;
      }
      if (child) {
        g.position.insert(child, -2);
        stack.emplace_back(child, 0);
      } else {
        const int k = static_cast<int>(g.order.size());
        g.order.push_back(n);
        g.position.set(n, k);
        stack.pop_back();
      }
    }
  }
  g.a.resize(g.order.size(), -1);
  g.b.resize(g.order.size(), -1);
  for (int k = 0; k < g.size(); ++k) {
    const Node* n = g.order[k];
    if (n->a) g.a[k] = g.position.find(n->a);
    if (n->b) g.b[k] = g.position.find(n->b);
  }
  return g;
}

}  // namespace detail

std::vector<const Node*> topological_order(const std::vector<Expr>& roots) {
  std::vector<const Node*> nodes;
  nodes.reserve(roots.size());
  for (const Expr& r : roots) nodes.push_back(r.node());
  return detail::make_dag(nodes).order;
}

std::size_t count_nodes(const std::vector<Expr>& roots) { return topological_order(roots).size(); }

std::size_t live_node_count() {
  Table& t = table();
  std::lock_guard lock(t.mutex);
  return t.nodes.size();
}

std::ostream& operator<<(std::ostream& os, const Expr& e) { return os << to_string(e); }

}  // namespace isac::expr
