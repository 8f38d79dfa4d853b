# One helper for every library of the project: alias target, warnings, include
# directories for build and install trees, installation into the library's own export set
# (one package-config component per library: find_package(nearfield COMPONENTS runtime)
# loads only the runtime and what it links).
include(GNUInstallDirs)
set(NEARFIELD_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/nearfield)
set_property(GLOBAL PROPERTY NEARFIELD_COMPONENTS "")

# nearfield_library(NAME SOURCES ...): the library nearfield::NAME from the current folder.
# Its include/ is public and installed; its internal/ (if any) is visible to the libraries,
# tools and tests of this build only, and never installed.
function(nearfield_library name)
    cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
    add_library(nearfield_${name} ${ARG_SOURCES})
    add_library(nearfield::${name} ALIAS nearfield_${name})
    set_target_properties(nearfield_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME nearfield_${name})
    target_compile_options(nearfield_${name} PRIVATE -Wall -Wextra -Wpedantic)
    target_include_directories(nearfield_${name} PUBLIC
        $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/internal)
        target_include_directories(nearfield_${name} PUBLIC
            $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/internal>)
    endif()
    install(TARGETS nearfield_${name} EXPORT nearfield_${name}Targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(EXPORT nearfield_${name}Targets NAMESPACE nearfield:: DESTINATION ${NEARFIELD_CMAKE_DIR})
    install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    set_property(GLOBAL APPEND PROPERTY NEARFIELD_COMPONENTS ${name})
endfunction()

function(nearfield_warnings target)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()
