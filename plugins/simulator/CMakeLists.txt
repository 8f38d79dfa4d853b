# The virtual acquisition rig: synthetic luminaires and measured ray sets, their ground
# truth, the planar and the cylindrical rig. Writes acquisitions (images and a manifest)
# through the converter; reads ray files through interchange.
nearfield_library(simulator SOURCES src/luminaire.cpp src/luminaire_factory.cpp src/ground_truth.cpp
    src/headlight.cpp src/planar_rig.cpp src/cylindrical_rig.cpp src/rig_knobs.cpp src/lab_time.cpp)
target_link_libraries(nearfield_simulator PUBLIC nearfield::converter nearfield::interchange
    PRIVATE OpenImageIO::OpenImageIO embree)
# plugins/common: the private Embree device shared with the renderer (errors as exceptions).
target_include_directories(nearfield_simulator PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
