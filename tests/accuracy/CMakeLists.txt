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
endif()
