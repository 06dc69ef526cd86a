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
