# Placeholder: the selection stage is built by its issue's work.
add_library(afford_selection INTERFACE)
add_library(afford::selection ALIAS afford_selection)
