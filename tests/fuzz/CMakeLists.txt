# libFuzzer targets (configure with -DPGLOC_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++).
