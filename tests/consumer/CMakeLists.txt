# A downstream renderer: proves that an installed nearfield is found by find_package and
# that its runtime component alone links and runs. scripts/test builds it twice: against the
# full install, and against a runtime-only install with OpenImageIO, JSON, Embree and GLM
# hidden (CMAKE_DISABLE_FIND_PACKAGE_*), as on a machine without them.
cmake_minimum_required(VERSION 3.20)
project(nearfield_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(nearfield CONFIG REQUIRED COMPONENTS runtime)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE nearfield::runtime)
