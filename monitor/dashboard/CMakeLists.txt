# exo-monitor's live dashboard: the page and uPlot's dist files (npm, pinned in package-lock.json,
# installed by scripts/setup.sh) staged into <build>/share/exo/dashboard, the folder the live
# server (--live) serves over HTTP, and installed to share/exo/dashboard. Without node_modules
# the staged page only says how to install it; the build does not fail.
include(GNUInstallDirs)

set(exo_dashboard_dir ${CMAKE_BINARY_DIR}/share/exo/dashboard)
set(exo_dashboard_uplot ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/uplot/dist)
# Creating node_modules (npm ci) changes this folder's entries: re-configure to stage the real page.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR})

if(EXISTS ${exo_dashboard_uplot}/uPlot.iife.min.js AND EXISTS ${exo_dashboard_uplot}/uPlot.min.css)
  # uPlot is MIT-licensed: its licence goes with the copy.
  set(exo_dashboard_sources
    ${CMAKE_CURRENT_SOURCE_DIR}/index.html ${CMAKE_CURRENT_SOURCE_DIR}/dashboard.js
    ${CMAKE_CURRENT_SOURCE_DIR}/dashboard.css
    ${exo_dashboard_uplot}/uPlot.iife.min.js ${exo_dashboard_uplot}/uPlot.min.css
    ${exo_dashboard_uplot}/../LICENSE)
  set(exo_dashboard_names index.html dashboard.js dashboard.css uPlot.iife.min.js uPlot.min.css uPlot-LICENSE.txt)
else()
  message(STATUS "exo dashboard: ${CMAKE_CURRENT_SOURCE_DIR}/node_modules is missing (scripts/setup.sh runs npm ci): "
                 "staging a page that says so")
  set(exo_dashboard_sources ${CMAKE_CURRENT_SOURCE_DIR}/needs_setup.html)
  set(exo_dashboard_names index.html)
  file(REMOVE ${exo_dashboard_dir}/dashboard.js ${exo_dashboard_dir}/dashboard.css
       ${exo_dashboard_dir}/uPlot.iife.min.js ${exo_dashboard_dir}/uPlot.min.css ${exo_dashboard_dir}/uPlot-LICENSE.txt)
endif()

set(exo_dashboard_outputs)
foreach(source name IN ZIP_LISTS exo_dashboard_sources exo_dashboard_names)
  add_custom_command(OUTPUT ${exo_dashboard_dir}/${name}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${exo_dashboard_dir}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${exo_dashboard_dir}/${name}
    DEPENDS ${source}
    COMMENT "Staging the dashboard's ${name}")
  list(APPEND exo_dashboard_outputs ${exo_dashboard_dir}/${name})
endforeach()
add_custom_target(exo_dashboard ALL DEPENDS ${exo_dashboard_outputs})

install(DIRECTORY ${exo_dashboard_dir}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/exo/dashboard)
