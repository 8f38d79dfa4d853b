# The virtual acquisition rig: synthetic luminaires, the planar and the cylindrical rig.
nearfield_library(simulator SOURCES src/luminaire.cpp src/headlight.cpp src/planar_rig.cpp src/cylindrical_rig.cpp src/lab_time.cpp)
target_link_libraries(nearfield_simulator PUBLIC nearfield::sdk PRIVATE OpenImageIO::OpenImageIO embree Threads::Threads)
# plugins/common: the private Embree device shared with the renderer (errors as exceptions).
target_include_directories(nearfield_simulator PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
