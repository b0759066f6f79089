// The big-data formats: the .npy reader (every error it raises) and writer, checked against
// NumPy itself (Debian's python3-numpy in a subprocess), binary PLY and raw + JSON sidecar.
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
#include "test_support.hpp"

namespace subdiv::host {
namespace {

namespace fs = std::filesystem;
using subdiv::test::python_in;
using subdiv::test::PythonOutput;
using subdiv::test::read_file;
using subdiv::test::temp_dir;
using subdiv::test::write_file;

static_assert(std::endian::native == std::endian::little,
              "the tests build expected bytes natively");

// Little-endian bytes of a vector of scalars.
template <class T>
std::string bytes_of(const std::vector<T>& values) {
  std::string out(values.size() * sizeof(T), '\0');
  if (!values.empty()) std::memcpy(out.data(), values.data(), out.size());
  return out;
}

template <class T>
std::vector<T> values_of(const std::string& bytes, std::size_t offset = 0) {
  std::vector<T> out((bytes.size() - offset) / sizeof(T));
  if (!out.empty()) std::memcpy(out.data(), bytes.data() + offset, out.size() * sizeof(T));
  return out;
}

// A .npy file's bytes with the given header dict text (unpadded but for the newline).
std::string npy_file(const std::string& dict, const std::string& data, int major = 1) {
  std::string out("\x93NUMPY", 6);
  out += static_cast<char>(major);
  out += '\0';
  const std::size_t len = dict.size() + 1;
  out += static_cast<char>(len & 0xFF);
  out += static_cast<char>((len >> 8) & 0xFF);
  if (major >= 2) out += std::string(2, '\0');
  return out + dict + "\n" + data;
}

std::string dict(const std::string& descr, const std::string& shape,
                 const std::string& fortran = "False") {
  return "{'descr': '" + descr + "', 'fortran_order': " + fortran + ", 'shape': " + shape + ", }";
}

// The InputError message that f throws ("" if none).
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Writes a file through a plain stdio stream.
void write_with(const fs::path& path, const std::function<void(std::FILE*)>& body) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  body(f);
  ASSERT_EQ(std::fclose(f), 0);
}

CurveBatch sample_curves(std::mt19937_64& rng, int dim, int count) {
  return subdiv::test::random_curves(rng, dim, count, 1, 40, 0.5, 0.0, 100.0);
}

std::vector<double> rounded_to_float(const std::vector<double>& values) {
  std::vector<double> out;
  out.reserve(values.size());
  for (double v : values) out.push_back(static_cast<double>(static_cast<float>(v)));
  return out;
}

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

// --- malformed files --------------------------------------------------------------------------

class NpyErrors : public ::testing::Test {
 protected:
  fs::path file(const std::string& name, const std::string& bytes) {
    return write_file(dir_ / name, bytes);
  }
  std::string points_error(const std::string& bytes) {
    const fs::path path = file("p.npy", bytes);
    return error_of([&] { read_points(path, "p.npy"); });
  }
  fs::path dir_ = temp_dir();
};

const std::string kTwoRows = bytes_of(std::vector{1.0, 2.0, 3.0, 4.0});

TEST_F(NpyErrors, Magic) {
  EXPECT_EQ(points_error("PK\x03\x04 not numpy"),
            "p.npy: not a NumPy .npy file; expected it to start with \\x93NUMPY");
  EXPECT_EQ(points_error(""), "p.npy: not a NumPy .npy file; expected it to start with \\x93NUMPY");
  const fs::path missing = dir_ / "none.npy";
  EXPECT_EQ(error_of([&] { read_points(missing); }),
            missing.string() + ": cannot open: No such file or directory");
  EXPECT_EQ(error_of([&] { read_points(dir_, "d"); }),
            "d: not a regular file; expected a .npy file");
}

TEST_F(NpyErrors, VersionAndHeaderFraming) {
  std::string v4 = npy_file(dict("<f8", "(2, 2)"), kTwoRows);
  v4[6] = 4;
  EXPECT_EQ(points_error(v4),
            "p.npy: .npy format version 4.0 not supported; expected 1.0, 2.0 or 3.0");
  const std::string good = npy_file(dict("<f8", "(2, 2)"), kTwoRows);
  EXPECT_EQ(points_error(good.substr(0, 30)),
            "p.npy: header truncated: it needs 60 bytes, the file has 20 after the length");
  std::string no_newline = good;
  no_newline[10 + 59] = ' ';
  EXPECT_EQ(points_error(no_newline), "p.npy: header does not end with a newline");
  // Versions 2.0 and 3.0 have a 4-byte length.
  for (int major : {2, 3}) {
    const fs::path path = file("v.npy", npy_file(dict("<f8", "(2, 2)"), kTwoRows, major));
    EXPECT_EQ(read_points(path).values, (std::vector{1.0, 2.0, 3.0, 4.0}));
  }
}

TEST_F(NpyErrors, HeaderDict) {
  EXPECT_EQ(points_error(npy_file("{'descr': '<f8', 'fortran_order': False}", kTwoRows)),
            "p.npy: header has no 'shape'; expected 'descr', 'fortran_order' and 'shape'");
  EXPECT_EQ(points_error(npy_file(
                "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), 'extra': 1}", kTwoRows)),
            "p.npy: header key 'extra' not recognised; expected 'descr', 'fortran_order' and "
            "'shape'");
  EXPECT_EQ(
      points_error(npy_file(
          "{'descr': '<f8', 'descr': '<f8', 'fortran_order': False, 'shape': (2, 2)}", kTwoRows)),
      "p.npy: header key 'descr' given twice");
  EXPECT_EQ(points_error(npy_file("{'descr' '<f8'}", kTwoRows)),
            "p.npy: malformed header at character 9: expected ':' after 'descr'");
  EXPECT_EQ(
      points_error(npy_file("{'descr': '<f8', 'fortran_order': false, 'shape': (4,)}", kTwoRows)),
      "p.npy: malformed header at character 34: expected True or False for "
      "'fortran_order'");
  EXPECT_EQ(points_error(npy_file(dict("<f8", "(4)"), kTwoRows)),
            "p.npy: malformed header at character 52: expected ',' after the only entry of "
            "'shape', as in (5,)");
  EXPECT_EQ(points_error(npy_file(dict("<f8", "(2, -2)"), kTwoRows)),
            "p.npy: malformed header at character 54: expected a non-negative integer in "
            "'shape'");
  EXPECT_EQ(points_error(npy_file(dict("<f8", "(2, 2)") + " x", kTwoRows)),
            "p.npy: malformed header at character 60: expected the end of the header after '}'");
  EXPECT_EQ(points_error(npy_file("{'descr': [('x', '<f8'), ('y', '<f8')], 'fortran_order': "
                                  "False, 'shape': (2,), }",
                                  kTwoRows)),
            "p.npy: dtype is a structured (record) type; expected a plain scalar type such as "
            "'<f8'");
  // Double quotes, no trailing comma, any key order and Python 2 longs are all Python literals.
  const fs::path path =
      file("q.npy",
           npy_file(R"({"shape": (2L, 2L), "fortran_order": False, "descr": "<f8"})", kTwoRows));
  EXPECT_EQ(read_points(path).values, (std::vector{1.0, 2.0, 3.0, 4.0}));
}

TEST_F(NpyErrors, DtypeOrderAndByteOrder) {
  EXPECT_EQ(points_error(npy_file(dict("<i4", "(2, 2)"), std::string(16, '\0'))),
            "p.npy: dtype '<i4' not supported; expected '<f4' or '<f8'");
  EXPECT_EQ(points_error(npy_file(dict("|O", "(2, 2)"), std::string(32, '\0'))),
            "p.npy: dtype '|O' not supported; expected '<f4' or '<f8'");
  EXPECT_EQ(points_error(npy_file(dict(">f8", "(2, 2)"), kTwoRows)),
            "p.npy: dtype '>f8' is big-endian; expected little-endian ('<f8')");
  EXPECT_EQ(points_error(npy_file(dict("<f8", "(2, 2)", "True"), kTwoRows)),
            "p.npy: fortran_order is True; expected False (C order)");
  const fs::path o = file("o.npy", npy_file(dict("<f8", "(3,)"), std::string(24, '\0')));
  EXPECT_EQ(error_of([&] { read_offsets(o, "o.npy"); }),
            "o.npy: dtype '<f8' not supported; expected '<i8' (or '<i4', '<u4', '<u8')");
  const fs::path c = file("c.npy", npy_file(dict("<i8", "(3,)"), std::string(24, '\0')));
  EXPECT_EQ(error_of([&] { read_flags(c, "c.npy"); }),
            "c.npy: dtype '<i8' not supported; expected '|b1' or '|u1'");
  // One-byte types have no byte order: '<u1' and '|u1' are the same type.
  const fs::path u = file("u.npy", npy_file(dict("<u1", "(3,)"), std::string("\1\0\1", 3)));
  EXPECT_EQ(read_flags(u), (std::vector<std::uint8_t>{1, 0, 1}));
}

TEST_F(NpyErrors, DataLength) {
  EXPECT_EQ(points_error(npy_file(dict("<f8", "(2, 2)"), kTwoRows.substr(0, 20))),
            "p.npy: data truncated: shape (2, 2) of '<f8' needs 32 bytes after the header, the "
            "file has 20");
  EXPECT_EQ(points_error(npy_file(dict("<f8", "(2, 2)"), kTwoRows + "abc")),
            "p.npy: 3 bytes after the data; shape (2, 2) of '<f8' needs 32");
  EXPECT_EQ(points_error(npy_file(dict("<f8", "(4294967296, 4294967296, 2)"), kTwoRows)),
            "p.npy: shape (4294967296, 4294967296, 2) too large");
}

TEST_F(NpyErrors, Shapes) {
  EXPECT_EQ(points_error(npy_file(dict("<f8", "(4,)"), kTwoRows)),
            "p.npy: shape (4,) not supported; expected 2 dimensions [points, dim]");
  EXPECT_EQ(points_error(npy_file(dict("<f8", "(1, 5)"), bytes_of(std::vector(5, 1.0)))),
            "p.npy: shape (1, 5): dim 5; expected 1 to 4");
  EXPECT_EQ(points_error(npy_file(dict("<f8", "(0, 2)"), "")),
            "p.npy: shape (0, 2) holds no point; expected at least one row");
  const fs::path o =
      file("o.npy", npy_file(dict("<i8", "(2, 1)"), bytes_of(std::vector<std::int64_t>{0, 2})));
  EXPECT_EQ(error_of([&] { read_offsets(o, "o.npy"); }),
            "o.npy: shape (2, 1) not supported; expected 1 dimension [curves + 1]");
  const fs::path c = file("c.npy", npy_file(dict("|b1", "()"), "\1"));
  EXPECT_EQ(error_of([&] { read_flags(c, "c.npy"); }),
            "c.npy: shape () not supported; expected 1 dimension [curves]");
  const fs::path r = file("r.npy", npy_file(dict("<f8", "(2, 2)"), kTwoRows));
  EXPECT_EQ(error_of([&] { read_pieces(r, "r.npy"); }),
            "r.npy: shape (2, 2) not supported; expected 3 dimensions [pieces, r, dim]");
  const fs::path r0 = file("r0.npy", npy_file(dict("<f8", "(1, 0, 2)"), ""));
  EXPECT_EQ(error_of([&] { read_pieces(r0, "r.npy"); }),
            "r.npy: shape (1, 0, 2): tuple size 0; expected 1 to 1024 points per piece");
  const fs::path r5 =
      file("r5.npy", npy_file(dict("<f8", "(1, 1, 5)"), bytes_of(std::vector(5, 0.0))));
  EXPECT_EQ(error_of([&] { read_pieces(r5, "r.npy"); }),
            "r.npy: shape (1, 1, 5): dim 5; expected 1 to 4");
}

TEST_F(NpyErrors, Values) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(
      points_error(npy_file(dict("<f8", "(2, 2)"), bytes_of(std::vector{1.0, 2.0, nan, 4.0}))),
      "p.npy: value nan at row 1, column 0; expected a finite number");
  EXPECT_EQ(points_error(npy_file(dict("<f4", "(2, 2)"),
                                  bytes_of(std::vector{1.0f, -HUGE_VALF, 3.0f, 4.0f}))),
            "p.npy: value -inf at row 0, column 1; expected a finite number");
  const fs::path r = file(
      "r.npy", npy_file(dict("<f8", "(1, 2, 2)"), bytes_of(std::vector{1.0, 2.0, 3.0, HUGE_VAL})));
  EXPECT_EQ(error_of([&] { read_pieces(r, "r.npy"); }),
            "r.npy: value inf at piece 0, point 1, coordinate 1; expected a finite number");
  const fs::path o =
      file("o.npy", npy_file(dict("<i8", "(3,)"), bytes_of(std::vector<std::int64_t>{0, -1, 2})));
  EXPECT_EQ(error_of([&] { read_offsets(o, "o.npy"); }),
            "o.npy: offsets[1] is -1; expected a value >= 0");
  const fs::path c = file("c.npy", npy_file(dict("|u1", "(3,)"), std::string("\1\2\0", 3)));
  EXPECT_EQ(error_of([&] { read_flags(c, "c.npy"); }), "c.npy: closed[1] is 2; expected 0 or 1");
}

