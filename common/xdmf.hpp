#pragma once
// XDMF 3 sidecars, so that ParaView opens the HDF5 files granmix writes: one writer for the DEM's grains
// (points with attributes) and the continuum's fields (a 2D co-rectilinear mesh per saved strain).
// Heavy data stays in the HDF5 file; each DataItem names "FILE.h5:/dataset". Written atomically.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace granmix::common {

// A dataset of the HDF5 file, Dimensions as XDMF lists them (slowest first).
struct XdmfData {
  std::vector<std::size_t> dimensions;
  std::string dataset;  // "FILE.h5:/group/name"
};

struct XdmfAttribute {
  std::string name;
  std::string type;    // "Scalar" or "Vector"
  std::string center;  // "Node" or "Cell"
  XdmfData data;
};

// One uniform grid at one time: either points (`points` set: an N x 3 XYZ dataset, Polyvertex topology)
// or a 2D co-rectilinear mesh of nx x ny cells of dx x dy from the origin.
struct XdmfGrid {
  std::string name;
  double time = 0.0;
  XdmfData points;  // empty dataset: the mesh below
  std::size_t nx = 0, ny = 0;
  double dx = 0.0, dy = 0.0;
  std::vector<XdmfAttribute> attributes;
};

// The document: one grid, or with `temporal_collection` a temporal collection named `collection_name`.
std::string xdmf_document(const std::vector<XdmfGrid>& grids, bool temporal_collection = false,
                          const std::string& collection_name = "");
void write_xdmf(const std::filesystem::path& path, const std::vector<XdmfGrid>& grids,
                bool temporal_collection = false, const std::string& collection_name = "");

}  // namespace granmix::common
