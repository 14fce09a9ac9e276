// One array as an HDF5 dataset: n values (columns = 1) or n/columns x columns (Vec3 arrays as
// n x 3). Shared by checkpoints and frames.
#pragma once
#include <H5Cpp.h>

#include <span>
#include <string>
#include <vector>

namespace jetsph {

template <class T>
void write_hdf5_array(H5::H5File& file, const std::string& name, std::span<const T> v, std::size_t columns,
                      const H5::PredType& type) {
  const hsize_t dims[2] = {v.size() / columns, columns};
  H5::DataSet ds = file.createDataSet(name, type, H5::DataSpace(columns == 1 ? 1 : 2, dims));
  if (!v.empty()) ds.write(v.data(), type);
}

template <class T>
void write_hdf5_array(H5::H5File& file, const std::string& name, const std::vector<T>& v, std::size_t columns,
                      const H5::PredType& type) {
  write_hdf5_array(file, name, std::span<const T>(v), columns, type);
}

}  // namespace jetsph
