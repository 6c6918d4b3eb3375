# The lap NLP (docs/lap-solver.md). Its initial guess is a QSS lap on the NLP's own
# discretisation (lap_guess.cpp), so it needs only the model headers, the Ipopt adapter and Ipopt.
pitwall_engine_library(pitwall_lap pitwall_ipopt_adapter PkgConfig::IPOPT)
