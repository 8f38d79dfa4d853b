nearfield_library(sdk SOURCES
    src/bspline.cpp
    src/banded_cholesky.cpp
    src/gram.cpp
    src/dual.cpp
    src/ndarray.cpp
    src/geometry.cpp
    src/overlap.cpp)
target_link_libraries(nearfield_sdk PUBLIC nearfield::format)
