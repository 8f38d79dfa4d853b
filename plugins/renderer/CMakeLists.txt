# The Embree photon-mapping sample renderer: glTF scenes, photon tracing, density estimation.
find_package(glm CONFIG REQUIRED)
nearfield_library(renderer SOURCES src/scene.cpp src/photon_map.cpp src/camera_view.cpp src/direct_light.cpp
                  src/wall_render.cpp)
target_include_directories(nearfield_renderer PRIVATE /usr/include/stb ${CMAKE_CURRENT_SOURCE_DIR}/../common)
# GLM is header-only and private: a consumer of the installed renderer does not need it.
target_link_libraries(nearfield_renderer PUBLIC nearfield::runtime PRIVATE embree $<BUILD_INTERFACE:glm::glm>)
