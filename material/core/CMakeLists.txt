# microplast_material: invariants, elasticity, yield functions, flow rules,
# hardening, integrators and the models behind make_model(). Eigen only.
add_library(microplast_material STATIC
  src/models.cpp
  src/tables.cpp)
add_library(microplast::material ALIAS microplast_material)
set_target_properties(microplast_material PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(microplast_material PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/material/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(microplast_material PUBLIC Eigen3::Eigen)
microplast_set_warnings(microplast_material)
install(TARGETS microplast_material EXPORT microplastTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/material/include/microplast
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        PATTERN "support" EXCLUDE)
