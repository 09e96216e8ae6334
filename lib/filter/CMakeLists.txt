# Baseline estimators to compare the pose graph against (issue 11).
add_library(pgloc_filter ekf.cc)
target_link_libraries(pgloc_filter PUBLIC pgloc_common)
