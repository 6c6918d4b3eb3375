# The lap NLP (docs/lap-solver.md). Its initial guess is a QSS lap on the NLP's own
# discretisation (lap_guess.cpp), so it needs only the model headers, the Ipopt adapter, Ipopt and
# Eigen (the small eigenproblems of the convexified Hessian, lap_nlp.cpp).
pitwall_engine_library(pitwall_lap pitwall_ipopt_adapter PkgConfig::IPOPT Eigen3::Eigen)
