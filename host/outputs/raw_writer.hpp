// Raw output: the coordinates as bare little-endian scalars in C order, in the job's precision
// (float32 or float64), plus a JSON sidecar "<file>.json" that says how to read them:
//   {"format": "subdiv-raw", "version": 1, "family": "curves" | "pieces",
//    "file": "out.raw", "dtype": "float32", "numpy_descr": "<f4", "byte_order": "little",
//    "order": "C", "shape": [points, dim] | [pieces, r, dim], "dim": 2, "axes": ["x", "y"],
//    "bytes": ..., "layout": "<how an index maps to a value>",
//    curves: "curves": C, "offsets": {"file": "out.offsets.raw", "dtype": "int64",
//            "numpy_descr": "<i8", "byte_order": "little", "shape": [C + 1], "bytes": ...},
//    pieces: "tuple_size": r, "pieces": N,
//    and whatever `extra` holds (scheme, level, ...), merged in at the top level}
// File names in the sidecar are relative to its folder. For curves the offsets ([C + 1] int64,
// curve c is points offsets[c] .. offsets[c+1]-1) go to a second raw file beside the data:
// "out.raw" -> "out.offsets.raw" (the last extension gets ".offsets" in front; none: appended).
#pragma once

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "subdiv/geometry.hpp"
#include "subdiv/refine.hpp"

namespace subdiv::host {

// "out.raw" -> "out.offsets.raw"; "out" -> "out.offsets".
std::string raw_offsets_path(const std::string& path);
// "out.raw" -> "out.raw.json".
std::string raw_sidecar_path(const std::string& path);

// The sidecars' contents. `data_name` / `offsets_name` are the file names written into them.
nlohmann::json raw_curves_sidecar(std::uint64_t points, int dim, std::uint64_t curves,
                                  Precision precision, const std::string& data_name,
                                  const std::string& offsets_name,
                                  const nlohmann::json& extra = nlohmann::json::object());
nlohmann::json raw_pieces_sidecar(std::uint64_t pieces, int tuple_size, int dim,
                                  Precision precision, const std::string& data_name,
                                  const nlohmann::json& extra = nlohmann::json::object());
nlohmann::json raw_curves_sidecar(const CurveBatch& batch, Precision precision,
                                  const std::string& data_name, const std::string& offsets_name,
                                  const nlohmann::json& extra = nlohmann::json::object());
nlohmann::json raw_pieces_sidecar(const PieceBatch& batch, Precision precision,
                                  const std::string& data_name,
                                  const nlohmann::json& extra = nlohmann::json::object());

// A sidecar's text (indented JSON and a newline) to `out`; `label` names it in messages.
void write_raw_sidecar(std::FILE* out, const nlohmann::json& sidecar, const std::string& label);

// The data streams alone (no sidecar).
void write_raw_curves(std::FILE* data, std::FILE* offsets, const CurveBatch& batch,
                      Precision precision, const std::string& data_label = "output",
                      const std::string& offsets_label = "offsets");
void write_raw_pieces(std::FILE* data, const PieceBatch& batch, Precision precision,
                      const std::string& label = "output");

// Data, offsets (curves) and sidecar, each written atomically through OutputFile; the data file
// is renamed into place last (OutputFile::commit_all). `path` must be a file name, not "-"
// (InputError).
void save_raw_curves(const std::string& path, const CurveBatch& batch, Precision precision,
                     const nlohmann::json& extra = nlohmann::json::object());
void save_raw_pieces(const std::string& path, const PieceBatch& batch, Precision precision,
                     const nlohmann::json& extra = nlohmann::json::object());

}  // namespace subdiv::host
