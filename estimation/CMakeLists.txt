# Estimation proper: range measurements, the MLE, missions (Algorithm 1), Monte Carlo and
# its statistics. The study drivers are the library in studies/.
isac_add_library(isac_estimation DEPS isac_design isac_problems)
add_subdirectory(studies)
