# eval: metrics and alignments (body only).
add_library(mannequin_eval STATIC metrics.cpp)
add_library(mannequin::eval ALIAS mannequin_eval)
target_link_libraries(mannequin_eval PUBLIC mannequin::body)
