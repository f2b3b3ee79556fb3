# Study drivers above estimation proper: sweeps and their shards, CRB-rate fronts, solver
# comparisons, and the result files they and the missions write.
isac_add_library(isac_studies DEPS isac_estimation)
