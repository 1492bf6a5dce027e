// pcl_console.h — internal: PCL prints warnings (e.g. "no model found" from
// SACSegmentation) to stderr; our errors are returned, so PCL is kept quiet.
#pragma once

namespace afford::perception::internal {
void QuietPcl();  // idempotent, thread-safe
}  // namespace afford::perception::internal
