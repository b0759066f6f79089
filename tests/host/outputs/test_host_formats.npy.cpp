// The .npy writer: its header against NumPy's layout, the promised counts, and round trips
// through the reader.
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

// --- header and writer ------------------------------------------------------------------------

TEST(NpyHeader, MatchesNumPyLayout) {
  const std::string header = npy_header(NpyType::F8, {3, 2});
  const std::string dict_text = "{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), }";
  ASSERT_EQ(header.size(), 128u);
  EXPECT_EQ(header.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  EXPECT_EQ(static_cast<unsigned char>(header[8]) | (static_cast<unsigned char>(header[9]) << 8),
            118);
  EXPECT_EQ(header.substr(10, dict_text.size()), dict_text);
  EXPECT_EQ(header.back(), '\n');
  EXPECT_EQ(header.find_first_not_of(' ', 10 + dict_text.size()), header.size() - 1);
  EXPECT_NE(npy_header(NpyType::I8, {7}).find("'shape': (7,), }"), std::string::npos);
  EXPECT_NE(npy_header(NpyType::B1, {}).find("'descr': '|b1'"), std::string::npos);
  EXPECT_EQ(shape_text({}), "()");
  EXPECT_EQ(shape_text({5}), "(5,)");
  EXPECT_EQ(shape_text({4, 3, 2}), "(4, 3, 2)");
}

TEST(NpyHeader, Version2WhenTheHeaderNeedsIt) {
  const std::vector<std::uint64_t> shape(30000, 1);  // "1, " each: a header over 65,535 bytes
  const std::string header = npy_header(NpyType::F8, shape);
  EXPECT_EQ(header[6], '\x02');
  EXPECT_EQ(header.size() % 64, 0u);
  const fs::path path = write_file(temp_dir() / "v2.npy", header + bytes_of(std::vector{2.5}));
  const NpyHeader read = read_npy_header(path);
  EXPECT_EQ(read.major, 2);
  EXPECT_EQ(read.shape, shape);
  EXPECT_EQ(read.data_offset, header.size());
  EXPECT_EQ(read.count(), 1u);
}

TEST(NpyWriter, ChecksThePromisedCount) {
  const fs::path dir = temp_dir();
  write_with(dir / "a.npy", [](std::FILE* f) {
    NpyWriter w(f, NpyType::F8, {2, 2}, "a.npy");
    w.write(std::vector{1.0, 2.0, 3.0});
    EXPECT_EQ(w.written(), 3u);
    try {
      w.finish();
      ADD_FAILURE() << "finish() accepted 3 of 4 values";
    } catch (const std::logic_error& e) {
      EXPECT_STREQ(e.what(), "a.npy: finished after 3 values; 4 were promised");
    }
    EXPECT_THROW(w.write(std::vector{4.0, 5.0}), std::logic_error);
    w.write(std::vector{4.0});
    w.finish();
    EXPECT_THROW(w.write(std::vector<std::size_t>{1}), std::logic_error);  // wrong kind
  });
  const NpyPoints p = read_points(dir / "a.npy");
  EXPECT_EQ(p.values, (std::vector{1.0, 2.0, 3.0, 4.0}));
}

TEST(NpyWriter, StreamsManyBlocksInTwoPrecisions) {
  // 300,000 values in blocks of 7: many flushes of the 64 KiB buffer.
  const fs::path dir = temp_dir();
  std::vector<double> all(300000);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = std::sin(static_cast<double>(i)) * 1e3;
  for (NpyType type : {NpyType::F4, NpyType::F8}) {
    const fs::path path = dir / (std::string(npy_descr(type) + 1) + ".npy");
    write_with(path, [&](std::FILE* f) {
      NpyWriter w(f, type, {all.size() / 3, 3}, path.string());
      for (std::size_t i = 0; i < all.size(); i += 7)
        w.write(std::span<const double>(all.data() + i, std::min<std::size_t>(7, all.size() - i)));
      w.finish();
    });
    const NpyPoints p = read_points(path);
    EXPECT_EQ(p.rows, 100000u);
    EXPECT_EQ(p.cols, 3);
    EXPECT_EQ(p.values, type == NpyType::F4 ? rounded_to_float(all) : all);
    EXPECT_EQ(fs::file_size(path), 128 + all.size() * npy_item_size(type));
  }
}

// --- round trips ------------------------------------------------------------------------------

TEST(NpyRoundTrip, EveryDtype) {
  const fs::path dir = temp_dir();
  const std::vector<double> coords{0.5, -1.25, 3.0, 1e-3, 7.0, -8.5, 1e6, 0.1, 2.0 / 3.0};
  for (NpyType type : {NpyType::F4, NpyType::F8}) {
    const fs::path path = dir / "points.npy";
    write_with(path, [&](std::FILE* f) {
      NpyWriter w(f, type, {3, 3}, "points.npy");
      w.write(coords);
      w.finish();
    });
    const NpyPoints p = read_points(path);
    EXPECT_EQ(p.rows, 3u);
    EXPECT_EQ(p.cols, 3);
    EXPECT_EQ(p.values, type == NpyType::F4 ? rounded_to_float(coords) : coords);
    const NpyHeader h = read_npy_header(path);
    EXPECT_EQ(h.descr, npy_descr(type));
    EXPECT_EQ(h.data_offset, 128u);

    const fs::path pieces_path = dir / "pieces.npy";
    write_with(pieces_path, [&](std::FILE* f) {
      NpyWriter w(f, type, {1, 3, 3}, "pieces.npy");
      w.write(coords);
      w.finish();
    });
    const PieceBatch pieces = read_pieces(pieces_path);
    EXPECT_EQ(pieces.piece_count(), 1u);
    EXPECT_EQ(pieces.tuple_size, 3);
    EXPECT_EQ(pieces.dim, 3);
    EXPECT_EQ(pieces.coords, type == NpyType::F4 ? rounded_to_float(coords) : coords);
  }
  const std::vector<std::size_t> offsets{0, 3, 4, 4000000000u};
  for (NpyType type : {NpyType::I4, NpyType::I8, NpyType::U4, NpyType::U8}) {
    const fs::path path = dir / "offsets.npy";
    std::vector<std::size_t> values = offsets;
    if (type == NpyType::I4) values.back() = 2147483647;  // the largest int32
    write_with(path, [&](std::FILE* f) {
      NpyWriter w(f, type, {values.size()}, "offsets.npy");
      w.write(std::span<const std::size_t>(values));
      w.finish();
    });
    EXPECT_EQ(read_offsets(path), values) << npy_descr(type);
    EXPECT_EQ(read_npy_header(path).descr, npy_descr(type));
  }
  for (NpyType type : {NpyType::B1, NpyType::U1}) {
    const fs::path path = dir / "flags.npy";
    write_with(path, [&](std::FILE* f) {
      NpyWriter w(f, type, {5}, "flags.npy");
      w.write(std::vector<std::uint8_t>{1, 0, 0, 1, 1});
      w.finish();
    });
    EXPECT_EQ(read_flags(path), (std::vector<std::uint8_t>{1, 0, 0, 1, 1}));
    EXPECT_EQ(read_npy_header(path).descr, npy_descr(type));
  }
}

TEST(NpyRoundTrip, CurveBatchThroughSaveAndLoad) {
  std::mt19937_64 rng(subdiv::test::fresh_seed());
  const fs::path dir = temp_dir();
  for (int dim = 1; dim <= 4; ++dim) {
    const CurveBatch batch = sample_curves(rng, dim, 25);
    const std::string path = (dir / ("out" + std::to_string(dim) + ".npy")).string();
    save_curves_npy(path, batch, Precision::F64);
    const std::string offsets_path = npy_offsets_path(path);
    EXPECT_EQ(offsets_path, (dir / ("out" + std::to_string(dim) + ".offsets.npy")).string());
    EXPECT_EQ(read_npy_header(offsets_path).descr, "<i8");
    // The outputs carry no closed flags; give the batch's own to compare.
    const fs::path closed = dir / "closed.npy";
    write_with(closed, [&](std::FILE* f) {
      NpyWriter w(f, NpyType::B1, {batch.curve_count()}, "closed.npy");
      w.write(std::span<const std::uint8_t>(batch.closed));
      w.finish();
    });
    const CurveBatch back = load_curve_batch({path, offsets_path, closed, "", "", ""});
    EXPECT_EQ(back.dim, dim);
    EXPECT_EQ(back.coords, batch.coords);
    EXPECT_EQ(back.offsets, batch.offsets);
    EXPECT_EQ(back.closed, batch.closed);
    // Without a closed file every curve is open.
    const CurveBatch open = load_curve_batch({path, offsets_path, {}, "", "", ""});
    EXPECT_EQ(open.closed, std::vector<std::uint8_t>(batch.curve_count(), 0));
  }
  // float32: the values rounded to float.
  const CurveBatch batch = sample_curves(rng, 2, 10);
  const std::string path = (dir / "f.npy").string();
  save_curves_npy(path, batch, Precision::F32);
  EXPECT_EQ(read_npy_header(path).descr, "<f4");
  EXPECT_EQ(read_points(path).values, rounded_to_float(batch.coords));
}

TEST(NpyRoundTrip, PiecesThroughSave) {
  std::mt19937_64 rng(subdiv::test::fresh_seed());
  const PieceBatch pieces = subdiv::test::random_pieces(rng, 3, 4, 17);
  const std::string path = (temp_dir() / "p.npy").string();
  save_pieces_npy(path, pieces, Precision::F64);
  const PieceBatch back = read_pieces(path);
  EXPECT_EQ(read_npy_header(path).shape, (std::vector<std::uint64_t>{17, 4, 3}));
  EXPECT_EQ(back.coords, pieces.coords);
  EXPECT_EQ(back.tuple_size, 4);
  EXPECT_EQ(back.dim, 3);
}

TEST(NpyPaths, OffsetsBesideTheOutput) {
  EXPECT_EQ(npy_offsets_path("out.npy"), "out.offsets.npy");
  EXPECT_EQ(npy_offsets_path("a/b.NPY"), "a/b.offsets.NPY");
  EXPECT_EQ(npy_offsets_path("data"), "data.offsets.npy");
  EXPECT_EQ(raw_offsets_path("out.raw"), "out.offsets.raw");
  EXPECT_EQ(raw_offsets_path("d/out"), "d/out.offsets");
  EXPECT_EQ(raw_sidecar_path("out.raw"), "out.raw.json");
}

TEST(NpySave, RefusesStdoutForCurvesAndLeavesNoFileOnFailure) {
  CurveBatch batch;
  batch.dim = 2;
  batch.add_curve(std::vector{0.0, 0.0, 1.0, 1.0}, false);
  EXPECT_EQ(error_of([&] { save_curves_npy("-", batch, Precision::F32); }),
            "-o -: .npy curves need a file name (the offsets go to a second file)");
  EXPECT_EQ(error_of([&] { save_raw_curves("-", batch, Precision::F32); }),
            "-o -: the raw format needs a file name (its JSON sidecar goes beside it)");
  const fs::path dir = temp_dir();
  EXPECT_NE(error_of([&] {
              save_curves_npy((dir / "missing" / "out.npy").string(), batch, Precision::F32);
            }),
            "");
  // A failing writer (dim mismatch mid-way) leaves neither file.
  const auto failing = [&] {
    OutputFile points((dir / "x.npy").string());
    OutputFile offsets((dir / "x.offsets.npy").string());
    CurveNpyWriter w(points.stream(), offsets.stream(), 2, 3, 1, Precision::F32, "x", "y");
    w.add(batch);  // dim 2 into an output of dim 3
  };
  EXPECT_THROW(failing(), std::logic_error);
  EXPECT_TRUE(fs::is_empty(dir));
}

}  // namespace
}  // namespace subdiv::host
