# The ISAC stage designers (direct, sca, sca+direct, multistart, the fleet's) and their
# caches: the layer that knows the UAV model and the generic solvers below it.
isac_add_library(isac_design DEPS isac_solvers isac_problems PRIVATE_DEPS fmt::fmt)
