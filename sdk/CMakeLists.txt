nearfield_library(sdk SOURCES
    src/bspline.cpp
    src/banded_cholesky.cpp
    src/gram.cpp
    src/dual.cpp
    src/ndarray.cpp
    src/geometry.cpp
    src/overlap.cpp
    src/light_field.cpp
    src/manifest.cpp
    src/wall_map.cpp
    src/text_file.cpp
    src/atomic_file.cpp
    src/input_file.cpp
    src/utc_time.cpp
    src/transform.cpp
    src/progress.cpp
    src/refinement.cpp
    src/nonnegative.cpp
    src/converter.cpp
    src/ray_projection.cpp
    src/emission.cpp
    src/light_source.cpp
    src/far_field.cpp
    src/luminance_image.cpp
    src/quadrature.cpp
    src/parallel.cpp)
target_compile_definitions(nearfield_sdk PRIVATE NEARFIELD_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(nearfield_sdk PUBLIC nearfield::format PRIVATE OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json Threads::Threads)
