# race/: the race strategy of §III and §VI: Problem 1 on the lap-time maps (63)-(65), the
# heuristic (69), the fuel-load sweep, and the shrinking-horizon MPC (Problem 3) with a race
# simulator.
pitwall_engine_library(pitwall_race pitwall_map pitwall_ipopt_adapter PkgConfig::IPOPT
                       Eigen3::Eigen)
