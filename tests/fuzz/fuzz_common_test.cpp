// SPDX-License-Identifier: BSD-3-Clause
// The fuzz targets' guard (fuzz_common.hpp; issue 23, defect 1): a refusal that bad input may get
// passes, and everything else is a finding that aborts. An InternalError or UndefinedOperation
// used to pass as a refusal; this test fails if the guard ever accepts them again.
#include "fuzz_common.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace bitemesh {
namespace {

TEST(FuzzGuard, RefusalsOfBadInputPass) {
  EXPECT_EQ(fuzz::guarded([] { throw InvalidInput("bad", {"f.mesh", 3, ""}); }), 0);
  EXPECT_EQ(fuzz::guarded([] { throw InvalidDomain("open boundary"); }), 0);
  EXPECT_EQ(fuzz::guarded([] { throw InvalidMetric("not positive definite"); }), 0);
  EXPECT_EQ(fuzz::guarded([] { throw BudgetExceeded("too many vertices"); }), 0);
  EXPECT_EQ(fuzz::guarded([] {}), 0);
}

TEST(FuzzGuardDeathTest, EverythingElseIsAFinding) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(fuzz::guarded([] { throw InternalError("a broken invariant"); }), "a bitemesh error that no input should cause");
  EXPECT_DEATH(fuzz::guarded([] { throw UndefinedOperation("Def 4.8 outside its domain"); }),
               "a bitemesh error that no input should cause");
  EXPECT_DEATH(fuzz::guarded([] { throw std::out_of_range("vector::at"); }), "unexpected exception \\(not a bitemesh::Error\\)");
  EXPECT_DEATH(fuzz::guarded([] { throw InvalidInput(""); }), "an error without a message");
  EXPECT_DEATH(fuzz::check(false, "a triangle vertex out of range"), "fuzz finding: a triangle vertex out of range");
}

}  // namespace
}  // namespace bitemesh
