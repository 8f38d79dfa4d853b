# One helper for every library of the project: alias target, warnings, include
# directories for build and install trees, installation into the exported set.
include(GNUInstallDirs)
set(NEARFIELD_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/nearfield)

function(nearfield_library name)
    cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
    add_library(nearfield_${name} ${ARG_SOURCES})
    add_library(nearfield::${name} ALIAS nearfield_${name})
    set_target_properties(nearfield_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME nearfield_${name})
    target_compile_options(nearfield_${name} PRIVATE -Wall -Wextra -Wpedantic)
    target_include_directories(nearfield_${name} PUBLIC
        $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    install(TARGETS nearfield_${name} EXPORT nearfieldTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

function(nearfield_warnings target)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()
