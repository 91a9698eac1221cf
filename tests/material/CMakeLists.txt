# tests/material: the material library (derivatives, return mapping, tangents,
# reference solutions, fuzzing, allocation, parameter tables). Budget < 2 min.
if(NOT TARGET microplast_material)
  return()
endif()
find_package(GSL REQUIRED)
microplast_add_gtest(test_material_derivatives SOURCES test_derivatives.cpp
  LIBS microplast_material LABELS material)
microplast_add_gtest(test_material_integrators SOURCES test_integrators.cpp
  LIBS microplast_material LABELS material)
microplast_add_gtest(test_material_reference SOURCES test_reference.cpp
  LIBS microplast_material GSL::gsl LABELS material)
microplast_add_gtest(test_material_robustness SOURCES test_robustness.cpp allocation_counter.cpp
  LIBS microplast_material LABELS material)
microplast_add_gtest(test_material_tables SOURCES test_tables.cpp
  LIBS microplast_material LABELS material)
target_compile_definitions(test_material_tables PRIVATE
  MICROPLAST_DOCS_MODELS_DIR="${PROJECT_SOURCE_DIR}/docs/models")
microplast_add_gtest(test_material_properties SOURCES test_properties.cpp
  LIBS microplast_material LABELS material)
microplast_add_gtest(test_material_stress_dilatancy SOURCES test_stress_dilatancy.cpp
  LIBS microplast_material LABELS material)
