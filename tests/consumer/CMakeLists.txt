# A downstream project: proves that an installed nearfield is found by find_package and
# that nearfield::sdk links and runs.
cmake_minimum_required(VERSION 3.20)
project(nearfield_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(nearfield CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE nearfield::sdk)
