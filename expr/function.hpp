// Function: a list of expressions compiled once into a flat instruction list, replayed often.
//
// Contract
//  - Inputs are named vectors of symbols (say "x" the decision variables, "p" the
//    parameters); outputs are named vectors of expressions, dense or with a sparsity pattern
//    (then the output holds the values of the structural nonzeros, in pattern order).
//  - Every symbol an output depends on must be an input: otherwise construction throws
//    std::invalid_argument naming the symbol and the function, and how to fix it.
//  - Compilation sorts the graph once (topologically, iteratively) and assigns work slots with
//    reuse; `eval` then replays the instructions without allocating.
//  - `eval` uses the Function's own work vector: one Function must not be evaluated from two
//    threads at once. Copies are independent (copy one per thread).
//  - `eval_generic` replays the same instructions with another scalar type (for example
//    Eigen's AutoDiffScalar, which the derivative checker uses).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "isac/expr/derivatives.hpp"
#include "isac/expr/expr.hpp"

namespace isac::expr {

struct FunctionInput {
  std::string name;
  std::vector<Expr> symbols;
};

struct FunctionOutput {
  std::string name;
  std::vector<Expr> values;  // dense: all entries; sparse: the nonzeros in pattern order
  int n_rows = 0;            // dense vectors: values.size() x 1
  int n_cols = 1;
  bool sparse = false;
  std::vector<int> rows, cols;  // the pattern when sparse (0-based)

  static FunctionOutput dense(std::string name, std::vector<Expr> values);
  static FunctionOutput scalar(std::string name, const Expr& value);
  static FunctionOutput sparse_matrix(std::string name, const SparseExpr& m);
};

// One step of the program (24 bytes): w[out] = op(w[a], w[b]). For Op::constant,
// w[out] = constants()[a]; for Op::variable / Op::parameter (an input load),
// w[out] = inputs[a][b]; for Op::muladd, w[out] = w[a] * w[b] + w[c], and for Op::dot2,
// w[out] = w[a] * w[b] + w[c] * w[d] (the products rounded, then the sum: what the graph's
// add(mul(a, b), c) and add(mul(a, b), mul(c, d)) compute, bit for bit); for kOutput,
// outputs[a][b] = w[out] (the copy follows the instruction that computed the value, so its
// work slot can be reused at once).
// `to_output` = 1 (arithmetic only): the result goes to outputs[o][out] instead of w[out] (an
// output value that no later instruction reads, wanted by one output entry: no copy).
struct Instruction {
  Op op;
  std::uint8_t to_output = 0;
  std::uint16_t o = 0;
  std::int32_t out;
  std::int32_t a;
  std::int32_t b;
  std::int32_t c = -1;
  std::int32_t d = -1;
};
constexpr Op kOutput = Op::output;

class Function {
 public:
  Function() = default;
  Function(std::string name, std::vector<FunctionInput> inputs,
           std::vector<FunctionOutput> outputs);

  const std::string& name() const { return name_; }
  int n_inputs() const { return static_cast<int>(input_names_.size()); }
  int n_outputs() const { return static_cast<int>(outputs_.size()); }
  int input_size(int i) const { return input_sizes_[i]; }
  int output_size(int i) const { return static_cast<int>(outputs_[i].size); }  // values held
  const std::string& input_name(int i) const { return input_names_[i]; }
  const std::string& output_name(int i) const { return outputs_[i].name; }
  int input_index(const std::string& name) const;   // throws std::out_of_range if absent
  int output_index(const std::string& name) const;  // throws std::out_of_range if absent
  // The pattern of a sparse output (rows, cols, shape); for a dense one rows/cols are empty.
  bool output_is_sparse(int i) const { return outputs_[i].sparse; }
  const std::vector<int>& output_rows(int i) const { return outputs_[i].rows; }
  const std::vector<int>& output_cols(int i) const { return outputs_[i].cols; }
  int output_n_rows(int i) const { return outputs_[i].n_rows; }
  int output_n_cols(int i) const { return outputs_[i].n_cols; }

