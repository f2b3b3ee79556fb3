#include "isac/expr/function.hpp"

#include "isac/expr/graph.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <ostream>
#include <stdexcept>
#include <unordered_map>

namespace isac::expr {

FunctionOutput FunctionOutput::dense(std::string name, std::vector<Expr> values) {
  FunctionOutput o;
  o.name = std::move(name);
  o.n_rows = static_cast<int>(values.size());
  o.values = std::move(values);
  return o;
}

FunctionOutput FunctionOutput::scalar(std::string name, const Expr& value) {
  return dense(std::move(name), {value});
}

FunctionOutput FunctionOutput::sparse_matrix(std::string name, const SparseExpr& m) {
  FunctionOutput o;
  o.name = std::move(name);
  o.values = m.values;
  o.n_rows = m.n_rows;
  o.n_cols = m.n_cols;
  o.sparse = true;
  o.rows = m.rows;
  o.cols = m.cols;
  return o;
}

namespace {

const char* symbol_kind(Op op) { return op == Op::variable ? "decision variable" : "parameter"; }

std::string input_list(const std::vector<FunctionInput>& inputs) {
  std::string s;
  for (const auto& in : inputs) s += (s.empty() ? "" : ", ") + in.name;
  return s.empty() ? "(none)" : s;
}

}  // namespace

Function::Function(std::string name, std::vector<FunctionInput> inputs,
                   std::vector<FunctionOutput> outputs)
    : name_(std::move(name)) {
  // Where each input symbol lives.
  std::unordered_map<const Node*, std::pair<int, int>> input_of;
  for (int i = 0; i < static_cast<int>(inputs.size()); ++i) {
    input_names_.push_back(inputs[i].name);
    input_sizes_.push_back(static_cast<int>(inputs[i].symbols.size()));
    for (int k = 0; k < static_cast<int>(inputs[i].symbols.size()); ++k) {
      const Expr& s = inputs[i].symbols[k];
      if (!s.is_symbol()) {
        throw std::invalid_argument("Function '" + name_ + "': entry " + std::to_string(k) +
                                    " of input '" + inputs[i].name + "' is " + to_string(s) +
                                    ", not a symbol; inputs must be variables or parameters");
      }
      input_of.emplace(s.node(), std::make_pair(i, k));
    }
  }
  std::vector<Expr> roots;
  for (const auto& out : outputs) {
    if (out.sparse &&
        (out.rows.size() != out.values.size() || out.cols.size() != out.values.size())) {
      throw std::invalid_argument("Function '" + name_ + "': output '" + out.name +
                                  "' has a pattern that does not match its values");
    }
    roots.insert(roots.end(), out.values.begin(), out.values.end());
    outputs_.push_back(
        {out.name, out.values.size(), out.sparse, out.n_rows, out.n_cols, out.rows, out.cols});
  }
  std::vector<const Node*> root_nodes;
  root_nodes.reserve(roots.size());
  for (const Expr& r : roots) root_nodes.push_back(r.node());
  const detail::Dag dag = detail::make_dag(root_nodes);
  const std::vector<const Node*>& order = dag.order;
  const int n_nodes = dag.size();

  // Where each root goes: (output, element) pairs in output order, as a list per position.
  std::vector<int> first_dest(n_nodes, -1);
  std::vector<std::pair<int, int>> dest_entry;  // (output, element)
  std::vector<int> next_dest;
  {
    std::vector<int> last_dest(n_nodes, -1);
    for (int o = 0; o < static_cast<int>(outputs.size()); ++o) {
      for (int e = 0; e < static_cast<int>(outputs[o].values.size()); ++e) {
        const int k = dag.position.find(outputs[o].values[e].node());
        const int d = static_cast<int>(dest_entry.size());
        dest_entry.emplace_back(o, e);
        next_dest.push_back(-1);
        if (last_dest[k] < 0) {
          first_dest[k] = d;
        } else {
          next_dest[last_dest[k]] = d;
        }
        last_dest[k] = d;
      }
    }
  }
  // Fusion: a product read once, by a sum, and not an output itself is computed by that sum
  // (Op::muladd: w = a * b + c; Op::dot2: w = a * b + c * d when both terms are such
  // products). `fused[k]`: node k emits no instruction; `mul_of[i]`, `mul2_of[i]`: the
  // products sum i absorbs (-1: none).
  std::vector<int> uses(n_nodes, 0);
  for (int i = 0; i < n_nodes; ++i) {
    if (dag.a[i] >= 0) ++uses[dag.a[i]];
    if (dag.b[i] >= 0) ++uses[dag.b[i]];
  }
  std::vector<char> fused(n_nodes, 0);
  std::vector<int> mul_of(n_nodes, -1), mul2_of(n_nodes, -1);
  const auto fusable = [&](int k) {
    return k >= 0 && order[k]->op == Op::mul && uses[k] == 1 && first_dest[k] < 0;
  };
  for (int i = 0; i < n_nodes; ++i) {
    if (order[i]->op != Op::add) continue;
    const int m = fusable(dag.a[i]) ? dag.a[i] : (fusable(dag.b[i]) ? dag.b[i] : -1);
    if (m < 0) continue;
    mul_of[i] = m;
    fused[m] = 1;
    if (dag.a[i] == m && fusable(dag.b[i])) {
      mul2_of[i] = dag.b[i];
      fused[dag.b[i]] = 1;
    }
  }
  // The arguments an instruction reads (up to four, distinct; -1 marks the end).
  const auto arguments = [&](int i) {
    std::array<int, 4> args{-1, -1, -1, -1};
    int n = 0;
    const auto push = [&](int k) {
      if (k < 0) return;
      for (int j = 0; j < n; ++j) {
        if (args[j] == k) return;
      }
      args[n++] = k;
    };
    if (const int m = mul_of[i], m2 = mul2_of[i]; m2 >= 0) {
      push(dag.a[m]);
      push(dag.b[m]);
      push(dag.a[m2]);
      push(dag.b[m2]);
    } else if (m >= 0) {
      push(dag.a[m]);
      push(dag.b[m]);
      push(dag.a[i] == m ? dag.b[i] : dag.a[i]);
    } else {
      push(dag.a[i]);
      push(dag.b[i]);
    }
    return args;
  };
  // Last instruction that reads each node as an argument (-1: none).
  std::vector<int> last_use(n_nodes, -1);
  for (int i = 0; i < n_nodes; ++i) {
    if (fused[i]) continue;
    for (int c : arguments(i)) {
      if (c >= 0) last_use[c] = i;
    }
  }
  // A root keeps its slot until its last reader; `pinned` marks roots not yet read for the
  // last time.
  std::vector<char> pinned(n_nodes, 0);
  for (int k = 0; k < n_nodes; ++k) pinned[k] = first_dest[k] >= 0;

  std::vector<int> slot(n_nodes, -1);
  std::unordered_map<std::uint64_t, int> constant_index;  // by bits: one entry per number
  std::vector<int> free_slots;
  int n_slots = 0;
  program_.reserve(order.size() + roots.size());
  for (int i = 0; i < n_nodes; ++i) {
    if (fused[i]) continue;
    const Node* n = order[i];
    Instruction ins{n->op, 0, 0, -1, -1, -1, -1, -1};
    bool arithmetic = false;
    if (op_info(n->op).kind == OpKind::symbol) {
      auto it = input_of.find(n);
      if (it == input_of.end()) {
        throw std::invalid_argument(
            "Function '" + name_ + "': an output depends on the " + symbol_kind(n->op) + " '" +
            n->name + "', which is not among its inputs (" + input_list(inputs) +
            "). Add the symbol to an input, or substitute a value for it before compiling.");
      }
      ins.a = it->second.first;
      ins.b = it->second.second;
    } else if (n->op == Op::constant) {
      const auto bits = std::bit_cast<std::uint64_t>(n->value);
      auto [it, added] = constant_index.emplace(bits, static_cast<int>(constants_.size()));
      if (added) constants_.push_back(n->value);
      ins.a = it->second;
    } else if (const int m = mul_of[i], m2 = mul2_of[i]; m2 >= 0) {
      arithmetic = true;
      ins.op = Op::dot2;
      ins.a = slot[dag.a[m]];
      ins.b = slot[dag.b[m]];
      ins.c = slot[dag.a[m2]];
      ins.d = slot[dag.b[m2]];
    } else if (m >= 0) {
      arithmetic = true;
      ins.op = Op::muladd;
      ins.a = slot[dag.a[m]];
      ins.b = slot[dag.b[m]];
      ins.c = slot[dag.a[i] == m ? dag.b[i] : dag.a[i]];
    } else {
      arithmetic = true;
      ins.a = slot[dag.a[i]];
      if (dag.b[i] >= 0) ins.b = slot[dag.b[i]];
    }
    // Arguments read for the last time free their slots before the result takes one.
    for (int c : arguments(i)) {
      if (c >= 0 && last_use[c] == i && !pinned[c]) free_slots.push_back(slot[c]);
    }
    // A result that only one output entry wants, and no instruction reads, is written there.
    const int d0 = first_dest[i];
    if (arithmetic && d0 >= 0 && next_dest[d0] < 0 && last_use[i] < 0 &&
        dest_entry[d0].first <= 0xFFFF) {
      ins.to_output = 1;
      ins.o = static_cast<std::uint16_t>(dest_entry[d0].first);
      ins.out = dest_entry[d0].second;
      program_.push_back(ins);
      continue;
    }
    if (free_slots.empty()) {
      ins.out = n_slots++;
    } else {
      ins.out = free_slots.back();
      free_slots.pop_back();
    }
    slot[i] = ins.out;
    program_.push_back(ins);
    for (int d = first_dest[i]; d >= 0; d = next_dest[d]) {
      program_.push_back({kOutput, 0, 0, ins.out, dest_entry[d].first, dest_entry[d].second});
    }
    // A value nobody reads later (a root, or an unused argument) gives its slot back now.
    if (last_use[i] < 0) {
      free_slots.push_back(ins.out);
    } else {
      // A root that is also an argument stays until its last reader, then is released.
      pinned[i] = 0;
    }
  }
  work_size_ = static_cast<std::size_t>(n_slots);
  work_.resize(work_size_);
}

int Function::input_index(const std::string& name) const {
  for (int i = 0; i < n_inputs(); ++i) {
    if (input_names_[i] == name) return i;
  }
  throw std::out_of_range("Function '" + name_ + "' has no input '" + name + "'");
}

int Function::output_index(const std::string& name) const {
  for (int i = 0; i < n_outputs(); ++i) {
    if (outputs_[i].name == name) return i;
  }
  throw std::out_of_range("Function '" + name_ + "' has no output '" + name + "'");
}

// The replay of detail::run_step (function.hpp): a jump per instruction to its op's case, whose
// value is the table's (op_value with the op a template argument, its switch folded away).
// Until the table served it, the frequent ops were written out here a second time, because
// op_value's run-time switch behind a `default:` made gradients 8-15% slower; the generated
// cases are as fast (issue 19: 12-14% fewer machine instructions per call than the written-out
// cases, same time within noise). Op::muladd and Op::dot2 round the products before the sum
// (separate statements: no contraction to a fused multiply-add, so the result is the unfused
// graph's, bit for bit).
void Function::eval(const double* const* inputs, double* const* outputs) const {
  double* w = work_.data();
  const double* c = constants_.data();
  for (const Instruction& ins : program_) detail::run_step<double>(ins, w, c, inputs, outputs);
}

std::vector<std::vector<double>> Function::operator()(
    const std::vector<std::vector<double>>& inputs) const {
  if (static_cast<int>(inputs.size()) != n_inputs()) {
    throw std::invalid_argument("Function '" + name_ + "' takes " + std::to_string(n_inputs()) +
                                " inputs, got " + std::to_string(inputs.size()));
  }
  std::vector<const double*> in;
  for (int i = 0; i < n_inputs(); ++i) {
    if (static_cast<int>(inputs[i].size()) != input_sizes_[i]) {
      throw std::invalid_argument("Function '" + name_ + "': input '" + input_names_[i] + "' has " +
                                  std::to_string(input_sizes_[i]) + " entries, got " +
                                  std::to_string(inputs[i].size()));
    }
    in.push_back(inputs[i].data());
  }
  std::vector<std::vector<double>> result(outputs_.size());
  std::vector<double*> out;
  for (std::size_t o = 0; o < outputs_.size(); ++o) {
    result[o].resize(outputs_[o].size);
    out.push_back(result[o].data());
  }
  eval(in.data(), out.data());
  return result;
}

namespace {

// An arithmetic instruction's right-hand side over work slots, by the op's notation: w1 + w2,
// -w1, sqrt(w1), muladd(w1, w2, w3).
void print_arithmetic(std::ostream& os, const OpInfo& info, const Instruction& ins) {
  const int operands[] = {ins.a, ins.b, ins.c, ins.d};
  switch (info.notation) {
    case Notation::infix:
    case Notation::infix_left:
    case Notation::infix_right:
      os << "w" << ins.a << info.symbol << "w" << ins.b;
      return;
    case Notation::prefix:
      os << info.symbol << "w" << ins.a;
      return;
    case Notation::call:
      os << info.name << "(";
      for (int k = 0; k < info.arity; ++k) os << (k ? ", w" : "w") << operands[k];
      os << ")";
      return;
    case Notation::atom:  // leaves and the output copy are not arithmetic
    case Notation::none:
      return;
  }
}

}  // namespace

void Function::print(std::ostream& os) const {
  os << "Function " << name_ << ": " << program_.size() << " instructions, " << work_size_
     << " work slots\n";
  for (const Instruction& ins : program_) {
    const OpInfo& info = op_info(ins.op);
    if (info.kind == OpKind::output) {
      os << "  " << outputs_[ins.a].name << "[" << ins.b << "] = w" << ins.out << "\n";
      continue;
    }
    os << "  ";
    if (ins.to_output) {
      os << outputs_[ins.o].name << "[" << ins.out << "] = ";
    } else {
      os << "w" << ins.out << " = ";
    }
    switch (info.kind) {
      case OpKind::constant:
        os << constants_[ins.a];
        break;
      case OpKind::symbol:
        os << input_names_[ins.a] << "[" << ins.b << "]";
        break;
      case OpKind::operation:
      case OpKind::fused:
        print_arithmetic(os, info, ins);
        break;
      case OpKind::output:  // printed above
        break;
    }
    os << "\n";
  }
}

}  // namespace isac::expr
