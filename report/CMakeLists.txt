# What people and firmware read: the text and HTML reports, SVG plots, the C header.
add_library(ironfit_report
  firmware_header.cc
  html_report.cc
  svg_plots.cc
  text_report.cc
  text_table.cc
)
target_link_libraries(ironfit_report PUBLIC ironfit_io)
