// An SVG picture of a job and its last level, streamed element by element.
// Curves: the input control polygon faint and dashed, the refined polygon bold; 1-D curves are
// drawn as graphs over the parameter (each point at the centre of its basis function).
// Pieces, by their PieceKind: triangles filled, other polygons filled and outlined, tetrahedra
// as their four faces (translucent) and six edges, polylines (Bezier control polygons) as open
// lines (the root's faint, the refined ones bold: they converge to the curve). The root piece
// is drawn faint: its outline, a tetrahedron's six edges. 3-D and 4-D points are projected
// obliquely (w is dropped).
#pragma once

#include <cstdio>

#include "inputs/job.hpp"

namespace subdiv::host {

void write_svg(std::FILE* out, const Job& job, const JobResult& result);

}  // namespace subdiv::host
