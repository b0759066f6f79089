// Binary PLY and raw + JSON sidecar, as written.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "inputs/npy_reader.hpp"
#include "outputs/npy_writer.hpp"
#include "outputs/output_file.hpp"
#include "outputs/ply_writer.hpp"
#include "outputs/raw_writer.hpp"
#include "python_numpy.hpp"
#include "subdiv/error.hpp"
#include "test_host_formats_shared.hpp"
#include "test_support.hpp"

namespace subdiv::host {
namespace {

using namespace formats_test;
namespace fs = std::filesystem;
using namespace subdiv::test;  // the shared support, test_support.hpp

// --- PLY --------------------------------------------------------------------------------------

struct Ply {
  std::vector<std::string> header;  // the lines, end_header excluded
  std::string body;
};

Ply parse_ply(const std::string& bytes) {
  Ply ply;
  std::size_t pos = 0;
  while (true) {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) {
      ADD_FAILURE() << "no end_header";
      return ply;
    }
    const std::string line = bytes.substr(pos, end - pos);
    pos = end + 1;
    if (line == "end_header") break;
    ply.header.push_back(line);
  }
  ply.body = bytes.substr(pos);
  return ply;
}

// Reads little-endian values of T from the body in order.
class BodyReader {
 public:
  explicit BodyReader(const std::string& body) : body_(body) {}
  template <class T>
  T next() {
    T v{};
    if (pos_ + sizeof(T) > body_.size()) {
      ADD_FAILURE() << "body too short";
      return v;
    }
    std::memcpy(&v, body_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  bool done() const { return pos_ == body_.size(); }

 private:
  const std::string& body_;
  std::size_t pos_ = 0;
};

// Segments are faces of 2 vertices: meshio and assimp read those as lines (and refuse an
// "element edge"; tests/ply_readers.py reads our files with both).
TEST(Ply, CurvesAsVerticesAndSegments) {
  CurveBatch batch;
  batch.dim = 2;
  batch.add_curve(std::vector{0.0, 0.0, 1.0, 0.5, 2.0, 0.25}, false);  // 2 edges
  batch.add_curve(std::vector{5.0, 5.0, 6.0, 5.0, 6.0, 6.0}, true);    // 3 edges, one closing
  batch.add_curve(std::vector{9.0, 9.0}, true);                        // none
  batch.add_curve(std::vector{7.0, 7.0, 8.0, 8.0}, true);              // 1 (no double edge)
  EXPECT_EQ(ply_curve_edge_count(batch), 6u);
  const fs::path path = temp_dir() / "c.ply";
  write_with(path, [&](std::FILE* f) { write_ply_curves(f, batch, Precision::F32, "c.ply"); });
  const Ply ply = parse_ply(read_file(path));
  EXPECT_EQ(ply.header,
            (std::vector<std::string>{"ply", "format binary_little_endian 1.0",
                                      "comment subdiv curves: 4 curves, dim 2", "element vertex 9",
                                      "property float x", "property float y", "property float z",
                                      "element face 6", "property list uchar int vertex_indices"}));
  BodyReader body(ply.body);
  for (std::size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(body.next<float>(), static_cast<float>(batch.coords[2 * i]));
    EXPECT_EQ(body.next<float>(), static_cast<float>(batch.coords[2 * i + 1]));
    EXPECT_EQ(body.next<float>(), 0.0f);  // z padding
  }
  const std::vector<std::array<std::int32_t, 2>> edges{{0, 1}, {1, 2}, {3, 4},
                                                       {4, 5}, {5, 3}, {7, 8}};
  for (const auto& e : edges) {
    EXPECT_EQ(body.next<std::uint8_t>(), 2);
    EXPECT_EQ(body.next<std::int32_t>(), e[0]);
    EXPECT_EQ(body.next<std::int32_t>(), e[1]);
  }
  EXPECT_TRUE(body.done());
}

TEST(Ply, IndexedMeshSharesItsVertices) {
  // Two parents of the four maps with thirds: 9 points each, 8 triangles over them.
  IndexedPieces mesh;
  mesh.dim = 2;
  mesh.tuple_size = 3;
  mesh.rows = 9;
  mesh.maps = IfsScheme::four_thirds(true).maps;
  for (int i = 0; i < 18; ++i) mesh.coords.insert(mesh.coords.end(), {1.0 * i, -0.5 * i});
  const fs::path path = temp_dir() / "m.ply";
  write_with(path, [&](std::FILE* f) { write_ply_indexed(f, mesh, Precision::F32, "m.ply"); });
  const Ply ply = parse_ply(read_file(path));
  EXPECT_EQ(
      ply.header,
      (std::vector<std::string>{
          "ply", "format binary_little_endian 1.0",
          "comment subdiv indexed mesh: 8 pieces of 3 points (polygon) over 9 points per parent, "
          "dim 2",
          "element vertex 18", "property float x", "property float y", "property float z",
          "element face 8", "property list uchar int vertex_indices"}));
  BodyReader body(ply.body);
  for (int i = 0; i < 18; ++i) {
    EXPECT_EQ(body.next<float>(), 1.0f * i);
    EXPECT_EQ(body.next<float>(), -0.5f * i);
    EXPECT_EQ(body.next<float>(), 0.0f);
  }
  for (int parent = 0; parent < 2; ++parent)
    for (const auto& map : mesh.maps) {
      EXPECT_EQ(body.next<std::uint8_t>(), 3);
      for (int v : map) EXPECT_EQ(body.next<std::int32_t>(), parent * 9 + v);
    }
  EXPECT_TRUE(body.done());
}

TEST(Ply, TrianglesAsFacesWithW) {
  std::mt19937_64 rng(subdiv::test::fresh_seed());
  const PieceBatch pieces = subdiv::test::random_pieces(rng, 4, 3, 5);
  const fs::path path = temp_dir() / "t.ply";
  write_with(path, [&](std::FILE* f) { write_ply_pieces(f, pieces, Precision::F64, "t.ply"); });
  const Ply ply = parse_ply(read_file(path));
  EXPECT_EQ(ply.header,
            (std::vector<std::string>{
                "ply", "format binary_little_endian 1.0",
                "comment subdiv pieces: 5 pieces of 3 points (polygon), dim 4", "element vertex 15",
                "property double x", "property double y", "property double z", "property double w",
                "element face 5", "property list uchar int vertex_indices"}));
  BodyReader body(ply.body);
  for (double v : pieces.coords) EXPECT_EQ(body.next<double>(), v);
  for (std::int32_t t = 0; t < 5; ++t) {
    EXPECT_EQ(body.next<std::uint8_t>(), 3);
    for (std::int32_t v = 0; v < 3; ++v) EXPECT_EQ(body.next<std::int32_t>(), 3 * t + v);
  }
  EXPECT_TRUE(body.done());
}

// Pieces of 4 points as each kind: a polygon is one face of 4, a polyline 3 segments, a
// tetrahedron 4 triangles wound outwards.
TEST(Ply, TuplesAsTheirPieceKind) {
  std::mt19937_64 rng(subdiv::test::fresh_seed());
  const PieceBatch quads = subdiv::test::random_pieces(rng, 1, 4, 2);
  using subdiv::host::PieceKind;
  const std::vector<std::vector<std::int32_t>> polygon{{0, 1, 2, 3}},
      polyline{{0, 1}, {1, 2}, {2, 3}}, tetrahedron{{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (const auto& [kind, faces] :
       {std::pair{PieceKind::Polygon, polygon}, std::pair{PieceKind::Polyline, polyline},
        std::pair{PieceKind::Tetrahedron, tetrahedron}}) {
    SCOPED_TRACE(subdiv::host::piece_kind_name(kind));
    const fs::path path = temp_dir() / "q.ply";
    const PieceKind piece = kind;  // a lambda may not capture a structured binding (Clang 14)
    write_with(path,
               [&](std::FILE* f) { write_ply_pieces(f, quads, Precision::F32, "q.ply", piece); });
    const Ply ply = parse_ply(read_file(path));
    EXPECT_EQ(ply.header[2], std::string("comment subdiv pieces: 2 pieces of 4 points (") +
                                 subdiv::host::piece_kind_name(kind) + "), dim 1");
    EXPECT_EQ(ply.header[3], "element vertex 8");
    EXPECT_EQ(ply.header[7], "element face " + std::to_string(2 * faces.size()));
    EXPECT_EQ(ply.header.size(), 9u);
    BodyReader body(ply.body);
    for (double v : quads.coords) {
      EXPECT_EQ(body.next<float>(), static_cast<float>(v));
      EXPECT_EQ(body.next<float>(), 0.0f);  // y
      EXPECT_EQ(body.next<float>(), 0.0f);  // z
    }
    for (std::int32_t t = 0; t < 2; ++t)
      for (const std::vector<std::int32_t>& face : faces) {
        EXPECT_EQ(body.next<std::uint8_t>(), face.size());
        for (const std::int32_t v : face) EXPECT_EQ(body.next<std::int32_t>(), 4 * t + v);
      }
    EXPECT_TRUE(body.done());
  }
}

TEST(Ply, WriterChecksOrderAndCounts) {
  const fs::path path = temp_dir() / "w.ply";
  write_with(path, [&](std::FILE* f) {
    PlyLayout layout;
    layout.vertices = 2;
    layout.dim = 2;
    layout.faces = 1;
    layout.face_indices = 2;
    PlyWriter w(f, layout, "w.ply");
    EXPECT_THROW(w.write_segment(0, 1), std::logic_error);  // before the vertices
    w.write_vertices(std::vector{1.0, 2.0, 3.0, 4.0});
    EXPECT_THROW(w.write_segment(0, 2), std::logic_error);  // index out of range
    const std::uint64_t three[3] = {0, 1, 0};
    EXPECT_THROW(w.write_face(three), std::logic_error);  // more indices than promised
    EXPECT_THROW(w.finish(), std::logic_error);           // the segment is missing
    w.write_segment(1, 0);
    w.finish();
    EXPECT_EQ(layout.body_bytes(), 2u * 12 + 9);
  });
  // The header, 2 vertices of 3 floats and one face of a uchar and 2 ints.
  EXPECT_EQ(fs::file_size(path), read_file(path).find("end_header\n") + 11 + 2 * 12 + 9);
  PlyLayout huge;
  huge.vertices = std::uint64_t{1} << 33;
  EXPECT_EQ(error_of([&] { PlyWriter w(stdout, huge, "h.ply"); }),
            "h.ply: 8589934592 vertices; a PLY file indexes at most 4294967295 (write .npy or "
            "raw instead)");
}

// --- raw --------------------------------------------------------------------------------------

TEST(Raw, CurvesWithSidecar) {
  std::mt19937_64 rng(subdiv::test::fresh_seed());
  const CurveBatch curves = sample_curves(rng, 3, 30);
  const fs::path dir = temp_dir();
  const std::string path = (dir / "out.raw").string();
  save_raw_curves(path, curves, Precision::F64, {{"scheme", "bspline degree 3"}, {"level", 4}});
  const nlohmann::json side = nlohmann::json::parse(read_file(dir / "out.raw.json"));
  EXPECT_EQ(side["format"], "subdiv-raw");
  EXPECT_EQ(side["family"], "curves");
  EXPECT_EQ(side["dtype"], "float64");
  EXPECT_EQ(side["numpy_descr"], "<f8");
  EXPECT_EQ(side["byte_order"], "little");
  EXPECT_EQ(side["order"], "C");
  EXPECT_EQ(side["dim"], 3);
  EXPECT_EQ(side["axes"], nlohmann::json::array({"x", "y", "z"}));
  EXPECT_EQ(side["scheme"], "bspline degree 3");
  EXPECT_EQ(side["level"], 4);
  EXPECT_EQ(side["curves"], curves.curve_count());
  // Read back through the sidecar alone.
  const std::vector<std::uint64_t> shape = side["shape"].get<std::vector<std::uint64_t>>();
  ASSERT_EQ(shape.size(), 2u);
  EXPECT_EQ(shape[0], curves.point_count());
  EXPECT_EQ(shape[1], 3u);
  const std::string data = read_file(dir / side["file"].get<std::string>());
  EXPECT_EQ(data.size(), side["bytes"].get<std::size_t>());
  EXPECT_EQ(values_of<double>(data), curves.coords);
  const nlohmann::json& off = side["offsets"];
  EXPECT_EQ(off["file"], "out.offsets.raw");
  EXPECT_EQ(off["dtype"], "int64");
  EXPECT_EQ(off["shape"], nlohmann::json::array({curves.curve_count() + 1}));
  const auto offsets = values_of<std::int64_t>(read_file(dir / off["file"].get<std::string>()));
  EXPECT_EQ(std::vector<std::size_t>(offsets.begin(), offsets.end()), curves.offsets);
  EXPECT_EQ(off["bytes"], offsets.size() * 8);
  // Only the three finished files are there.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 3);
}

TEST(Raw, PiecesWithSidecar) {
  std::mt19937_64 rng(subdiv::test::fresh_seed());
  const PieceBatch pieces = subdiv::test::random_pieces(rng, 2, 3, 40);
  const fs::path dir = temp_dir();
  const std::string path = (dir / "tri.bin").string();
  save_raw_pieces(path, pieces, Precision::F32);
  const nlohmann::json side = nlohmann::json::parse(read_file(dir / "tri.bin.json"));
  EXPECT_EQ(side["family"], "pieces");
  EXPECT_EQ(side["file"], "tri.bin");
  EXPECT_EQ(side["dtype"], "float32");
  EXPECT_EQ(side["shape"], nlohmann::json::array({40, 3, 2}));
  EXPECT_EQ(side["tuple_size"], 3);
  EXPECT_EQ(side["pieces"], 40);
  EXPECT_FALSE(side.contains("offsets"));
  const std::vector<float> values = values_of<float>(read_file(dir / "tri.bin"));
  EXPECT_EQ(side["bytes"], values.size() * 4);
  EXPECT_EQ(std::vector<double>(values.begin(), values.end()), rounded_to_float(pieces.coords));
}

}  // namespace
}  // namespace subdiv::host
