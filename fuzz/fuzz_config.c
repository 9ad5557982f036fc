/* fuzz_config: the run-configuration parser (cJSON, then our checks of
 * every key) on arbitrary bytes: `fit` and `synth` configurations; and
 * `--set PATH=VALUE` (src/cfgset.c): the input's first line as a setting
 * on a fit configuration that parses, the whole then loaded as a fit's. */
#include "fuzz_common.h"
#include "../src/config.h"

#include <string.h>

static const char base[] =
    "{\"inputs\": {\"pattern\": \"c_%02d.png\", \"count\": 4},"
    " \"rings\": [{\"theta_i\": 30, \"n\": 2}, {\"theta_i\": 60, \"n\": 2}],"
    " \"fit\": {\"loops\": 1}, \"output\": {\"folder\": \"m\", \"formats\": [\"exr\"]}}";

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".json");
    sv_fit_config fit;
    sv_synth_config synth;
    if (sv_fit_config_load(path, NULL, &fit) == 0)
        sv_fit_config_free(&fit);
    if (sv_synth_config_load(path, NULL, &synth) == 0)
        sv_synth_config_free(&synth);
    unlink(path);
    /* the first line (at most 4 KiB) as one --set, on the base configuration */
    char set[4096];
    size_t n = 0;
    while (n < size && n < sizeof set - 1 && data[n] != '\n' && data[n] != '\0')
        n++;
    memcpy(set, data, n);
    set[n] = '\0';
    sv_overrides ov;
    memset(&ov, 0, sizeof ov);
    ov.sets[0] = set;
    ov.nsets = 1;
    path = fuzz_file((const uint8_t *)base, sizeof base - 1, ".json");
    if (sv_fit_config_load(path, &ov, &fit) == 0)
        sv_fit_config_free(&fit);
    unlink(path);
    return 0;
}
