# granmix::common — pieces shared by every module: statistics (block averages), the mixing-width
# routine used by both DEM and continuum, atomic output directories, small JSON/HDF5 helpers, the XDMF
# sidecar writer. (The
# comparison of their outputs is compare/, above both.)
granmix_add_library(common
  statistics.cpp
  output_dir.cpp
  hdf5_file.cpp
  mixing.cpp
  xdmf.cpp
  shear_summary.cpp
  child_process.cpp)
target_link_libraries(granmix_common PUBLIC granmix_hdf5 nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
