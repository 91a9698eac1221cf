# An outside project finds the installed material library with
# find_package(microplast) and links it (issue 2). The test installs this
# build into a scratch prefix, configures and builds tests/package/consumer
# against it, and runs the consumer, which integrates one modified Cam-clay
# step and checks it against the closed-form elastic answer.
if(NOT TARGET microplast_material)
  message(STATUS "tests/package: microplast_material not built yet, package test skipped")
  return()
endif()
set(prefix ${CMAKE_CURRENT_BINARY_DIR}/install)
set(consumer_build ${CMAKE_CURRENT_BINARY_DIR}/consumer-build)
add_test(NAME package.find_package_and_link
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR}
    -DPREFIX=${prefix}
    -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DCONSUMER_BUILD=${consumer_build}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_package_test.cmake)
set_tests_properties(package.find_package_and_link PROPERTIES LABELS "package" TIMEOUT 600)
