# SPDX-License-Identifier: BSD-3-Clause
# tests/fuzz: one fuzz target per reader (.poly, .mesh, .sol, .meshb and .solb, .msh), the metric expression, and the
# whole pipeline on tiny PSLGs (issue 9).
#
# Every target is built twice over:
# - replay_<name>, with replay_main.cpp, in every build: CTest runs the committed corpus
#   (corpus/<name>/) through it once, so the plain and the sanitizer builds check every input that
#   ever found a bug;
# - fuzz_<name>, with libFuzzer, when BITEMESH_FUZZ is ON (clang only; see README, "Fuzzing").
set(fuzz_targets poly medit_mesh medit_sol meshb gmsh expression pipeline)
foreach(name ${fuzz_targets})
  add_executable(replay_${name} fuzz_${name}.cpp replay_main.cpp)
  target_link_libraries(replay_${name} PRIVATE bitemesh::bitemesh)
  target_include_directories(replay_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  bitemesh_warnings(replay_${name})
  add_test(NAME fuzz_corpus_${name} COMMAND replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(BITEMESH_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE bitemesh::bitemesh)
    target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    bitemesh_warnings(fuzz_${name})
  endif()
endforeach()
# The guard itself: what a target accepts and what aborts (issue 23, defect 1).
bitemesh_test(fuzz_common_test fuzz_common_test.cpp)
target_include_directories(fuzz_common_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
bitemesh_default_timeouts(${CMAKE_CURRENT_SOURCE_DIR} 600)
