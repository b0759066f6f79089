// The .npy files against NumPy itself (Debian's python3-numpy in a subprocess), as the
// independent reader and writer.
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

}  // namespace
}  // namespace subdiv::host
