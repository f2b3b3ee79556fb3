#include "expr/function.hpp"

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
    if (out.sparse && (out.rows.size() != out.values.size() || out.cols.size() != out.values.size())) {
      throw std::invalid_argument("Function '" + name_ + "': output '" + out.name +
                                  "' has a pattern that does not match its values");
    }
    roots.insert(roots.end(), out.values.begin(), out.values.end());
    outputs_.push_back({out.name, out.values.size(), out.sparse, out.n_rows, out.n_cols, out.rows,
                        out.cols});
  }
  const std::vector<const Node*> order = topological_order(roots);

  // Last instruction that reads each node; outputs stay live to the end.
  std::unordered_map<const Node*, int> position, last_use;
  for (int i = 0; i < static_cast<int>(order.size()); ++i) {
    position[order[i]] = i;
    for (const Node* c : {order[i]->a, order[i]->b}) {
      if (c) last_use[c] = i;
    }
  }
  const int end = static_cast<int>(order.size());
  for (const Expr& r : roots) last_use[r.node()] = end;

  std::unordered_map<const Node*, int> slot;
  std::vector<int> free_slots;
  int n_slots = 0;
  program_.reserve(order.size());
  for (int i = 0; i < end; ++i) {
    const Node* n = order[i];
    Instruction ins{n->op, -1, -1, -1, 0.0};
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
      ins.value = n->value;
    } else {
      ins.a = slot.at(n->a);
      if (n->b) ins.b = slot.at(n->b);
    }
    // Arguments read for the last time free their slots before the result takes one.
    for (const Node* c : {n->a, n->b != n->a ? n->b : nullptr}) {
      if (c && last_use[c] == i) free_slots.push_back(slot[c]);
    }
    if (free_slots.empty()) {
      ins.out = n_slots++;
    } else {
      ins.out = free_slots.back();
      free_slots.pop_back();
    }
    slot[n] = ins.out;
    if (!last_use.count(n)) free_slots.push_back(ins.out);  // never read (cannot happen for roots)
    program_.push_back(ins);
  }
  for (int o = 0, k = 0; o < static_cast<int>(outputs.size()); ++o) {
    for (int e = 0; e < static_cast<int>(outputs[o].values.size()); ++e, ++k) {
      copies_.push_back({o, e, slot.at(roots[k].node())});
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

void Function::eval(const double* const* inputs, double* const* outputs) const {
  double* w = work_.data();
  for (const Instruction& ins : program_) {
    switch (ins.op) {
      case Op::constant: w[ins.out] = ins.value; break;
      case Op::variable:
      case Op::parameter: w[ins.out] = inputs[ins.a][ins.b]; break;
      case Op::add: w[ins.out] = w[ins.a] + w[ins.b]; break;
      case Op::sub: w[ins.out] = w[ins.a] - w[ins.b]; break;
      case Op::mul: w[ins.out] = w[ins.a] * w[ins.b]; break;
      case Op::div: w[ins.out] = w[ins.a] / w[ins.b]; break;
      case Op::neg: w[ins.out] = -w[ins.a]; break;
      case Op::square: w[ins.out] = w[ins.a] * w[ins.a]; break;
      default: w[ins.out] = op_value<double>(ins.op, w[ins.a], ins.b < 0 ? 0.0 : w[ins.b]);
    }
  }
  for (const OutputCopy& c : copies_) {
    if (outputs[c.output]) outputs[c.output][c.element] = w[c.slot];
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
      throw std::invalid_argument("Function '" + name_ + "': input '" + input_names_[i] +
                                  "' has " + std::to_string(input_sizes_[i]) + " entries, got " +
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
    os << "  w" << ins.out << " = ";
    switch (ins.op) {
      case Op::constant: os << ins.value; break;
      case Op::variable:
      case Op::parameter: os << input_names_[ins.a] << "[" << ins.b << "]"; break;
      case Op::add: os << "w" << ins.a << " + w" << ins.b; break;
      case Op::sub: os << "w" << ins.a << " - w" << ins.b; break;
      case Op::mul: os << "w" << ins.a << " * w" << ins.b; break;
      case Op::div: os << "w" << ins.a << " / w" << ins.b; break;
      case Op::neg: os << "-w" << ins.a; break;
      case Op::pow: os << "w" << ins.a << " ^ w" << ins.b; break;
      default: os << op_name(ins.op) << "(w" << ins.a << ")";
    }
    os << "\n";
  }
  for (const OutputCopy& c : copies_) {
    os << "  " << outputs_[c.output].name << "[" << c.element << "] = w" << c.slot << "\n";
  }
}

}  // namespace isac::expr
