# The public C++ interface (include/ironfit/ironfit.h) as the shared library libironfit.so: the
# layers' static libraries behind the functions of that one header, and only those exported
# (exports.map), so the internals can change without breaking a program built against it.
add_library(ironfit_library SHARED
  library_calibrate.cc
  library_results.cc
  library_samples.cc
)
add_library(ironfit::ironfit ALIAS ironfit_library)
set_target_properties(ironfit_library PROPERTIES
  OUTPUT_NAME ironfit
  EXPORT_NAME ironfit
  VERSION ${PROJECT_VERSION}
  # While 0.x a minor version may change the interface (ironfitConfigVersion below), so the
  # soname names it: a program built against 0.6 never loads 0.7's library.
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
target_include_directories(ironfit_library PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(ironfit_library PRIVATE ironfit_pipeline glog::glog)
target_link_options(ironfit_library PRIVATE
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map -Wl,--no-undefined)

# Installed: the library, its one header, a CMake package (find_package(ironfit) gives
# ironfit::ironfit) and a pkg-config file.
install(TARGETS ironfit_library EXPORT ironfitTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_SOURCE_DIR}/include/ironfit/ironfit.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ironfit)
set(IRONFIT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ironfit)
install(EXPORT ironfitTargets NAMESPACE ironfit:: DESTINATION ${IRONFIT_CMAKE_DIR})
include(CMakePackageConfigHelpers)
configure_package_config_file(ironfitConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/ironfitConfig.cmake INSTALL_DESTINATION ${IRONFIT_CMAKE_DIR})
# 0.x: a minor version may change the interface, so only the same minor version is compatible.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ironfitConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ironfitConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/ironfitConfigVersion.cmake DESTINATION ${IRONFIT_CMAKE_DIR})
# The prefix as a path from the .pc file's own directory, so that the file stays right in a
# prefix given only at install time (`cmake --install --prefix`, a package's staging root).
file(RELATIVE_PATH IRONFIT_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
configure_file(ironfit.pc.in ${CMAKE_CURRENT_BINARY_DIR}/ironfit.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ironfit.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
