#include "solver/io/frames.hpp"

#include <H5Cpp.h>

#include <filesystem>
#include <fmt/format.h>
#include <fstream>

#include "solver/errors.hpp"
#include "solver/io/hdf5_array.hpp"

namespace jetsph {

namespace fs = std::filesystem;

namespace {

std::string frame_name(std::size_t k) { return fmt::format("frame_{:06d}.h5", k); }

std::vector<float> flat(const std::vector<Vec3>& v) {
  std::vector<float> out;
  out.reserve(3 * v.size());
  for (const auto& x : v) out.insert(out.end(), {float(x.x()), float(x.y()), float(x.z())});
  return out;
}

std::string data_item(const std::string& file, const std::string& dataset, std::int64_t n, int columns,
                      const char* type, int precision) {
  const std::string dims = columns == 1 ? fmt::format("{}", n) : fmt::format("{} {}", n, columns);
  return fmt::format(R"(<DataItem Dimensions="{}" NumberType="{}" Precision="{}" Format="HDF">{}:/{}</DataItem>)",
                     dims, type, precision, file, dataset);
}

std::string grid(const std::string& name, const std::string& file, std::int64_t n, const std::string& extra) {
  return fmt::format(
      "   <Grid Name=\"{}\" GridType=\"Uniform\">\n{}"
      "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\"/>\n"
      "    <Geometry GeometryType=\"XYZ\">{}</Geometry>\n",
      name, extra, n, data_item(file, "position", n, 3, "Float", 4));
}

std::string attribute(const std::string& name, const std::string& file, std::int64_t n, int columns,
                      const char* type, int precision) {
  return fmt::format("    <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"Node\">{}</Attribute>\n", name,
                     columns == 3 ? "Vector" : "Scalar", data_item(file, name, n, columns, type, precision));
}

void write_text_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw IoError(io_failure(tmp.string(), "cannot write"));
  }
  fs::rename(tmp, path);
}

const char* kHeader = "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n <Domain>\n";
const char* kFooter = " </Domain>\n</Xdmf>\n";

}  // namespace

FrameWriter::FrameWriter(const std::string& run_folder) : dir_((fs::path(run_folder) / "frames").string()) {
  fs::create_directories(dir_);
}

void FrameWriter::write_walls(const State& s) const {
  H5::Exception::dontPrint();
  const auto n = static_cast<std::int64_t>(s.walls.size());
  try {
    H5::H5File file((fs::path(dir_) / "walls.h5").string(), H5F_ACC_TRUNC);
    write_hdf5_array(file, "position", flat(s.walls.x), 3, H5::PredType::NATIVE_FLOAT);
    file.close();
  } catch (const H5::Exception& e) {
    throw IoError(fmt::format("{}/walls.h5: cannot write: {}", dir_, e.getDetailMsg()));
  }
  write_text_atomically(fs::path(dir_) / "walls.xdmf",
                        std::string(kHeader) + grid("walls", "walls.h5", n, "") + "   </Grid>\n" + kFooter);
}

void FrameWriter::write(const State& s, const std::vector<std::unique_ptr<Effect>>& effects) {
  H5::Exception::dontPrint();
  const auto& f = s.fluid;
  const std::size_t n = f.size();
  if (times_.empty()) {  // the fields are fixed by the first frame: the index describes every frame alike
    fields_.clear();
    for (const auto& e : effects)
      for (const auto& field : e->frame_fields()) fields_.push_back(field.name);
  }
  const std::string name = frame_name(times_.size());
  try {
    H5::H5File file((fs::path(dir_) / name).string(), H5F_ACC_TRUNC);
    write_hdf5_array(file, "position", flat(f.x), 3, H5::PredType::NATIVE_FLOAT);
    write_hdf5_array(file, "velocity", flat(f.v), 3, H5::PredType::NATIVE_FLOAT);
    write_hdf5_array(file, "density", std::vector<float>(f.rho.begin(), f.rho.end()), 1, H5::PredType::NATIVE_FLOAT);
    write_hdf5_array(file, "surface", f.surface, 1, H5::PredType::NATIVE_UINT8);
    write_hdf5_array(file, "id", f.id, 1, H5::PredType::NATIVE_INT64);
    for (const auto& field : fields_) {
      // The effect's values of the last step (compacted with its removals); the particles emitted
      // since come last and get 0.
      std::vector<float> values(n, 0.0f);
      if (const auto* v = effect_field(effects, field); v && v->size() <= n)
        for (std::size_t i = 0; i < v->size(); ++i) values[i] = static_cast<float>((*v)[i]);
      write_hdf5_array(file, field, values, 1, H5::PredType::NATIVE_FLOAT);
    }
    const double t = s.t;
    file.createAttribute("time", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_DOUBLE, &t);
    file.close();
  } catch (const H5::Exception& e) {
    throw IoError(fmt::format("{}/{}: cannot write the frame: {}", dir_, name, e.getDetailMsg()));
  }
  times_.push_back(s.t);
  counts_.push_back(static_cast<std::int64_t>(n));
  write_index();
}

void FrameWriter::restore(std::vector<double> times, std::vector<std::int64_t> counts, std::vector<std::string> fields) {
  times_ = std::move(times);
  counts_ = std::move(counts);
  fields_ = std::move(fields);
  std::error_code ec;
  for (std::size_t k = times_.size();; ++k) {  // frames of the interrupted run past the checkpoint
    const fs::path p = fs::path(dir_) / frame_name(k);
    if (!fs::exists(p, ec)) break;
    fs::remove(p, ec);
  }
  write_index();
}

void FrameWriter::write_index() const {
  std::string text = std::string(kHeader) + "  <Grid Name=\"fluid\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < times_.size(); ++k) {
    const std::string file = frame_name(k);
    const std::int64_t n = counts_[k];
    text += grid(fmt::format("frame_{:06d}", k), file, n, fmt::format("    <Time Value=\"{}\"/>\n", times_[k]));
    text += attribute("velocity", file, n, 3, "Float", 4);
    text += attribute("density", file, n, 1, "Float", 4);
    text += attribute("surface", file, n, 1, "UChar", 1);
    text += attribute("id", file, n, 1, "Int", 8);
    for (const auto& field : fields_) text += attribute(field, file, n, 1, "Float", 4);
    text += "   </Grid>\n";
  }
  text += "  </Grid>\n";
  text += kFooter;
  write_text_atomically(fs::path(dir_) / "frames.xdmf", text);
}

}  // namespace jetsph
