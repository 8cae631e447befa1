add_library(ironfit_common INTERFACE)
target_include_directories(ironfit_common INTERFACE ${PROJECT_SOURCE_DIR})
