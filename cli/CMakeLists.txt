# The command line is parsed by CLI11 (Debian's libcli11-dev, header-only).
find_package(CLI11 CONFIG REQUIRED)
add_executable(nearfield_cli main.cpp commands.cpp render.cpp common.cpp arguments.cpp progress_bar.cpp)
set_target_properties(nearfield_cli PROPERTIES OUTPUT_NAME nearfield)
target_link_libraries(nearfield_cli PRIVATE nearfield::converter nearfield::simulator nearfield::renderer nearfield::interchange
    nlohmann_json::nlohmann_json CLI11::CLI11)
nearfield_warnings(nearfield_cli)
target_compile_definitions(nearfield_cli PRIVATE NEARFIELD_VERSION="${PROJECT_VERSION}")
install(TARGETS nearfield_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# `pip install .`: the tool into the environment's bin/ (scikit-build-core's scripts folder).
if(SKBUILD)
    install(TARGETS nearfield_cli RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR} COMPONENT python)
endif()
