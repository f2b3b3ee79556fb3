# Out-of-tree consumer of the expression layer alone: find_package(isac COMPONENTS expr)
# must need Eigen and fmt only (no toml++, nlohmann-json or Ipopt). scripts/check_package.sh
# configures it with those packages made unfindable to prove it. Build with
#   cmake -S examples/consumer_expr -B <dir> -DCMAKE_PREFIX_PATH=<isac prefix>
cmake_minimum_required(VERSION 3.25)
project(isac_consumer_expr LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(isac REQUIRED COMPONENTS expr)

add_executable(consumer_expr main.cpp)
target_link_libraries(consumer_expr PRIVATE isac::isac_expr)
