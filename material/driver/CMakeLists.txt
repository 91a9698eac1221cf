# microplast-point: material-point driver (MTest-like). The path solver lives
# in the static library microplast_point (tested directly by tests/driver),
# the CLI in src/main.cpp.
if(NOT TARGET microplast_io)
  message(STATUS "material/driver: microplast_io not available yet, microplast-point skipped")
  return()
endif()
add_library(microplast_point STATIC src/point_driver.cpp src/path_file.cpp)
target_include_directories(microplast_point PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(microplast_point PUBLIC microplast_material microplast_support
                      PRIVATE nlohmann_json::nlohmann_json)
microplast_set_warnings(microplast_point)

add_executable(microplast-point src/main.cpp)
target_include_directories(microplast-point PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(microplast-point PRIVATE microplast_point microplast_io microplast_support)
microplast_set_warnings(microplast-point)
install(TARGETS microplast-point RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
