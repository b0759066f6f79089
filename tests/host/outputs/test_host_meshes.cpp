// Meshes other tools read right: what a piece is ("piece" in the spec, its defaults), the
// elements OBJ, PLY and SVG write for each kind, and the indexed mesh's shared points, end to
// end through the subdiv program. (meshio and assimp read the files in tests/ply_readers.py.)
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "inputs/spec.hpp"
#include "subdiv/error.hpp"
#include "test_support.hpp"

namespace subdiv::host {
namespace {

namespace fs = std::filesystem;
using subdiv::test::CliResult;
using subdiv::test::read_file;
using subdiv::test::run_cli;
using subdiv::test::temp_dir;
using subdiv::test::write_file;

const std::string kExamples = std::string(SUBDIV_SOURCE_DIR) + "/examples/";

Job parse(const std::string& text) { return parse_spec_text(text, "spec.json", temp_dir()); }

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* const kTetrahedron = R"([[[0,0,0],[1,0,0],[0,1,0],[0,0,1]]])";
const char* const kTetraMaps =
    R"({"type": "ifs", "denominator": 2, "maps": [
         [[2,0,0,0],[1,1,0,0],[1,0,1,0],[1,0,0,1]], [[1,1,0,0],[0,2,0,0],[0,1,1,0],[0,1,0,1]],
         [[1,0,1,0],[0,1,1,0],[0,0,2,0],[0,0,1,1]], [[1,0,0,1],[0,1,0,1],[0,0,1,1],[0,0,0,2]]]})";

std::string pieces_spec(const std::string& scheme, const std::string& pieces,
                        const std::string& extra = "") {
  return R"({"scheme": )" + scheme + R"(, "levels": 1, "pieces": )" + pieces + extra + "}";
}

TEST(PieceKindSpec, DefaultsByScheme) {
  EXPECT_EQ(
      parse(pieces_spec(R"({"type": "ifs", "preset": "sierpinski"})", R"([[[0,0],[1,0],[0,1]]])"))
          .as<PieceJob>()
          .piece,
      PieceKind::Polygon);
  EXPECT_EQ(parse(pieces_spec(R"({"type": "bezier", "degree": 3})",
                              R"([[[0,0,0],[1,0,0],[0,1,0],[0,0,1]]])"))
                .as<PieceJob>()
                .piece,
            PieceKind::Polyline);  // 4 points in 3-D, but a Bezier curve's control polygon
  EXPECT_EQ(parse(pieces_spec(kTetraMaps, kTetrahedron)).as<PieceJob>().piece,
            PieceKind::Tetrahedron);
  EXPECT_EQ(parse(pieces_spec(kTetraMaps, R"([[[0,0],[1,0],[1,1],[0,1]]])")).as<PieceJob>().piece,
            PieceKind::Polygon);  // 4 points in the plane: a quadrilateral
  EXPECT_EQ(parse_spec_file(kExamples + "sierpinski-tetrahedron.json").as<PieceJob>().piece,
            PieceKind::Tetrahedron);
}

TEST(PieceKindSpec, TheSpecSaysWhatAPieceIs) {
  EXPECT_EQ(
      parse(pieces_spec(kTetraMaps, kTetrahedron, R"(, "piece": "polygon")")).as<PieceJob>().piece,
      PieceKind::Polygon);
  EXPECT_EQ(
      parse(pieces_spec(kTetraMaps, kTetrahedron, R"(, "piece": "polyline")")).as<PieceJob>().piece,
      PieceKind::Polyline);
  EXPECT_EQ(parse(pieces_spec(kTetraMaps, R"([[[0,0],[1,0],[1,1],[0,1]]])",
                              R"(, "piece": "tetrahedron")"))
                .as<PieceJob>()
                .piece,
            PieceKind::Tetrahedron);
  EXPECT_EQ(parse(pieces_spec(R"({"type": "bezier", "degree": 2})", R"([[[0,0],[1,2],[2,0]]])",
                              R"(, "piece": "polygon")"))
                .as<PieceJob>()
                .piece,
            PieceKind::Polygon);
  EXPECT_EQ(error_of(pieces_spec(R"({"type": "ifs", "preset": "sierpinski"})",
                                 R"([[[0,0],[1,0],[0,1]]])", R"(, "piece": "tetrahedron")")),
            "spec.json: piece: a tetrahedron is a piece of 4 points; the scheme's pieces have 3 "
            "(use \"polygon\" or \"polyline\")");
  EXPECT_EQ(error_of(pieces_spec(kTetraMaps, kTetrahedron, R"(, "piece": "cube")")),
            "spec.json: piece: expected \"polyline\", \"polygon\" or \"tetrahedron\", got the "
            "string \"cube\"");
  EXPECT_EQ(error_of(R"({"scheme": {"type": "chaikin"}, "levels": 1, "piece": "polyline",
                         "curves": [{"points": [[0,0],[1,1],[2,0]]}]})"),
            "spec.json: piece: not used by a curve scheme (\"chaikin\"); curves go under "
            "\"curves\" or \"batch\"");
}

