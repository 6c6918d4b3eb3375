#pragma once
// A pitwall subcommand: its declared flags and the function that runs it. Each area of the
// CLI contributes its commands from its own file (cmd_track.cpp, cmd_lap.cpp, ...); main.cpp
// only collects and dispatches them.
#include <functional>
#include <ostream>
#include <vector>

#include "cli/args.hpp"

namespace pitwall::cli {

struct Command {
  CommandSpec spec;
  // Returns the process exit code. Errors are thrown (engine::InputError for bad input) and
  // reported by main.
  std::function<int(const Args&, std::ostream&)> run;
};

std::vector<Command> track_commands();     // cmd_track.cpp
std::vector<Command> lap_commands();       // cmd_lap.cpp
std::vector<Command> map_commands();       // cmd_map.cpp
std::vector<Command> worker_commands();    // cmd_worker.cpp
std::vector<Command> validate_commands();  // cmd_validate.cpp
std::vector<Command> race_commands();      // cmd_race.cpp
std::vector<Command> car_commands();       // cmd_car.cpp

}  // namespace pitwall::cli
