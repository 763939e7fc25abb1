// FNV-1a 64 against the reference vectors of its authors' test suite.
#include "engine/io/fnv1a.hpp"

#include <gtest/gtest.h>

namespace armscye {
namespace {

TEST(Fnv1a, ReferenceVectors) {
  EXPECT_EQ(fnv1a(""), 0xcbf29ce484222325ULL);  // the offset basis itself
  EXPECT_EQ(fnv1a("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a("foobar"), 0x85944171f73967e8ULL);
}

TEST(Fnv1a, AppendingInPiecesEqualsOneGo) {
  std::uint64_t h = kFnv1aOffsetBasis;
  fnv1aAppend(h, "foo", 3);
  fnv1aAppend(h, "bar", 3);
  EXPECT_EQ(h, fnv1a("foobar"));
}

}  // namespace
}  // namespace armscye
