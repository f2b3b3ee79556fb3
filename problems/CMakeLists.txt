isac_add_library(isac_problems DEPS isac_expr PRIVATE_DEPS tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
