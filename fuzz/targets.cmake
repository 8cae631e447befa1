# The fuzz targets, named once: fuzz/CMakeLists.txt builds them with libFuzzer, and
# fuzz/replay.cmake builds each with fuzz/replay_main.cc to replay its saved regressions in
# every build. Each is fuzz/<name>.cc, its inputs fuzz/{corpus,regressions,dicts}/<name>*.
set(IRONFIT_FUZZ_TARGETS samples_csv_fuzzer calibration_file_fuzzer fit_pipeline_fuzzer motioncal_fuzzer ulog_fuzzer)
