/* Misuse of the C API, each case checked for its status code and message. Also run under
 * valgrind memcheck by the tests. Exit status 0 when every check passes.
 *   misuse CONFIG.json   (a valid configuration with relative airfoil paths) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vbm.h"

static int failures = 0;

static void expect(int got, int want, const char *needle, const char *what) {
    char message[4096];
    size_t len = vbm_last_error_message(message, sizeof message);
    if (got != want || (needle && !strstr(message, needle))) {
        fprintf(stderr, "FAIL %s: status %d (want %d), message [%s] (want to contain [%s], length %zu)\n", what, got, want,
                message, needle ? needle : "", len);
        ++failures;
    } else {
        printf("ok   %s: %d %s\n", what, got, needle ? message : "");
    }
}

int main(int argc, char **argv) {
    if (argc < 2) return 2;
    vbm_model *m = NULL;
    /* destroy(NULL) is a no-op. */
    vbm_model_destroy(NULL);
    /* NULL handle. */
    size_t count = 99;
    expect(vbm_model_rotor_count(NULL, &count), VBM_ERR_NULL, "the model handle is NULL", "NULL handle");
    expect(count == 99 ? VBM_OK : -1, VBM_OK, NULL, "output untouched on failure");
    /* Unknown configuration key. */
    expect(vbm_model_create_from_string("{\"rotors\": [], \"rotorz\": 1}", ".", &m), VBM_ERR_CONFIG, "unknown field `rotorz`",
           "unknown config key");
    expect(m == NULL ? VBM_OK : -1, VBM_OK, NULL, "no handle on failure");
    /* Missing airfoil file. */
    const char *missing =
        "{\"rotors\": [{\"name\": \"r\", \"centre\": [0,0,0], \"tip_radius\": 1, \"thickness\": 0.1, \"blades\": 2,"
        " \"rpm\": 600, \"blade\": {\"stations\": [{\"r_over_R\": 0, \"chord\": 0.1, \"airfoil\": \"a\"},"
        " {\"r_over_R\": 1, \"chord\": 0.1, \"airfoil\": \"a\"}]}, \"airfoils\": {\"a\": \"no/such/file.json\"}}]}";
    expect(vbm_model_create_from_string(missing, ".", &m), VBM_ERR_IO, "no/such/file.json", "missing airfoil file");
    /* A good model. */
    expect(vbm_model_create_from_file(argv[1], &m), VBM_OK, NULL, "create");
    double velocity[6] = {0, 0, -2, 0, 0, -2}, source[6] = {7, 7, 7, 7, 7, 7};
    /* Compute before set_cells. */
    expect(vbm_model_compute_sources(m, 2, velocity, NULL, source, NULL), VBM_ERR_ORDER, "before set_cells",
           "compute before set_cells");
    /* NULL array with n > 0. */
    expect(vbm_model_set_cells(m, 2, NULL, NULL), VBM_ERR_NULL, "centres is NULL but 6 values were announced",
           "NULL array with n > 0");
    /* NULL with n = 0 is valid (a rank without cells). */
    expect(vbm_model_set_cells(m, 0, NULL, NULL), VBM_OK, NULL, "NULL with n = 0");
    expect(vbm_model_compute_sources(m, 0, NULL, NULL, NULL, NULL), VBM_OK, NULL, "compute with n = 0");
    /* Two cells on the disk. */
    double centres[6] = {0.5, 0.0, 0.0, 0.0, 0.7, 0.0}, volumes[2] = {1e-3, 1e-3};
    expect(vbm_model_set_cells(m, 2, centres, volumes), VBM_OK, NULL, "set_cells");
    /* n different from set_cells. */
    expect(vbm_model_compute_sources(m, 3, velocity, NULL, source, NULL), VBM_ERR_SIZE,
           "n = 3 differs from the 2 cells given to vbm_model_set_cells", "n differs from set_cells");
    /* NaN velocity: the message names the cell; nothing written. */
    velocity[4] = NAN;
    expect(vbm_model_compute_sources(m, 2, velocity, NULL, source, NULL), VBM_ERR_INPUT, "velocity of cell 1",
           "NaN velocity");
    expect(source[0] == 7 && source[5] == 7 ? VBM_OK : -1, VBM_OK, NULL, "source untouched after NaN");
    velocity[4] = 0.0;
    expect(vbm_model_compute_sources(m, 2, velocity, NULL, source, NULL), VBM_OK, NULL, "compute");
    /* Rotor index out of range. */
    vbm_rotor_state state;
    expect(vbm_model_rotor_state(m, 5, &state), VBM_ERR_RANGE, "rotor 5 does not exist", "rotor out of range");
    expect(vbm_model_rotor_state(m, 0, &state), VBM_OK, NULL, "rotor state");
    /* last_error into a 1-byte buffer: NUL only, full length returned. */
    vbm_model_rotor_count(NULL, &count);
    char one[1] = {'x'};
    size_t full = vbm_last_error_message(one, 1);
    if (one[0] != '\0' || full != strlen("vbm_model_rotor_count: the model handle is NULL")) {
        fprintf(stderr, "FAIL 1-byte buffer: [%d] %zu\n", one[0], full);
        ++failures;
    } else {
        printf("ok   1-byte buffer: length %zu\n", full);
    }
    expect((int)vbm_last_error_message(NULL, 0) == (int)full ? VBM_OK : -1, VBM_OK, NULL, "NULL buffer with len 0");
    vbm_model_destroy(m);
    printf("%d failed\n", failures);
    return failures == 0 ? 0 : 1;
}
