// run_program: run another program with an argument vector, never through a shell.
//
// Why: a user-supplied string (an output path, a key read from a shard) that reaches a shell or
// is pasted into a command line can run commands. Every external program the project starts
// (gnuplot for the plots) goes through this one function, which hands the arguments to
// posix_spawnp unchanged, so no character of them is ever interpreted.
//
// Contract
//  - argv[0] is the program, looked up in PATH as execvp does (this process's PATH, not one given
//    in `environment`); argv[1..] are its arguments.
//  - The child's environment is this process's, with each "NAME=value" of `environment` set in
//    it (replacing an inherited NAME): variables reach the child as data, never as shell words.
//    Throws std::invalid_argument for an entry without a name or without '='.
//  - The child gets: `stdin_text` on its standard input (then end of file), its standard output
//    captured into `stdout_text` and its standard error into `stderr_text` (or, with
//    `stderr_to_stdout`, into `stdout_text` too, interleaved as written, as `2>&1` would; each up
//    to `capture_limit_bytes`; more is read and dropped, and `*_truncated` set), the working folder
//    `cwd` (empty: this process's), no other file descriptor of this process (every fd
//    >= 3 is closed in the child, so it cannot hold a worker's pipe open), and the default
//    disposition of SIGPIPE and SIGXFSZ.
//  - `timeout_s` > 0: a child still running after that many seconds is killed (SIGKILL) and
//    `timed_out` is set. 0 waits for as long as it takes.
//  - Never throws for the child's behaviour: a program that cannot be started (not found, not
//    executable) gives started = false and `error` says why. Throws std::invalid_argument for an
//    empty argv and std::runtime_error when this process cannot make a pipe.
//  - Thread-safe as long as no other thread changes SIGPIPE's disposition: SIGPIPE is blocked in
//    the calling thread while the child's input is written, so a child that exits without
//    reading its input gives an error, not a dead parent.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace isac {

struct ProgramOptions {
  std::string stdin_text;  // written to the child's standard input, which is then closed
  std::string cwd;         // working folder of the child; empty: inherited
  double timeout_s = 0.0;  // > 0: kill the child after this many seconds
  std::size_t capture_limit_bytes = std::size_t{256} << 20;  // per stream
  std::vector<std::string> environment;  // "NAME=value" set in the child's environment
  bool stderr_to_stdout = false;         // the child's stderr joins stdout_text, in order
};

struct ProgramResult {
  bool started = false;    // the program was found and executed
  int exit_code = -1;      // its exit status when it exited normally, else -1
  int signal = 0;          // the signal that ended it, else 0
  bool timed_out = false;  // killed after options.timeout_s
  std::string stdout_text;
  std::string stderr_text;
  bool stdout_truncated = false;
  bool stderr_truncated = false;
  std::string error;       // why it could not be started (started == false)
  double timeout_s = 0.0;  // options.timeout_s, for status_text

  bool succeeded() const { return started && !timed_out && signal == 0 && exit_code == 0; }
  // "exit status 0", "exit status 1", "killed by signal 11 (Segmentation fault)",
  // "timed out after 60 s", or `error`.
  std::string status_text() const;
};

ProgramResult run_program(const std::vector<std::string>& argv, const ProgramOptions& options = {});

}  // namespace isac
