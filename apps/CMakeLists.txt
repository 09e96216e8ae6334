add_executable(pgloc pgloc/main.cc)
target_link_libraries(pgloc PRIVATE pgloc_pipeline gflags)
