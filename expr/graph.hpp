// Internal to expr/: a flat, position-indexed view of the DAG below some roots, for the
// traversals of differentiation and compilation (no per-node hash look-ups after it is built).
//
//  - NodeMap: an open-addressing hash map from node pointers to ints (about 3x faster than
//    std::unordered_map for this use: no allocation per entry, one probe sequence in an array).
//  - Dag: the distinct nodes below the roots in a topological order (children first), each
//    node's position, and the positions of its arguments.
#pragma once

#include <cstdint>
#include <vector>

#include "isac/expr/expr.hpp"

namespace isac::expr::detail {

class NodeMap {
 public:
  explicit NodeMap(std::size_t expected = 16) { rehash(expected); }

  // The value stored for n, or -1.
  int find(const Node* n) const {
    for (std::size_t h = slot_of(n);; h = (h + 1) & mask_) {
      if (keys_[h] == n) return values_[h];
      if (!keys_[h]) return -1;
    }
  }
  // Stores (n, v) unless n is present; returns the value stored for n.
  int insert(const Node* n, int v) {
    if (2 * (size_ + 1) > keys_.size()) rehash(2 * keys_.size());
    std::size_t h = slot_of(n);
    for (; keys_[h]; h = (h + 1) & mask_) {
      if (keys_[h] == n) return values_[h];
    }
    keys_[h] = n;
    values_[h] = v;
    ++size_;
    return v;
  }
  // Overwrites the value of a present n.
  void set(const Node* n, int v) {
    std::size_t h = slot_of(n);
    while (keys_[h] != n) h = (h + 1) & mask_;
    values_[h] = v;
  }
  std::size_t size() const { return size_; }

 private:
  std::size_t slot_of(const Node* n) const {
    return static_cast<std::size_t>(
               (reinterpret_cast<std::uintptr_t>(n) >> 4) * 0x9E3779B97F4A7C15ULL >> shift_) &
           mask_;
  }
  void rehash(std::size_t expected) {
    std::size_t cap = 16;
    int bits = 4;
    while (cap < 2 * expected) cap *= 2, ++bits;
    std::vector<const Node*> old_keys(cap, nullptr);
    std::vector<int> old_values(cap, 0);
    old_keys.swap(keys_);
    old_values.swap(values_);
    mask_ = cap - 1;
    shift_ = 64 - bits;
    size_ = 0;
    for (std::size_t i = 0; i < old_keys.size(); ++i) {
      if (old_keys[i]) insert(old_keys[i], old_values[i]);
    }
  }
  std::vector<const Node*> keys_;
  std::vector<int> values_;
  std::size_t mask_ = 0;
  int shift_ = 60;
  std::size_t size_ = 0;
};

struct Dag {
  std::vector<const Node*> order;  // children before parents
  std::vector<int> a, b;           // positions of the arguments, -1 when absent
  NodeMap position;
  int size() const { return static_cast<int>(order.size()); }
};

// Iterative depth-first post-order over the nodes below the roots (the order of
// topological_order).
Dag make_dag(const std::vector<const Node*>& roots);

}  // namespace isac::expr::detail
