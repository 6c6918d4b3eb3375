#include "cli/command.hpp"

namespace pitwall::cli {
std::vector<Command> lap_commands() { return {}; }
}  // namespace pitwall::cli
