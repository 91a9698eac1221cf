# tests/analysis: contact-fabric statistics, fits, the calibration file and the
# LAMMPS reader of calibration/analysis (issue 4). Whole area < 2 min (Release).
if(TARGET microplast_analysis)
  microplast_add_gtest(test_analysis_fabric SOURCES test_fabric.cpp LIBS microplast_analysis LABELS analysis)
  microplast_add_gtest(test_analysis_fits SOURCES test_fits.cpp LIBS microplast_analysis LABELS analysis)
  microplast_add_gtest(test_analysis_calibration_file SOURCES test_calibration_file.cpp LIBS microplast_analysis LABELS analysis)
  microplast_add_gtest(test_analysis_lammps SOURCES test_lammps.cpp LIBS microplast_analysis LABELS analysis)
  target_compile_definitions(test_analysis_lammps PRIVATE
    MICROPLAST_ANALYSIS_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  microplast_add_gtest(test_analysis_pipeline SOURCES test_pipeline.cpp LIBS microplast_analysis LABELS analysis)
  target_compile_definitions(test_analysis_pipeline PRIVATE
    MICROPLAST_DEFAULT_CALIBRATION="${CMAKE_CURRENT_SOURCE_DIR}/../../calibration/data/default_calibration.json")
  microplast_add_gtest(test_analysis_eq7_groups SOURCES test_eq7_groups.cpp LIBS microplast_analysis LABELS analysis)
  microplast_add_gtest(test_analysis_pooled_shear SOURCES test_pooled_shear.cpp LIBS microplast_analysis LABELS analysis)
endif()
if(TARGET test_analysis_calibration_file)
  target_compile_definitions(test_analysis_calibration_file PRIVATE
    MICROPLAST_SCHEMA_DOC="${CMAKE_CURRENT_SOURCE_DIR}/../../docs/calibration_schema.md")
endif()
if(TARGET microplast_analysis)
  microplast_add_gtest(test_analysis_hardening_network SOURCES test_hardening_network.cpp LIBS microplast_analysis LABELS analysis)
endif()
# session 26: what run checks in a manifest, and that a failed run writes nothing (runs the program too)
if(TARGET microplast_analysis AND TARGET microplast-calibrate)
  microplast_add_gtest(test_analysis_manifest_checks SOURCES test_manifest_checks.cpp LIBS microplast_analysis LABELS analysis)
  target_compile_definitions(test_analysis_manifest_checks PRIVATE MICROPLAST_CALIBRATE="$<TARGET_FILE:microplast-calibrate>")
  add_dependencies(test_analysis_manifest_checks microplast-calibrate)
endif()
# session 31: microplast-calibrate's command line, fabric's rose figure, pairs of one state, the
# phi_cs warning of validate (runs the program)
if(TARGET microplast-calibrate)
  microplast_add_gtest(test_analysis_calibrate_cli SOURCES test_calibrate_cli.cpp LIBS microplast_analysis LABELS analysis)
  target_compile_definitions(test_analysis_calibrate_cli PRIVATE
    MICROPLAST_CALIBRATE="$<TARGET_FILE:microplast-calibrate>"
    MICROPLAST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")
  add_dependencies(test_analysis_calibrate_cli microplast-calibrate)
endif()
