/* alignlight.c: the light made even over alignment's reduced copies
 * (alignlight.h). */
#include "alignlight.h"
#include "geometry.h"
#include "msg.h"
#include "nearlight.h"

#include <stdlib.h>

int sv_align_even_light(const sv_fit_config *cfg, const sv_flat_field *field, int k, int w, int h,
                        sv_reduced *r)
{
    const int f = r->factor, has_field = field && field->coef;
    double c[2], l[3];
    float *g = NULL;
    if (!has_field && !(cfg->light_distance > 0))
        return 0;
    if (has_field) {
        if (!(g = malloc(sizeof(float) * (size_t)w)))
            return sv_error("out of memory for a row of the flat field of inputs[%d]", k);
    } else {
        int j, ring = sv_image_ring(cfg->rings, cfg->nrings, k, &j);
        if (sv_near_centre(cfg->light_centre, w, h, c))
            return -1;
        sv_ring_light(&cfg->rings[ring], j, l);
    }
    for (int v = 0; v < r->height; v++) {
        /* each block's light taken at its middle pixel: the light is smooth */
        int y = f * v + f / 2 < h ? f * v + f / 2 : h - 1;
        if (has_field)
            sv_flat_field_row(field, k, y, g);
        for (int u = 0; u < r->width; u++) {
            int x = f * u + f / 2 < w ? f * u + f / 2 : w - 1;
            double card;
            if (has_field) {
                card = g[x];
            } else {   /* a white card: the inverse square and the cosine at the pixel, over the centre's */
                double i[3], fall = sv_near_light(l, cfg->light_distance * w, c, x, y, i);
                card = fall * i[2] / l[2];
            }
            if (card > 0)
                r->data[(size_t)v * r->width + u] /= (float)card;
        }
    }
    free(g);
    return 0;
}
