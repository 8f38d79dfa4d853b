# The runtime a renderer links: the B-spline basis and its projections, evaluation,
# irradiance, sampling and the light-source interface, the far field, wall maps in memory.
# Needs only the format (OpenEXR): no OpenImageIO, no JSON, no Embree.
nearfield_library(runtime SOURCES
    src/bspline.cpp
    src/banded_cholesky.cpp
    src/gram.cpp
    src/dual.cpp
    src/ndarray.cpp
    src/geometry.cpp
    src/camera.cpp
    src/overlap.cpp
    src/light_field.cpp
    src/wall_map.cpp
    src/transform.cpp
    src/refinement.cpp
    src/nonnegative.cpp
    src/ray_projection.cpp
    src/emission.cpp
    src/light_source.cpp
    src/li_cache.cpp
    src/far_field.cpp
    src/quadrature.cpp)
target_compile_definitions(nearfield_runtime PRIVATE NEARFIELD_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(nearfield_runtime PUBLIC nearfield::format nearfield::core)
