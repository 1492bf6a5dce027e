# In the build tree: build/examples/hello_afford. The same program builds as its
# own project against an installed afford (examples/hello_afford/CMakeLists.txt,
# the install test scripts/test-install).
add_executable(hello_afford hello_afford/hello_afford.cc)
target_link_libraries(hello_afford PRIVATE afford::afford)
