// SPDX-License-Identifier: BSD-3-Clause
// Tests of the .poly reader and writer (core/io/poly_io.hpp).
#include "bitemesh/core/io/poly_io.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace bitemesh {
namespace {

Domain parse(const std::string& text) {
  std::istringstream in(text);
  return parse_poly(in, "t.poly");
}

void expect_error(const std::string& text, std::initializer_list<const char*> fragments) {
  try {
    parse(text);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const InvalidInput& e) {
    for (const char* f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

const char* kSquareWithHole = R"(# a square with a square hole, 1-based
8 2 1 1      # vertices, dimension, attributes, markers
1 0 0   7.5 1
2 1 0   7.5 1
3 1 1   7.5 1
4 0 1   7.5 1

5 0.25 0.25 0 2
6 0.75 0.25 0 2
7 0.75 0.75 0 2
8 0.25 0.75 0 2
8 1
1 1 2 1
2 2 3 1
3 3 4 1
4 4 1 1
5 5 6 2
6 6 7 2
7 7 8 2
8 8 5 2
1
1 0.5 0.5
1
1 0.1 0.1 42 0.01
)";

TEST(PolyReader, ReadsAOneBasedFile) {
  const Domain d = parse(kSquareWithHole);
  ASSERT_EQ(d.vertices.size(), 8u);
  ASSERT_EQ(d.segments.size(), 8u);
  EXPECT_EQ(d.vertices[4], Vec2(0.25, 0.25));
  EXPECT_EQ(d.vertex_markers[4], 2);
  EXPECT_EQ((d.segments[0]), (std::array<std::uint32_t, 2>{0, 1}));
  EXPECT_EQ(d.segment_markers[5], 2);
  ASSERT_EQ(d.holes.size(), 1u);
  EXPECT_EQ(d.holes[0], Vec2(0.5, 0.5));
  ASSERT_EQ(d.regions.size(), 1u);
  EXPECT_EQ(d.regions[0].tag, 42);
  EXPECT_EQ(d.regions[0].max_area, 0.01);
  EXPECT_EQ(d.vertex_lines[0], 3u);
  EXPECT_EQ(d.segment_lines[0], 13u);
  EXPECT_NO_THROW(validate_domain(d));
}

TEST(PolyReader, ReadsZeroBasedWithoutMarkers) {
  const Domain d = parse("3 2 0 0\n0 0 0\n1 1 0\n2 0 1\n3 0\n0 0 1\n1 1 2\n2 2 0\n0\n");
  EXPECT_EQ(d.segments[2][0], 2u);
  EXPECT_EQ(d.segment_markers[0], 0);
  EXPECT_TRUE(d.regions.empty());
  EXPECT_NO_THROW(validate_domain(d));
}

TEST(PolyReader, ValidationErrorsNameTheFileLine) {
  // Segment 3 (line 7) crosses segment 1: the message names the line the user wrote.
  const Domain d = parse("4 2 0 0\n1 0 0\n2 1 0\n3 0 1\n4 1 1\n4 0\n1 1 2\n2 2 3\n3 3 4\n4 4 1\n0\n");
  try {
    validate_domain(d);
    ADD_FAILURE();
  } catch (const InvalidDomain& e) {
    EXPECT_NE(std::string(e.what()).find("t.poly:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cross"), std::string::npos) << e.what();
  }
}

TEST(PolyReader, MalformedFiles) {
  expect_error("", {"t.poly", "unexpected end of file"});
  expect_error("4 3 0 0\n", {"t.poly:1", "dimension must be 2"});
  expect_error("2 2 0 0\n1 0 0\n", {"unexpected end of file", "vertex 2 of 2"});
  expect_error("2 2 0 0\n1 0 zero\n2 1 1\n", {"t.poly:2", "y coordinate 'zero' is not a number"});
  expect_error("2 2 0 0\n1 0 nan\n2 1 1\n", {"not finite"});
  expect_error("2 2 0 0\n1 0\n", {"t.poly:2", "expected 3 values, found 2"});
  expect_error("2 2 0 0\n1 0 0\n3 1 1\n", {"out of sequence"});
  expect_error("2 2 0 0\n5 0 0\n", {"numbered 0 or 1"});
  expect_error("2 2 0 1\n1 0 0\n2 1 1 1\n", {"t.poly:2", "expected 4 values"});
  expect_error("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n1 0\n1 1 7\n0\n", {"t.poly:6", "segment endpoint 7 is not a vertex"});
  expect_error("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n2 0\n1 1 2\n", {"segment 2 of 2"});
  expect_error("3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n1 0\n1 1 2\n", {"the hole header"});
  expect_error("-3 2 0 0\n", {"vertex count -3 is out of range"});
  expect_error("1 2 0 2\n", {"marker count must be 0 or 1"});
}

TEST(PolyReader, HugeCountsDoNotAllocateUpFront) {
  // A header that claims two billion vertices followed by two: an error at the end of the data,
  // not an attempt to reserve 32 GB.
  expect_error("2000000000 2 0 0\n1 0 0\n2 1 0\n", {"unexpected end of file", "vertex 3 of 2000000000"});
  expect_error("99999999999 2 0 0\n", {"out of range"});
}

TEST(PolyReader, VerticesFromANodeFile) {
  const auto dir = std::filesystem::temp_directory_path() / "bitemesh_poly_test";
  std::filesystem::create_directories(dir);
  const std::string base = (dir / "tri").string();
  std::ofstream(base + ".node") << "3 2 0 0\n1 0 0\n2 1 0\n3 0 1\n";
  std::ofstream(base + ".poly") << "0 2 0 0\n3 0\n1 1 2\n2 2 3\n3 3 1\n0\n";
  const Domain d = read_poly(base + ".poly");
  EXPECT_EQ(d.vertices.size(), 3u);
  EXPECT_NO_THROW(validate_domain(d));
  std::filesystem::remove(base + ".node");
  EXPECT_THROW(read_poly(base + ".poly"), InvalidInput);
  EXPECT_THROW(read_poly((dir / "missing.poly").string()), InvalidInput);
  std::filesystem::remove_all(dir);
}

TEST(PolyWriter, RoundTrip) {
  const Domain a = naca0012_in_box(20);
  const auto path = (std::filesystem::temp_directory_path() / "bitemesh_roundtrip.poly").string();
  write_poly(a, path);
  const Domain b = read_poly(path);
  std::filesystem::remove(path);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  for (std::size_t v = 0; v < a.vertices.size(); ++v) EXPECT_EQ(a.vertices[v], b.vertices[v]);  // %.17g is exact
  EXPECT_EQ(a.segments, b.segments);
  EXPECT_EQ(a.segment_markers, b.segment_markers);
  EXPECT_EQ(a.holes, b.holes);
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::temp_directory_path()))
    EXPECT_EQ(entry.path().string().find("bitemesh_roundtrip.poly.tmp"), std::string::npos) << entry.path();
}

}  // namespace
}  // namespace bitemesh
