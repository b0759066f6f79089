// The .npy reader: every error a malformed file raises.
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

}  // namespace
}  // namespace subdiv::host
