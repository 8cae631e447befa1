# The bundled World Magnetic Model, converted at build time from NOAA's WMM.COF into the files
# GeographicLib::MagneticModel reads (data/README.md). The output sits in the build tree
# beside the ironfit binary, where io/field_model.cc looks for it.
add_executable(wmm_to_geographiclib wmm_to_geographiclib.cc)

set(IRONFIT_MAGNETIC_DIR ${PROJECT_BINARY_DIR}/share/ironfit/magnetic)
add_custom_command(
  OUTPUT ${IRONFIT_MAGNETIC_DIR}/wmm2025.wmm ${IRONFIT_MAGNETIC_DIR}/wmm2025.wmm.cof
  COMMAND ${CMAKE_COMMAND} -E make_directory ${IRONFIT_MAGNETIC_DIR}
  COMMAND wmm_to_geographiclib ${CMAKE_CURRENT_SOURCE_DIR}/wmm2025/WMM.COF
          ${IRONFIT_MAGNETIC_DIR} wmm2025
  DEPENDS wmm_to_geographiclib ${CMAKE_CURRENT_SOURCE_DIR}/wmm2025/WMM.COF
  COMMENT "Converting WMM2025 (WMM.COF) for GeographicLib"
  VERBATIM)
add_custom_target(ironfit_magnetic_model ALL
  DEPENDS ${IRONFIT_MAGNETIC_DIR}/wmm2025.wmm ${IRONFIT_MAGNETIC_DIR}/wmm2025.wmm.cof)
# Every program that evaluates the model links ironfit_io (ironfit, ironfit_tests).
add_dependencies(ironfit_io ironfit_magnetic_model)
# Installed where an installed ironfit (bin/../share) and libironfit (IRONFIT_INSTALLED_MAGNETIC_DIR,
# io/field_model.cc) look for it.
install(FILES ${IRONFIT_MAGNETIC_DIR}/wmm2025.wmm ${IRONFIT_MAGNETIC_DIR}/wmm2025.wmm.cof
  DESTINATION ${CMAKE_INSTALL_DATADIR}/ironfit/magnetic)
