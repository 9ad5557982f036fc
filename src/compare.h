/* compare.h: `svbrdf compare` (docs/compare.md): the same capture fitted on
 * two OpenCL devices, the maps compared quantity by quantity against a
 * documented tolerance. */
#ifndef SV_COMPARE_H
#define SV_COMPARE_H

/* Compares every OpenEXR map of dir_a with its namesake in dir_b: prints a
 * line per map (median, p99 and largest difference, fraction outside the
 * tolerance) and returns 0 when every map's fraction is at most
 * max_outside, 1 when one is above, -1 with a message on error. */
int sv_compare_maps(const char *dir_a, const char *dir_b, double max_outside);

#endif
