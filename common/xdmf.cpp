#include "common/xdmf.hpp"

#include <sstream>

#include "common/number_format.hpp"
#include "common/output_dir.hpp"

namespace granmix::common {

namespace {

std::string dimensions(const std::vector<std::size_t>& dims) {
  std::ostringstream out;  // (not string + to_string: GCC 12 -Wrestrict false positive)
  for (std::size_t k = 0; k < dims.size(); ++k) out << (k ? " " : "") << dims[k];
  return out.str();
}

void data_item(std::ostringstream& out, const XdmfData& data, const std::string& indent) {
  out << indent << "<DataItem Dimensions=\"" << dimensions(data.dimensions)
      << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << data.dataset << "</DataItem>\n";
}

void grid(std::ostringstream& out, const XdmfGrid& g, const std::string& indent) {
  out << indent << "<Grid Name=\"" << g.name << "\" GridType=\"Uniform\">\n";
  out << indent << "  <Time Value=\"" << format_number(g.time, 17) << "\"/>\n";
  if (!g.points.dataset.empty()) {
    const std::size_t n = g.points.dimensions.empty() ? 0 : g.points.dimensions.front();
    out << indent << "  <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
        << "\" NodesPerElement=\"1\"/>\n";
    out << indent << "  <Geometry GeometryType=\"XYZ\">\n";
    data_item(out, g.points, indent + "    ");
    out << indent << "  </Geometry>\n";
  } else {
    // Node counts, slowest (y) first; ORIGIN_DXDY lists y before x likewise.
    out << indent << "  <Topology TopologyType=\"2DCoRectMesh\" Dimensions=\"" << g.ny + 1 << " " << g.nx + 1
        << "\"/>\n";
    out << indent << "  <Geometry GeometryType=\"ORIGIN_DXDY\">\n";
    out << indent << "    <DataItem Dimensions=\"2\" Format=\"XML\">0 0</DataItem>\n";
    out << indent << "    <DataItem Dimensions=\"2\" Format=\"XML\">" << format_number(g.dy, 17) << " "
        << format_number(g.dx, 17) << "</DataItem>\n";
    out << indent << "  </Geometry>\n";
  }
  for (const auto& a : g.attributes) {
    out << indent << "  <Attribute Name=\"" << a.name << "\" AttributeType=\"" << a.type << "\" Center=\""
        << a.center << "\">\n";
    data_item(out, a.data, indent + "    ");
    out << indent << "  </Attribute>\n";
  }
  out << indent << "</Grid>\n";
}

}  // namespace

std::string xdmf_document(const std::vector<XdmfGrid>& grids, bool temporal_collection,
                          const std::string& collection_name) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n  "
         "<Domain>\n";
  if (temporal_collection) {
    out << "    <Grid Name=\"" << collection_name
        << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& g : grids) grid(out, g, "      ");
    out << "    </Grid>\n";
  } else {
    for (const auto& g : grids) grid(out, g, "    ");
  }
  out << "  </Domain>\n</Xdmf>\n";
  return out.str();
}

void write_xdmf(const std::filesystem::path& path, const std::vector<XdmfGrid>& grids,
                bool temporal_collection, const std::string& collection_name) {
  write_text_atomically(path, xdmf_document(grids, temporal_collection, collection_name));
}

}  // namespace granmix::common
