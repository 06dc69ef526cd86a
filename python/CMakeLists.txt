# SPDX-License-Identifier: BSD-3-Clause
# python/: the Python module `bitemesh` (pybind11 on NumPy), a thin shell over the library like the
# command line and the C API. Built when Debian's pybind11-dev and python3-numpy are found.
#
# The interpreter: the one that Debian's python3-numpy, python3-meshio and pybind11-dev serve,
# /usr/bin/python3, even where another python3 (pyenv's, say) comes first on PATH. Give
# -DPython3_EXECUTABLE=... to build for another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.8 COMPONENTS Interpreter Development.Module NumPy)
if(Python3_FOUND AND Python3_NumPy_FOUND)
  set(PYBIND11_FINDPYTHON ON)  # pybind11 uses the Python3 found above
  find_package(pybind11 2.6 CONFIG)
endif()
if(NOT (Python3_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND))
  message(STATUS "bitemesh: no Python module (install pybind11-dev python3-dev python3-numpy)")
  set(BITEMESH_PYTHON_BUILT OFF PARENT_SCOPE)
  return()
endif()
message(STATUS "bitemesh: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}, NumPy ${Python3_NumPy_VERSION})")
set(BITEMESH_PYTHON_BUILT ON PARENT_SCOPE)
set(BITEMESH_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)

# The package in the build tree, importable with PYTHONPATH=build/python: the pure-Python half
# copied beside the native one.
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/bitemesh)
pybind11_add_module(bitemesh_python MODULE NO_EXTRAS src/module.cpp)  # NO_EXTRAS: no LTO (the library is not LTO-built)
set_target_properties(bitemesh_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(bitemesh_python PRIVATE bitemesh_parallel bitemesh_core)
bitemesh_warnings(bitemesh_python)
set(python_files __init__.py __init__.pyi py.typed)
foreach(f IN LISTS python_files)
  configure_file(bitemesh/${f} ${package_dir}/${f} COPYONLY)
endforeach()

# Installed where that interpreter finds packages for the install prefix: Debian's layout is
# lib/python3/dist-packages under /usr and lib/python3.X/dist-packages under any other prefix
# (/usr/local among them); elsewhere lib/python3.X/site-packages.
if(NOT DEFINED BITEMESH_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sys; print(int(any(p.endswith('dist-packages') for p in sys.path)))"
                  OUTPUT_VARIABLE debian_layout OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(py_version python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR})
  if(debian_layout AND CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    set(dir lib/python3/dist-packages)
  elseif(debian_layout)
    set(dir lib/${py_version}/dist-packages)
  else()
    set(dir lib/${py_version}/site-packages)
  endif()
  set(BITEMESH_PYTHON_INSTALL_DIR ${dir} CACHE STRING "Where the Python package is installed, under the prefix")
endif()
install(TARGETS bitemesh_python LIBRARY DESTINATION ${BITEMESH_PYTHON_INSTALL_DIR}/bitemesh COMPONENT python)
install(FILES ${package_dir}/__init__.py ${package_dir}/__init__.pyi ${package_dir}/py.typed
        DESTINATION ${BITEMESH_PYTHON_INSTALL_DIR}/bitemesh COMPONENT python)