// --- PLY as written by the program ------------------------------------------------------------

struct Ply {
  std::vector<std::string> header;
  std::vector<std::array<double, 3>> vertices;  // x, y, z
  std::vector<std::vector<std::int32_t>> faces;
};

// Reads a PLY of float or double x, y, z and one face list (uchar count, int indices), as we
// write it.
Ply read_ply(const fs::path& path) {
  const std::string bytes = read_file(path);
  Ply ply;
  std::size_t pos = 0;
  std::size_t vertices = 0, faces = 0;
  bool doubles = false;
  while (true) {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) {
      ADD_FAILURE() << "no end_header in " << path;
      return ply;
    }
    const std::string line = bytes.substr(pos, end - pos);
    pos = end + 1;
    if (line == "end_header") break;
    ply.header.push_back(line);
    std::sscanf(line.c_str(), "element vertex %zu", &vertices);
    std::sscanf(line.c_str(), "element face %zu", &faces);
    doubles = doubles || line == "property double x";
  }
  const auto take = [&](void* to, std::size_t n) {
    if (pos + n > bytes.size()) {
      ADD_FAILURE() << "short body";
      return;
    }
    std::memcpy(to, bytes.data() + pos, n);
    pos += n;
  };
  ply.vertices.resize(vertices);
  for (auto& v : ply.vertices)
    for (double& c : v) {
      if (doubles) {
        take(&c, 8);
      } else {
        float f = 0;
        take(&f, 4);
        c = f;
      }
    }
  for (std::size_t f = 0; f < faces; ++f) {
    std::uint8_t n = 0;
    take(&n, 1);
    std::vector<std::int32_t> face(n);
    take(face.data(), 4u * n);
    ply.faces.push_back(face);
  }
  EXPECT_EQ(pos, bytes.size()) << path;
  return ply;
}

using Points = std::set<std::array<double, 3>>;

std::string vertex_line(const Ply& ply) {
  for (const std::string& line : ply.header)
    if (line.rfind("element vertex ", 0) == 0) return line;
  return "";
}

// --indexed: every equal point of a parent is one vertex. Sierpinski's matrix form repeats each
// midpoint in two maps; the four maps' matrix form repeats their shared corners.
TEST(IndexedMesh, SharesEveryEqualPointWithinAParent) {
  const fs::path dir = temp_dir();
  const std::string tri = R"([[[0,0],[1,0],[0.5,0.8]]])";
  write_file(dir / "s.json", pieces_spec(R"({"type": "ifs", "preset": "sierpinski"})", tri));
  write_file(dir / "s2.json",
             R"({"scheme": {"type": "ifs", "preset": "sierpinski"}, "levels": 2, "pieces": )" +
                 std::string(tri) + "}");
  write_file(dir / "fm.json",
             pieces_spec(R"({"type": "ifs", "preset": "four-thirds", "form": "matrix"})", tri));
  write_file(dir / "fs.json",
             pieces_spec(R"({"type": "ifs", "preset": "four-thirds", "form": "stacked"})", tri));
  struct Case {
    std::string spec;
    std::size_t rows, parents;
  };
  const std::vector<Case> cases{{"s.json", 6, 1},    // 3 corners and 3 midpoints, not 3 x 3
                                {"s2.json", 6, 3},   // level 2, made level by level
                                {"fm.json", 9, 1},   // 12 rows in matrix form, 9 distinct
                                {"fs.json", 9, 1}};  // the stacked form's 9
  for (const auto& [spec, rows, parents] : cases)
    for (const char* backend : {"vulkan", "cpu"}) {
      SCOPED_TRACE(spec + " on " + backend);
      CliResult r = run_cli({"refine", spec, "-o", "mesh.ply", "--indexed", "--backend", backend},
                            dir, {"SUBDIV_FUSE_IFS=0"});
      ASSERT_EQ(r.exit_code, 0) << r.err;
      r = run_cli({"refine", spec, "-o", "plain.ply", "--backend", backend}, dir,
                  {"SUBDIV_FUSE_IFS=0"});
      ASSERT_EQ(r.exit_code, 0) << r.err;
      const Ply mesh = read_ply(dir / "mesh.ply"), plain = read_ply(dir / "plain.ply");
      EXPECT_EQ(vertex_line(mesh), "element vertex " + std::to_string(rows * parents));
      // Every vertex distinct within its parent; each face picks the plain file's points.
      for (std::size_t p = 0; p < parents && mesh.vertices.size() == rows * parents; ++p) {
        const auto first = mesh.vertices.begin() + static_cast<std::ptrdiff_t>(p * rows);
        EXPECT_EQ(Points(first, first + static_cast<std::ptrdiff_t>(rows)).size(), rows);
      }
      ASSERT_EQ(mesh.faces.size(), plain.faces.size());
      for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
        ASSERT_EQ(mesh.faces[f].size(), 3u);
        for (std::size_t v = 0; v < 3; ++v) {
          const auto index = static_cast<std::size_t>(mesh.faces[f][v]);
          ASSERT_LT(index, mesh.vertices.size());
          EXPECT_EQ(mesh.vertices[index], plain.vertices[3 * f + v]) << "face " << f << " " << v;
        }
      }
    }
  // Level 1 of Sierpinski's triangle, spelt out: corners 0, 1, 2 and the midpoints.
  ASSERT_EQ(run_cli({"refine", "s.json", "-o", "mesh.ply", "--indexed", "--backend", "cpu"}, dir)
                .exit_code,
            0);
  const Ply mesh = read_ply(dir / "mesh.ply");
  const Points expected{{0, 0, 0},   {1, 0, 0},      {0.5, 0.8, 0},
                        {0.5, 0, 0}, {0.25, 0.4, 0}, {0.75, 0.4, 0}};
  EXPECT_EQ(Points(mesh.vertices.begin(), mesh.vertices.end()), expected);
}

