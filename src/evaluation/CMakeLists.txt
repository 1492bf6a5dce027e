# Placeholder: the evaluation stage is built by its issue's work.
add_library(afford_evaluation INTERFACE)
add_library(afford::evaluation ALIAS afford_evaluation)
