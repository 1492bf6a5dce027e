// Placeholder until the hierarchy bench command lands.
#include "cli.h"
#include "commands.h"

namespace afford::cmd {
int BenchHierarchy(int, char**) { return cli::Fail("this subcommand is not built yet"); }
}  // namespace afford::cmd