// --- tetrahedra -------------------------------------------------------------------------------

std::vector<std::string> lines_starting(const std::string& text, char kind) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.size() > 2 && line[0] == kind && line[1] == ' ') lines.push_back(line.substr(2));
  return lines;
}

std::vector<int> numbers_of(const std::string& text) {
  std::vector<int> out;
  std::istringstream in(text);
  for (int n; in >> n;) out.push_back(n);
  return out;
}

// The Sierpinski tetrahedron at one level: 4 tetrahedra, each written as its 4 triangles.
TEST(Tetrahedra, FourTrianglesInObjAndPly) {
  const fs::path dir = temp_dir();
  const std::string spec = kExamples + "sierpinski-tetrahedron.json";
  CliResult r = run_cli({"refine", spec, "--levels", "1", "-o", "t.obj", "--backend", "cpu"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_cli({"refine", spec, "--levels", "1", "-o", "t.ply"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string obj = read_file(dir / "t.obj");
  EXPECT_EQ(lines_starting(obj, 'v').size(), 10u);  // 4 corners, 6 edge midpoints (welded)
  EXPECT_TRUE(lines_starting(obj, 'l').empty()) << obj;
  const std::vector<std::string> faces = lines_starting(obj, 'f');
  ASSERT_EQ(faces.size(), 16u);
  const Ply ply = read_ply(dir / "t.ply");
  EXPECT_EQ(vertex_line(ply), "element vertex 16");
  EXPECT_NE(std::find(ply.header.begin(), ply.header.end(), "element face 16"), ply.header.end());
  ASSERT_EQ(ply.faces.size(), 16u);
  const std::vector<std::vector<int>> pattern{{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (std::size_t t = 0; t < 4; ++t) {
    // OBJ: piece t's four faces over its four (welded) vertices, in the pattern's order.
    std::vector<int> corner(4, 0);
    const std::vector<int> f0 = numbers_of(faces[4 * t]), f1 = numbers_of(faces[4 * t + 1]);
    corner = {f0[0], f0[2], f0[1], f1[2]};
    EXPECT_EQ(std::set<int>(corner.begin(), corner.end()).size(), 4u);
    for (std::size_t k = 0; k < 4; ++k) {
      const std::vector<int> face = numbers_of(faces[4 * t + k]);
      ASSERT_EQ(face.size(), 3u);
      for (std::size_t v = 0; v < 3; ++v) EXPECT_EQ(face[v], corner[pattern[k][v]]);
      // PLY: the same pattern over the piece's own vertices 4t .. 4t + 3.
      ASSERT_EQ(ply.faces[4 * t + k].size(), 3u);
      for (std::size_t v = 0; v < 3; ++v)
        EXPECT_EQ(ply.faces[4 * t + k][v], static_cast<int>(4 * t) + pattern[k][v]);
    }
    // Wound outwards: each face's normal points away from the vertex it leaves out.
    for (std::size_t k = 0; k < 4; ++k) {
      const auto p = [&](int v) { return ply.vertices[4 * t + static_cast<std::size_t>(v)]; };
      const auto a = p(pattern[k][0]), b = p(pattern[k][1]), c = p(pattern[k][2]);
      const auto d = p(6 - pattern[k][0] - pattern[k][1] - pattern[k][2]);
      const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      const double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                           u[0] * w[1] - u[1] * w[0]};
      EXPECT_LT(n[0] * (d[0] - a[0]) + n[1] * (d[1] - a[1]) + n[2] * (d[2] - a[2]), 0)
          << "piece " << t << " face " << k;
    }
  }
}

// The SVG draws each tetrahedron's six edges (a closed loop of its points would draw four).
TEST(Tetrahedra, AllSixEdgesInTheSvg) {
  const fs::path dir = temp_dir();
  const CliResult r = run_cli({"refine", kExamples + "sierpinski-tetrahedron.json", "--levels", "1",
                               "-o", "t.svg", "--backend", "cpu"},
                              dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string svg = read_file(dir / "t.svg");
  // Each path's d: one line per piece of "M" and "L" points; collect each line's segments.
  std::vector<std::vector<std::set<std::pair<std::string, std::string>>>> paths;
  for (std::size_t at = svg.find(" d=\""); at != std::string::npos;
       at = svg.find(" d=\"", at + 1)) {
    const std::string d = svg.substr(at + 4, svg.find('"', at + 4) - at - 4);
    paths.emplace_back();
    std::istringstream lines(d);
    for (std::string line; std::getline(lines, line);) {
      std::set<std::pair<std::string, std::string>> segments;
      std::string previous;
      for (std::size_t i = 0; i < line.size();) {
        const char op = line[i];
        const std::size_t next = line.find_first_of("MLZ", i + 1);
        const std::string point = line.substr(i + 1, next - i - 1);
        if (op == 'L') segments.insert(std::minmax(previous, point));
        if (op != 'Z') previous = point;
        i = next == std::string::npos ? line.size() : next;
      }
      paths.back().push_back(segments);
    }
  }
  // The root's faint edges, the translucent faces, the refined pieces' edges.
  ASSERT_EQ(paths.size(), 3u) << svg;
  ASSERT_EQ(paths[0].size(), 1u);
  ASSERT_EQ(paths[2].size(), 4u);
  for (const auto* piece : {&paths[0][0], &paths[2][0], &paths[2][1], &paths[2][2], &paths[2][3]}) {
    EXPECT_EQ(piece->size(), 6u);  // six distinct segments
    std::set<std::string> corners;
    for (const auto& [a, b] : *piece) corners.insert({a, b});
    EXPECT_EQ(corners.size(), 4u);  // between four points: every pair of them
  }
}

// "piece": "polygon" makes the same four points one face; "polyline" an open line.
TEST(Tetrahedra, TheSpecCanSayOtherwise) {
  const fs::path dir = temp_dir();
  write_file(dir / "quad.json", pieces_spec(kTetraMaps, kTetrahedron, R"(, "piece": "polygon")"));
  write_file(dir / "line.json", pieces_spec(kTetraMaps, kTetrahedron, R"(, "piece": "polyline")"));
  for (const char* spec : {"quad.json", "line.json"}) {
    SCOPED_TRACE(spec);
    CliResult r = run_cli({"refine", spec, "-o", "q.obj", "--backend", "cpu"}, dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_cli({"refine", spec, "-o", "q.ply", "--backend", "cpu"}, dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const bool quad = std::string(spec) == "quad.json";
    const std::string obj = read_file(dir / "q.obj");
    EXPECT_EQ(lines_starting(obj, quad ? 'f' : 'l').size(), 4u) << obj;
    EXPECT_TRUE(lines_starting(obj, quad ? 'l' : 'f').empty()) << obj;
    for (const std::string& line : lines_starting(obj, quad ? 'f' : 'l'))
      EXPECT_EQ(numbers_of(line).size(), 4u) << line;
    const Ply ply = read_ply(dir / "q.ply");
    ASSERT_EQ(ply.faces.size(), quad ? 4u : 12u);
    EXPECT_EQ(ply.faces[0],
              quad ? (std::vector<std::int32_t>{0, 1, 2, 3}) : (std::vector<std::int32_t>{0, 1}));
  }
}

}  // namespace
}  // namespace subdiv::host
