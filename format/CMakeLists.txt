nearfield_library(format SOURCES src/error.cpp)
target_link_libraries(nearfield_format PUBLIC OpenEXR::OpenEXR)
