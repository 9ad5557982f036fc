/* fitsummary.c: the fit's closing summary: the relative residual's
 * quantiles from a histogram of bounded size, and the hints the summary
 * adds (fitsummary.h). */
#include "fitsummary.h"
#include "msg.h"
#include "../kernels/params.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* Quantiles of the relative residual from a histogram (bounded memory,
 * whatever the image size): 100 bins per decade (2.3% wide) from 1e-8 to
 * 10, fine enough to see the spread of the right basins' residuals. */
static double res_centre(int b) { return pow(10.0, (b + 0.5) / SV_RES_PER_DECADE - 8.0); }

int sv_res_bin(float r)
{
    double b = r > 1e-8f ? SV_RES_PER_DECADE * (log10(r) + 8.0) : 0.0;
    return b < 0 ? 0 : b >= SV_RES_BINS ? SV_RES_BINS - 1 : (int)b;
}

static double res_quantile(const long *hist, long total, double q)
{
    long acc = 0;
    for (int b = 0; b < SV_RES_BINS; b++) {
        acc += hist[b];
        if (acc >= q * total)
            return res_centre(b);
    }
    return 0;
}

double sv_res_median(const long *hist, long total) { return res_quantile(hist, total, 0.5); }

void sv_fit_tally_band(sv_fit_tally *t, const float *params, const uint32_t *flags, size_t npix)
{
    /* a pixel not fitted, or whose roughness a bound or the iteration
     * limit placed, tells nothing of the material's roughness */
    const uint32_t unfitted = SV_FLAG_NO_SIGNAL | SV_FLAG_AT_BOUND | SV_FLAG_NOT_CONVERGED |
                              SV_FLAG_ESTIMATE_ONLY | SV_FLAG_TOO_FEW_SAMPLES | SV_FLAG_BACKGROUND;
    for (size_t p = 0; p < npix; p++) {
        t->hist[sv_res_bin(params[(size_t)SV_P_RESID * npix + p])]++;
        for (int b = 0; b < SV_FLAG_COUNT; b++)
            t->nflag[b] += (flags[p] >> b) & 1;
        const float ax = params[(size_t)SV_P_AX * npix + p], ay = params[(size_t)SV_P_AY * npix + p];
        const float sx = params[(size_t)SV_P_SIG_AX * npix + p], sy = params[(size_t)SV_P_SIG_AY * npix + p];
        /* sigma 0: not computed; NaN fails every comparison */
        if (!(flags[p] & unfitted) && ax > 0 && ay > 0 && sx > 0 && sy > 0 && sx < 0.1f * ax &&
            sy < 0.1f * ay) {
            t->determined++;
            t->determined_log_sum += 0.5 * log((double)ax * ay);
        }
    }
    t->pixels += (long long)npix;
}

double sv_fit_tally_centre(const sv_fit_tally *t)
{
    return t->determined > 0 ? exp(t->determined_log_sum / (double)t->determined) : NAN;
}

/* One elevation leaves the roughness of most pixels to the rule's prior,
 * centred on fit.one_ring_rule.alpha (docs/fit.md, "The one-ring rule");
 * the pixels whose roughness the capture determines anyway (tilted
 * normals break the tie) show where this material's is. Their geometric
 * mean is a fair centre where the material is of one kind: on issue 3's
 * population it lies within 20% of the truth's, and one of a factor 1.5
 * or more from the rule's is worth a second pass (fit.c; measured in
 * docs/fit.md).
 * Said where at least 5% of the pixels, and 100, are determined. */
double sv_fit_rule_recentre(const sv_fit_config *cfg, const sv_fit_tally *t)
{
    char digits[32];
    if (cfg->fit.prior_weight <= 0 || cfg->fit.estimate_only || t->pixels <= 0 || t->determined < 100 ||
        t->determined < t->pixels / 20)
        return 0;
    double ratio = sv_fit_tally_centre(t) / cfg->fit.prior_alpha;
    if (ratio < 1.5 && ratio > 1 / 1.5)
        return 0;
    /* the figure the hint prints, so that a refit (fit.c) and the --set
     * the hint names fit the same */
    snprintf(digits, sizeof digits, "%.3g", sv_fit_tally_centre(t));
    return strtod(digits, NULL);
}

