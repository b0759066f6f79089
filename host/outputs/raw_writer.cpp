#include "outputs/raw_writer.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <span>

#include "outputs/npy_writer.hpp"
#include "outputs/output_file.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

const char* dtype_name(Precision precision) {
  return precision == Precision::F64 ? "float64" : "float32";
}

nlohmann::json axes(int dim) {
  static const char* const names[] = {"x", "y", "z", "w"};
  nlohmann::json list = nlohmann::json::array();
  for (int d = 0; d < dim; ++d) list.push_back(names[d]);
  return list;
}

nlohmann::json common(Precision precision, const std::string& data_name, const char* family,
                      int dim, nlohmann::json shape, std::uint64_t values) {
  nlohmann::json j;
  j["format"] = "subdiv-raw";
  j["version"] = 1;
  j["family"] = family;
  j["file"] = data_name;
  j["dtype"] = dtype_name(precision);
  j["numpy_descr"] = npy_descr(npy_float_type(precision));
  j["byte_order"] = "little";
  j["order"] = "C";
  j["shape"] = std::move(shape);
  j["dim"] = dim;
  j["axes"] = axes(dim);
  j["bytes"] = values * npy_item_size(npy_float_type(precision));
  return j;
}

void merge(nlohmann::json& into, const nlohmann::json& extra) {
  if (!extra.is_object()) return;
  for (const auto& [key, value] : extra.items())
    if (!into.contains(key)) into[key] = value;
}

std::string file_name(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

void require_file(const std::string& path) {
  if (path == "-")
    throw InputError("-o -: the raw format needs a file name (its JSON sidecar goes beside it)");
}

}  // namespace

std::string raw_offsets_path(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string ext = p.extension().string();
  if (ext.empty()) return path + ".offsets";
  return path.substr(0, path.size() - ext.size()) + ".offsets" + ext;
}

std::string raw_sidecar_path(const std::string& path) { return path + ".json"; }

nlohmann::json raw_curves_sidecar(std::uint64_t points, int dim, std::uint64_t curves,
                                  Precision precision, const std::string& data_name,
                                  const std::string& offsets_name, const nlohmann::json& extra) {
  nlohmann::json j =
      common(precision, data_name, "curves", dim, nlohmann::json::array({points, dim}),
             points * static_cast<std::uint64_t>(dim));
  j["curves"] = curves;
  j["offsets"] = {{"file", offsets_name},
                  {"dtype", "int64"},
                  {"numpy_descr", "<i8"},
                  {"byte_order", "little"},
                  {"shape", nlohmann::json::array({curves + 1})},
                  {"bytes", (curves + 1) * 8}};
  j["layout"] =
      "point i has coordinates data[i*dim .. i*dim+dim-1]; curve c is points offsets[c] .. "
      "offsets[c+1]-1, curves in input order";
  merge(j, extra);
  return j;
}

nlohmann::json raw_pieces_sidecar(std::uint64_t pieces, int tuple_size, int dim,
                                  Precision precision, const std::string& data_name,
                                  const nlohmann::json& extra) {
  const auto r = static_cast<std::uint64_t>(tuple_size);
  nlohmann::json j =
      common(precision, data_name, "pieces", dim, nlohmann::json::array({pieces, r, dim}),
             pieces * r * static_cast<std::uint64_t>(dim));
  j["pieces"] = pieces;
  j["tuple_size"] = r;
  j["layout"] =
      "piece t, point v has coordinates data[(t*tuple_size + v)*dim .. +dim-1]; pieces in "
      "the order of docs/conventions.md";
  merge(j, extra);
  return j;
}

nlohmann::json raw_curves_sidecar(const CurveBatch& batch, Precision precision,
                                  const std::string& data_name, const std::string& offsets_name,
                                  const nlohmann::json& extra) {
  return raw_curves_sidecar(batch.point_count(), batch.dim, batch.curve_count(), precision,
                            data_name, offsets_name, extra);
}

nlohmann::json raw_pieces_sidecar(const PieceBatch& batch, Precision precision,
                                  const std::string& data_name, const nlohmann::json& extra) {
  return raw_pieces_sidecar(batch.piece_count(), batch.tuple_size, batch.dim, precision, data_name,
                            extra);
}

void write_raw_sidecar(std::FILE* out, const nlohmann::json& sidecar, const std::string& label) {
  const std::string text = sidecar.dump(2) + "\n";
  if (std::fwrite(text.data(), 1, text.size(), out) != text.size())
    throw RunTimeError("writing " + label + " failed: " + std::strerror(errno));
}

void write_raw_curves(std::FILE* data, std::FILE* offsets, const CurveBatch& batch,
                      Precision precision, const std::string& data_label,
                      const std::string& offsets_label) {
  const std::uint64_t values = batch.point_count() * static_cast<std::uint64_t>(batch.dim);
  ScalarWriter coords(data, npy_float_type(precision), values, data_label);
  coords.write(std::span<const double>(batch.coords.data(), static_cast<std::size_t>(values)));
  coords.finish();
  ScalarWriter index(offsets, NpyType::I8, batch.offsets.size(), offsets_label);
  index.write(std::span<const std::size_t>(batch.offsets));
  index.finish();
}

void write_raw_pieces(std::FILE* data, const PieceBatch& batch, Precision precision,
                      const std::string& label) {
  const std::uint64_t values =
      batch.piece_count() * static_cast<std::uint64_t>(batch.tuple_size) * batch.dim;
  ScalarWriter coords(data, npy_float_type(precision), values, label);
  coords.write(std::span<const double>(batch.coords.data(), static_cast<std::size_t>(values)));
  coords.finish();
}

void save_raw_curves(const std::string& path, const CurveBatch& batch, Precision precision,
                     const nlohmann::json& extra) {
  require_file(path);
  const std::string offsets_path = raw_offsets_path(path);
  const std::string sidecar_path = raw_sidecar_path(path);
  OutputFile data(path);
  OutputFile offsets(offsets_path);
  OutputFile sidecar(sidecar_path);
  write_raw_curves(data.stream(), offsets.stream(), batch, precision, path, offsets_path);
  write_raw_sidecar(
      sidecar.stream(),
      raw_curves_sidecar(batch, precision, file_name(path), file_name(offsets_path), extra),
      sidecar_path);
  OutputFile::commit_all({&offsets, &sidecar, &data});
}

void save_raw_pieces(const std::string& path, const PieceBatch& batch, Precision precision,
                     const nlohmann::json& extra) {
  require_file(path);
  const std::string sidecar_path = raw_sidecar_path(path);
  OutputFile data(path);
  OutputFile sidecar(sidecar_path);
  write_raw_pieces(data.stream(), batch, precision, path);
  write_raw_sidecar(sidecar.stream(), raw_pieces_sidecar(batch, precision, file_name(path), extra),
                    sidecar_path);
  OutputFile::commit_all({&sidecar, &data});
}

}  // namespace subdiv::host
