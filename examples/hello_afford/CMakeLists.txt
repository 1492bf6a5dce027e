# hello_afford as a project of its own, built against an installed afford:
#   cmake -S examples/hello_afford -B build-hello -DCMAKE_PREFIX_PATH=P
#   cmake --build build-hello && build-hello/hello_afford
cmake_minimum_required(VERSION 3.25)
project(hello_afford LANGUAGES CXX)

find_package(afford 0.2 REQUIRED)

add_executable(hello_afford hello_afford.cc)
target_link_libraries(hello_afford PRIVATE afford::afford)
install(TARGETS hello_afford RUNTIME DESTINATION bin)
