# The Mitsuba 3 emitter for the scalar variants in C++ (nearfield_emitter.cpp), built when
# the build's Python (python/CMakeLists.txt) has Mitsuba, Dr.Jit and nanobind's headers
# (scripts/requirements.txt): it compiles against the wheel's own headers and links its
# libraries, so it is bound to that Mitsuba version (nearfield.mitsuba checks it at load and
# otherwise keeps the Python emitter). Mitsuba's CMake package in the wheel exports only
# libjpeg (with its build machine's path), so the paths come from the Python packages.
execute_process(COMMAND ${Python_EXECUTABLE} -c
    "import os, mitsuba, drjit, nanobind; print(os.path.dirname(mitsuba.__file__)); print(os.path.dirname(drjit.__file__)); print(nanobind.include_dir()); print(os.path.join(os.path.dirname(nanobind.include_dir()), 'ext', 'robin_map', 'include')); print(mitsuba.__version__)"
    OUTPUT_VARIABLE _mi OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _mi_rc)
if(NOT _mi_rc EQUAL 0)
    message(STATUS "nearfield: no native Mitsuba emitter (mitsuba, drjit or nanobind not in ${Python_EXECUTABLE}); "
        "the Python emitter serves every variant")
    return()
endif()
string(REPLACE "\n" ";" _mi "${_mi}")
list(GET _mi 0 _mi_dir)
list(GET _mi 1 _drjit_dir)
list(GET _mi 2 _nb_include)
list(GET _mi 3 _robin_include)
list(GET _mi 4 _mi_version)
find_library(NEARFIELD_LIBMITSUBA NAMES libmitsuba.so PATHS ${_mi_dir} NO_DEFAULT_PATH)
find_library(NEARFIELD_LIBDRJIT_CORE NAMES libdrjit-core.so PATHS ${_drjit_dir} NO_DEFAULT_PATH)
find_library(NEARFIELD_LIBDRJIT_EXTRA NAMES libdrjit-extra.so PATHS ${_drjit_dir} NO_DEFAULT_PATH)
find_library(NEARFIELD_LIBNANOBIND_DRJIT NAMES libnanobind-drjit.so PATHS ${_mi_dir} NO_DEFAULT_PATH)
if(NOT NEARFIELD_LIBMITSUBA OR NOT NEARFIELD_LIBDRJIT_CORE OR NOT NEARFIELD_LIBDRJIT_EXTRA
        OR NOT NEARFIELD_LIBNANOBIND_DRJIT OR NOT EXISTS ${_mi_dir}/include/mitsuba/mitsuba.h)
    message(STATUS "nearfield: no native Mitsuba emitter (Mitsuba ${_mi_version} in ${_mi_dir} lacks its "
        "headers or libraries)")
    return()
endif()
message(STATUS "nearfield: native Mitsuba emitter for the scalar variants, against Mitsuba ${_mi_version}")
add_library(nearfield_mitsuba MODULE nearfield_emitter.cpp)
set_target_properties(nearfield_mitsuba PROPERTIES OUTPUT_NAME nearfield_mitsuba_scalar PREFIX "lib"
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/nearfield
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
    # Beside the package in site-packages, and the build interpreter's for the build tree.
    BUILD_RPATH "${_mi_dir};${_drjit_dir}"
    INSTALL_RPATH "$ORIGIN/../mitsuba;$ORIGIN/../drjit")
target_include_directories(nearfield_mitsuba SYSTEM PRIVATE ${_mi_dir}/include ${_drjit_dir}/include
    ${_nb_include} ${_robin_include})
target_link_libraries(nearfield_mitsuba PRIVATE nearfield::runtime ${NEARFIELD_LIBMITSUBA}
    ${NEARFIELD_LIBDRJIT_CORE} ${NEARFIELD_LIBDRJIT_EXTRA} ${NEARFIELD_LIBNANOBIND_DRJIT})
target_compile_definitions(nearfield_mitsuba PRIVATE NEARFIELD_MITSUBA_VERSION="${_mi_version}")
# Dr.Jit's scalar arrays are SIMD packets whose size and alignment follow the instruction set
# (a 3-vector of doubles is one AVX register with AVX, two SSE ones without): the records and
# properties passed to and from Mitsuba have the wheel's layout only with the wheel's flags.
# Its x86-64 libmitsuba.so uses AVX2, FMA and F16C and no AVX-512 (objdump: ymm registers,
# vfmadd, vpermq, vcvtph2ps; no zmm), the flags below; without them Properties::set crashed
# and every DirectionSample3f field read back shifted. nearfield.mitsuba probes the float
# records' layout at load.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    target_compile_options(nearfield_mitsuba PRIVATE -mavx2 -mfma -mf16c)
endif()
if(SKBUILD)
    install(TARGETS nearfield_mitsuba LIBRARY DESTINATION nearfield COMPONENT python)
endif()
