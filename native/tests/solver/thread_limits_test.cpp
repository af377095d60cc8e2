#include "depict/solver/thread_limits.h"

#include <gtest/gtest.h>

namespace depict::solver {
namespace {

TEST(ThreadLimits, SetBlasCountIsTheCountRead) {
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

TEST(ThreadLimits, ScopedBlasThreadsSetsAndRestores) {
  const int before = blas_threads();
  if (before == 0) GTEST_SKIP() << "the loaded BLAS has no thread control";
  {
    const ScopedBlasThreads two(2);
    EXPECT_EQ(blas_threads(), 2);
    {
      const ScopedBlasThreads one(1);
      EXPECT_EQ(blas_threads(), 1);
    }
    EXPECT_EQ(blas_threads(), 2);
  }
  EXPECT_EQ(blas_threads(), before);
}

TEST(ThreadLimits, ScopedOpenMpThreadsSetsAndRestores) {
  const int threads_before = openmp_max_threads();
  if (threads_before == 0) GTEST_SKIP() << "no libgomp loaded (CHOLMOD built without OpenMP?)";
  const bool dynamic_before = openmp_dynamic();
  {
    const ScopedOpenMpThreads three(3);
    EXPECT_EQ(openmp_max_threads(), 3);
    EXPECT_TRUE(openmp_dynamic());
    {
      const ScopedOpenMpThreads one(1);
      EXPECT_EQ(openmp_max_threads(), 1);
      EXPECT_TRUE(openmp_dynamic());
    }
    EXPECT_EQ(openmp_max_threads(), 3);
  }
  EXPECT_EQ(openmp_max_threads(), threads_before);
  EXPECT_EQ(openmp_dynamic(), dynamic_before);
}

TEST(ThreadLimits, ScopedOpenMpThreadsIgnoresACountBelowOne) {
  const int threads_before = openmp_max_threads();
  if (threads_before == 0) GTEST_SKIP() << "no libgomp loaded";
  const bool dynamic_before = openmp_dynamic();
  {
    const ScopedOpenMpThreads none(0);
    EXPECT_EQ(openmp_max_threads(), threads_before);
    EXPECT_EQ(openmp_dynamic(), dynamic_before);
  }
  EXPECT_EQ(openmp_max_threads(), threads_before);
}

}  // namespace
}  // namespace depict::solver
