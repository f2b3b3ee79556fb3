// Code generation: a compiled Function as straight-line C, built into a shared library at run
// time and called through a function pointer (what CasADi calls "jit").
//
// The interpreter (Function::eval) pays a dispatch per instruction, about 1.7 ns here, where
// hand-written code pays a fraction of a nanosecond per flop (docs/PERFORMANCE.md). Generated
// code removes the dispatch: every work slot becomes a local variable, and the C compiler
// allocates registers and schedules.
//
// Contract
//  - `generate_c(f, symbol)` returns C99 source defining
//        void <symbol>(const double* const* inputs, double* const* outputs);
//    with the layout of Function::eval (an output pointer may be null).
//  - `JitFunction(f)` writes that source to a temporary folder, compiles it with the system C
//    compiler (`cc`, or $CC) at -O2 into a shared library and loads it. The compiler runs from
//    an argument vector, never through a shell: $CC and `compiler_flags` are split on blanks
//    into words, which are passed as they are (no quoting, no expansion). Construction throws
//    std::runtime_error, with the compiler's message, when any step fails; the temporary files
//    are removed either way. Compilation takes from milliseconds to seconds (large Hessians):
//    use it for functions evaluated many times.
//  - Every constant is reproduced bit for bit, infinities and NaNs included (C has no literal
//    for them: they are rebuilt from their bits).
//  - A JitFunction is immutable after construction and thread-safe to call.
#pragma once

#include <memory>
#include <string>

#include "isac/expr/function.hpp"

namespace isac::expr {

std::string generate_c(const Function& f, const std::string& symbol);

class JitFunction {
 public:
  explicit JitFunction(const Function& f, const std::string& compiler_flags = "-O2");
  ~JitFunction();
  JitFunction(const JitFunction&) = delete;
  JitFunction& operator=(const JitFunction&) = delete;

  void eval(const double* const* inputs, double* const* outputs) const { fn_(inputs, outputs); }
  const std::string& name() const { return name_; }

 private:
  using Entry = void (*)(const double* const*, double* const*);
  std::string name_;
  void* library_ = nullptr;
  Entry fn_ = nullptr;
};

}  // namespace isac::expr
