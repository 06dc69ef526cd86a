# SPDX-License-Identifier: BSD-3-Clause
# Install rules and the exported CMake package: find_package(bitemesh) -> bitemesh::bitemesh.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS bitemesh_core bitemesh_index bitemesh_parallel bitemesh_capi bitemesh
  EXPORT bitemeshTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/include/ ${PROJECT_BINARY_DIR}/core/include/
                  ${PROJECT_SOURCE_DIR}/index/include/ ${PROJECT_SOURCE_DIR}/parallel/include/
                  ${PROJECT_SOURCE_DIR}/capi/include/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

set(BITEMESH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/bitemesh)
install(EXPORT bitemeshTargets NAMESPACE bitemesh:: DESTINATION ${BITEMESH_CMAKE_DIR})
# The MPI driver, when built, in an export set of its own: find_package(bitemesh) then needs MPI
# only where the driver was installed (bitemeshConfig.cmake includes it if present).
if(TARGET bitemesh_parallel_mpi)
  install(TARGETS bitemesh_parallel_mpi EXPORT bitemeshMpiTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT bitemeshMpiTargets NAMESPACE bitemesh:: DESTINATION ${BITEMESH_CMAKE_DIR})
endif()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/bitemeshConfig.cmake.in
  ${PROJECT_BINARY_DIR}/bitemeshConfig.cmake INSTALL_DESTINATION ${BITEMESH_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/bitemeshConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/bitemeshConfig.cmake
              ${PROJECT_BINARY_DIR}/bitemeshConfigVersion.cmake
        DESTINATION ${BITEMESH_CMAKE_DIR})
