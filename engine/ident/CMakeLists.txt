# Car identification from measured laps (docs/car-fit.md): the envelope fit of step 1 and the
# Levenberg-Marquardt refinement of step 2 on Ceres, over QSS and lap-NLP laps.
find_package(Ceres REQUIRED)
pitwall_engine_library(pitwall_ident pitwall_lap pitwall_qss Ceres::ceres Eigen3::Eigen)
