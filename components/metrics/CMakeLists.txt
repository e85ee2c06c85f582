exo_component(metrics SOURCES error_metrics.cpp chattering.cpp PRIVATE_DEPS PkgConfig::FFTW3)
