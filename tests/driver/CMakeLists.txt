# Driver tests: mixed-control solver against analytic answers, path and
# parameter files (malformed / out of range), the CLI, the DEM comparison.
if(NOT TARGET microplast-point OR NOT TARGET microplast_accuracy)
  message(STATUS "tests/driver: microplast-point not built yet, skipped")
  return()
endif()
# test_driver uses the paper-calibration fixture of material/accuracy
# (paper_models.hpp, shared with tests/accuracy and microplast-accuracy).
microplast_add_gtest(test_driver
  SOURCES test_driver.cpp
  LIBS microplast_point microplast_accuracy microplast_io microplast_material microplast_support
  LABELS driver)
microplast_add_gtest(test_parameter_files
  SOURCES test_parameter_files.cpp
  LIBS microplast_io microplast_material microplast_support
  LABELS driver)
target_compile_definitions(test_parameter_files PRIVATE MICROPLAST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")
microplast_add_gtest(test_driver_cli
  SOURCES test_driver_cli.cpp
  LIBS microplast_support
  LABELS driver)
target_compile_definitions(test_driver_cli PRIVATE
  MICROPLAST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../.."
  MICROPLAST_POINT_EXE="$<TARGET_FILE:microplast-point>")
add_dependencies(test_driver_cli microplast-point)
# The reference-state table (p0, e0, N0) and its two readers: material/io
# always, calibration/analysis's loader where that module is built.
microplast_add_gtest(test_reference_state
  SOURCES test_reference_state.cpp
  LIBS microplast_io microplast_material microplast_support nlohmann_json::nlohmann_json
  LABELS driver)
target_compile_definitions(test_reference_state PRIVATE MICROPLAST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")
if(TARGET microplast_analysis)
  target_link_libraries(test_reference_state PRIVATE microplast_analysis)
  target_compile_definitions(test_reference_state PRIVATE MICROPLAST_TEST_ANALYSIS_READER=1)
endif()
# The model sections of a calibration file and the same two readers (session 36): the bounds of each
# model's table, and every calibration file the repository ships read the same by both.
microplast_add_gtest(test_calibration_readers
  SOURCES test_calibration_readers.cpp
  LIBS microplast_io microplast_material microplast_support nlohmann_json::nlohmann_json
  LABELS driver)
target_compile_definitions(test_calibration_readers PRIVATE MICROPLAST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")
if(TARGET microplast_analysis)
  target_link_libraries(test_calibration_readers PRIVATE microplast_analysis)
  target_compile_definitions(test_calibration_readers PRIVATE MICROPLAST_TEST_ANALYSIS_READER=1)
endif()
