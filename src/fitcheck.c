/* fitcheck.c: what svbrdf fit checks of a capture before the work, and
 * the warnings and hints it gives then (fitcheck.h). */
#include "fitcheck.h"
#include "exif.h"
#include "geometry.h"
#include "imgread.h"
#include "msg.h"
#include "pageref.h"
#include "pngio.h"
#include "../kernels/params.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Whether a pixel's samples can determine the model at all: nch channels
 * of every image against the unknowns (kd and ks per channel, two
 * roughnesses, the axis, the normal's two angles, exppow's p).  Fewer
 * values than unknowns leave a family of fits, not one, so the run stops
 * before any work.  A one-ring capture of fewer than 8 images runs, with a
 * warning: its axis and normal are measured less well (docs/fit.md). */
int sv_fit_check_samples(const sv_fit_config *cfg, int nch)
{
    int unknowns = 2 * nch + 5 + (cfg->distribution == SV_DIST_EXPPOW);
    int shots = sv_photographs(cfg), values = shots * nch;   /* the photographs taken */
    if (values < unknowns)
        return sv_error("%s: %d %s image%s give %d value%s a pixel, fewer than the %d unknowns of the "
                        "%s model: add images or rings (docs/fit.md, \"What a capture needs\")",
                        cfg->file, shots, nch == 1 ? "gray" : "RGB", shots > 1 ? "s" : "",
                        values, values > 1 ? "s" : "", unknowns, sv_distribution_names[cfg->distribution]);
    if (cfg->nrings == 1 && shots < 8)
        sv_warn("%s: one ring of %d images%s: phi_a and the normal are measured less well than with 8 "
                "or more (docs/fit.md, \"What a capture needs\")\n", cfg->file, shots,
                cfg->nmissing ? " (its shots less the missing)" : "");
    if (cfg->nmissing)
        sv_info("fit: %d of the %d shots missing (null inputs): their samples are left out at every "
                "pixel (maps.json's \"missing\")\n", cfg->nmissing, cfg->ninputs);
    return 0;
}

/* Every light at one elevation leaves (ks, alpha_x, alpha_y) on a ridge
 * (MODEL.md, "What one ring can and cannot tell"); a second elevation
 * determines them, and a ring whose lights alternate 10 deg apart already
 * fits to two rings' accuracy (docs/capture.md, "One arm, two
 * elevations"): worth a line before the work, where the user can still
 * move a light. */
void sv_fit_hint_one_elevation(const sv_fit_config *cfg)
{
    if (!sv_one_elevation(cfg->rings, cfg->nrings))
        return;
    sv_info("fit: every light at %.1f deg elevation: ks and the roughnesses are traded along a ridge, "
            "%s (docs/fit.md); lights at a second elevation determine them: a second ring, or the "
            "ring's lights alternating 5 deg above and below (rings[].elevations, docs/capture.md)\n",
            sv_ring_elevation(&cfg->rings[0], 0) * 180.0 / M_PI,
            cfg->fit.prior_weight > 0 ? "fixed by fit.one_ring_rule" : "left to the data (fit.one_ring_rule off)");
}

/* A PNG whose chunks name another encoding than the configuration's
 * transfer: a warning, not an error (a converter may tag wrongly), since
 * codes read through the wrong transfer give roughnesses far off (a factor
 * of 3 in tests/test_independent_capture.sh's 8-bit case). */
void sv_fit_check_transfer(const sv_fit_config *cfg, const sv_capture *cap)
{
    const char *chunk;
    const int k0 = sv_first_input(cfg);
    int d = sv_image_declares(cap->images[k0], &chunk);
    if (d == SV_PNG_DECLARES_SRGB && cfg->transfer == SV_TRANSFER_LINEAR)
        sv_warn("%s: inputs[%d] '%s' says its codes are sRGB-encoded (%s), but transfer is "
                "\"linear\" (the default when left out): if they are, set \"transfer\": \"srgb\" (docs/inputs.md)\n",
                cfg->file, k0, cfg->inputs[k0], chunk);
    if (d == SV_PNG_DECLARES_LINEAR && cfg->transfer == SV_TRANSFER_SRGB)
        sv_warn("%s: inputs[%d] '%s' says its codes are linear (%s), but transfer is \"srgb\": if "
                "they are, leave transfer out (docs/inputs.md)\n", cfg->file, k0, cfg->inputs[k0], chunk);
}

