pitwall_engine_library(pitwall_lap pitwall_qss PkgConfig::IPOPT Eigen3::Eigen)
