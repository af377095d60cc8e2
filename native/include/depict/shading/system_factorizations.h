// The factorizations of one stroke's linear systems (thesis ch.2 §2.6.2):
// an orthographic stroke solves two symmetric positive definite systems
// with one sparsity pattern, (right, up), which carries E_midpoint, and
// forward, which stores the same entries with E_midpoint's values at zero
// (stroke_solver.h). They are the solver core's SystemFactorizations: one
// numeric factorization per system over one symbolic analysis.
#pragma once

#include "depict/solver/system_factorizations.h"

namespace depict::shading {

using solver::FactorizationScheme;
using solver::SystemFactorizations;

}  // namespace depict::shading
