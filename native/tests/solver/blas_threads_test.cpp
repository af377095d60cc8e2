#include "depict/solver/blas_threads.h"

#include <gtest/gtest.h>

namespace depict::solver {
namespace {

TEST(BlasThreads, SetCountIsTheCountRead) {
  const int before = blas_threads();
  if (!set_blas_threads(1)) {
    EXPECT_EQ(before, 0) << "a BLAS that reports its threads should also take a count";
    GTEST_SKIP() << "the loaded BLAS has no thread control";
  }
  EXPECT_EQ(blas_threads(), 1);
  EXPECT_FALSE(set_blas_threads(0));
  EXPECT_EQ(blas_threads(), 1);
  set_blas_threads(before);
  EXPECT_EQ(blas_threads(), before);
}

}  // namespace
}  // namespace depict::solver
