/* A host built against the vbm 0.1 header (tests/fixtures/abi/vbm-0.1.0.h) still runs against
 * this library, and vbm writes nothing past the struct that header declares: the state is
 * read into a buffer filled with a canary, and every byte after sizeof(vbm_rotor_state) must
 * keep it. Built a second time against the current header (-DCURRENT), it also checks that
 * vbm_model_rotor_state_sized writes exactly the bytes it is given.
 *   old_header CONFIG.json */
#include <stdio.h>
#include <string.h>
#include <stdlib.h>
#ifdef CURRENT
#include "vbm.h"
#else
#include "vbm-0.1.0.h"
#endif

#define CANARY 0xA5

static int canary_intact(const unsigned char *bytes, size_t from, size_t to) {
    for (size_t k = from; k < to; k++)
        if (bytes[k] != CANARY) { printf("byte %zu overwritten\n", k); return 0; }
    return 1;
}

int main(int argc, char **argv) {
    if (argc < 2) { fprintf(stderr, "usage: old_header CONFIG.json\n"); return 2; }
    vbm_model *m = NULL;
    if (vbm_model_create_from_file(argv[1], &m) != VBM_OK) { fprintf(stderr, "create failed\n"); return 1; }
    unsigned char buffer[sizeof(vbm_rotor_state) + 256];
    memset(buffer, CANARY, sizeof buffer);
    int failed = 0;
    if (vbm_model_rotor_state(m, 0, (vbm_rotor_state *)buffer) != VBM_OK) failed++;
    vbm_rotor_state state;
    memcpy(&state, buffer, sizeof state);
    /* The example rotor is at the origin with n = +z before any cell is set. */
    if (state.normal[2] != 1.0 || state.disk_cells_local != 0) { printf("wrong state\n"); failed++; }
    if (!canary_intact(buffer, sizeof(vbm_rotor_state), sizeof buffer)) failed++;
#ifdef CURRENT
    /* A header with fewer fields: only the bytes it names are written. */
    memset(buffer, CANARY, sizeof buffer);
    size_t older = offsetof(vbm_rotor_state, normal) + 3 * sizeof(double);
    if (vbm_model_rotor_state_sized(m, 0, (vbm_rotor_state *)buffer, older) != VBM_OK) failed++;
    if (!canary_intact(buffer, older, sizeof buffer)) failed++;
    /* A header with more fields than this library: its later bytes are left alone. */
    memset(buffer, CANARY, sizeof buffer);
    if (vbm_model_rotor_state_sized(m, 0, (vbm_rotor_state *)buffer, sizeof buffer) != VBM_OK) failed++;
    if (!canary_intact(buffer, sizeof(vbm_rotor_state), sizeof buffer)) failed++;
    if (vbm_model_rotor_state_sized(m, 0, (vbm_rotor_state *)buffer, 8) != VBM_ERR_SIZE) failed++;
#endif
    vbm_model_destroy(m);
    printf("%d failed\n", failed);
    return failed != 0;
}
