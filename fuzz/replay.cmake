# Every saved fuzz input replayed through its target's checks by ctest, in the normal build
# (gcc, no libFuzzer): <target>_replay is the target's code with fuzz/replay_main.cc as main,
# given the directory fuzz/regressions/<target>/, whose files it lists when the test runs. An
# input dropped into that directory is replayed without editing any list. Included from
# tests/CMakeLists.txt.
include(${CMAKE_CURRENT_LIST_DIR}/targets.cmake)
foreach(target ${IRONFIT_FUZZ_TARGETS})
  add_executable(${target}_replay ${CMAKE_CURRENT_LIST_DIR}/${target}.cc
                                  ${CMAKE_CURRENT_LIST_DIR}/replay_main.cc)
  target_link_libraries(${target}_replay PRIVATE ironfit_pipeline)
  add_test(NAME fuzz_regressions.${target}
           COMMAND ${target}_replay ${CMAKE_CURRENT_LIST_DIR}/regressions/${target})
endforeach()
