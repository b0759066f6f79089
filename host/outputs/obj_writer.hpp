// Wavefront OBJ output of the last level: vertices welded (bit-identical coordinates share one
// "v"), then each piece as its PieceKind's elements (piece_kind.hpp): a polygon one face "f" (a
// line "l" for r = 2), a tetrahedron four triangles "f", a polyline (Bezier control polygons)
// one open line "l"; curves as lines (closed curves return to their first vertex). 1-D and
// 2-D points get z = 0; a 4-D point's w is dropped (a comment says so).
#pragma once

#include <cstdio>

#include "inputs/job.hpp"

namespace subdiv::host {

void write_obj(std::FILE* out, const Job& job, const JobResult& result, int digits);

}  // namespace subdiv::host
