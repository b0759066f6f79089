// How far a GPU result may lie from the CPU reference, and why.
#pragma once

#include "subdiv/types.hpp"

namespace subdiv {

// The machine epsilon of a precision: 2^-23 for F32 (the GPU's float), 2^-52 for F64.
double epsilon(Precision precision);

// The largest acceptable |gpu - reference| after `level` levels:
//   c * (level + 1) * epsilon * growth^level * max_abs,   c = 4,
// where growth = sum|s|/2 for masks (1 for B-splines) or the max row sum of |entries| for IFS,
// and max_abs is the largest |coordinate| of the input. Each level rounds every output once
// per coefficient sum (bounded by growth * max_abs * epsilon), and carries the previous level's
// error multiplied by at most `growth`; the input itself is rounded to the precision first.
// c = 4 covers the few roundings inside one weighted sum with room to spare.
double tolerance(Precision precision, int level, double growth, double max_abs);

}  // namespace subdiv