TEST_F(NpyErrors, CurveBatchCrossChecks) {
  // Three points of dim 2.
  const fs::path p = file("p.npy", npy_file(dict("<f8", "(3, 2)"), bytes_of(std::vector(6, 1.0))));
  const auto batch_error = [&](std::vector<std::int64_t> offsets, std::string closed = "") {
    const fs::path o =
        file("o.npy", npy_file(dict("<i8", shape_text({offsets.size()})), bytes_of(offsets)));
    fs::path c;
    if (!closed.empty())
      c = file("c.npy", npy_file(dict("|b1", shape_text({closed.size()})), closed));
    return error_of([&] { load_curve_batch({p, o, c, "p.npy", "o.npy", "c.npy"}); });
  };
  EXPECT_EQ(batch_error({0, 2, 3}), "");
  EXPECT_EQ(batch_error({0, 2, 3}, std::string("\1\0", 2)), "");
  EXPECT_EQ(batch_error({1, 3}), "o.npy: offsets[0] is 1; expected 0");
  EXPECT_EQ(batch_error({0}),
            "o.npy: shape (1,) holds no curve; expected at least 2 entries "
            "[curves + 1]");
  EXPECT_EQ(batch_error({0, 2, 1, 3}),
            "o.npy: offsets[2] is 1, below offsets[1] = 2; expected non-decreasing values");
  EXPECT_EQ(batch_error({0, 2, 2, 3}),
            "o.npy: curve 1 is empty (offsets[1] = offsets[2] = 2); expected at least one point "
            "per curve");
  EXPECT_EQ(batch_error({0, 1, 2}),
            "o.npy: offsets[2] (the last) is 2; expected 3, the row count of p.npy");
  EXPECT_EQ(batch_error({0, 1, 4}),
            "o.npy: offsets[2] (the last) is 4; expected 3, the row count of p.npy");
  EXPECT_EQ(batch_error({0, 2, 3}, std::string("\1\0\1", 3)),
            "c.npy: shape (3,) holds 3 flags; expected 2, one per curve of o.npy");
  // The loaded batch.
  const fs::path o =
      file("o.npy", npy_file(dict("<i4", "(3,)"), bytes_of(std::vector<std::int32_t>{0, 1, 3})));
  const fs::path c = file("c.npy", npy_file(dict("|u1", "(2,)"), std::string("\0\1", 2)));
  const CurveBatch batch = load_curve_batch({p, o, c, "", "", ""});
  EXPECT_EQ(batch.dim, 2);
  EXPECT_EQ(batch.offsets, (std::vector<std::size_t>{0, 1, 3}));
  EXPECT_EQ(batch.closed, (std::vector<std::uint8_t>{0, 1}));
  EXPECT_EQ(batch.coords, std::vector(6, 1.0));
}

