microplast_add_gtest(test_support SOURCES test_csv.cpp test_plot.cpp LIBS microplast_support)
if(TARGET test_support)
  target_compile_definitions(test_support PRIVATE MICROPLAST_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
