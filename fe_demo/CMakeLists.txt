# fe_demo/: deal.II plane-strain biaxial test that reaches the material model
# only through the Abaqus-style umat_ entry point of a shared library loaded
# with dlopen (as an outside FE code would).
#
# deal.II's configuration is used for this target only: we do not call
# DEAL_II_INITIALIZE_CACHED_VARIABLES or deal_ii_setup_target (both would
# impose deal.II's build type and -std=c++17 on the project); instead the
# release library, its include directories (as SYSTEM, so that warnings in
# deal.II/Trilinos headers do not count as ours) and its definitions are
# attached to the one target.
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} /usr/share/deal.II /usr/share/cmake/deal.II)

add_executable(microplast-fe-biaxial biaxial.cc calibration_manifest.cc)
target_include_directories(microplast-fe-biaxial SYSTEM PRIVATE ${DEAL_II_INCLUDE_DIRS})
target_compile_definitions(microplast-fe-biaxial PRIVATE ${DEAL_II_USER_DEFINITIONS}
  MICROPLAST_FE_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(microplast-fe-biaxial PRIVATE ${DEAL_II_LIBRARIES_RELEASE} microplast_support nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
microplast_set_warnings(microplast-fe-biaxial)

# The default UMAT library is the project's own, when it is part of this build.
if(TARGET microplast_umat)
  target_compile_definitions(microplast-fe-biaxial PRIVATE
    MICROPLAST_FE_DEFAULT_UMAT="$<TARGET_FILE:microplast_umat>")
  add_dependencies(microplast-fe-biaxial microplast_umat)
  get_target_property(_umat_includes microplast_umat INTERFACE_INCLUDE_DIRECTORIES)
  if(_umat_includes)
    # only the C header microplast/umat.h is used (types of the C helpers)
    target_include_directories(microplast-fe-biaxial PRIVATE ${_umat_includes})
  endif()
endif()
# Replays UMAT calls recorded by fe_demo (Debug/UMAT call log) through umat_
# of a shared library, outside the FE host (no deal.II).
add_executable(microplast-fe-umat-replay umat_replay.cc)
target_include_directories(microplast-fe-umat-replay PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(microplast-fe-umat-replay PRIVATE microplast_support ${CMAKE_DL_LIBS})
microplast_set_warnings(microplast-fe-umat-replay)
if(TARGET microplast_umat)
  target_compile_definitions(microplast-fe-umat-replay PRIVATE
    MICROPLAST_FE_DEFAULT_UMAT="$<TARGET_FILE:microplast_umat>")
  add_dependencies(microplast-fe-umat-replay microplast_umat)
endif()
install(TARGETS microplast-fe-biaxial microplast-fe-umat-replay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
