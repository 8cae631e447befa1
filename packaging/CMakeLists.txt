# What an installed ironfit needs besides the program, the library and the magnetic model: the
# man page and the bash completion (both generated from the built binary's own help, so that
# they cannot drift from it), the systemd unit of `ironfit serve`, the copyright file; and
# CPack's Debian package of the whole install (docs/package.md).

set(IRONFIT_MANPAGE ${CMAKE_CURRENT_BINARY_DIR}/ironfit.1.gz)
add_custom_command(
  OUTPUT ${IRONFIT_MANPAGE}
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make_manpage.sh $<TARGET_FILE:ironfit> ${IRONFIT_MANPAGE}
  DEPENDS ironfit ${CMAKE_CURRENT_SOURCE_DIR}/make_manpage.sh
  COMMENT "Generating the man page ironfit(1) from ironfit help"
  VERBATIM)

# bash-completion loads a command's completion from a file named as the command.
set(IRONFIT_COMPLETION ${CMAKE_CURRENT_BINARY_DIR}/completions/ironfit)
add_custom_command(
  OUTPUT ${IRONFIT_COMPLETION}
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make_completion.sh $<TARGET_FILE:ironfit>
          ${CMAKE_CURRENT_SOURCE_DIR}/ironfit.bash-completion ${IRONFIT_COMPLETION}
  DEPENDS ironfit ${CMAKE_CURRENT_SOURCE_DIR}/make_completion.sh
          ${CMAKE_CURRENT_SOURCE_DIR}/ironfit.bash-completion
  COMMENT "Generating the bash completion of ironfit from ironfit help"
  VERBATIM)
add_custom_target(ironfit_package_files ALL DEPENDS ${IRONFIT_MANPAGE} ${IRONFIT_COMPLETION})

install(FILES ${IRONFIT_MANPAGE} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${IRONFIT_COMPLETION} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
# Installed, not enabled: the unit names /usr/bin/ironfit, the package's program. Relative to
# the prefix: /usr/lib/systemd/system (the same directory as /lib/systemd/system on a merged
# /usr, and searched by systemd on every Debian 12 system).
install(FILES ironfit.service DESTINATION lib/systemd/system)
install(FILES copyright DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/ironfit)

# The Debian package: `cpack -G DEB` in the build directory (docs/package.md).
set(IRONFIT_PACKAGE_MAINTAINER "ironfit maintainers <maintainers@ironfit.invalid>"
    CACHE STRING "Maintainer field of the Debian package (Name <address>)")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ironfit)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "ironfit")
set(CPACK_PACKAGE_CONTACT "${IRONFIT_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "magnetometer hard- and soft-iron calibration")
set(CPACK_PACKAGE_DESCRIPTION
    "ironfit calibrates magnetometers from raw samples recorded while the device is turned
through many orientations: a robust ellipsoid fit by nonlinear least squares (Ceres), quality
gates, reports, and outputs for firmware, ArduPilot and PX4.
The package holds the command ironfit (fit, apply, check, live, synth, field, sensors,
serve), the calibration service as a systemd unit (not enabled), the library libironfit
with its C++ header, CMake package and pkg-config file, and the World Magnetic Model
WMM2025.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${IRONFIT_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# Depends: from dpkg-shlibdeps, the run-time libraries of the program and libironfit only.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# A shlibs file for libironfit.so.0.6 (and the ldconfig trigger CPack adds for a library).
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "bash-completion")
# The Python module (python/), where built, is for one Python version (its ABI tag) and uses
# NumPy; dpkg-shlibdeps cannot see either (the module does not link libpython). Recommended,
# not required: the command and the library need no Python.
if(TARGET ironfit_python)
  get_directory_property(python_minor DIRECTORY ${PROJECT_SOURCE_DIR}/python
                         DEFINITION Python_VERSION_MINOR)
  math(EXPR python_next "${python_minor} + 1")
  set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
      "python3 (>= 3.${python_minor}~), python3 (<< 3.${python_next}), python3-numpy")
  string(APPEND CPACK_PACKAGE_DESCRIPTION "\nThe Python module ironfit binds the library.")
endif()
# Maintainer scripts: ldconfig (CPack's own, which these replace) and the systemd unit's
# handling that dh_installsystemd would add: stop on remove, an enablement removed on purge.
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm ${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# gzip at its default level: the package is a few MB and this is its build time that counts
# (tests/deb_package_test.sh makes one in every CI run).
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)
include(CPack)

# tests/deb_package_test.sh: builds the package, installs it into the system, checks what it
# installed, and purges it; only where CI or IRONFIT_PACKAGE_TEST=1 is set (else exit 77, a
# skip). It shares the build tree's install scripts and install_manifest.txt with the ctest
# `install` (tests/install_test.sh), hence the lock.
if(IRONFIT_BUILD_TESTS)
  add_test(NAME deb_package
           COMMAND ${PROJECT_SOURCE_DIR}/tests/deb_package_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(deb_package PROPERTIES
    LABELS package
    SKIP_RETURN_CODE 77
    RESOURCE_LOCK system_packages
    TIMEOUT 300)
endif()
