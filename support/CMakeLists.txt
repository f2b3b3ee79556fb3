# The bottom layer: what every layer above may use and that knows nothing of optimisation:
# subprocesses (fork/exec with an argument vector), atomic files, the thread and process
# pools, printable text for messages.
isac_add_library(isac_support DEPS Threads::Threads)
