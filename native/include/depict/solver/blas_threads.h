// Thread count of the BLAS under CHOLMOD's supernodal kernels.
//
// Debian's OpenBLAS (pthread build) starts one worker per core. When Depict
// already runs two factorizations side by side, those workers oversubscribe
// the cores and spin, which made a 46k-vertex shading stroke 2-3x slower
// than with one BLAS thread. The BLAS is picked at run time (Debian's
// alternatives), so the control is looked up at run time too; with any other
// BLAS these calls do nothing.
#pragma once

namespace depict::solver {

// Sets the BLAS thread count (>= 1). Returns false when the loaded BLAS
// has no thread control (netlib, for instance).
bool set_blas_threads(int threads);

// The BLAS thread count, or 0 when the loaded BLAS does not say.
int blas_threads();

}  // namespace depict::solver
