# A downstream renderer: proves that an installed nearfield is found by find_package and
# that its runtime component alone links and runs. scripts/test builds it twice: against the
# full install, and against a runtime-only install with OpenImageIO, JSON, Embree and GLM
# hidden (CMAKE_DISABLE_FIND_PACKAGE_*), as on a machine without them.
cmake_minimum_required(VERSION 3.20)
project(nearfield_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
# The components asked for: `runtime` by default; "" names none (the package's "all built");
# scripts/test also asks for each other component alone. Every nearfield target found is linked, so a
# target whose links the package did not load fails at generation.
set(NEARFIELD_CONSUMER_COMPONENTS "runtime" CACHE STRING "components for find_package; empty: none named")
if(NEARFIELD_CONSUMER_COMPONENTS)
    find_package(nearfield CONFIG REQUIRED COMPONENTS ${NEARFIELD_CONSUMER_COMPONENTS})
else()
    find_package(nearfield CONFIG REQUIRED)
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE nearfield::runtime)
foreach(_c IN ITEMS converter interchange simulator renderer)
    if(TARGET nearfield::${_c})
        target_link_libraries(consumer PRIVATE nearfield::${_c})
    endif()
endforeach()
