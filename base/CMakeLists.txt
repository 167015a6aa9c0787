# The vocabulary below every module: config field descriptions, ranges, number formatting, the
# atomic file write, the bounded file read, and GAITLAB_DEMAND (docs/design.md §2). Header-only but
# for the demand's out-of-line failure path.
add_library(base STATIC demand.cpp)
target_include_directories(base PUBLIC ${PROJECT_SOURCE_DIR})
