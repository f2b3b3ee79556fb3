isac_add_library(isac_expr DEPS isac_support Eigen3::Eigen fmt::fmt Threads::Threads ${CMAKE_DL_LIBS})
