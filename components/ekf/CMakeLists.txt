exo_component(ekf SOURCES extended_kalman_filter.cpp PUBLIC_DEPS exo::model)