  // inputs[i] points to input_size(i) numbers, outputs[i] to output_size(i) numbers; an
  // output pointer may be null (not wanted). No allocation.
  void eval(const double* const* inputs, double* const* outputs) const;
  // Convenience, allocating: one vector per input, returns one vector per output.
  std::vector<std::vector<double>> operator()(const std::vector<std::vector<double>>& inputs) const;

  template <class T>
  void eval_generic(const T* const* inputs, T* const* outputs, std::vector<T>& work) const;

  const std::vector<Instruction>& instructions() const { return program_; }
  const std::vector<double>& constants() const { return constants_; }
  std::size_t work_size() const { return work_size_; }
  // The instruction list, one line each ("w3 = w1 * w2"), and the output copies.
  void print(std::ostream& os) const;

 private:
  struct OutputInfo {
    std::string name;
    std::size_t size = 0;
    bool sparse = false;
    int n_rows = 0, n_cols = 1;
    std::vector<int> rows, cols;
  };
  std::string name_;
  std::vector<std::string> input_names_;
  std::vector<int> input_sizes_;
  std::vector<OutputInfo> outputs_;
  std::vector<Instruction> program_;
  std::vector<double> constants_;
  std::size_t work_size_ = 0;
  mutable std::vector<double> work_;
};

namespace detail {

// One instruction, its op known at compile time: what Function::eval (T = double) and
// eval_generic replay for every op. Arithmetic takes its value from the table (op_value), reading
// only the operands the op has.
template <class T, Op op, bool to_output>
inline void step(const Instruction& ins, T* w, const double* constants, const T* const* inputs,
                 T* const* outputs) {
  constexpr OpInfo info = op_info(op);
  if constexpr (info.kind == OpKind::constant) {
    w[ins.out] = T(constants[ins.a]);
  } else if constexpr (info.kind == OpKind::symbol) {
    w[ins.out] = inputs[ins.a][ins.b];
  } else if constexpr (info.kind == OpKind::output) {
    if (outputs[ins.a]) outputs[ins.a][ins.b] = w[ins.out];
  } else {
    static_assert(info.arity >= 1 && info.arity <= 4);
    const T& a = w[ins.a];
    const T& b = info.arity >= 2 ? w[ins.b] : a;
    const T& c = info.arity >= 3 ? w[ins.c] : a;
    const T& d = info.arity >= 4 ? w[ins.d] : a;
    const T value = op_value<T>(op, a, b, c, d);
    if constexpr (to_output) {
      if (T* o = outputs[ins.o]) o[ins.out] = value;
    } else {
      w[ins.out] = value;
    }
  }
}

// The dispatch key of an instruction: its op, and whether it writes to an output.
constexpr unsigned step_key(Op op, bool to_output) {
  return static_cast<unsigned>(op) | (to_output ? 0x80u : 0u);
}
static_assert(kOpCount <= 0x80, "step_key keeps the op in 7 bits");

// Runs one instruction: one jump, to step<T, op, to_output>, with the cases expanded from the
// list of ops (ISAC_EXPR_OPS), so that no op is spelled out here.
template <class T>
inline void run_step(const Instruction& ins, T* w, const double* constants, const T* const* inputs,
                     T* const* outputs) {
  switch (step_key(ins.op, ins.to_output != 0)) {
#define ISAC_EXPR_STEP_CASES(name, ...)                           \
  case step_key(Op::name, false):                                 \
    step<T, Op::name, false>(ins, w, constants, inputs, outputs); \
    return;                                                       \
  case step_key(Op::name, true):                                  \
    step<T, Op::name, true>(ins, w, constants, inputs, outputs);  \
    return;
    ISAC_EXPR_OPS(ISAC_EXPR_STEP_CASES)
#undef ISAC_EXPR_STEP_CASES
  }
}

}  // namespace detail

template <class T>
void Function::eval_generic(const T* const* inputs, T* const* outputs, std::vector<T>& work) const {
  work.resize(work_size_);
  T* w = work.data();
  const double* c = constants_.data();
  for (const Instruction& ins : program_) detail::run_step<T>(ins, w, c, inputs, outputs);
}

}  // namespace isac::expr