// --- NumPy as the independent reader and writer -----------------------------------------------

TEST(NpyNumPy, NumPyReadsOurFiles) {
  std::mt19937_64 rng(subdiv::test::fresh_seed());
  const fs::path dir = temp_dir();
  const CurveBatch curves = sample_curves(rng, 3, 200);
  save_curves_npy((dir / "c64.npy").string(), curves, Precision::F64);
  save_curves_npy((dir / "c32.npy").string(), curves, Precision::F32);
  const PieceBatch pieces = subdiv::test::random_pieces(rng, 2, 3, 333);
  save_pieces_npy((dir / "p64.npy").string(), pieces, Precision::F64);
  save_pieces_npy((dir / "p32.npy").string(), pieces, Precision::F32);
  const std::vector<std::size_t> ints{0, 5, 17, 2147483647};
  for (NpyType type : {NpyType::I4, NpyType::U4, NpyType::U8}) {
    write_with(dir / (std::string("i_") + (npy_descr(type) + 1) + ".npy"), [&](std::FILE* f) {
      NpyWriter w(f, type, {ints.size()}, "ints");
      w.write(std::span<const std::size_t>(ints));
      w.finish();
    });
  }
  for (NpyType type : {NpyType::B1, NpyType::U1}) {
    write_with(dir / (std::string("b_") + (npy_descr(type) + 1) + ".npy"), [&](std::FILE* f) {
      NpyWriter w(f, type, {curves.curve_count()}, "flags");
      w.write(std::span<const std::uint8_t>(curves.closed));
      w.finish();
    });
  }
  // NumPy loads each file, prints dtype / shape / C-contiguity and writes the values back as
  // float64 for an exact comparison.
  const PythonOutput run = python_in(dir, R"(
import numpy as np
for name in ['c64', 'c64.offsets', 'c32', 'c32.offsets', 'p64', 'p32', 'i_i4', 'i_u4', 'i_u8',
             'b_b1', 'b_u1']:
    a = np.load(name + '.npy', allow_pickle=False)
    print(name, a.dtype.str, a.shape, a.flags.c_contiguous)
    a.astype('<f8').tofile(name + '.check')
)");
  ASSERT_EQ(run.status, 0) << run.output;
  const std::string points = std::to_string(curves.point_count());
  const std::string count = std::to_string(curves.curve_count());
  EXPECT_EQ(run.output, "c64 <f8 (" + points + ", 3) True\n" + "c64.offsets <i8 (" +
                            std::to_string(curves.curve_count() + 1) + ",) True\n" + "c32 <f4 (" +
                            points + ", 3) True\n" + "c32.offsets <i8 (" +
                            std::to_string(curves.curve_count() + 1) + ",) True\n" +
                            "p64 <f8 (333, 3, 2) True\np32 <f4 (333, 3, 2) True\n"
                            "i_i4 <i4 (4,) True\ni_u4 <u4 (4,) True\ni_u8 <u8 (4,) True\n"
                            "b_b1 |b1 (" +
                            count + ",) True\nb_u1 |u1 (" + count + ",) True\n");
  const auto check = [&](const std::string& name) {
    return values_of<double>(read_file(dir / (name + ".check")));
  };
  std::vector<double> offsets(curves.offsets.begin(), curves.offsets.end());
  EXPECT_EQ(check("c64"), curves.coords);
  EXPECT_EQ(check("c32"), rounded_to_float(curves.coords));
  EXPECT_EQ(check("c64.offsets"), offsets);
  EXPECT_EQ(check("c32.offsets"), offsets);
  EXPECT_EQ(check("p64"), pieces.coords);
  EXPECT_EQ(check("p32"), rounded_to_float(pieces.coords));
  const std::vector<double> int_values(ints.begin(), ints.end());
  for (const char* name : {"i_i4", "i_u4", "i_u8"}) EXPECT_EQ(check(name), int_values) << name;
  const std::vector<double> flags(curves.closed.begin(), curves.closed.end());
  EXPECT_EQ(check("b_b1"), flags);
  EXPECT_EQ(check("b_u1"), flags);
}

