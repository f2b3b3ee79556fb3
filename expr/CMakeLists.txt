isac_add_library(isac_expr DEPS isac_support Eigen3::Eigen fmt::fmt Threads::Threads ${CMAKE_DL_LIBS})
# Every switch over Op (and OpKind, Notation) lists every enumerator and has no `default:`, so
# an op added to the table (expr/ops.hpp) and missing from a dispatch does not compile.
# -Werror=switch-enum also refuses a `default:` that would hide a missing case.
target_compile_options(isac_expr PRIVATE -Werror=switch -Werror=switch-enum)
