# What a command does, once, for the command line and the service alike.
add_library(ironfit_pipeline
  apply.cc
  calibration_run.cc
  check.cc
  check_text.cc
  declared_units.cc
  field_reference.cc
  fit_parameters.cc
  imu_alignment.cc
  imu_samples.cc
  input_hints.cc
  live_session.cc
  spaced_samples.cc
  output_paths.cc
  run_outputs.cc
  synth.cc
)
target_link_libraries(ironfit_pipeline PUBLIC ironfit_report ironfit_io PRIVATE fmt::fmt)
# The sphere fits' sums (input_hints.cc) in vectorised loops: see solver/CMakeLists.txt.
set_source_files_properties(input_hints.cc PROPERTIES COMPILE_OPTIONS "-fopenmp-simd;-fno-math-errno")
