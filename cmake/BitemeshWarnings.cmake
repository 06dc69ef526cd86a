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

# bitemesh_scalable_malloc(<target>): an executable that meshes on several threads replaces malloc
# by oneTBB's scalable allocator, unless sanitizers (which intercept malloc themselves) are on.
# Measured on the 946k-triangle square at 2 threads: the subregions' summed time 4.12 -> 3.63 s
# (glibc's allocator contends between threads).
function(bitemesh_scalable_malloc target)
  if(BITEMESH_SCALABLE_MALLOC AND NOT BITEMESH_SANITIZE)
    find_package(TBB REQUIRED)
    target_link_libraries(${target} PRIVATE TBB::tbbmalloc_proxy)
    target_link_options(${target} PRIVATE "LINKER:--no-as-needed")
  endif()
endfunction()
