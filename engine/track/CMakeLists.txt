pitwall_engine_library(pitwall_track Eigen3::Eigen)
