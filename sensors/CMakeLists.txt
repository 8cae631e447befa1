add_library(ironfit_sensors sensor_chain.cc sensor_registry.cc)
target_link_libraries(ironfit_sensors PUBLIC ironfit_common Eigen3::Eigen)
