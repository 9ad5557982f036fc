/* report.h: `svbrdf report` (docs/report.md): report.html, the maps with
 * their histograms, statistics and polar plots of chosen pixels, and
 * viewer.html, the material relit live in WebGL2; both self-contained. */
#ifndef SV_REPORT_H
#define SV_REPORT_H

#define SV_REPORT_MAX_PIXELS 16
#define SV_REPORT_MAX_SIDE 512   /* default decimation of the embedded planes */

typedef struct {
    const char *maps_dir;
    const char *out_dir;     /* where report.html and viewer.html go (default maps_dir) */
    const char *capture;     /* fit configuration of the capture, for the measured samples; or NULL */
    const char *const *sets; /* --set PATH=VALUE applied to it (the fit's own), nsets of them */
    int nsets;
    int npixels;             /* chosen pixels (0: a spread of well and badly fitted ones) */
    int pixels[SV_REPORT_MAX_PIXELS][2];
    int max_side;            /* the embedded planes are decimated to at most this many pixels a side */
} sv_report_opts;

int sv_run_report(const sv_report_opts *o);

#endif
