include(GoogleTest)

add_executable(ironfit_tests
  accel_alignment_test.cc
  alignment_cli_test.cc
  apply_cli_test.cc
  atomic_output_test.cc
  output_set_test.cc
  postgres_replicas_test.cc
  postgres_store_test.cc
  autopilot_params_test.cc
  bad_input_cases.cc
  bad_input_test.cc
  outcome_test.cc
  pipeline_test.cc
  utf8_test.cc
  calibration_json_test.cc
  calibration_store_test.cc
  check_cli_test.cc
  counts_fit_test.cc
  coverage_test.cc
  ellipsoid_cost_test.cc
  rms_causes_test.cc
  ellipsoid_fit_test.cc
  extremes_test.cc
  field_cli_test.cc
  field_model_test.cc
  firmware_formula_test.cc
  firmware_judgement_test.cc
  firmware_header_test.cc
  fuzz_regressions_test.cc
  html_report_test.cc
  imu_calibration_test.cc
  imu_samples_test.cc
  input_hints_test.cc
  json_format_test.cc
  line_source_test.cc
  live_session_test.cc
  live_cli_test.cc
  live_device.cc
  live_http_test.cc
  devtools_browser.cc
  live_page_test.cc
  motioncal_packet_test.cc
  method_summaries_test.cc
  ironfit_cli_test.cc
  minmax_test.cc
  motioncal_test.cc
  positive_definite_test.cc
  quality_gates_test.cc
  real_data_test.cc
  residual_stats_test.cc
  robust_start_test.cc
  select_nth_test.cc
  gross_values.cc
  samples_csv_test.cc
  samples_csv_inputs_test.cc
  file_bytes_test.cc
  samples_reader_test.cc
  server_process.cc
  service_front_test.cc
  front_stream_test.cc
  service_load.cc
  load_connection.cc
  service_store_test.cc
  store_vfs_test.cc
  count_newlines_test.cc
  wal_checkpointer_test.cc
  service_test.cc
  sensor_chain_test.cc
  sensor_registry_test.cc
  sphere_directions_test.cc
  direction_uncertainty_test.cc
  chunk_loss_test.cc
  test_main.cc
  svg_plots_test.cc
  text_table_test.cc
  ulog_test.cc
)
target_link_libraries(ironfit_tests PRIVATE ironfit_pipeline ironfit_service ironfit_store SQLite::SQLite3 ZLIB::ZLIB
  PkgConfig::LIBPQ GTest::gtest)
target_compile_definitions(ironfit_tests PRIVATE
  IRONFIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  IRONFIT_BINARY="$<TARGET_FILE:ironfit>")
add_dependencies(ironfit_tests ironfit)
# The suite's own code drives the libraries (built as the build type says) and does little
# arithmetic itself, so it is compiled for the compiler's time, not for speed: at Release's -O3
# the suite's 60 files were 1,100 of the 1,900 CPU seconds of a whole build on the CI machine;
# -O1 takes a third of -O3's time on the slowest (bad_input_cases.cc: 40 s -> 14 s).
# tests/sanitize.sh gives -O0 (IRONFIT_TEST_OPTIMIZATION) for its slower instrumented build.
set(IRONFIT_TEST_OPTIMIZATION "-O1" CACHE STRING "Optimization flag of the test suite's own code")
target_compile_options(ironfit_tests PRIVATE ${IRONFIT_TEST_OPTIMIZATION})
gtest_discover_tests(ironfit_tests DISCOVERY_TIMEOUT 60)

add_test(NAME layering COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.sh ${PROJECT_SOURCE_DIR})

# Every file of fuzz/regressions/<target>/ through its fuzz target's checks.
include(${PROJECT_SOURCE_DIR}/fuzz/replay.cmake)
# Files under 600 lines outside tests/, functions under 80 in solver/, pipeline/ and report/;
# shape_checker proves on hand-made files that the check can fail.
add_test(NAME shape COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/shape_test.sh ${PROJECT_SOURCE_DIR})
add_test(NAME shape_checker COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/shape_test.sh --self-test)
# The documentation's sample outputs, links and wording against the build (tests/docs_test.sh).
add_test(NAME docs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs_test.sh $<TARGET_FILE_DIR:ironfit>)

