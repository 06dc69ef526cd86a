# SPDX-License-Identifier: BSD-3-Clause
# index/: Boost.Geometry R-trees over integer ids. A leaf: it depends on nothing else of bitemesh.
find_package(Boost 1.74 REQUIRED)
bitemesh_library(bitemesh_index index src/box_tree.cpp)
target_link_libraries(bitemesh_index PRIVATE Boost::headers)
# Boost 1.74's R-tree includes headers that Boost itself deprecated; nothing to fix on our side.
target_compile_definitions(bitemesh_index PRIVATE BOOST_ALLOW_DEPRECATED_HEADERS)
