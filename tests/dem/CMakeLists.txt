# DEM tests (issue 3): reduced specimens, each asserting a number fixed by physics.
microplast_add_gtest(test_dem_physics SOURCES test_physics.cpp LIBS microplast_dem LABELS dem)
microplast_add_gtest(test_dem_scenario SOURCES test_scenario.cpp LIBS microplast_dem LABELS dem)
microplast_add_gtest(test_dem_preparation SOURCES test_preparation.cpp LIBS microplast_dem LABELS dem)
microplast_add_gtest(test_dem_speed_paths SOURCES test_speed_paths.cpp LIBS microplast_dem LABELS dem)
microplast_add_gtest(test_dem_compaction SOURCES test_compaction.cpp LIBS microplast_dem LABELS dem)
microplast_add_gtest(test_dem_start_from SOURCES test_start_from.cpp LIBS microplast_dem LABELS dem)
microplast_add_gtest(test_dem_loading_steps SOURCES test_loading_steps.cpp LIBS microplast_dem LABELS dem)
microplast_add_gtest(test_dem_shear_start SOURCES test_shear_start.cpp LIBS microplast_dem LABELS dem)
target_compile_definitions(test_dem_shear_start PRIVATE MICROPLAST_DEM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
# The two programs as a user runs them (exit codes, messages, the bench's last line).
microplast_add_gtest(test_dem_cli SOURCES test_cli.cpp LIBS microplast_dem LABELS dem)
target_compile_definitions(test_dem_cli PRIVATE
  MICROPLAST_DEM_EXE="$<TARGET_FILE:microplast-dem>"
  MICROPLAST_DEM_BENCH_EXE="$<TARGET_FILE:microplast-dem-bench>"
  MICROPLAST_DEM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(test_dem_cli microplast-dem microplast-dem-bench)
