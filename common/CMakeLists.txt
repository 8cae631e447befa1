# Rules that cut across layers, each stated once: status and outcomes, UTF-8, limits,
# parallelism, the atomic file.
add_library(ironfit_common
  atomic_file.cc
  outcome.cc
  parallel_for.cc
  utf8.cc
)
target_include_directories(ironfit_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ironfit_common PUBLIC Threads::Threads)
