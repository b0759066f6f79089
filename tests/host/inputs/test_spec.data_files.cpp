// Specs whose data come from files: "batch" and "pieces_file" (.npy, ours and NumPy's).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <span>
#include <string>

#include "inputs/points_file.hpp"
#include "inputs/sizes.hpp"
#include "inputs/spec.hpp"
#include "outputs/npy_writer.hpp"
#include "python_numpy.hpp"
#include "subdiv/error.hpp"
#include "test_spec_shared.hpp"
#include "test_support.hpp"

namespace subdiv::host {
namespace {

using namespace spec_test;
using subdiv::test::temp_dir;
using subdiv::test::write_file;

// --- Data files: "batch" and "pieces_file" ---------------------------------------------------

// Writes a file through a stdio stream.
void write_stream(const std::filesystem::path& path, const std::function<void(std::FILE*)>& body) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  body(f);
  ASSERT_EQ(std::fclose(f), 0);
}

// The curves as p.npy, o.npy and (optionally) c.npy in `dir`, through our writer.
void save_batch(const std::filesystem::path& dir, const CurveBatch& batch, Precision precision,
                bool with_closed) {
  std::FILE* points = std::fopen((dir / "p.npy").c_str(), "wb");
  std::FILE* offsets = std::fopen((dir / "o.npy").c_str(), "wb");
  ASSERT_TRUE(points && offsets);
  write_curves_npy(points, offsets, batch, precision);
  ASSERT_EQ(std::fclose(points), 0);
  ASSERT_EQ(std::fclose(offsets), 0);
  if (!with_closed) return;
  write_stream(dir / "c.npy", [&](std::FILE* f) {
    NpyWriter w(f, NpyType::B1, {batch.curve_count()}, "c.npy");
    w.write(std::span<const std::uint8_t>(batch.closed));
    w.finish();
  });
}

// The InputError message parse_spec_file throws for the spec text in dir/spec.json ("" if none).
std::string file_error(const std::filesystem::path& dir, const std::string& text) {
  write_file(dir / "spec.json", text);
  try {
    parse_spec_file(dir / "spec.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* const kBatch =
    R"({"scheme": {"type": "bspline", "degree": 3}, "levels": 2, "batch": {"points": "p.npy",
        "offsets": "o.npy", "closed": "c.npy"}})";

TEST(SpecData, BatchFromOurNpyWriter) {
  const auto dir = temp_dir();
  std::mt19937_64 rng(subdiv::test::fresh_seed());
  const CurveBatch curves = subdiv::test::random_curves(rng, 3, 300, 4, 40, 0.5);
  save_batch(dir, curves, Precision::F64, true);
  write_file(dir / "spec.json", kBatch);
  const Job job = parse_spec_file(dir / "spec.json");
  EXPECT_TRUE(job.is<CurveJob>());
  EXPECT_EQ(job.as<CurveJob>().batch.dim, 3);
  EXPECT_EQ(job.as<CurveJob>().batch.coords, curves.coords);
  EXPECT_EQ(job.as<CurveJob>().batch.offsets, curves.offsets);
  EXPECT_EQ(job.as<CurveJob>().batch.closed, curves.closed);
  // Without "closed" every curve is open; the files are found relative to the spec's folder.
  std::filesystem::create_directories(dir / "specs");
  write_file(dir / "specs" / "open.json",
             R"({"scheme": {"type": "chaikin"}, "levels": 1, "batch": {"points": "../p.npy",
                 "offsets": "../o.npy"}})");
  const Job open = parse_spec_file(dir / "specs" / "open.json");
  EXPECT_EQ(open.as<CurveJob>().batch.offsets, curves.offsets);
  EXPECT_EQ(open.as<CurveJob>().batch.closed, std::vector<std::uint8_t>(curves.curve_count(), 0));
}

TEST(SpecData, BatchAndPiecesFromNumPy) {
  const auto dir = temp_dir();
  const subdiv::test::PythonOutput run = subdiv::test::python_in(dir, R"(
import numpy as np
np.save('p.npy', np.array([[0, 0], [1, 2], [3, 1], [4, 4], [5, 5], [6, 6], [0.1, 0.2]], np.float32))
np.save('o.npy', np.array([0, 4, 7], np.int64))
np.save('c.npy', np.array([False, True]))
np.save('r.npy', np.array([[[0, 0], [1, 0], [0, 1]], [[0, 0], [0, 2], [2, 0]]], np.float64))
)");
  ASSERT_EQ(run.status, 0) << run.output;
  write_file(dir / "spec.json", kBatch);
  const Job job = parse_spec_file(dir / "spec.json");
  EXPECT_EQ(job.as<CurveJob>().batch.offsets, (std::vector<std::size_t>{0, 4, 7}));
  EXPECT_EQ(job.as<CurveJob>().batch.closed, (std::vector<std::uint8_t>{0, 1}));
  EXPECT_EQ(job.as<CurveJob>().batch.coords,
            (std::vector<double>{0, 0, 1, 2, 3, 1, 4, 4, 5, 5, 6, 6, static_cast<float>(0.1),
                                 static_cast<float>(0.2)}));
  write_file(dir / "tri.json", R"({"scheme": {"type": "ifs", "preset": "sierpinski"},
      "levels": 2, "pieces_file": "r.npy"})");
  const Job ifs = parse_spec_file(dir / "tri.json");
  EXPECT_TRUE(ifs.is<PieceJob>());
  EXPECT_EQ(ifs.as<PieceJob>().batch.tuple_size, 3);
  EXPECT_EQ(ifs.as<PieceJob>().batch.dim, 2);
  EXPECT_EQ(ifs.as<PieceJob>().batch.coords,
            (std::vector<double>{0, 0, 1, 0, 0, 1, 0, 0, 0, 2, 2, 0}));
}

