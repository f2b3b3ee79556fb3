#include "expr/function.hpp"

#include "expr/graph.hpp"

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
  // Last instruction that reads each node as an argument (-1: none).
  std::vector<int> last_use(n_nodes, -1);
  for (int i = 0; i < n_nodes; ++i) {
    if (dag.a[i] >= 0) last_use[dag.a[i]] = i;
    if (dag.b[i] >= 0) last_use[dag.b[i]] = i;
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
    const Node* n = order[i];
    Instruction ins{n->op, -1, -1, -1};
    if (n->op == Op::variable || n->op == Op::parameter) {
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
    } else {
      ins.a = slot[dag.a[i]];
      if (dag.b[i] >= 0) ins.b = slot[dag.b[i]];
    }
    // Arguments read for the last time free their slots before the result takes one.
    const int ca = dag.a[i], cb = dag.b[i] != dag.a[i] ? dag.b[i] : -1;
    for (int c : {ca, cb}) {
      if (c >= 0 && last_use[c] == i && !pinned[c]) free_slots.push_back(slot[c]);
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
      program_.push_back({kOutput, ins.out, dest_entry[d].first, dest_entry[d].second});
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

// The most frequent operations are spelled out here rather than going through op_value (the
// table in ops.hpp, which computes the same): measured 8-15% faster gradients (grad/project /
// grad/hand 5.9 -> 6.4 at N = 80, 5.5 -> 6.5 at N = 400 without them). They must stay equal to
// the table's entries: the checker tests compare eval with AutoDiff replaying op_value.
void Function::eval(const double* const* inputs, double* const* outputs) const {
  using std::abs, std::cos, std::exp, std::log, std::sin, std::sqrt, std::tanh;
  double* w = work_.data();
  const double* c = constants_.data();
  for (const Instruction& ins : program_) {
    switch (ins.op) {
      case Op::constant:
        w[ins.out] = c[ins.a];
        break;
      case Op::variable:
      case Op::parameter:
        w[ins.out] = inputs[ins.a][ins.b];
        break;
      case kOutput:
        if (outputs[ins.a]) outputs[ins.a][ins.b] = w[ins.out];
        break;
      case Op::add:
        w[ins.out] = w[ins.a] + w[ins.b];
        break;
      case Op::sub:
        w[ins.out] = w[ins.a] - w[ins.b];
        break;
      case Op::mul:
        w[ins.out] = w[ins.a] * w[ins.b];
        break;
      case Op::div:
        w[ins.out] = w[ins.a] / w[ins.b];
        break;
      case Op::neg:
        w[ins.out] = -w[ins.a];
        break;
      case Op::square:
        w[ins.out] = w[ins.a] * w[ins.a];
        break;
      case Op::sqrt:
        w[ins.out] = sqrt(w[ins.a]);
        break;
      case Op::exp:
        w[ins.out] = exp(w[ins.a]);
        break;
      case Op::log:
        w[ins.out] = log(w[ins.a]);
        break;
      default:
        w[ins.out] = op_value<double>(ins.op, w[ins.a], ins.b < 0 ? 0.0 : w[ins.b]);
    }
  }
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

void Function::print(std::ostream& os) const {
  os << "Function " << name_ << ": " << program_.size() << " instructions, " << work_size_
     << " work slots\n";
  for (const Instruction& ins : program_) {
    if (ins.op == kOutput) {
      os << "  " << outputs_[ins.a].name << "[" << ins.b << "] = w" << ins.out << "\n";
      continue;
    }
    os << "  w" << ins.out << " = ";
    switch (ins.op) {
      case Op::constant:
        os << constants_[ins.a];
        break;
      case Op::variable:
      case Op::parameter:
        os << input_names_[ins.a] << "[" << ins.b << "]";
        break;
      case Op::add:
        os << "w" << ins.a << " + w" << ins.b;
        break;
      case Op::sub:
        os << "w" << ins.a << " - w" << ins.b;
        break;
      case Op::mul:
        os << "w" << ins.a << " * w" << ins.b;
        break;
      case Op::div:
        os << "w" << ins.a << " / w" << ins.b;
        break;
      case Op::neg:
        os << "-w" << ins.a;
        break;
      case Op::pow:
        os << "w" << ins.a << " ^ w" << ins.b;
        break;
      default:
        os << op_name(ins.op) << "(w" << ins.a << ")";
    }
    os << "\n";
  }
}

}  // namespace isac::expr
