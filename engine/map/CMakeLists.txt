# map/: the fitted lap-time map of §V (eqs. 56-65): tanh networks, their Levenberg-Marquardt
# training, the nominal two-branch fit, the battery-limit correction and evaluation, and the
# adaptive sampling of a map build's points (space-filling design, committee disagreement).
pitwall_engine_library(pitwall_map Eigen3::Eigen)
