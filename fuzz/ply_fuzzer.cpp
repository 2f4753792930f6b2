// PLY reader: any bytes in a .ply file; what it accepts must survive a write and a read in both encodings.
#include "clouds.hpp"
#include "fuzz_target.hpp"
#include "recal/io/point_cloud_io.hpp"

namespace {

using namespace recal;

void write_seeds(const std::filesystem::path& dir) {
  for (PlyEncoding e : {PlyEncoding::kAscii, PlyEncoding::kBinaryLittleEndian}) {
    const std::string name = to_string(e);
    fuzz::write_seed(dir, "full_" + name + ".ply", format_ply(fuzz::seed_cloud(6, true), e));
    fuzz::write_seed(dir, "xyz_" + name + ".ply", format_ply(fuzz::seed_cloud(5, false), e));
  }
  // What mesh tools write: faces with list properties, doubles, float colours, big endian.
  fuzz::write_seed(dir, "mesh_ascii.ply",
                   "ply\nformat ascii 1.0\ncomment a mesh\nobj_info x\nelement vertex 3\nproperty double x\n"
                   "property double y\nproperty double z\nproperty float red\nproperty float green\n"
                   "property float blue\nproperty float scalar_intensity\nelement face 1\n"
                   "property list uchar int vertex_indices\nend_header\n0 0 0 1 0 0 5\n1 0 0 0 1 0 6\n"
                   "0 1 0 0 0 1 7\n3 0 1 2\n");
  std::string big = "ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                    "property float z\nproperty ushort red\nproperty ushort green\nproperty ushort blue\n"
                    "element face 1\nproperty list uchar uint vertex_indices\nend_header\n";
  const unsigned char vertex[] = {0x3f, 0x80, 0, 0, 0x40, 0, 0, 0, 0x40, 0x40, 0, 0, 0xff, 0xff, 0, 0, 0x80, 0};
  for (int i = 0; i < 2; ++i) big.append(reinterpret_cast<const char*>(vertex), sizeof vertex);
  const unsigned char face[] = {2, 0, 0, 0, 0, 0, 0, 0, 1};
  big.append(reinterpret_cast<const char*>(face), sizeof face);
  fuzz::write_seed(dir, "big_endian.ply", big);
}

void fuzz_one(std::string_view input) {
  const auto file = fuzz::write_scratch_file("input.ply", input);
  PointCloudFileInfo info;
  const PointCloud cloud = read_ply(file, &info);
  fuzz::check(info.points_in_file >= cloud.size(), "a PLY cloud has more points than the file");
  const PlyEncoding encoding = input.size() % 2 ? PlyEncoding::kAscii : PlyEncoding::kBinaryLittleEndian;
  const PointCloud back = parse_ply(format_ply(cloud, encoding), "round trip");
  fuzz::check(fuzz::same_cloud(cloud, back), "a PLY cloud read back differs from the cloud written");
}

}  // namespace

RECAL_FUZZ_TARGET(write_seeds, fuzz_one)
