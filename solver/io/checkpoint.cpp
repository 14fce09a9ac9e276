#include "solver/io/checkpoint.hpp"

#include "solver/app/fault.hpp"
#include "solver/io/hdf5_array.hpp"

#include <H5Cpp.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <set>

namespace jetsph {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "jetsph checkpoint";
constexpr int kFormatVersion = 1;

void fsync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) throw CheckpointError(fmt::format("{}: cannot open to fsync", path));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw CheckpointError(fmt::format("{}: fsync failed (disk full or I/O error)", path));
}

bool fault_now() {
  static int writes = 0;
  ++writes;
  const auto k = test_fault("kill-in-checkpoint");
  return k && static_cast<int>(*k) == writes;
}

void write_string_attribute(H5::H5File& file, const std::string& name, const std::string& value) {
  const H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  file.createAttribute(name, type, H5::DataSpace(H5S_SCALAR)).write(type, value);
}

std::string read_string_attribute(const H5::H5File& file, const std::string& name) {
  const H5::Attribute a = file.openAttribute(name);
  std::string value;
  a.read(a.getStrType(), value);
  return value;
}

void read_group(const H5::Group& g, const std::string& prefix, Archive& ar) {
  for (hsize_t i = 0; i < g.getNumObjs(); ++i) {
    const std::string name = g.getObjnameByIdx(i);
    const std::string key = prefix.empty() ? name : prefix + "/" + name;
    const H5G_obj_t type = g.getObjTypeByIdx(i);
    if (type == H5G_GROUP) {
      read_group(g.openGroup(name), key, ar);
      continue;
    }
    if (type != H5G_DATASET) continue;
    const H5::DataSet ds = g.openDataSet(name);
    const H5T_class_t cls = ds.getTypeClass();
    if (cls == H5T_STRING) {
      std::string s;
      ds.read(s, ds.getStrType());
      ar.put_text(key, std::move(s));
      continue;
    }
    const H5::DataSpace space = ds.getSpace();
    const int rank = space.getSimpleExtentNdims();
    hsize_t dims[2] = {0, 1};
    space.getSimpleExtentDims(dims);
    const std::size_t columns = rank == 2 ? dims[1] : 1, n = dims[0] * columns;
    if (cls == H5T_FLOAT) {
      std::vector<double> v(n);
      if (n) ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
      ar.put_entry(key, {std::move(v), columns});
    } else if (cls == H5T_INTEGER && ds.getIntType().getSize() == 1) {
      std::vector<std::uint8_t> v(n);
      if (n) ds.read(v.data(), H5::PredType::NATIVE_UINT8);
      ar.put_bytes(key, std::move(v));
    } else if (cls == H5T_INTEGER) {
      std::vector<std::int64_t> v(n);
      if (n) ds.read(v.data(), H5::PredType::NATIVE_INT64);
      ar.put_ints(key, std::move(v));
    } else {
      throw CheckpointError(fmt::format("dataset '{}' has an unexpected type", key));
    }
  }
}

}  // namespace

std::string checkpoint_folder(const std::string& run_folder) { return (fs::path(run_folder) / "checkpoints").string(); }

std::string write_checkpoint(const std::string& run_folder, std::int64_t step, const Archive& archive, int keep) {
  const fs::path dir = checkpoint_folder(run_folder);
  fs::create_directories(dir);
  for (const auto& e : fs::directory_iterator(dir))  // leftovers of a write that was killed
    if (e.path().extension() == ".tmp") fs::remove(e.path());
  const fs::path final_path = dir / fmt::format("step_{:012d}.h5", step);
  const fs::path tmp = dir / fmt::format(".step_{:012d}.h5.tmp", step);
  H5::Exception::dontPrint();
  try {
    H5::H5File file(tmp.string(), H5F_ACC_TRUNC);
    std::set<std::string> groups;
    for (const auto& [key, e] : archive.entries()) {
      for (std::size_t p = key.find('/'); p != std::string::npos; p = key.find('/', p + 1))
        if (groups.insert(key.substr(0, p)).second) file.createGroup(key.substr(0, p));
      std::visit(
          [&](const auto& v) {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, std::string>) {
              const H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
              file.createDataSet(key, type, H5::DataSpace(H5S_SCALAR)).write(v, type);
            } else if constexpr (std::is_same_v<T, std::vector<double>> || std::is_same_v<T, std::span<const double>>) {
              write_hdf5_array(file, key, std::span<const double>(v), e.columns, H5::PredType::NATIVE_DOUBLE);
            } else if constexpr (std::is_same_v<T, std::vector<std::int64_t>>) {
              write_hdf5_array(file, key, v, e.columns, H5::PredType::NATIVE_INT64);
            } else {
              write_hdf5_array(file, key, v, e.columns, H5::PredType::NATIVE_UINT8);
            }
          },
          e.data);
    }
    file.flush(H5F_SCOPE_GLOBAL);
    if (fault_now()) std::raise(SIGKILL);
    write_string_attribute(file, "format", kFormat);
    const int version = kFormatVersion, one = 1;
    file.createAttribute("format_version", H5::PredType::NATIVE_INT, H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_INT, &version);
    write_string_attribute(file, "checksum", archive.checksum());
    file.createAttribute("complete", H5::PredType::NATIVE_INT, H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_INT, &one);
    file.close();
  } catch (const H5::Exception& e) {
    fs::remove(tmp);
    throw CheckpointError(fmt::format("{}: cannot write the checkpoint: {}", tmp.string(), e.getDetailMsg()));
  }
  try {
    fsync_path(tmp.string(), O_RDONLY);
  } catch (...) {
    fs::remove(tmp);
    throw;
  }
  fs::rename(tmp, final_path);
  fsync_path(dir.string(), O_RDONLY | O_DIRECTORY);
  const auto all = list_checkpoints(run_folder);
  for (std::size_t k = static_cast<std::size_t>(std::max(keep, 1)); k < all.size(); ++k) fs::remove(all[k]);
  return final_path.string();
}

Archive read_checkpoint(const std::string& path) {
  H5::Exception::dontPrint();
  Archive ar;
  std::string stored;
  try {
    const H5::H5File file(path, H5F_ACC_RDONLY);
    if (!file.attrExists("complete") || !file.attrExists("checksum") || !file.attrExists("format"))
      throw CheckpointError(fmt::format("{}: incomplete (not marked complete)", path));
    if (read_string_attribute(file, "format") != kFormat)
      throw CheckpointError(fmt::format("{}: not a jetsph checkpoint", path));
    stored = read_string_attribute(file, "checksum");
    read_group(file, "", ar);
  } catch (const H5::Exception& e) {
    throw CheckpointError(fmt::format("{}: unreadable HDF5 ({})", path, e.getDetailMsg()));
  }
  if (ar.checksum() != stored)
    throw CheckpointError(fmt::format("{}: checksum {} does not match the stored {} (corrupt)", path, ar.checksum(), stored));
  return ar;
}

std::vector<std::string> list_checkpoints(const std::string& run_folder) {
  std::vector<std::string> out;
  const fs::path dir = checkpoint_folder(run_folder);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("step_", 0) == 0 && e.path().extension() == ".h5") out.push_back(e.path().string());
  }
  std::sort(out.rbegin(), out.rend());  // zero-padded steps: lexical order is step order
  return out;
}

}  // namespace jetsph
