# microplast_analysis: contact-fabric statistics (N(alpha), Fourier/fabric fits,
# steady/appearing/disappearing contacts, mobilized plane), GSL fits of the
# paper's laws (eqs. 2, 3, 7, 8, isotropic law, hardening, elasticity,
# stress-dilatancy, modified Cam-clay), the calibration file (writer and
# validating loader), LAMMPS/LIGGGHTS dump reader. Program microplast-calibrate.
add_library(microplast_analysis STATIC
  src/contacts.cpp
  src/lammps_dump.cpp
  src/fabric.cpp
  src/mobilized.cpp
  src/nlfit.cpp
  src/laws.cpp
  src/calibration_file.cpp
  src/synthetic.cpp
  src/network.cpp
  src/pipeline.cpp)
add_library(microplast::analysis ALIAS microplast_analysis)
target_include_directories(microplast_analysis PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# microplast_material: the models' parameter tables (names, units, bounds,
# defaults) that the calibration file's model sections are checked against.
target_link_libraries(microplast_analysis PUBLIC microplast_support microplast_material GSL::gsl
                      nlohmann_json::nlohmann_json Eigen3::Eigen)
microplast_set_warnings(microplast_analysis)

add_executable(microplast-calibrate tools/calibrate_main.cpp)
target_include_directories(microplast-calibrate PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(microplast-calibrate PRIVATE microplast_analysis)
microplast_set_warnings(microplast-calibrate)
install(TARGETS microplast-calibrate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
