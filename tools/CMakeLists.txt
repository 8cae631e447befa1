# The command's own sources are compiled into the executable, not a library: gflags' DEFINE_*
# registrations in an unreferenced archive member would be dropped by the linker.
add_executable(ironfit
  apply_command.cc
  check_command.cc
  command_line.cc
  commands.cc
  field_command.cc
  fit_command.cc
  fit_flags.cc
  live_command.cc
  live_loop.cc
  sensor_flags.cc
  sensors_command.cc
  serve_command.cc
  synth_command.cc
  ironfit_main.cc
)
target_link_libraries(ironfit PRIVATE ironfit_pipeline ironfit_service gflags glog::glog)
set_target_properties(ironfit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS ironfit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
