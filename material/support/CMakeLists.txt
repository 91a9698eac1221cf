# Small utilities shared by every program of the project: atomic file writes,
# CSV tables with named columns, PNG figures through gnuplot, input errors that
# name the file and field. Standard library only.
# version_string(): generated at every build from `git describe` (cmake/write_version.cmake)
set(MICROPLAST_VERSION_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_custom_target(microplast_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${MICROPLAST_VERSION_SOURCE}
          -DPROJECT_VERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/write_version.cmake
  BYPRODUCTS ${MICROPLAST_VERSION_SOURCE}
  COMMENT "microplast version string"
  VERBATIM)
add_library(microplast_support STATIC
  src/atomic_file.cpp
  src/csv.cpp
  src/plot.cpp
  src/staging.cpp
  ${MICROPLAST_VERSION_SOURCE})
add_dependencies(microplast_support microplast_version)
add_library(microplast::support ALIAS microplast_support)
target_include_directories(microplast_support PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
microplast_set_warnings(microplast_support)
# provenance_path(): absolute paths inside the repository are recorded relative to it
target_compile_definitions(microplast_support PRIVATE MICROPLAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(TARGETS microplast_support EXPORT microplastTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
