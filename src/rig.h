/* rig.h: `svbrdf rig`: the light's azimuth (and elevation) in every photograph
 * of a capture, measured from the shadow of an upright pin, against what the
 * configuration's rings say. A wrong phi0 or sense turns or mirrors the
 * fitted maps without any sign in the fit (docs/capture.md); the pin's
 * shadow says which is right. */
#ifndef SV_RIG_H
#define SV_RIG_H

typedef struct {
    const char *config;   /* the fit configuration whose inputs show the pin */
    double u, v;          /* the pin's base, pixels (column, row; row 0 at the top) */
    double height;        /* the pin's height in pixels of the image; 0: not given */
    double r_in, r_out;   /* the ring around the base whose darkest azimuth is the
                           * shadow's, pixels */
    double tolerance;     /* degrees: a ring agrees within it */
    const char *const *sets; /* --set PATH=VALUE applied to config, nsets of them */
    int nsets;
} sv_rig_opts;

/* 0: every ring agrees with the shadows; 1: one does not (said on stderr,
 * with the numbers the shadows give); -1 with a message: the inputs cannot
 * be read, or an image shows no shadow. */
int sv_run_rig(const sv_rig_opts *o);

#endif
