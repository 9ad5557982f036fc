/* checkpoint.h: finished bands of a fit, kept on disk so that a run killed
 * at any point and started again with --resume computes only what is
 * missing and ends with outputs identical, byte for byte, to an
 * uninterrupted run (each band's parameters are stored exactly as computed,
 * and the maps are written from them in order).  Files live in
 * <output>/.svbrdf-bands/, each written whole (temporary name, then
 * rename); a completed run removes them. */
#ifndef SV_CHECKPOINT_H
#define SV_CHECKPOINT_H

#include <stdint.h>

typedef struct sv_checkpoint sv_checkpoint;

/* key names the run (configuration, band height, size, device): resume
 * requires the same key; a fresh run clears what an earlier one left. */
sv_checkpoint *sv_checkpoint_open(const char *outdir, const char *key, int resume);
/* Where the interrupted run in outdir was a recentred pass of the run
 * named key (its key: key, then " alpha=A"; fit.c run_key): A; else 0. */
double sv_checkpoint_kept_alpha(const char *outdir, const char *key);
/* 1 if band b is stored whole for npix pixels. */
int sv_checkpoint_has(const sv_checkpoint *c, int band, int npix);
int sv_checkpoint_load(const sv_checkpoint *c, int band, int npix, float *params, uint32_t *flags);
int sv_checkpoint_save(const sv_checkpoint *c, int band, int npix, const float *params,
                       const uint32_t *flags);
/* The run completed: removes the files. Frees c. */
void sv_checkpoint_remove(sv_checkpoint *c);
/* The run stopped: keeps the files for --resume. Frees c; NULL is fine. */
void sv_checkpoint_close(sv_checkpoint *c);

#endif
