# microplast_io: JSON calibration files (docs/calibration_schema.md) and
# hand-written model files (docs/parameter_files.md) -> validated
# ParameterSet + initial conditions -> make_model(). Every error is a
# microplast::InputError naming the file, the field and the allowed range.
# Internal static library (linked into microplast_umat and microplast-point),
# so it is not part of the installed package.
if(NOT TARGET microplast_material)
  message(STATUS "material/io: microplast_material not present yet, microplast_io skipped")
  return()
endif()
add_library(microplast_io STATIC src/parameter_file.cpp)
add_library(microplast::io ALIAS microplast_io)
target_include_directories(microplast_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(microplast_io PUBLIC microplast_material microplast_support
                      PRIVATE nlohmann_json::nlohmann_json)
microplast_set_warnings(microplast_io)
