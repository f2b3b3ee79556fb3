#include "isac/expr/codegen.hpp"

#include <dlfcn.h>
#include <unistd.h>


#include <atomic>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "isac/support/subprocess.hpp"

namespace isac::expr {
namespace {

// A C expression with exactly the value v. Finite numbers (denormals, -0.0 and DBL_MAX
// included) print exactly as hexadecimal floating literals; C has no literal for an infinity or
// a NaN, so those are rebuilt from their bits (which also keeps a NaN's sign and payload).
std::string c_number(double v) {
  char buf[48];
  if (std::isfinite(v)) {
    std::snprintf(buf, sizeof buf, "%a", v);
  } else {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    std::snprintf(buf, sizeof buf, "isac_from_bits(0x%016" PRIx64 "ULL)", bits);
  }
  return buf;
}

}  // namespace

std::string generate_c(const Function& f, const std::string& symbol) {
  std::ostringstream c;
  c << "/* Generated from isac Function '" << f.name() << "': " << f.instructions().size()
    << " instructions. */\n#include <math.h>\n#include <stdint.h>\n#include <string.h>\n"
    << "static inline double isac_from_bits(uint64_t b) {\n"
    << "  double d;\n  memcpy(&d, &b, sizeof d);\n  return d;\n}\n"
    << "void " << symbol << "(const double* const* in, double* const* out) {\n";
  for (std::size_t s = 0; s < f.work_size(); ++s) c << "  double w" << s << ";\n";
  const auto w = [](int slot) {
    std::string name(1, 'w');  // (appending avoids a GCC 12 -Wrestrict false positive)
    name += std::to_string(slot);
    return name;
  };
  for (const Instruction& ins : f.instructions()) {
    const OpInfo& info = op_info(ins.op);
    std::string dst;  // where the result goes: a work slot, or an output entry
    if (ins.to_output) {
      const std::string o = "out[" + std::to_string(ins.o) + "]";
      dst = "if (" + o + ") " + o + "[" + std::to_string(ins.out) + "]";
    } else if (info.kind != OpKind::output) {
      dst = w(ins.out);
    }
    c << "  ";
    switch (info.kind) {
      case OpKind::constant:
        c << dst << " = " << c_number(f.constants()[ins.a]);
        break;
      case OpKind::symbol:
        c << dst << " = in[" << ins.a << "][" << ins.b << "]";
        break;
      case OpKind::output:
        c << "if (out[" << ins.a << "]) out[" << ins.a << "][" << ins.b << "] = " << w(ins.out);
        break;
      case OpKind::operation:
      case OpKind::fused: {
        // The table's C spelling with $a .. $d replaced by the operands' work slots. muladd and
        // dot2 round once per operation because JitFunction compiles with -ffp-contract=off.
        const int operands[] = {ins.a, ins.b, ins.c, ins.d};
        c << dst << " = ";
        for (const char* p = info.c_spelling; *p; ++p) {
          if (*p == '$') {
            c << w(operands[*++p - 'a']);
          } else {
            c << *p;
          }
        }
        break;
      }
    }
    c << ";\n";
  }
  c << "}\n";
  return c.str();
}

namespace {

// Splits on blanks: $CC ("ccache gcc") and the flags are word lists, never shell text.
std::vector<std::string> words(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::string join(const std::vector<std::string>& argv) {
  std::string s;
  for (const std::string& a : argv) s += (s.empty() ? "" : " ") + a;
  return s;
}

}  // namespace

JitFunction::JitFunction(const Function& f, const std::string& compiler_flags) : name_(f.name()) {
  static std::atomic<int> counter{0};
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() /
                       ("isac-jit-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  fs::create_directories(dir);
  const fs::path source = dir / "f.c", library = dir / "f.so";
  std::string error;
  {
    std::ofstream out(source);
    out << generate_c(f, "isac_jit_entry");
  }
  const char* cc = std::getenv("CC");
  std::vector<std::string> argv = words(cc && *cc ? cc : "cc");
  if (argv.empty()) argv.emplace_back("cc");
  for (std::string& w : words(compiler_flags)) argv.push_back(std::move(w));
  for (const char* w : {"-ffp-contract=off", "-shared", "-fPIC", "-o"}) argv.emplace_back(w);
  argv.push_back(library.string());
  argv.push_back(source.string());
  argv.emplace_back("-lm");
  // The one way the project starts a program (support/subprocess.hpp: an argument vector, no
  // shell, no inherited descriptors).
  const ProgramResult compiled = run_program(argv);
  if (!compiled.succeeded()) {
    error = "JitFunction '" + name_ + "': the C compiler failed (" + join(argv) + ", " +
            compiled.status_text() + "):\n" + compiled.stdout_text + compiled.stderr_text;
  } else {
    library_ = ::dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!library_) {
      error = "JitFunction '" + name_ + "': dlopen failed: " + ::dlerror();
    } else {
      fn_ = reinterpret_cast<Entry>(::dlsym(library_, "isac_jit_entry"));
      if (!fn_) error = "JitFunction '" + name_ + "': entry point missing";
    }
  }
  std::error_code ec;
  fs::remove_all(dir, ec);  // a loaded library stays mapped after its file is removed
  if (!error.empty()) {
    if (library_) ::dlclose(library_);
    throw std::runtime_error(error);
  }
}

JitFunction::~JitFunction() {
  if (library_) ::dlclose(library_);
}

}  // namespace isac::expr