/* Photos whose EXIF settings say the camera let in more or less light
 * from one to the next (auto-exposure left on), with no "exposure" given:
 * the fit would read the change as reflectance. A warning naming the first
 * such photo, and how many there are: the settings are the camera's word,
 * which a converter may have dropped or kept from another file. */
void sv_fit_check_exif(const sv_fit_config *cfg)
{
    sv_exif_exposure first, e;
    int differ = 0, k_first = -1;
    double rel_first = 1;
    char a[96], b[96];
    const int k0 = sv_first_input(cfg);
    if (cfg->exposure || cfg->exposure_exif || !sv_exif_read_exposure(cfg->inputs[k0], &first))
        return;
    for (int k = k0 + 1; k < cfg->ninputs; k++) {
        double rel;
        if (!cfg->inputs[k] || !sv_exif_read_exposure(cfg->inputs[k], &e) || !((rel = sv_exif_relative(&e, &first)) > 0) ||
            fabs(rel - 1) <= 0.01)
            continue;
        if (differ++ == 0) {
            k_first = k;
            rel_first = rel;
            sv_exif_describe(&e, a, sizeof a);
        }
    }
    if (differ)
        sv_warn("%s: inputs[%d] '%s' was shot at %s and inputs[%d] at %s (%.3g times the light; %d of the "
                "%d photos differ from inputs[%d]): the camera's exposure changed between photos, which "
                "the fit reads as reflectance. Fix the exposure, or set \"exposure\": \"exif\" "
                "(docs/inputs.md)\n", cfg->file, k_first, cfg->inputs[k_first], a, k0,
                sv_exif_describe(&first, b, sizeof b), rel_first, differ, sv_photographs(cfg), k0);
}

/* TIFF inputs that chain several photographs (pages): every reader, libtiff's
 * and OpenCV's, takes the first, and a capture is one photograph a file,
 * so a stack saved as one file would be fitted as its first photograph
 * without a word. Said once a run, naming the first such file and the
 * count; thumbnails chained after the image are not counted (src/tiffhead.c,
 * read as each image opened). */
void sv_fit_check_pages(const sv_fit_config *cfg, const sv_capture *cap)
{
    int many = 0, k_first = -1, pages = 0, page;
    char stack[4096];
    const int k0 = sv_first_input(cfg), present = sv_photographs(cfg);
    if (cfg->stack == 1 && (pages = sv_image_pages(cap->images[k0])) > present &&
        !sv_page_ref_split(cfg->inputs[k0], stack, sizeof stack, &page))
        sv_warn("%s: inputs.stack: '%s' holds %d pages, and the rings take the first %d (inputs.count "
                "and inputs.first choose others)\n", cfg->file, stack, pages, present);
    for (int k = 0; k < cfg->ninputs; k++)
        if (cap->images[k] && sv_image_page(cap->images[k]) < 0 && sv_image_pages(cap->images[k]) > 1 && many++ == 0) {
            k_first = k;
            pages = sv_image_pages(cap->images[k]);
        }
    if (many)
        sv_warn("%s: inputs[%d] '%s' holds %d%s images (pages); only the first is read (a capture takes "
                "one photograph a file, or the pages of one file as {\"stack\": FILE}; %d of the %d inputs "
                "hold more than one)\n", cfg->file, k_first,
                cfg->inputs[k_first], pages, pages >= 1024 ? " or more" : "", many, cfg->ninputs);
}
