# Safety logic of the processes, pure (no DDS, no clock): the plant's command watchdog.
add_library(exo_safety INTERFACE)
add_library(exo::safety ALIAS exo_safety)
target_include_directories(exo_safety INTERFACE ${PROJECT_SOURCE_DIR}/components)
target_link_libraries(exo_safety INTERFACE exo::model)
