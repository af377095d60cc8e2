// Test helper of the solver tests: which FactorizationError a call throws.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "depict/solver/sparse_factorization.h"

namespace depict::solver {

// The kind of the FactorizationError that call() throws (its message must
// not be empty); a test failure, reported as kBackendFailure, if it throws
// none.
template <typename F>
FactorizationError::Kind kind_of_error(F&& call) {
  try {
    call();
  } catch (const FactorizationError& e) {
    EXPECT_FALSE(std::string(e.what()).empty());
    return e.kind();
  }
  ADD_FAILURE() << "no FactorizationError thrown";
  return FactorizationError::Kind::kBackendFailure;
}

}  // namespace depict::solver
