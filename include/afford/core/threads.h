// afford/core/threads.h — the thread count behind every `threads` option.
#pragma once

namespace afford {

// `requested` threads when > 0; otherwise (0 = "all cores") OpenMP's
// omp_get_max_threads(), i.e. $OMP_NUM_THREADS or the number of cores; ≥ 1.
int ResolveThreads(int requested);

}  // namespace afford
