// pitwall worker: the solver worker process (api/worker_protocol.hpp). Started by map builds
// and the server, one per available CPU; not meant to be run by hand, but harmless if it is: it
// reads JSON tasks on stdin until EOF.
#include <iostream>

#include "api/worker_protocol.hpp"
#include "cli/command.hpp"

namespace pitwall::cli {

std::vector<Command> worker_commands() {
  CommandSpec spec{"worker",
                   "internal: solver worker process (JSON tasks on stdin, answers on stdout)",
                   "pitwall worker",
                   {},
                   0};
  return {Command{spec,
                  [](const Args&, std::ostream&) { return api::run_worker(std::cin, std::cout); }}};
}

}  // namespace pitwall::cli
