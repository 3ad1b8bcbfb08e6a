# Install rules and the exported CMake package. A downstream project:
#   find_package(navmc 0.1 CONFIG REQUIRED)
#   target_link_libraries(app PRIVATE navmc::core navmc::montecarlo navmc::analysis)
# The package carries only real usage requirements (include path, C++20, the Eigen ABI
# definitions, the dependencies' imported targets), never navmc_options.
include(CMakePackageConfigHelpers)

set(NAVMC_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/navmc" CACHE STRING
  "Install directory of the navmc CMake package, relative to the prefix")

set_target_properties(navmc_core PROPERTIES EXPORT_NAME core)
set_target_properties(navmc_montecarlo PROPERTIES EXPORT_NAME montecarlo)
set_target_properties(navmc_analysis PROPERTIES EXPORT_NAME analysis)
# The build tree offers the same names as the installed package.
add_library(navmc::montecarlo ALIAS navmc_montecarlo)
add_library(navmc::analysis ALIAS navmc_analysis)

install(TARGETS navmc RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(TARGETS navmc_core navmc_montecarlo navmc_analysis EXPORT navmcTargets
  ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  INCLUDES DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
# Public headers of the three layers share the navmc/ tree; private headers live under src/.
foreach(dir include montecarlo/include analysis/include)
  install(DIRECTORY "${PROJECT_SOURCE_DIR}/${dir}/navmc" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
    FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(FILES "${PROJECT_BINARY_DIR}/generated/navmc/version.hpp"
  DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/navmc")

install(EXPORT navmcTargets NAMESPACE navmc:: DESTINATION "${NAVMC_INSTALL_CMAKEDIR}")
configure_package_config_file("${CMAKE_CURRENT_LIST_DIR}/navmcConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/navmcConfig.cmake" INSTALL_DESTINATION "${NAVMC_INSTALL_CMAKEDIR}")
# 0.x: a minor version may change the API.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/navmcConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/navmcConfig.cmake" "${PROJECT_BINARY_DIR}/navmcConfigVersion.cmake"
  DESTINATION "${NAVMC_INSTALL_CMAKEDIR}")

# The plotting scripts, where an installed `navmc` looks for them (find_plot_script:
# <prefix>/share/navmc/plots).
install(FILES "${PROJECT_SOURCE_DIR}/analysis/plots/navmc_plots.py"
  "${PROJECT_SOURCE_DIR}/analysis/plots/characterize_plots.py"
  DESTINATION "${CMAKE_INSTALL_DATADIR}/navmc/plots")
