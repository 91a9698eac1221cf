# A minimal outside project: nothing of microplast's source tree is visible here.
cmake_minimum_required(VERSION 3.20)
project(microplast_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(microplast 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE microplast::material)
