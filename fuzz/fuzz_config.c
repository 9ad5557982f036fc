/* fuzz_config: the run-configuration parser (cJSON, then our checks of
 * every key) on arbitrary bytes: `fit` and `synth` configurations. */
#include "fuzz_common.h"
#include "../src/config.h"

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
    return 0;
}
