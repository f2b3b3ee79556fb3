// run_in_processes: parallel tasks in forked worker processes.
//
// Why processes and not threads: Ipopt 3.11 with Debian's sequential MUMPS is not thread-safe
// (MUMPS keeps Fortran module state), so solves/ipopt_solver.cpp serialises every solve behind
// a global lock; threads would then only overlap the work around the solves. Worker processes
// each have their own Ipopt and MUMPS and use every core.
//
// Contract
//  - task(i) is called once for each i in [0, n_tasks) and returns a string (the task's
//    serialised result); the results come back in task order, whatever the worker count.
//  - n_workers <= 0 means one per core; n_workers == 1 (or n_tasks <= 1) runs in this process,
//    without forking. Tasks are handed out one at a time (dynamic load balance).
//  - Call from a process with no other running threads (fork copies only the calling thread).
//  - An exception in a task stops the pool: the workers are ended and a std::runtime_error
//    with the task's message is thrown. A worker that dies (signal) is reported the same way.
//  - A worker holds its own two pipe ends and nothing of the other workers' (it closes their
//    parent ends after the fork); all pipes are close-on-exec, so a program a task starts
//    inherits none of them.
//  - progress (may be null) advances once per finished task and finishes at the end.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "isac/support/parallel.hpp"

namespace isac {

std::vector<std::string> run_in_processes(int n_tasks, int n_workers,
                                          const std::function<std::string(int task)>& task,
                                          ProgressReporter* progress = nullptr);

}  // namespace isac
