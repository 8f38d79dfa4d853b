# The virtual acquisition rig: synthetic luminaires and the planar rig.
nearfield_library(simulator SOURCES src/luminaire.cpp src/headlight.cpp src/planar_rig.cpp)
target_link_libraries(nearfield_simulator PUBLIC nearfield::sdk PRIVATE OpenImageIO::OpenImageIO embree Threads::Threads)
