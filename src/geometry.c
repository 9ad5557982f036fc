/* geometry.c: light directions and DFT tables, computed in double once. */
#include "geometry.h"
#include "msg.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int sv_image_ring(const sv_ring *rings, int nrings, int k, int *j)
{
    int first = 0, r = 0;
    while (r + 1 < nrings && k >= first + rings[r].n)
        first += rings[r++].n;
    *j = k - first;
    return r;
}

double sv_ring_elevation(const sv_ring *r, int k)
{
    return r->elevated ? r->elevation[k] : r->theta_i;
}

double sv_ring_azimuth(const sv_ring *r, int k)
{
    return r->measured ? r->azimuth[k] : r->phi0 + r->sense * 2.0 * M_PI * k / r->n;
}

int sv_geometry_build(const sv_ring *rings, int nrings, sv_geometry *g)
{
    int k = 0, t = 0, h = 0;
    memset(g, 0, sizeof *g);
    g->nrings = nrings;
    for (int r = 0; r < nrings; r++) {
        g->nimages += rings[r].n;
        g->nharmonics += rings[r].n / 2 + 1;
        g->ntwiddle += (rings[r].n / 2 + 1) * rings[r].n;
    }
    g->lights = malloc(sizeof(float) * 4 * (size_t)g->nimages);
    g->rings = malloc(sizeof(int) * 4 * (size_t)nrings);
    g->twiddle = malloc(sizeof(float) * 2 * (size_t)g->ntwiddle);
    if (!g->lights || !g->rings || !g->twiddle) {
        sv_geometry_free(g);
        return sv_error("out of memory");
    }
    for (int r = 0; r < nrings; r++) {
        const sv_ring *ring = &rings[r];
        g->rings[4 * r + 0] = ring->n;
        g->rings[4 * r + 1] = k;
        g->rings[4 * r + 2] = t;
        g->rings[4 * r + 3] = h;
        for (int j = 0; j < ring->n; j++, k++) {
            double l[3];
            sv_ring_light(ring, j, l);
            g->lights[4 * k + 0] = (float)l[0];
            g->lights[4 * k + 1] = (float)l[1];
            g->lights[4 * k + 2] = (float)l[2];
            g->lights[4 * k + 3] = (float)r;
        }
        for (int m = 0; m <= ring->n / 2; m++) {
            for (int j = 0; j < ring->n; j++, t++) {
                double a = m * sv_ring_azimuth(ring, j);
                g->twiddle[2 * t + 0] = (float)cos(a);
                g->twiddle[2 * t + 1] = (float)sin(a);
            }
        }
        h += ring->n / 2 + 1;
    }
    return 0;
}

void sv_ring_light(const sv_ring *r, int j, double l[3])
{
    double phi = sv_ring_azimuth(r, j), theta = sv_ring_elevation(r, j);
    l[0] = sin(theta) * cos(phi);
    l[1] = sin(theta) * sin(phi);
    l[2] = cos(theta);
}

void sv_geometry_free(sv_geometry *g)
{
    free(g->lights);
    free(g->rings);
    free(g->twiddle);
    memset(g, 0, sizeof *g);
}
