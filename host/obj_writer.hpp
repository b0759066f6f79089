// Wavefront OBJ output of the last level: vertices welded (bit-identical coordinates share one
// "v"), then triangles (r = 3) as faces "f", other tuples as polylines "l" (closed for IFS
// pieces, open for Bezier control polygons), curves as polylines (closed curves return to their
// first vertex). 1-D and 2-D points get z = 0; a 4-D point's w is dropped (a comment says so).
#pragma once

#include <cstdio>

#include "job.hpp"

namespace subdiv::host {

void write_obj(std::FILE* out, const Job& job, const JobResult& result, int digits);

}  // namespace subdiv::host
