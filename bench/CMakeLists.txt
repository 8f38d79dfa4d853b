# Benchmarks: never part of ctest's default run. Each prints a table; scripts/bench runs all.
add_executable(bench_dual bench_dual.cpp)
target_link_libraries(bench_dual PRIVATE nearfield::runtime)
nearfield_warnings(bench_dual)

add_executable(bench_format bench_format.cpp)
target_link_libraries(bench_format PRIVATE nearfield::format)
nearfield_warnings(bench_format)

add_executable(bench_convert bench_convert.cpp)
target_link_libraries(bench_convert PRIVATE nearfield::simulator OpenImageIO::OpenImageIO OpenEXR::OpenEXR Threads::Threads)
nearfield_warnings(bench_convert)

add_executable(bench_runtime bench_runtime.cpp)
target_link_libraries(bench_runtime PRIVATE nearfield::runtime)
nearfield_warnings(bench_runtime)

add_executable(bench_renderer bench_renderer.cpp)
target_link_libraries(bench_renderer PRIVATE nearfield::renderer nearfield::simulator)
target_compile_definitions(bench_renderer PRIVATE NEARFIELD_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    NEARFIELD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
nearfield_warnings(bench_renderer)

add_executable(bench_cylinder bench_cylinder.cpp)
target_link_libraries(bench_cylinder PRIVATE nearfield::simulator nearfield::runtime)
nearfield_warnings(bench_cylinder)

add_executable(bench_far_field bench_far_field.cpp)
target_link_libraries(bench_far_field PRIVATE nearfield::simulator)
nearfield_warnings(bench_far_field)

add_executable(bench_light_source bench_light_source.cpp)
target_link_libraries(bench_light_source PRIVATE nearfield::simulator nearfield::runtime)
nearfield_warnings(bench_light_source)