TEST(NpyNumPy, WeReadNumPyFiles) {
  const fs::path dir = temp_dir();
  // NumPy writes the arrays with np.save (and write_array for versions 2.0 and 3.0) and the
  // same values as bare float64 / int64 for reference.
  const PythonOutput run = python_in(dir, R"(
import numpy as np
rng = np.random.default_rng(12345)
def save(name, a, ref_dtype='<f8'):
    np.save(name + '.npy', a)
    np.ascontiguousarray(a).astype(ref_dtype).tofile(name + '.ref')
save('p64', rng.standard_normal((100000, 3)) * 1e3)
save('p32', rng.standard_normal((777, 2)).astype(np.float32))
sizes = rng.integers(1, 50, size=5000)
save('o64', np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64), '<i8')
save('o32', np.concatenate([[0], np.cumsum(sizes)]).astype(np.int32), '<i8')
save('ou64', np.concatenate([[0], np.cumsum(sizes)]).astype(np.uint64), '<i8')
save('cb', rng.random(5000) < 0.5, '<i8')
save('cu', (rng.random(5000) < 0.3).astype(np.uint8), '<i8')
save('r', rng.standard_normal((250, 3, 2)))
save('pts', rng.standard_normal((int(sizes.sum()), 2)))
for v in [(2, 0), (3, 0)]:
    with open('v%d.npy' % v[0], 'wb') as f:
        np.lib.format.write_array(f, np.arange(12.0).reshape(4, 3), version=v)
np.save('big.npy', np.arange(6.0).reshape(3, 2).astype('>f8'))
np.save('fortran.npy', np.asfortranarray(np.arange(6.0).reshape(3, 2)))
np.save('object.npy', np.array([[1.0, None]], dtype=object), allow_pickle=True)
np.save('ints.npy', np.arange(6).reshape(3, 2).astype(np.int32))
np.save('flat.npy', np.arange(4.0))
print('ok')
)");
  ASSERT_EQ(run.status, 0) << run.output;
  ASSERT_EQ(run.output, "ok\n");
  const auto ref_f8 = [&](const std::string& name) {
    return values_of<double>(read_file(dir / (name + ".ref")));
  };
  const auto ref_i8 = [&](const std::string& name) {
    const auto v = values_of<std::int64_t>(read_file(dir / (name + ".ref")));
    return std::vector<std::size_t>(v.begin(), v.end());
  };
  const NpyPoints p64 = read_points(dir / "p64.npy");
  EXPECT_EQ(p64.rows, 100000u);
  EXPECT_EQ(p64.cols, 3);
  EXPECT_EQ(p64.values, ref_f8("p64"));
  const NpyPoints p32 = read_points(dir / "p32.npy");
  EXPECT_EQ(p32.rows, 777u);
  EXPECT_EQ(p32.cols, 2);
  EXPECT_EQ(p32.values, ref_f8("p32"));
  for (const char* name : {"o64", "o32", "ou64"})
    EXPECT_EQ(read_offsets(dir / (std::string(name) + ".npy")), ref_i8(name)) << name;
  std::vector<std::uint8_t> cb, cu;
  for (std::size_t v : ref_i8("cb")) cb.push_back(static_cast<std::uint8_t>(v));
  for (std::size_t v : ref_i8("cu")) cu.push_back(static_cast<std::uint8_t>(v));
  EXPECT_EQ(read_flags(dir / "cb.npy"), cb);
  EXPECT_EQ(read_flags(dir / "cu.npy"), cu);
  const PieceBatch r = read_pieces(dir / "r.npy");
  EXPECT_EQ(r.piece_count(), 250u);
  EXPECT_EQ(r.tuple_size, 3);
  EXPECT_EQ(r.dim, 2);
  EXPECT_EQ(r.coords, ref_f8("r"));
  // A whole batch of 5000 curves from NumPy's files.
  const CurveBatch batch =
      load_curve_batch({dir / "pts.npy", dir / "o64.npy", dir / "cb.npy", "", "", ""});
  EXPECT_EQ(batch.curve_count(), 5000u);
  EXPECT_EQ(batch.offsets, ref_i8("o64"));
  EXPECT_EQ(batch.coords, ref_f8("pts"));
  EXPECT_EQ(batch.closed, cb);
  for (const char* name : {"v2", "v3"}) {
    const fs::path path = dir / (std::string(name) + ".npy");
    EXPECT_EQ(read_npy_header(path).major, name[1] - '0');
    const NpyPoints v = read_points(path);
    EXPECT_EQ(v.rows, 4u);
    EXPECT_EQ(v.values,
              (std::vector{0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0}));
  }
  // What NumPy writes that the reader refuses.
  EXPECT_EQ(error_of([&] { read_points(dir / "big.npy", "big.npy"); }),
            "big.npy: dtype '>f8' is big-endian; expected little-endian ('<f8')");
  EXPECT_EQ(error_of([&] { read_points(dir / "fortran.npy", "fortran.npy"); }),
            "fortran.npy: fortran_order is True; expected False (C order)");
  EXPECT_EQ(error_of([&] { read_points(dir / "object.npy", "object.npy"); }),
            "object.npy: dtype '|O' not supported; expected '<f4' or '<f8'");
  EXPECT_EQ(error_of([&] { read_points(dir / "ints.npy", "ints.npy"); }),
            "ints.npy: dtype '<i4' not supported; expected '<f4' or '<f8'");
  EXPECT_EQ(error_of([&] { read_points(dir / "flat.npy", "flat.npy"); }),
            "flat.npy: shape (4,) not supported; expected 2 dimensions [points, dim]");
}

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
