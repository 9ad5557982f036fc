/* fitdev.h: one OpenCL device's side of the fit (docs/fit.md): its
 * programs, kernels and buffers, and one band (or tile) through the DFT,
 * the Fourier estimate and the Levenberg-Marquardt stages. */
#ifndef SV_FITDEV_H
#define SV_FITDEV_H

#include "clock.h"
#include "clrt.h"
#include "config.h"
#include "geometry.h"

#include <stdint.h>



typedef struct {
    sv_cl *cl;
    cl_program p_dft, p_est, p_spec, p_diff, p_full;   /* lm.cl once per kernel (its SV_LM_MODE) */
    cl_kernel k_dft, k_est, k_spec, k_diff, k_full;
    cl_mem samples, mask, lights, rings, twiddle, spectra, params, flags, settings, estimate;
    cl_mem queue;   /* the LM kernels' next pixel, and whether to go on (three ints, lm.cl) */
    int lanes;   /* pixels per work-item of the LM kernels (kernels/lanes.h) */
    /* Where the device ends loops after a number of iterations (llvmpipe):
     * the LM kernels' steps per launch, and their saved state between
     * launches; 0 and none elsewhere. */
    int step_budget, loop_limit;
    size_t state_bytes;   /* one work-item's */
    cl_mem state;
    /* fit.outliers (docs/fit.md, "Outliers"): synth.cl renders the fit at
     * every sample into model; the host compares, in buffers of the tile's
     * size, and the pixels with outliers are fitted again */
    cl_program p_synth;
    cl_kernel k_synth;
    cl_mem model;
    float *h_model, *h_params, *h_scratch, *h_pack;   /* h_pack: the samples of the pixels refitted */
    uint8_t *h_mask, *h_marked;
    int *h_idx;   /* their places in the tile */
    uint32_t *h_flags;
    cl_float4 near, cam;   /* synth.cl's near lights and camera, in pixels */
} sv_fit_device;

enum { ST_DFT, ST_EST, ST_SPEC, ST_DIFF, ST_FULL, ST_OUTLIERS, ST_COUNT };

/* Where a band's pixels lie in the images, for near lights (the LM
 * kernels' at, kernels/lm_starts.h lane_position): its rows' first column and
 * width, its first pixel's row, and that pixel's place in its row (0 but
 * for a chunk that starts within a row). */
typedef struct { int x, y, width, col; } sv_band_at;
extern const char *const sv_stage_names[ST_COUNT];

/* The buffers sized by the tile, and everything. */
void sv_fitdev_release_tile(sv_fit_device *d);
void sv_fitdev_release(sv_fit_device *d);
/* Buffers for tiles of maxpix pixels (device_memory_limit_mb honoured). */
int sv_fitdev_tile(sv_fit_device *d, const sv_fit_config *cfg, const sv_geometry *g, int channels,
                   size_t maxpix);
/* Programs, kernels and the small buffers; d->cl must be open.  width,
 * height: the images' (not the region's), whose centre near lights are
 * measured from. */
int sv_fitdev_open(sv_fit_device *d, const sv_fit_config *cfg, const sv_geometry *g, int channels,
                   int width, int height);
/* npix pixels (at most the tile), starting at at, through every stage;
 * results stay on the device. */
int sv_fitdev_band(sv_fit_device *d, const sv_fit_config *cfg, const sv_geometry *g, int npix, int nch,
                   sv_band_at at, const float *samples, const uint8_t *mask, double *t_stage);
/* Host buffers to pack a tile of up to cap pixels into. */
typedef struct {
    float *samples, *params;
    uint8_t *mask;
    uint32_t *flags;
    int cap;
} sv_tile_scratch;
int sv_tile_scratch_alloc(sv_tile_scratch *t, const sv_geometry *g, int nch, int cap);
void sv_tile_scratch_free(sv_tile_scratch *t);   /* zeroed or allocated; fine twice */
/* Pixels p0 .. p0 + n - 1 of a band of npix (n at most the device's tile
 * and t->cap): packed plane by plane when they are not the whole band,
 * fitted, and their results put back at their place in params and flags. */
int sv_fitdev_chunk(sv_fit_device *d, const sv_fit_config *cfg, const sv_geometry *g, int nch, int npix,
                    sv_band_at at, int p0, int n, const float *samples, const uint8_t *mask, float *params,
                    uint32_t *flags, sv_tile_scratch *t, double *t_stage);
/* A band in tiles of *tile pixels, halving them when the device runs out
 * of memory; params and flags receive the band's results. */
int sv_fitdev_band_tiled(sv_fit_device *d, const sv_fit_config *cfg, const sv_geometry *g, int npix,
                         int nch, sv_band_at at, const float *samples, const uint8_t *mask, float *params,
                         uint32_t *flags, int *tile, double *t_stage);

#endif
