#include "isac/expr/codegen.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace isac::expr {
namespace {

const char* c_function(Op op) {
  switch (op) {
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
      return "fabs";
    default:
      return nullptr;
  }
}

std::string c_number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%a", v);  // exact
  return buf;
}

}  // namespace

std::string generate_c(const Function& f, const std::string& symbol) {
  std::ostringstream c;
  c << "/* Generated from isac Function '" << f.name() << "': " << f.instructions().size()
    << " instructions. */\n#include <math.h>\n"
    << "void " << symbol << "(const double* const* in, double* const* out) {\n";
  for (std::size_t s = 0; s < f.work_size(); ++s) c << "  double w" << s << ";\n";
  const auto w = [](int slot) {
    std::string name(1, 'w');  // (appending avoids a GCC 12 -Wrestrict false positive)
    name += std::to_string(slot);
    return name;
  };
  for (const Instruction& ins : f.instructions()) {
    const std::string a = ins.a >= 0 ? w(ins.a) : "", b = ins.b >= 0 ? w(ins.b) : "";
    std::string dst;  // where the result goes: a work slot, or an output entry
    if (ins.to_output) {
      const std::string o = "out[" + std::to_string(ins.o) + "]";
      dst = "if (" + o + ") " + o + "[" + std::to_string(ins.out) + "]";
    } else if (ins.op != Op::output) {
      dst = w(ins.out);
    }
    c << "  ";
    switch (ins.op) {
      case Op::constant:
        c << dst << " = " << c_number(f.constants()[ins.a]);
        break;
      case Op::variable:
      case Op::parameter:
        c << dst << " = in[" << ins.a << "][" << ins.b << "]";
        break;
      case Op::output:
        c << "if (out[" << ins.a << "]) out[" << ins.a << "][" << ins.b << "] = " << w(ins.out);
        break;
      case Op::add:
        c << dst << " = " << a << " + " << b;
        break;
      case Op::sub:
        c << dst << " = " << a << " - " << b;
        break;
      case Op::mul:
        c << dst << " = " << a << " * " << b;
        break;
      case Op::muladd:  // one rounding each: JitFunction compiles with -ffp-contract=off
        c << dst << " = " << a << " * " << b << " + " << w(ins.c);
        break;
      case Op::dot2:
        c << dst << " = " << a << " * " << b << " + " << w(ins.c) << " * " << w(ins.d);
        break;
      case Op::div:
        c << dst << " = " << a << " / " << b;
        break;
      case Op::neg:
        c << dst << " = -" << a;
        break;
      case Op::square:
        c << dst << " = " << a << " * " << a;
        break;
      case Op::pow:
        c << dst << " = pow(" << a << ", " << b << ")";
        break;
      case Op::log2:  // as the table computes it (ops.hpp), so results are bit-equal
        c << dst << " = log(" << a << ") / " << c_number(M_LN2);
        break;
      case Op::sign:
        c << dst << " = (" << a << " > 0) - (" << a << " < 0)";
        break;
      default:
        c << dst << " = " << c_function(ins.op) << "(" << a << ")";
        break;
    }
    c << ";\n";
  }
  c << "}\n";
  return c.str();
}

namespace {

std::string run_and_capture(const std::string& cmd, int& status) {
  std::string text;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) {
    status = -1;
    return "cannot start: " + cmd;
  }
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) text += buf;
  status = ::pclose(p);
  return text;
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
  const std::string cmd = std::string(cc && *cc ? cc : "cc") + " " + compiler_flags +
                          " -ffp-contract=off -shared -fPIC -o '" + library.string() + "' '" +
                          source.string() + "' -lm";
  int status = 0;
  const std::string log = run_and_capture(cmd, status);
  if (status != 0) {
    error = "JitFunction '" + name_ + "': the C compiler failed (" + cmd + "):\n" + log;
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
