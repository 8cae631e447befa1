# libFuzzer targets (IRONFIT_FUZZ=ON, clang only): see tests/sanitize.sh, which builds them
# with AddressSanitizer and UndefinedBehaviorSanitizer and runs them on fuzz/corpus. Their
# saved regressions are replayed in every build, without libFuzzer (fuzz/replay.cmake).
#
# libFuzzer steers by the coverage of the code under test, so the libraries it calls are
# compiled with -fsanitize=fuzzer-no-link (coverage counters and comparison hooks, no main).
# Those hooks are defined by the sanitizer runtimes, which is why the whole build must be
# sanitized (CMAKE_CXX_FLAGS with -fsanitize=address): otherwise the ironfit executable and the
# tests, which link the same libraries, would not link.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "IRONFIT_FUZZ needs clang (libFuzzer); the fuzz targets are not built with "
                  "${CMAKE_CXX_COMPILER_ID}")
  return()
endif()
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
  message(FATAL_ERROR "IRONFIT_FUZZ needs a sanitized build: configure as tests/sanitize.sh "
                      "does (CMAKE_CXX_FLAGS with -fsanitize=address,undefined)")
endif()

set(coverage -fsanitize=fuzzer-no-link
    -fsanitize-coverage-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/coverage_ignorelist.txt)
foreach(library ironfit_common ironfit_sensors ironfit_io ironfit_report ironfit_pipeline)
  target_compile_options(${library} PRIVATE ${coverage})
endforeach()
# The solver's integer comparisons are loop bounds; its decisions compare doubles, which the
# comparison hooks do not see. Edge coverage alone guides it (fuzzer-no-link's hooks cannot be
# turned off one by one, so its coverage is spelt out).
target_compile_options(ironfit_solver PRIVATE -fsanitize-coverage=inline-8bit-counters,pc-table
  -fsanitize-coverage-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/coverage_ignorelist.txt)

include(${CMAKE_CURRENT_SOURCE_DIR}/targets.cmake)
foreach(target ${IRONFIT_FUZZ_TARGETS})
  add_executable(${target} ${target}.cc)
  target_link_libraries(${target} PRIVATE ironfit_pipeline)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer ${coverage})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
