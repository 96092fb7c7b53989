// The `.vdb` writer of `convert` and `simulate` (vdb.h write_vdb): float fog-volume grids (the
// density and each channel) through OpenVDB,
// written to a temporary file and renamed into place like every other output.
#include <cmath>
#include <cstdio>

#include <unistd.h>

#include <openvdb/io/File.h>

#include "volume/vdb.h"
#include "volume/vdb/grid.h"

namespace vr {

using vdb::guarded;
using vdb::initialize_openvdb;

namespace {

// One float fog-volume grid of `values` on the volume's voxels (see write_vdb).
openvdb::FloatGrid::Ptr float_grid(const std::string& name, const std::vector<float>& values, const Volume& volume,
                                   double tolerance) {
  const glm::dvec3 s = volume.source.file_spacing, o = volume.source.file_origin;
  auto grid = openvdb::FloatGrid::create(0.0f);
  grid->setName(name);
  grid->setGridClass(openvdb::GRID_FOG_VOLUME);
  openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(
      openvdb::Mat4d(s.x, 0.0, 0.0, 0.0, 0.0, s.y, 0.0, 0.0, 0.0, 0.0, s.z, 0.0, o.x, o.y, o.z, 1.0));
  grid->setTransform(xf);
  auto acc = grid->getAccessor();
  const glm::ivec3 d = volume.dims;
  for (int k = 0; k < d.z; ++k)
    for (int j = 0; j < d.y; ++j)
      for (int i = 0; i < d.x; ++i) {
        const float v = values[volume.index(i, j, k)];
        if (std::fabs(double(v)) > tolerance) acc.setValue(openvdb::Coord(i, j, k), v);
      }
  grid->pruneGrid(0.0f);  // constant leaves become tiles (exact: tolerance 0)
  return grid;
}

}  // namespace

void write_vdb(const std::string& path, const Volume& volume, double tolerance) {
  if (!(tolerance >= 0) || !std::isfinite(tolerance)) throw InputError("--vdb-tolerance must be a finite number >= 0");
  initialize_openvdb();
  guarded(path, [&] {
    openvdb::GridPtrVec grids{float_grid("density", volume.density, volume, tolerance)};
    for (const Channel& c : volume.channels) grids.push_back(float_grid(c.name, c.values, volume, tolerance));
    const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
    try {
      openvdb::io::File file(tmp);
      file.setCompression(openvdb::io::Archive::hasBloscCompression()
                              ? openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK
                              : openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK);
      file.write(grids);
      file.close();
    } catch (...) {
      std::remove(tmp.c_str());
      throw InputError(path + ": cannot write output file (is the folder there and writable?)");
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
      std::remove(tmp.c_str());
      throw InputError(path + ": cannot move the finished file into place");
    }
    return 0;
  });
}

}  // namespace vr
