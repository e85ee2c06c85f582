exo_component(differentiator SOURCES super_twisting_differentiator.cpp PUBLIC_DEPS exo::model)
