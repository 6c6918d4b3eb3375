#include "cli/command.hpp"

namespace pitwall::cli {
std::vector<Command> track_commands() { return {}; }
}  // namespace pitwall::cli
