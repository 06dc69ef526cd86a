// SPDX-License-Identifier: BSD-3-Clause
// Tests of the error vocabulary (core/error.hpp): what() names the file, line and entity.
#include "bitemesh/core/error.hpp"

#include <gtest/gtest.h>

namespace bitemesh {
namespace {

TEST(Error, MessageNamesFileLineAndEntity) {
  const InvalidInput e("expected 3 values, got 2", {"wing.sol", 41, "vertex 12"});
  EXPECT_STREQ(e.what(), "wing.sol:41: vertex 12: expected 3 values, got 2");
  EXPECT_EQ(e.reason(), "expected 3 values, got 2");
  EXPECT_EQ(e.where().file, "wing.sol");
}

TEST(Error, MissingPartsAreLeftOut) {
  EXPECT_STREQ(InvalidInput("empty domain").what(), "empty domain");
  EXPECT_STREQ(InvalidInput("bad", {"", 0, "segment 3"}).what(), "segment 3: bad");
  EXPECT_STREQ(InvalidInput("bad", {"", 9, ""}).what(), "line 9: bad");
  EXPECT_STREQ(InvalidInput("bad", {"a.poly", 0, ""}).what(), "a.poly: bad");
}

TEST(Error, Hierarchy) {
  EXPECT_THROW(throw InvalidMetric("x"), InvalidInput);
  EXPECT_THROW(throw UndefinedOperation("x"), Error);
  EXPECT_THROW(throw InvalidInput("x"), std::runtime_error);
}

}  // namespace
}  // namespace bitemesh
