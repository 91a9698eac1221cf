# tests/accuracy: the reference solution against closed forms, and (once the
# core library exists) the conclusions of docs/accuracy.md at small size.
if(TARGET microplast_accuracy_reference)
  microplast_add_gtest(accuracy_reference_test
    SOURCES reference_test.cpp
    LIBS microplast_accuracy_reference
    LABELS accuracy)
endif()
if(TARGET microplast_accuracy AND TARGET microplast_material AND
   EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/conclusions_test.cpp)
  microplast_add_gtest(accuracy_conclusions_test
    SOURCES conclusions_test.cpp
    LIBS microplast_accuracy
    LABELS accuracy)
  # The failure maps (AccuracyConclusions.KnownFailureCasesOnTheMapsFailSafely):
  # ~5 s in Release, 226 s under ASan/UBSan; the label keeps it out of
  # test.sh's sanitizer stage (ctest -LE 'heavy|nosanitize|package' matches
  # the substring) and in the Release stage. One label only: a list
  # ("accuracy;nosanitize") reaches set_tests_properties flattened through
  # microplast_add_gtest and only the first would apply.
  microplast_add_gtest(accuracy_failure_maps_test
    SOURCES failure_maps_test.cpp
    LIBS microplast_accuracy
    LABELS accuracy_nosanitize)
endif()
# microplast-accuracy fe's command line against a stand-in for fe_demo
# (no deal.II needed): which runs get --explicit-set.
if(TARGET microplast-accuracy)
  microplast_add_gtest(accuracy_fe_cli_test
    SOURCES fe_cli_test.cpp
    LABELS accuracy)
  target_compile_definitions(accuracy_fe_cli_test PRIVATE MICROPLAST_ACCURACY_EXE="$<TARGET_FILE:microplast-accuracy>")
  add_dependencies(accuracy_fe_cli_test microplast-accuracy)
endif()
