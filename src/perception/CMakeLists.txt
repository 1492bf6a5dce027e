# Placeholder: the perception stage is built by its issue's work.
add_library(afford_perception INTERFACE)
add_library(afford::perception ALIAS afford_perception)
