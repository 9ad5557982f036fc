/* render.h: `svbrdf render` (docs/render.md): the maps under a light and a
 * view of the user's choice, or under every light of a capture, compared
 * with its photographs. */
#ifndef SV_RENDER_H
#define SV_RENDER_H

#include "config.h"

typedef struct {
    const char *maps_dir;
    const char *out;            /* PNG file (light mode) or folder (capture mode) */
    const char *capture;        /* fit configuration of the capture, or NULL */
    const char *const *sets;    /* --set PATH=VALUE applied to it, nsets of them */
    int nsets;
    double light[2], view[2];   /* theta, phi in degrees (material frame) */
    double scale;               /* light mode: values times scale before coding */
    int srgb;                   /* light mode: sRGB-coded PNG (else linear) */
    sv_device_sel device;
} sv_render_opts;

int sv_run_render(const sv_render_opts *o);

#endif
