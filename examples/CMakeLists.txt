add_executable(hello_afford hello_afford.cc)
target_link_libraries(hello_afford PRIVATE afford::hierarchy afford::io)
