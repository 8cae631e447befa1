add_library(ironfit_io
  applied_csv.cc
  atomic_file.cc
  calibration_file.cc
  calibration_json.cc
  firmware_header.cc
  html_report.cc
  imu_samples.cc
  json_format.cc
  samples_csv.cc
  samples_writer.cc
  svg_plots.cc
  text_report.cc
  text_table.cc
  truth_json.cc
)
target_link_libraries(ironfit_io PUBLIC ironfit_sensors ironfit_solver nlohmann_json::nlohmann_json)
