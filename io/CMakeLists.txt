# File formats: samples readers and writers, the calibration file, the truth file, applied CSV.
add_library(ironfit_io
  applied_csv.cc
  calibration_file.cc
  calibration_json.cc
  csv_header.cc
  csv_rows.cc
  csv_tokens.cc
  field_model.cc
  file_bytes.cc
  json_format.cc
  live_lines.cc
  line_source.cc
  motioncal.cc
  samples_csv.cc
  samples_reader.cc
  samples_writer.cc
  sigbus_guard.cc
  text_file.cc
  truth_json.cc
  ulog_format.cc ulog_reader.cc ulog_samples.cc
)
target_link_libraries(ironfit_io PUBLIC ironfit_sensors ironfit_solver nlohmann_json::nlohmann_json)
target_link_libraries(ironfit_io PRIVATE ${GeographicLib_LIBRARIES})  # field_model.cc
# Where `cmake --install` puts the magnetic model (data/CMakeLists.txt): the last place
# io/field_model.cc looks, for programs outside the prefix's bin/ that link libironfit.
set_source_files_properties(field_model.cc PROPERTIES COMPILE_DEFINITIONS
  IRONFIT_INSTALLED_MAGNETIC_DIR="${CMAKE_INSTALL_FULL_DATADIR}/ironfit/magnetic")
