# The Python bindings: the extension module nearfield._nearfield, built into
# build/python/nearfield/ beside which python/nearfield/ (the package) finds it.
# Debian's pybind11 needs FindPython told explicitly (BUILD-NOTES.md); the interpreter is
# the project's venv when scripts/install-deps made one, so the module matches its Python.
if(NOT Python_EXECUTABLE AND EXISTS ${PROJECT_SOURCE_DIR}/.venv/bin/python)
    set(Python_EXECUTABLE ${PROJECT_SOURCE_DIR}/.venv/bin/python)
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
# pybind11 from PyPI in that interpreter when it has it (scripts/requirements.txt), before
# Debian's 2.10: 2.10's GIL handling deadlocked two threads calling into the bindings
# (issues 14 and 16). pip's build isolation (pyproject.toml) provides PyPI's the same way.
if(Python_Interpreter_FOUND)
    execute_process(COMMAND ${Python_EXECUTABLE} -m pybind11 --cmakedir
        OUTPUT_VARIABLE _pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
        RESULT_VARIABLE _pybind11_rc)
    if(_pybind11_rc EQUAL 0 AND EXISTS "${_pybind11_dir}")
        set(pybind11_DIR "${_pybind11_dir}" CACHE PATH "pybind11's CMake package (from PyPI)" FORCE)
    endif()
endif()
find_package(pybind11 CONFIG)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
    message(STATUS "nearfield: Python bindings not built (Python development files or pybind11 not found)")
    return()
endif()
pybind11_add_module(nearfield_python MODULE src/module.cpp src/light_field.cpp
    src/light_source.cpp src/conversion.cpp src/walls.cpp)
set_target_properties(nearfield_python PROPERTIES OUTPUT_NAME _nearfield
    LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/nearfield)
target_link_libraries(nearfield_python PRIVATE nearfield::converter nearfield::simulator nearfield::interchange
    nearfield::renderer)
target_compile_definitions(nearfield_python PRIVATE NEARFIELD_VERSION_STRING="${PROJECT_VERSION}")
nearfield_warnings(nearfield_python)
# The C++ Mitsuba emitter for the scalar variants, where the interpreter has Mitsuba.
add_subdirectory(${PROJECT_SOURCE_DIR}/plugins/mitsuba ${PROJECT_BINARY_DIR}/plugins/mitsuba)
# Typed stubs, generated from the built module (its signatures and docstrings) by
# pybind11-stubgen from PyPI when the interpreter has it: build/python/nearfield/_nearfield.pyi,
# installed beside the extension; python/nearfield/py.typed marks the package typed.
execute_process(COMMAND ${Python_EXECUTABLE} -c "import pybind11_stubgen"
    RESULT_VARIABLE _stubgen_rc OUTPUT_QUIET ERROR_QUIET)
set(NEARFIELD_STUBS OFF)
if(_stubgen_rc EQUAL 0)
    set(NEARFIELD_STUBS ON)
    # The build's module first, then the PYTHONPATH the build was configured under: pip's
    # isolated build environment, where pybind11-stubgen was installed, is on it (replacing
    # it made `pip install .` fail in a bare venv, issue 32).
    set(_stubgen_path "${PROJECT_BINARY_DIR}/python:${PROJECT_SOURCE_DIR}/python")
    if(DEFINED ENV{PYTHONPATH} AND NOT "$ENV{PYTHONPATH}" STREQUAL "")
        string(APPEND _stubgen_path ":$ENV{PYTHONPATH}")
    endif()
    add_custom_command(TARGET nearfield_python POST_BUILD
        COMMAND ${CMAKE_COMMAND} -E env
            "PYTHONPATH=${_stubgen_path}"
            ${Python_EXECUTABLE} -m pybind11_stubgen nearfield._nearfield
            -o ${PROJECT_BINARY_DIR}/python --exit-code
        COMMENT "nearfield: typed stubs nearfield/_nearfield.pyi (pybind11-stubgen)"
        VERBATIM)
else()
    message(STATUS "nearfield: no typed stubs (pybind11-stubgen not in ${Python_EXECUTABLE})")
endif()
# `pip install .` (scikit-build-core, pyproject.toml): the extension (and its stubs) into
# the package.
if(SKBUILD)
    install(TARGETS nearfield_python LIBRARY DESTINATION nearfield COMPONENT python)
    if(NEARFIELD_STUBS)
        install(FILES ${PROJECT_BINARY_DIR}/python/nearfield/_nearfield.pyi
            DESTINATION nearfield COMPONENT python)
    endif()
endif()
