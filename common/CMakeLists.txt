add_library(ironfit_common atomic_file.cc)
target_include_directories(ironfit_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ironfit_common PUBLIC Threads::Threads)
