# SPDX-License-Identifier: BSD-3-Clause
# index/: Boost.Geometry R-trees over integer ids. A leaf: it depends on nothing else of bitemesh.
find_package(Boost 1.74 REQUIRED)
add_library(bitemesh_index STATIC src/box_tree.cpp)
add_library(bitemesh::index ALIAS bitemesh_index)
set_target_properties(bitemesh_index PROPERTIES EXPORT_NAME index OUTPUT_NAME bitemesh_index
                                                POSITION_INDEPENDENT_CODE ON)
target_include_directories(bitemesh_index PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(bitemesh_index PUBLIC cxx_std_20)
target_link_libraries(bitemesh_index PRIVATE Boost::headers)
# Boost 1.74's R-tree includes headers that Boost itself deprecated; nothing to fix on our side.
target_compile_definitions(bitemesh_index PRIVATE BOOST_ALLOW_DEPRECATED_HEADERS)
bitemesh_warnings(bitemesh_index)
