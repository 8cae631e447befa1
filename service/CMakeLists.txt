# The calibration service's storage: SQLite by default, PostgreSQL (libpq, Debian libpq-dev) for a
# postgresql:// URI. SQLite, libpq, zlib and libdeflate stay private: the header names none of them.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET GLOBAL libpq)
# Samples are compressed by libdeflate (Debian libdeflate-dev) and read back by zlib
# (store_sql.h says why).
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET GLOBAL libdeflate)
add_library(ironfit_store attempt_store.cc calibration_store.cc store_health.cc store_schema.cc
  store_vfs.cc wal_checkpointer.cc postgres_attempts.cc postgres_schema.cc postgres_store.cc)
target_link_libraries(ironfit_store PUBLIC ironfit_common PRIVATE SQLite::SQLite3 ZLIB::ZLIB
  PkgConfig::LIBDEFLATE PkgConfig::LIBPQ glog::glog)

# The HTTP service: Debian's cpp-httplib, a compiled library whose header must see the same
# CPPHTTPLIB_* options as the library was built with; pkg-config gives them.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
add_library(ironfit_service
  calibration_reads.cc
  calibration_service.cc
  front_stream.cc
  http_front.cc
  live_http.cc
  serve.cc
  service_metrics.cc
  service_responses.cc
  service_routes.cc
  stored_outputs.cc
)
target_link_libraries(ironfit_service PUBLIC ironfit_pipeline ironfit_store PkgConfig::HTTPLIB
  Threads::Threads PRIVATE glog::glog)