void sv_fit_rule_hint(const sv_fit_config *cfg, const sv_fit_tally *t)
{
    const double centre = sv_fit_rule_recentre(cfg, t), alpha = cfg->fit.prior_alpha;
    if (centre <= 0)
        return;
    /* by default the rule moves only rougher by itself: a lobe fitted too
     * sharp relights worse than one fitted too broad (docs/fit.md) */
    const int sharper_held = cfg->fit.recentre == SV_RECENTRE_ROUGHER && centre < alpha;
    sv_info("fit: the %.1f%% of the pixels whose roughness this capture determines (sigma_alpha_x and "
            "sigma_alpha_y under 10%%) have a mean roughness sqrt(alpha_x alpha_y) of %.3g (geometric "
            "mean), %.1f times the one-ring rule's %.3g that the others were pulled towards; for a "
            "material of one kind, --set fit.one_ring_rule.alpha=%.3g centres the rule on it%s "
            "(docs/fit.md, \"A centre from the capture\")\n",
            100.0 * (double)t->determined / (double)t->pixels, centre, centre / alpha, alpha, centre,
            sharper_held ? ": maps nearer the truth, but a lobe fitted too sharp relights worse than one "
                           "fitted too broad, so the rule moves only rougher by itself"
                         : " instead");
}

/* The pixels whose residual lies in [lo, hi), from the same histogram. */
static long res_between(const long *hist, double lo, double hi)
{
    long n = 0;
    for (int b = 0; b < SV_RES_BINS; b++) {
        double c = res_centre(b);
        n += c >= lo && c < hi ? hist[b] : 0;
    }
    return n;
}

/* A hint where fit.retry_residual sits far above the residual most pixels
 * reach, with fit.retry_correlation 1 (the structure test off).  Where the
 * model is right, residuals gather around the noise level with a spread of
 * 10-15%; pixels more than four spreads above the
 * median (the median minus the 16th percentile) and below the threshold
 * had no extra starts, and wrong basins hide there (docs/fit.md, "Starts":
 * broad Beckmann lobes with a large tilt at 1.5-2 times the noise).  Said
 * where at least 1% of the pixels lie there. */
void sv_fit_retry_hint(const sv_fit_config *cfg, const long *hist, long total)
{
    double med = sv_res_median(hist, total), spread = med - res_quantile(hist, total, 0.16);
    double lo = fmax(med + 4.0 * spread, 1.2 * med), hi = cfg->fit.retry_residual;
    /* with the structure test on, the pixels below the retry level whose
     * residual is not the noise's had their extra starts already */
    if (cfg->fit.estimate_only || cfg->fit.retry_correlation < 1.0 || total <= 0 || med <= 0 || hi <= lo)
        return;
    long n = res_between(hist, lo, hi);
    if (n < total / 100)
        return;
    sv_info("fit: %.1f%% of the pixels have a residual between %.3g (the median %.3g plus four "
            "spreads) and fit.retry_residual %.3g, so they had no extra starts; where the median "
            "is the noise level, wrong basins may hide there: fit.retry_residual %.2g retries "
            "them (docs/fit.md, \"Starts\")\n",
            100.0 * n / total, lo, med, hi, lo);
}

/* A hint where more than SATURATED_HINT of the samples read were
 * saturated, and masked, in codes no bracket filled: the highlights' peaks,
 * which tell the roughness, left out (docs/inputs.md, "Exposure
 * brackets"). Float images take no brackets. */
#define SATURATED_HINT 0.01
void sv_fit_saturation_hint(const sv_capture *cap)
{
    long read = 0, unsaturated = 0;
    if (cap->bits == 32)
        return;
    for (int k = 0; k < cap->nimages; k++) {
        read += cap->opaque[k];
        unsaturated += cap->unsaturated[k];
    }
    if (read <= 0 || read - unsaturated <= SATURATED_HINT * read)
        return;
    sv_info("fit: %.2f%% of the samples read are saturated (at or above saturation_level %d), and "
            "left out: a highlight's peak among them tells the roughness; %s (docs/inputs.md, "
            "\"Exposure brackets\")\n", 100.0 * (read - unsaturated) / read, cap->saturation,
            cap->nbrackets ? "a shorter bracket would fill in those the brackets do not hold"
                           : "shorter exposures of the same photographs, given as brackets, fill them in");
}

/* A hint where ks reached fit.ks_max on at least 0.1% of the pixels
 * (they carry the flag at_bound): lobes seen only by their tails, whose ks
 * the bound holds back, or lobes fitted to the noise, which it is there to
 * keep bounded (docs/fit.md, "Why ks may be huge"). */
void sv_fit_ks_max_hint(const sv_fit_config *cfg, long capped, long long total)
{
    if (cfg->fit.estimate_only || total <= 0 || capped * 1000 < total)
        return;
    sv_info("fit: %.2f%% of the pixels have ks at fit.ks_max %.4g (flag at_bound): lobes seen only "
            "by their tails, whose ks the bound holds back, or lobes fitted to the noise; on a "
            "clean capture a larger fit.ks_max lets the first reach their ks (docs/fit.md, \"Why "
            "ks may be huge\")\n",
            100.0 * capped / total, cfg->fit.ks_max);
}
