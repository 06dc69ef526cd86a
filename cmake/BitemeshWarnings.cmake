# SPDX-License-Identifier: BSD-3-Clause
# bitemesh_warnings(<target>): our warning set, applied to our own targets only.
# -Werror comes from BITEMESH_WERROR (ON in CI) and is never part of an exported target,
# so a consumer with a newer compiler is not broken by a new warning.
function(bitemesh_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  if(BITEMESH_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# bitemesh_scalable_malloc(<target>): with BITEMESH_SCALABLE_MALLOC=ON, an executable that meshes on
# several threads replaces malloc by oneTBB's scalable allocator, unless sanitizers (which
# intercept malloc themselves) are on. Off by default since session 6: at 9.46M triangles on 2
# threads it took the same time as glibc's (20.76 and 21.41 s against 20.82 and 20.69 s) and
# 1.32 GB of peak RSS against 0.82 GB (docs/memory.md). It had saved 12 % of the parts' time when
# the parts allocated more.
function(bitemesh_scalable_malloc target)
  if(BITEMESH_SCALABLE_MALLOC AND NOT BITEMESH_SANITIZE)
    find_package(TBB REQUIRED)
    target_link_libraries(${target} PRIVATE TBB::tbbmalloc_proxy)
    target_link_options(${target} PRIVATE "LINKER:--no-as-needed")
  endif()
endfunction()

# bitemesh_library(<name> <export name> <sources>...): one of bitemesh's static libraries,
# bitemesh_<name> with the alias bitemesh::<export name>: position-independent (it may end up in
# a shared library), its include/ folder public, C++20, our warnings.
function(bitemesh_library target export_name)
  add_library(${target} STATIC ${ARGN})
  add_library(bitemesh::${export_name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name} OUTPUT_NAME ${target}
                                             POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  bitemesh_warnings(${target})
endfunction()

# bitemesh_default_timeouts(<dir> <seconds>): a TIMEOUT on every test added so far in <dir> that
# has none (issue 23: a deadlocked test must fail, not hang CI).
function(bitemesh_default_timeouts dir seconds)
  get_property(tests DIRECTORY ${dir} PROPERTY TESTS)
  foreach(t IN LISTS tests)
    get_test_property(${t} TIMEOUT current)
    if(NOT current)
      set_tests_properties(${t} PROPERTIES TIMEOUT ${seconds})
    endif()
  endforeach()
endfunction()
