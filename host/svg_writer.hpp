// An SVG picture of a job and its last level, streamed element by element.
// Curves: the input control polygon faint and dashed, the refined polygon bold; 1-D curves are
// drawn as graphs over the parameter (each point at the centre of its basis function).
// Pieces: triangles filled, tetrahedra (r = 4 in 3-D) as their four faces, Bezier pieces as
// their control polygons (the root's faint, the refined ones bold: they converge to the curve),
// other tuples as closed outlines. 3-D and 4-D points are projected obliquely (w is dropped).
#pragma once

#include <cstdio>

#include "job.hpp"

namespace subdiv::host {

void write_svg(std::FILE* out, const Job& job, const JobResult& result);

}  // namespace subdiv::host
