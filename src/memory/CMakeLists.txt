# Placeholder: the memory stage is built by its issue's work.
add_library(afford_memory INTERFACE)
add_library(afford::memory ALIAS afford_memory)
