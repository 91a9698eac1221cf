# material/accuracy: speed against accuracy, and stability where methods fail
# (issue 7). microplast_accuracy_reference (rate equations, load paths, the
# GSL reference solution) needs only Eigen and GSL; the driver, the
# experiments and the program microplast-accuracy need the core library.
find_package(GSL REQUIRED)

add_library(microplast_accuracy_reference STATIC
  src/rate_models.cpp
  src/load_path.cpp
  src/reference.cpp)
target_include_directories(microplast_accuracy_reference PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/material/include)
target_link_libraries(microplast_accuracy_reference PUBLIC Eigen3::Eigen GSL::gsl)
microplast_set_warnings(microplast_accuracy_reference)

# The experiments reach models only through the Model interface (model.hpp),
# so they build before the core library exists; the program needs make_model.
add_library(microplast_accuracy STATIC
  src/point_driver.cpp
  src/reference_model.cpp
  src/experiments.cpp
  src/charts.cpp)
target_link_libraries(microplast_accuracy PUBLIC microplast_accuracy_reference microplast_support)
microplast_set_warnings(microplast_accuracy)

if(TARGET microplast_material)
  target_link_libraries(microplast_accuracy PUBLIC microplast_material)
  add_executable(microplast-accuracy src/main.cpp)
  target_include_directories(microplast-accuracy PRIVATE ${CLI11_INCLUDE_DIR})
  target_link_libraries(microplast-accuracy PRIVATE microplast_accuracy)
  target_compile_definitions(microplast-accuracy PRIVATE MICROPLAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  microplast_set_warnings(microplast-accuracy)
endif()