# `cmake --install` into a scratch prefix, and a separate project built against it
# (tests/consumer/) that must print the command line's numbers (tests/install_test.sh).
add_test(NAME install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR})
# The prefix's model must be found without IRONFIT_MAGNETIC_DIR (io/field_model.h).
set_tests_properties(install PROPERTIES LABELS package TIMEOUT 300 RESOURCE_LOCK system_packages
  ENVIRONMENT_MODIFICATION IRONFIT_MAGNETIC_DIR=unset:)

# The PostgreSQL store against a server the script starts, two replicas under load with one
# killed, and nginx in front of two (tests/postgres_test.sh); 77 = skipped (no PostgreSQL or nginx,
# CI not set). One PostgreSQL test at a time.
add_test(NAME postgres COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/postgres_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(postgres PROPERTIES LABELS package TIMEOUT 120 SKIP_RETURN_CODE 77
  RESOURCE_LOCK postgres)

# Benchmarks and report tools are not run by ctest (speed is measured, not asserted) and not
# built by default (they were a minute of CI's 30): `cmake --build build --target benchmarks`.
# tests/fit_benchmark.sh and tests/service_benchmark.sh build what they run.
add_executable(csv_read_benchmark EXCLUDE_FROM_ALL csv_read_benchmark.cc)
target_link_libraries(csv_read_benchmark PRIVATE ironfit_io benchmark::benchmark)

# Requests per second and latency of `ironfit serve` (tests/service_benchmark.sh runs it).
add_executable(service_benchmark EXCLUDE_FROM_ALL service_benchmark.cc service_load.cc
  load_connection.cc)
target_link_libraries(service_benchmark PRIVATE ironfit_solver Threads::Threads)

# The floor that tests/fit_benchmark.sh compares the whole `ironfit fit` run with.
add_executable(csv_floor EXCLUDE_FROM_ALL csv_floor.cc)

# The README's accuracy table over 50 seeds (tests assert the bounds on fewer).
add_executable(accuracy_report EXCLUDE_FROM_ALL accuracy_report.cc)
add_executable(robustness_report EXCLUDE_FROM_ALL robustness_report.cc gross_values.cc)
target_link_libraries(robustness_report PRIVATE ironfit_io ironfit_solver)
target_compile_definitions(robustness_report PRIVATE IRONFIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(accuracy_report PRIVATE ironfit_solver)

# Accelerometer alignment over 50 seeds and misalignments of 1-5 degrees (issue 15's table).
add_executable(alignment_report EXCLUDE_FROM_ALL alignment_report.cc)
target_link_libraries(alignment_report PRIVATE ironfit_solver)

# `ironfit live`'s refit and per-line cost beside their floors (docs/performance.md).
add_executable(live_refit_benchmark EXCLUDE_FROM_ALL live_refit_benchmark.cc)
target_link_libraries(live_refit_benchmark PRIVATE ironfit_pipeline benchmark::benchmark)
# One calibration as the service runs it, 200 to a million samples, beside its floor (issue 16).
add_executable(calibrate_benchmark EXCLUDE_FROM_ALL calibrate_benchmark.cc)
target_link_libraries(calibrate_benchmark PRIVATE ironfit_pipeline benchmark::benchmark)

# Each stage of a service POST's CPU, for the service benchmark's body.
add_executable(request_stages_benchmark EXCLUDE_FROM_ALL request_stages_benchmark.cc
  service_load.cc load_connection.cc)
target_link_libraries(request_stages_benchmark PRIVATE ironfit_service benchmark::benchmark)

add_custom_target(benchmarks DEPENDS calibrate_benchmark request_stages_benchmark csv_read_benchmark service_benchmark
  csv_floor accuracy_report robustness_report alignment_report live_refit_benchmark)
