# The converter: acquisition manifests (JSON), filtered HDR images to coefficients, and
# the images the SDK writes (wall maps, luminance images) through OpenImageIO.
nearfield_library(converter SOURCES
    src/manifest.cpp
    src/converter.cpp
    src/image_file.cpp
    src/wall_image.cpp
    src/luminance_image.cpp)
target_compile_definitions(nearfield_converter PRIVATE NEARFIELD_VERSION_STRING="${PROJECT_VERSION}")
# JSON is header-only and private: a consumer of the installed converter does not need it.
target_link_libraries(nearfield_converter PUBLIC nearfield::runtime
    PRIVATE OpenImageIO::OpenImageIO $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
