isac_add_library(isac_problems
  DEPS isac_expr nlohmann_json::nlohmann_json
  PRIVATE_DEPS tomlplusplus::tomlplusplus fmt::fmt)
