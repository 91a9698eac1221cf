# tests/: GoogleTest suites registered with ctest. Every test asserts a number
# that physics or mathematics fixes, with its tolerance stated in the test.
# Each area lives in its own folder with its own CMakeLists.txt and uses
# microplast_add_gtest().
find_package(GTest REQUIRED)
include(GoogleTest)

# microplast_add_gtest(<name> SOURCES <files...> LIBS <targets...> [LABELS <labels...>])
function(microplast_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
  microplast_set_warnings(${name})
  # gtest_discover_tests (CMake 3.25) flattens a list-valued property: with
  # LABELS "umat;nosanitize" only the first label reached ctest. The labels are
  # therefore joined into one ("umat_nosanitize"); ctest -L / -LE match labels
  # as regular expressions, so -L umat and -LE nosanitize both still apply.
  list(JOIN ARG_LABELS "_" label)
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    DISCOVERY_TIMEOUT 120
    PROPERTIES LABELS "${label}")
endfunction()

file(GLOB children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT children)
# Areas whose module is switched off (MICROPLAST_WITH_CALIBRATION=OFF, ...)
# are skipped here, so every configuration builds.
set(microplast_area_dem_requires microplast_dem)
set(microplast_area_analysis_requires microplast_analysis)
foreach(child ${children})
  if(DEFINED microplast_area_${child}_requires AND NOT TARGET ${microplast_area_${child}_requires})
    message(STATUS "tests/${child}: skipped (${microplast_area_${child}_requires} not built)")
    continue()
  endif()
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child} AND
     EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
    add_subdirectory(${child})
  endif()
endforeach()
