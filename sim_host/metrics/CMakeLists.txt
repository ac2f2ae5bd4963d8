# Step-response and error metrics for logged runs (host only: uses std::vector).
add_library(softjoint_metrics STATIC step_metrics.cpp)
target_include_directories(softjoint_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
softjoint_project_warnings(softjoint_metrics)
