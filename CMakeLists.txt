# microplast: microstructure-calibrated plasticity of granular soils.
#
# Dependency direction (DESIGN.md): material -> Eigen only;
# calibration -> Eigen, GSL (+ material's support and model libraries), never deal.II;
# fe_demo -> deal.II + the material UMAT library (loaded as an outside code would).
cmake_minimum_required(VERSION 3.20)
project(microplast VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MICROPLAST_WITH_DEALII      "Build fe_demo/ (needs deal.II 9.4)" ON)
option(MICROPLAST_WITH_CALIBRATION "Build calibration/ (DEM, analysis, fits; needs GSL)" ON)
option(MICROPLAST_BUILD_TESTS      "Build the GoogleTest suite (ctest)" ON)
option(MICROPLAST_BUILD_BENCHMARKS "Build benchmark programs" ON)
option(MICROPLAST_WERROR           "Treat compiler warnings as errors" OFF)
option(MICROPLAST_SANITIZE         "Build with -fsanitize=address,undefined (Debug test builds)" OFF)

include(GNUInstallDirs)

# Warnings for the project's own targets only (not imported ones):
# call microplast_set_warnings(<target>) on every target the project defines.
function(microplast_set_warnings target)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic>
    $<$<AND:$<BOOL:${MICROPLAST_WERROR}>,$<COMPILE_LANGUAGE:CXX>>:-Werror>)
endfunction()
if(MICROPLAST_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)

# Version string compiled into programs (provenance of calibration files): written at
# every build by cmake/write_version.cmake (material/support/CMakeLists.txt).

add_subdirectory(material)
# Exported names: outside projects link microplast::material, microplast::support,
# microplast::umat (see docs/build.md).
foreach(t material support umat io)
  if(TARGET microplast_${t})
    set_target_properties(microplast_${t} PROPERTIES EXPORT_NAME ${t})
  endif()
endforeach()
if(MICROPLAST_WITH_CALIBRATION AND EXISTS ${CMAKE_SOURCE_DIR}/calibration/CMakeLists.txt)
  add_subdirectory(calibration)
endif()
if(MICROPLAST_WITH_DEALII AND EXISTS ${CMAKE_SOURCE_DIR}/fe_demo/CMakeLists.txt)
  add_subdirectory(fe_demo)
endif()

if(MICROPLAST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- install rules and exported CMake package (find_package(microplast)) ----
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/microplastConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/microplastConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/microplast)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/microplastConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/microplastConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/microplastConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/microplast)
install(EXPORT microplastTargets NAMESPACE microplast::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/microplast)
