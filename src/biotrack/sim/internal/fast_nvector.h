#pragma once
// Tight loops for the vector operations CVODES calls most on this project's short serial vectors
// (9 states, plus sensitivities). SUNDIALS lets a user replace an N_Vector's operations, and
// clones inherit them; nvector_serial's generic versions cost about 200 instructions per
// 9-element operation, over half of a run (measured with callgrind, README "what it costs").
// Each loop reads every operand element before writing the result element, so in-place calls
// (z aliasing x or an X[i]) stay correct. Semantics as in nvector_serial.
// Internal: used by sim/ode_solver.cc and the tuner's sensitivity solver.

struct _generic_N_Vector;

namespace biotrack {

/// Replaces the hot operations of a serial N_Vector (call before cloning it).
void InstallFastVectorOps(_generic_N_Vector* v);

}  // namespace biotrack
