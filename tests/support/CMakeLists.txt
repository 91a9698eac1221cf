microplast_add_gtest(test_support SOURCES test_csv.cpp test_plot.cpp test_manifest_entry.cpp test_version.cpp LIBS microplast_support nlohmann_json::nlohmann_json)
if(TARGET test_support)
  target_compile_definitions(test_support PRIVATE MICROPLAST_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                 MICROPLAST_TEST_PROJECT_VERSION="${PROJECT_VERSION}")
endif()
