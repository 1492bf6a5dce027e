#include "afford/core/version.h"

namespace afford {

const char* Version() { return AFFORD_VERSION; }

}  // namespace afford
