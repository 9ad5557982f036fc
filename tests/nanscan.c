/* nanscan DIR...: reads every OpenEXR map in each DIR and fails (exit 1)
 * on any NaN or infinity, naming the map, the pixel and the channel;
 * prints how many maps and values it read. */
#include "../src/exrio.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

int main(int argc, char **argv)
{
    long maps = 0, values = 0, bad = 0;
    for (int a = 1; a < argc; a++) {
        DIR *d = opendir(argv[a]);
        if (!d) {
            perror(argv[a]);
            return 2;
        }
        for (struct dirent *e; (e = readdir(d));) {
            size_t n = strlen(e->d_name);
            char path[8192];
            sv_exr_image img;
            if (n < 5 || strcmp(e->d_name + n - 4, ".exr"))
                continue;
            snprintf(path, sizeof path, "%s/%s", argv[a], e->d_name);
            if (sv_exr_read(path, &img)) {
                printf("FAIL: cannot read %s\n", path);
                closedir(d);
                return 2;
            }
            size_t total = (size_t)img.width * img.height * img.nch;
            for (size_t i = 0; i < total; i++) {
                if (!isfinite(img.data[i])) {
                    if (bad++ < 10)
                        printf("FAIL: %s holds %g at pixel (%zu, %zu), channel %s\n", path,
                               img.data[i], (i / img.nch) % img.width, i / img.nch / img.width,
                               img.names[i % img.nch]);
                }
            }
            maps++;
            values += (long)total;
            sv_exr_image_free(&img);
        }
        closedir(d);
    }
    printf("nanscan: %ld maps, %ld values, %ld not finite\n", maps, values, bad);
    return bad || maps == 0 ? 1 : 0;
}
