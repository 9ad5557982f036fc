/* fitsummary.h: the fit's closing summary (fitsummary.c): a histogram of
 * the relative residual, 100 bins a decade from 1e-8 to 10, its median,
 * and the hints that follow the summary. */
#ifndef SV_FITSUMMARY_H
#define SV_FITSUMMARY_H

#include "capture.h"
#include "config.h"
#include "../kernels/flags.h"

#include <stddef.h>
#include <stdint.h>

#define SV_RES_PER_DECADE 100
#define SV_RES_BINS (9 * SV_RES_PER_DECADE)

/* the bin of relative residual R (below 1e-8 and NaN: the first; above
 * 10: the last) */
int sv_res_bin(float r);
/* the median of TOTAL residuals counted in HIST */
double sv_res_median(const long *hist, long total);

/* What a fit's pixels came to, counted band by band: the fit's closing
 * summary and maps.json's "summary" (src/maps.c) are both made from one. */
typedef struct {
    long long pixels, nflag[SV_FLAG_COUNT];   /* nflag[b]: the pixels with flag bit b */
    long hist[SV_RES_BINS];                   /* their relative residuals (sv_res_bin) */
    long long determined;                     /* fitted pixels whose alpha_x and alpha_y the
                                               * capture determines to 10% (sv_fit_rule_hint) */
    double determined_log_sum;                /* and the sum of their log sqrt(alpha_x alpha_y) */
} sv_fit_tally;

/* A band's NPIX pixels added: PARAMS one plane of NPIX a parameter
 * (kernels/params.h), FLAGS one word a pixel. */
void sv_fit_tally_band(sv_fit_tally *t, const float *params, const uint32_t *flags, size_t npix);

/* the geometric mean of the determined pixels' sqrt(alpha_x alpha_y);
 * NaN where there are none */
double sv_fit_tally_centre(const sv_fit_tally *t);

/* fit.retry_residual far above the residuals most pixels reach */
void sv_fit_retry_hint(const sv_fit_config *cfg, const long *hist, long total);
/* over 1% of the samples saturated, none filled by a bracket */
void sv_fit_saturation_hint(const sv_capture *cap);
/* The rule on, at least 5% of the pixels (and 100) determined, and their
 * centre (sv_fit_tally_centre) a factor 1.5 or more from
 * fit.one_ring_rule.alpha: that centre to 3 digits; else 0. */
double sv_fit_rule_recentre(const sv_fit_config *cfg, const sv_fit_tally *t);
/* says so (sv_fit_rule_recentre), with the --set that centres the rule
 * there */
void sv_fit_rule_hint(const sv_fit_config *cfg, const sv_fit_tally *t);
/* ks held at fit.ks_max on at least 0.1% of the TOTAL pixels */
void sv_fit_ks_max_hint(const sv_fit_config *cfg, long capped, long long total);

#endif
