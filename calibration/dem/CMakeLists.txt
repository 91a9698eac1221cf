# microplast_dem: the embedded 2D DEM (issue 3). Contact kernels
# (contact_law.hpp), particles + neighbour list + integrator + walls
# (simulation.*), packings (packing.*), scenario stages, servo and outputs
# (scenario.*, output.*). Programs: microplast-dem, microplast-dem-bench.
add_library(microplast_dem STATIC
  src/simulation.cpp
  src/packing.cpp
  src/scenario.cpp
  src/output.cpp)
add_library(microplast::dem ALIAS microplast_dem)
target_include_directories(microplast_dem PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(microplast_dem PUBLIC microplast_support nlohmann_json::nlohmann_json)
if(OpenMP_CXX_FOUND)
  target_link_libraries(microplast_dem PUBLIC OpenMP::OpenMP_CXX)
endif()
microplast_set_warnings(microplast_dem)
# sqrt without the errno check (no branch + libm call per contact); results unchanged
target_compile_options(microplast_dem PRIVATE -fno-math-errno)

add_executable(microplast-dem apps/main.cpp)
target_link_libraries(microplast-dem PRIVATE microplast_dem)
target_include_directories(microplast-dem PRIVATE ${CLI11_INCLUDE_DIR})
microplast_set_warnings(microplast-dem)

add_executable(microplast-dem-bench apps/bench.cpp)
target_link_libraries(microplast-dem-bench PRIVATE microplast_dem)
microplast_set_warnings(microplast-dem-bench)
