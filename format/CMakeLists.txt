nearfield_library(format SOURCES
    src/format_error.cpp
    src/checksum.cpp
    src/attributes.cpp
    src/streams.cpp
    src/mosaic.cpp
    src/nfl_io.cpp)
target_link_libraries(nearfield_format PUBLIC nearfield::core OpenEXR::OpenEXR)
