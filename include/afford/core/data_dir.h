// afford/core/data_dir.h — where the shipped data (robots/, hierarchy/,
// presets/, scenes/, worlds/, oacs/) is found at run time.
#pragma once

#include <string>

namespace afford {

// The data directory, first of:
//   1. $AFFORD_DATA_DIR, when set and not empty (no check that it exists);
//   2. <directory of the running executable>/../share/afford, when that
//      folder exists (an installed `afford` or a program installed beside it:
//      `cmake --install build --prefix P` puts the data in P/share/afford);
//   3. the source tree's data/ folder the library was built from, when it
//      exists (the build tree: build/apps/afford/afford, tests, examples);
//   4. <install prefix given at configure time>/share/afford (a program
//      elsewhere linking an installed afford whose source tree is gone).
// A program outside the install prefix can set $AFFORD_DATA_DIR to the
// package's afford_DATA_DIR (docs/INSTALL.md).
// Never fails; a missing file is reported by whoever opens it, with its path.
std::string DataDir();

}  // namespace afford
