# material/accuracy: speed against accuracy, and stability where methods fail
# (issue 7). microplast_accuracy_reference (rate equations, load paths, the
# GSL reference solution) needs only Eigen and GSL; the host (which runs the
# project's material-point driver, material/driver), the experiments and the
# program microplast-accuracy need the core library and microplast_point.
find_package(GSL REQUIRED)

add_library(microplast_accuracy_reference STATIC
  src/rate_models.cpp
  src/load_path.cpp
  src/reference.cpp)
target_include_directories(microplast_accuracy_reference PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/material/include)
# format.hpp alone of material/support (header-only: the messages' numbers), no link dependency
target_include_directories(microplast_accuracy_reference PRIVATE ${PROJECT_SOURCE_DIR}/material/support/include)
target_link_libraries(microplast_accuracy_reference PUBLIC Eigen3::Eigen GSL::gsl)
microplast_set_warnings(microplast_accuracy_reference)

if(NOT TARGET microplast_point OR NOT TARGET microplast_io)
  message(STATUS "material/accuracy: microplast_point / microplast_io not available, microplast-accuracy skipped")
  return()
endif()

# paper_models.cpp: the paper-calibration models (material/data/paper_calibration.json)
# shared by microplast-accuracy, tests/accuracy and tests/driver.
add_library(microplast_accuracy STATIC
  src/point_driver.cpp
  src/reference_model.cpp
  src/experiments.cpp
  src/charts.cpp
  src/paper_models.cpp)
target_link_libraries(microplast_accuracy PUBLIC microplast_accuracy_reference microplast_point
                      microplast_io microplast_material microplast_support)
target_compile_definitions(microplast_accuracy PRIVATE
  MICROPLAST_PAPER_CALIBRATION="${PROJECT_SOURCE_DIR}/material/data/paper_calibration.json")
microplast_set_warnings(microplast_accuracy)

add_executable(microplast-accuracy src/main.cpp)
target_include_directories(microplast-accuracy PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(microplast-accuracy PRIVATE microplast_accuracy)
target_compile_definitions(microplast-accuracy PRIVATE MICROPLAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
microplast_set_warnings(microplast-accuracy)
