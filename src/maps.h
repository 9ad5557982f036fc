/* maps.h: the output maps of docs/maps.md, written band by band as the fit
 * (or the synthetic renderer, for ground truth) produces them: each map as a
 * 32-bit float OpenEXR and/or a 16-bit PNG with its scale, and a maps.json
 * manifest that says, per file, what it holds and how to decode it.  All
 * files are written under temporary names and renamed when complete; the
 * manifest comes last. */
#ifndef SV_MAPS_H
#define SV_MAPS_H

#include <stdint.h>

typedef struct sv_maps sv_maps;

typedef struct {
    const char *folder;
    int width, height;
    int channels;          /* of kd and ks: 1 (gray capture) or 3 */
    int distribution;      /* SV_DIST_* */
    int formats;           /* SV_FORMAT_* bits */
    const char *stage;     /* "fourier-estimate", "ground-truth", ... */
    int fit_outputs;       /* also residual and flags */
    const char *source;    /* config file the maps come from */
    int roi_x, roi_y;      /* where pixel (0, 0) lies in the source images */
    const char *units;     /* "image" or "absolute" */
    double irradiance[3];  /* absolute: the irradiance divided out, per channel */
    int uncertainty;       /* also the standard-error maps */
    const char *alignment; /* the warps' file beside the maps (svbrdf align's JSON), or NULL */
    const char *const *overrides; /* the --set PATH=VALUE the source was read with, noverrides
                                   * of them; kept until sv_maps_finish */
    int noverrides;
    const double *light_scale; /* per image, its light over the mean, divided out (nlight of
                                * them, 0: none); kept until sv_maps_finish */
    int nlight;
    const char *const *inputs; /* the configuration's inputs, NULL where a shot is missing
                                * (ninputs of them, or none); kept until sv_maps_finish */
    int ninputs;
    double rule_alpha, rule_weight; /* the one-ring rule the fit applied (0: none), */
    int rule_recentre;              /* its fit.one_ring_rule.recentre (SV_RECENTRE_*), */
    double rule_from;               /* and the first pass's alpha, where this is a refit (else 0) */
} sv_maps_spec;

sv_maps *sv_maps_create(const sv_maps_spec *spec);
/* params: SV_P_COUNT planes of rows * width values (kernels/params.h);
 * flags: rows * width words, or NULL. */
int sv_maps_write_band(sv_maps *m, int rows, const float *params, const uint32_t *flags);
/* Completes every file and writes maps.json. Frees m. */
int sv_maps_finish(sv_maps *m);
/* Removes every partial file. Frees m; NULL is fine. */
void sv_maps_abort(sv_maps *m);

#endif
