// CSV output, one row per output point, streamed row by row.
//   curves: curve,index,x[,y,z,w]        (curves in input order, index as docs/conventions.md)
//   pieces: root,piece,vertex,x[,y,z,w]  (by root, then piece in the order of docs/conventions.md,
//   then vertex)
// With all levels, a leading "level" column and the levels in order, the input first.
#pragma once

#include <cstdio>

#include "job.hpp"

namespace subdiv::host {

void write_csv(std::FILE* out, const Job& job, const JobResult& result, int digits,
               bool all_levels);

}  // namespace subdiv::host
