# SPDX-License-Identifier: BSD-3-Clause
# Runs a command and checks its exit code and output: the command-line tests of issue 6.
#   cmake -DCMD="prog|arg|arg" -DCODE=<exit code> -DREGEX=<regex on stdout+stderr> [-DFORBIDDEN=<regex>] -P expect.cmake
# Arguments are separated by '|' so that CTest passes the list through unchanged.
string(REPLACE "|" ";" argv "${CMD}")
execute_process(COMMAND ${argv} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 300)
set(all "${out}${err}")
if(NOT "${code}" STREQUAL "${CODE}")
  message(FATAL_ERROR "exit code ${code}, expected ${CODE}\n${all}")
endif()
if(NOT "${all}" MATCHES "${REGEX}")
  message(FATAL_ERROR "output does not match '${REGEX}':\n${all}")
endif()
if(DEFINED FORBIDDEN AND NOT "${FORBIDDEN}" STREQUAL "" AND "${all}" MATCHES "${FORBIDDEN}")
  message(FATAL_ERROR "output matches the forbidden '${FORBIDDEN}':\n${all}")
endif()
