isac_add_library(isac_expr DEPS Eigen3::Eigen fmt::fmt Threads::Threads ${CMAKE_DL_LIBS})
