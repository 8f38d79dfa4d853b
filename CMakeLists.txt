cmake_minimum_required(VERSION 3.20)
project(nearfield VERSION 0.1.0 LANGUAGES CXX)

# Release with debug info unless the caller chose otherwise.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(NEARFIELD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(NEARFIELD_BUILD_TESTS "Build the Catch2 test suite" ON)
option(NEARFIELD_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(NEARFIELD_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)
option(NEARFIELD_TSAN "Build with ThreadSanitizer (scripts/test --tsan runs the [threads] tests)" OFF)
# Only the libraries a renderer links (core, format, runtime): needs OpenEXR alone, none of
# OpenImageIO, JSON, Embree, GLM, Catch2 or Python (scripts/test builds a consumer this way).
option(NEARFIELD_RUNTIME_ONLY "Build only the core, format and runtime libraries" OFF)

include(cmake/NearfieldHelpers.cmake)

if(NEARFIELD_FUZZ)
    # ASan+UBSan everywhere; libFuzzer's coverage instrumentation only on the readers of
    # outside data (below, after the targets exist) and the harnesses, whose main libFuzzer
    # gives. Coverage on every library (counters and comparison traces in every loop) made
    # the test suite in this build 1.6x slower (ctest 455 s against the numbers in
    # scripts/test's note) for no coverage the harnesses use.
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined)
endif()

if(NEARFIELD_TSAN)
    add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
    add_link_options(-fsanitize=thread)
endif()

if(NEARFIELD_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    add_link_options(-fsanitize=address,undefined)
endif()

# The folders in the order of the data flow: core -> format -> runtime -> converter ->
# plugins (simulator, interchange, renderer) -> the tool and the bindings.
find_package(Threads REQUIRED)
find_package(OpenEXR 3 CONFIG REQUIRED)
add_subdirectory(sdk/core)
add_subdirectory(format)
add_subdirectory(sdk/runtime)
if(NEARFIELD_RUNTIME_ONLY)
    set(NEARFIELD_BUILD_TESTS OFF)
    set(NEARFIELD_BUILD_BENCH OFF)
else()
    find_package(nlohmann_json 3 CONFIG REQUIRED)
    find_package(OpenImageIO CONFIG REQUIRED)
    find_package(embree 3 CONFIG REQUIRED)
    add_subdirectory(sdk/converter)
    add_subdirectory(plugins)
    add_subdirectory(cli)
    # Python bindings (not under the sanitizers: the interpreter is not instrumented).
    option(NEARFIELD_BUILD_PYTHON "Build the Python bindings in python/" ON)
    if(NEARFIELD_BUILD_PYTHON AND NOT NEARFIELD_SANITIZE AND NOT NEARFIELD_FUZZ)
        add_subdirectory(python)
    endif()
endif()

if(NEARFIELD_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(NEARFIELD_FUZZ)
    add_subdirectory(tests/fuzz)
    # The sources the harnesses fuzz: the .nfl reader (all of format/), the manifest and
    # its file checks, the interchange readers, the glTF scene reader.
    set(fuzz_coverage COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
    file(GLOB format_sources ${PROJECT_SOURCE_DIR}/format/src/*.cpp)
    set_source_files_properties(${format_sources} TARGET_DIRECTORY nearfield_format PROPERTIES ${fuzz_coverage})
    set_source_files_properties(sdk/converter/src/manifest.cpp
        TARGET_DIRECTORY nearfield_converter PROPERTIES ${fuzz_coverage})
    set_source_files_properties(sdk/core/src/input_file.cpp sdk/core/src/text_file.cpp
        TARGET_DIRECTORY nearfield_core PROPERTIES ${fuzz_coverage})
    set_source_files_properties(plugins/interchange/src/ies.cpp plugins/interchange/src/eulumdat.cpp plugins/interchange/src/tm25.cpp
        TARGET_DIRECTORY nearfield_interchange PROPERTIES ${fuzz_coverage})
    set_source_files_properties(plugins/renderer/src/scene.cpp TARGET_DIRECTORY nearfield_renderer PROPERTIES ${fuzz_coverage})
endif()
if(NEARFIELD_BUILD_BENCH)
    add_subdirectory(bench)
endif()

# Package config so that other projects can find_package(nearfield CONFIG [COMPONENTS ...]):
# each component (one per library) loads its own targets and finds only its dependencies.
get_property(NEARFIELD_COMPONENTS GLOBAL PROPERTY NEARFIELD_COMPONENTS)
# Each component's nearfield:: links, read from its target (the names target_link_libraries
# was given, $<LINK_ONLY:...> of a static library's private links included) into the
# config's _nearfield_links_<component> lines: the package config follows the CMakeLists.
set(NEARFIELD_COMPONENT_LINKS "")
foreach(_c IN LISTS NEARFIELD_COMPONENTS)
    get_target_property(_links nearfield_${_c} INTERFACE_LINK_LIBRARIES)
    set(_deps "")
    foreach(_l IN LISTS _links)
        if(_l MATCHES "nearfield::([a-z_]+)" AND NOT CMAKE_MATCH_1 IN_LIST _deps)
            list(APPEND _deps ${CMAKE_MATCH_1})
        endif()
    endforeach()
    string(APPEND NEARFIELD_COMPONENT_LINKS "set(_nearfield_links_${_c} \"${_deps}\")\n")
endforeach()
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/nearfieldConfig.cmake.in
    ${PROJECT_BINARY_DIR}/nearfieldConfig.cmake
    INSTALL_DESTINATION ${NEARFIELD_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/nearfieldConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/nearfieldConfig.cmake
              ${PROJECT_BINARY_DIR}/nearfieldConfigVersion.cmake
        DESTINATION ${NEARFIELD_CMAKE_DIR})