TEST(SpecData, PiecesFromOurNpyWriterEqualTheInlinePieces) {
  const auto dir = temp_dir();
  const Job inline_job = parse(ifs_spec(R"({"type": "bezier", "degree": 2})",
                                        R"([[[0,0],[1,2],[3,0]], [[0.5,0.25],[1,1],[2,-1]]])"));
  write_stream(dir / "r.npy", [&](std::FILE* f) {
    write_pieces_npy(f, inline_job.as<PieceJob>().batch, Precision::F64);
  });
  write_file(dir / "spec.json", R"({"scheme": {"type": "bezier", "degree": 2}, "levels": 3,
      "pieces_file": "r.npy"})");
  const Job job = parse_spec_file(dir / "spec.json");
  EXPECT_TRUE(job.as<PieceJob>().bezier);
  EXPECT_EQ(job.as<PieceJob>().batch.tuple_size, 3);
  EXPECT_EQ(job.as<PieceJob>().batch.coords, inline_job.as<PieceJob>().batch.coords);
}

TEST(SpecData, ErrorsNameTheSpecFieldAndTheFile) {
  const auto dir = temp_dir();
  const std::string spec = (dir / "spec.json").string();
  const std::string p = (dir / "p.npy").string(), o = (dir / "o.npy").string(),
                    c = (dir / "c.npy").string(), r = (dir / "r.npy").string();
  CurveBatch curves;
  curves.dim = 2;
  for (int i = 0; i < 3; ++i)
    curves.add_curve(std::vector<double>{0, 0, 1, 1, 2, 0, 3, 1, 4, 0, 5, 1}, i == 1);
  save_batch(dir, curves, Precision::F32, true);
  ASSERT_EQ(file_error(dir, kBatch), "");

  // Both fields of a pair.
  EXPECT_EQ(file_error(dir, R"({"scheme": {"type": "chaikin"}, "levels": 1,
      "curves": [{"points": [[0,0],[1,1],[2,2]]}], "batch": {"points": "p.npy", "offsets": "o.npy"}})"),
            spec +
                ": both \"curves\" and \"batch\" given; \"batch\" replaces \"curves\", give "
                "one of them");
  EXPECT_EQ(file_error(dir, R"({"scheme": {"type": "ifs", "preset": "sierpinski"}, "levels": 1,
      "pieces": [[[0,0],[1,0],[0,1]]], "pieces_file": "r.npy"})"),
            spec +
                ": both \"pieces\" and \"pieces_file\" given; \"pieces_file\" replaces "
                "\"pieces\", give one of them");
  // The wrong family's field.
  EXPECT_EQ(file_error(dir, R"({"scheme": {"type": "chaikin"}, "levels": 1, "pieces_file": "r.npy",
      "batch": {"points": "p.npy", "offsets": "o.npy"}})"),
            spec +
                ": pieces_file: not used by a curve scheme (\"chaikin\"); curves go under "
                "\"curves\" or \"batch\"");
  EXPECT_EQ(file_error(dir, R"({"scheme": {"type": "ifs", "preset": "sierpinski"}, "levels": 1,
      "batch": {"points": "p.npy", "offsets": "o.npy"}})"),
            spec +
                ": batch: not used by a \"ifs\" scheme; its tuples of points go under "
                "\"pieces\" or \"pieces_file\"");
  // The batch object itself.
  EXPECT_EQ(
      file_error(dir,
                 R"({"scheme": {"type": "chaikin"}, "levels": 1, "batch": {"points": "p.npy"}})"),
      spec +
          ": batch.offsets: missing; expected a .npy file of [curves + 1] int64 offsets "
          "(curve c is rows offsets[c] .. offsets[c+1]-1 of \"points\")");
  EXPECT_EQ(
      file_error(dir, R"({"scheme": {"type": "chaikin"}, "levels": 1, "batch": {"points": "p.npy",
      "offsets": "o.npy", "open": "c.npy"}})"),
      spec +
          ": batch.open: unknown field in a batch of .npy files {\"points\", \"offsets\", "
          "\"closed\" (optional: all open without it)}; allowed: points, offsets, closed");
  EXPECT_EQ(file_error(dir, R"({"scheme": {"type": "chaikin"}, "levels": 1, "batch": {"points": "",
      "offsets": "o.npy"}})"),
            spec + ": batch.points: expected a .npy file name, got the string \"\"");
  EXPECT_EQ(file_error(dir, R"({"scheme": {"type": "chaikin"}, "levels": 1, "batch": "p.npy"})"),
            spec +
                ": batch: expected a batch of .npy files {\"points\", \"offsets\", \"closed\" "
                "(optional: all open without it)} (a JSON object), got the string \"p.npy\"");
  // Each file's errors under its field.
  const std::string wrong_points =
      R"({"scheme": {"type": "chaikin"}, "levels": 1, "batch": {"points": "none.npy", "offsets": "o.npy"}})";
  EXPECT_EQ(file_error(dir, wrong_points)
                .rfind(spec + ": batch.points: " + (dir / "none.npy").string() + ": ", 0),
            0u)
      << file_error(dir, wrong_points);
  write_stream(dir / "o.npy", [&](std::FILE* f) {
    NpyWriter w(f, NpyType::I8, {4}, "o.npy");
    const std::vector<std::size_t> offsets{0, 10, 9, 18};
    w.write(std::span<const std::size_t>(offsets));
    w.finish();
  });
  EXPECT_EQ(file_error(dir, kBatch),
            spec + ": batch.offsets: " + o +
                ": offsets[2] is 9, below offsets[1] = 10; expected non-decreasing values");
  write_stream(dir / "o.npy", [&](std::FILE* f) {
    NpyWriter w(f, NpyType::I8, {4}, "o.npy");
    const std::vector<std::size_t> offsets{0, 6, 12, 17};
    w.write(std::span<const std::size_t>(offsets));
    w.finish();
  });
  EXPECT_EQ(file_error(dir, kBatch), spec + ": batch.offsets: " + o +
                                         ": offsets[3] (the last) is 17; expected 18, the row "
                                         "count of " +
                                         p);
  save_batch(dir, curves, Precision::F32, false);
  write_stream(dir / "c.npy", [&](std::FILE* f) {
    NpyWriter w(f, NpyType::U1, {2}, "c.npy");
    const std::vector<std::uint8_t> flags{0, 1};
    w.write(std::span<const std::uint8_t>(flags));
    w.finish();
  });
  EXPECT_EQ(file_error(dir, kBatch),
            spec + ": batch.closed: " + c +
                ": shape (2,) holds 2 flags; expected 3, one per curve of " + o);
  write_stream(dir / "c.npy", [&](std::FILE* f) {
    NpyWriter w(f, NpyType::F8, {3}, "c.npy");
    const std::vector<double> flags{0, 1, 0};
    w.write(std::span<const double>(flags));
    w.finish();
  });
  EXPECT_EQ(file_error(dir, kBatch),
            spec + ": batch.closed: " + c + ": dtype '<f8' not supported; expected '|b1' or '|u1'");
  // An open curve too short for the mask, found in the offsets.
  CurveBatch short_curves;
  short_curves.dim = 1;
  short_curves.add_curve(std::vector<double>{0, 1, 2, 3, 4}, false);
  short_curves.add_curve(std::vector<double>{0, 1, 2}, false);
  save_batch(dir, short_curves, Precision::F64, false);
  EXPECT_EQ(file_error(dir, R"({"scheme": {"type": "bspline", "degree": 3}, "levels": 1,
      "batch": {"points": "p.npy", "offsets": "o.npy"}})"),
            spec + ": batch.offsets: " + o +
                ": curve 1 (rows 5 .. 7): an open curve needs at "
                "least 4 points for the bspline degree 3 mask "
                "(support K = 5, so N > K - 2), got 3; add points, "
                "close the curve or use levels 0");
  // pieces_file: the tuple size must be the scheme's; the reader's errors come under the field.
  PieceBatch pieces;
  pieces.tuple_size = 2;
  pieces.dim = 2;
  pieces.coords = {0, 0, 1, 1};
  write_stream(dir / "r.npy", [&](std::FILE* f) { write_pieces_npy(f, pieces, Precision::F32); });
  EXPECT_EQ(file_error(dir, R"({"scheme": {"type": "ifs", "preset": "sierpinski"}, "levels": 1,
      "pieces_file": "r.npy"})"),
            spec + ": pieces_file: " + r +
                ": shape (1, 2, 2): expected pieces of 3 points (the "
                "scheme's tuple size r = 3), got 2");
  EXPECT_EQ(file_error(dir, R"({"scheme": {"type": "bezier", "degree": 3}, "levels": 1,
      "pieces_file": "r.npy"})"),
            spec + ": pieces_file: " + r +
                ": shape (1, 2, 2): expected pieces of 4 control points "
                "(a degree-3 Bezier curve has degree + 1), got 2");
  write_stream(dir / "r.npy", [&](std::FILE* f) {
    NpyWriter w(f, NpyType::F8, {2, 2}, "r.npy");
    w.write(std::span<const double>(pieces.coords));
    w.finish();
  });
  EXPECT_EQ(file_error(dir, R"({"scheme": {"type": "ifs", "preset": "sierpinski"}, "levels": 1,
      "pieces_file": "r.npy"})"),
            spec + ": pieces_file: " + r +
                ": shape (2, 2) not supported; expected 3 dimensions [pieces, r, dim]");
}

}  // namespace
}  // namespace subdiv::host
