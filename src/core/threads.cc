#include "afford/core/threads.h"

#include <omp.h>

#include <algorithm>

namespace afford {

int ResolveThreads(int requested) { return requested > 0 ? requested : std::max(1, omp_get_max_threads()); }

}  // namespace afford
