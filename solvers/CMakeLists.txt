isac_add_library(isac_solvers DEPS isac_problems PRIVATE_DEPS PkgConfig::IPOPT)
