/* reduce.h: a reduced gray copy of one capture image, made while its rows
 * stream by (memory: the copy and one row), for alignment: each pixel the
 * mean of a factor x factor block over every channel, in codes (or values),
 * of the block's opaque pixels. A block with none is not valid: it holds
 * the mean of the valid ones, and valid says which are. */
#ifndef SV_REDUCE_H
#define SV_REDUCE_H

typedef struct {
    int width, height, factor;   /* factor: source pixels per reduced pixel, a side */
    float *data;                 /* width * height */
    unsigned char *valid;        /* width * height, 1 where valid; NULL: all are */
} sv_reduced;

/* The factor that brings width x height to at most max_side a side. */
int sv_reduce_factor(int width, int height, int max_side);
int sv_reduce_image(const char *path, int factor, sv_reduced *out);
void sv_reduced_free(sv_reduced *r);

#endif
