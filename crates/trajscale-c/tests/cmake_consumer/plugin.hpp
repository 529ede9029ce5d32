// The consumer's own interface: no trajscale type crosses it.
#pragma once

#if defined(__GNUC__)
__attribute__((visibility("default")))
#endif
int quintic_midpoint(double *q_ref, double *dq_ref);
