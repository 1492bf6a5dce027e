# Placeholder: the fusion stage is built by its issue's work.
add_library(afford_fusion INTERFACE)
add_library(afford::fusion ALIAS afford_fusion)
