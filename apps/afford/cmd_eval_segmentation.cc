// Placeholder until this subcommand lands; replaced by its issue's work.
#include "cli.h"
#include "commands.h"

namespace afford::cmd {
int EvalSegmentation(int, char**) { return cli::Fail("this subcommand is not built yet"); }
}  // namespace afford::cmd
