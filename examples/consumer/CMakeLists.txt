# Out-of-tree consumer of an installed isac: checks that find_package(isac) and
# the exported targets work. Build with
#   cmake -S examples/consumer -B <dir> -DCMAKE_PREFIX_PATH=<isac prefix>
cmake_minimum_required(VERSION 3.25)
project(isac_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(isac REQUIRED)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE isac::isac_solvers)
