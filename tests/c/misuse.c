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

/* A host reduction that fails (returns 7) once `failing` is set; serial otherwise. */
static int failing = 0;
static int flaky_sum(double *buf, size_t n, void *ctx) {
    (void)buf;
    (void)n;
    (void)ctx;
    return failing ? 7 : 0;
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
    /* Halo before set_cells. */
    expect(vbm_model_set_halo_cells(m, 1), VBM_ERR_ORDER, "before set_cells", "halo before set_cells");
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
    expect(vbm_model_set_halo_cells(m, 3), VBM_ERR_SIZE, "only 2 cells are registered", "halo larger than the cells");
    expect(vbm_model_set_halo_cells(NULL, 0), VBM_ERR_NULL, "handle is NULL", "halo on a NULL handle");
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
    expect(vbm_model_write_disk_loading_csv(m, 0, "/dev/full"), VBM_ERR_IO, "/dev/full: No space left on device",
           "disk loading to a full device");
    expect(vbm_model_write_trim_history_csv(m, 0, "/no/such/folder/trim.csv"), VBM_ERR_IO, "/no/such/folder/trim.csv",
           "trim history into a missing folder");
    /* Time and body rates: a bad step or rate is refused with its value named. */
    expect(vbm_model_advance(m, 0.0), VBM_ERR_INPUT, "positive number of seconds, got 0", "advance by 0");
    expect(vbm_model_advance(m, -0.5), VBM_ERR_INPUT, "got -0.5", "advance by a negative dt");
    expect(vbm_model_advance(NULL, 0.1), VBM_ERR_NULL, "handle is NULL", "advance on a NULL handle");
    const double bad_rates[3] = {0.0, NAN, 0.0}, rates[3] = {0.0, 0.0, 0.0};
    expect(vbm_model_set_rotor_rates(m, 0, bad_rates), VBM_ERR_INPUT, "must be finite", "NaN body rate");
    expect(vbm_model_set_rotor_rates(m, 0, NULL), VBM_ERR_NULL, "omega is NULL", "NULL body rates");
    expect(vbm_model_set_rotor_rates(m, 7, rates), VBM_ERR_RANGE, "rotor 7", "body rates of a missing rotor");
    /* The sparse path: the two disk cells, checked sizes and list, same sources as the dense call. */
    double dense[6];
    memcpy(dense, source, sizeof dense);
    size_t disk_count = 0, cells[2] = {0, 0}, swapped[2] = {1, 0};
    expect(vbm_model_disk_cell_count(m, &disk_count), VBM_OK, NULL, "disk cell count");
    expect(disk_count == 2 ? VBM_OK : -1, VBM_OK, NULL, "two disk cells");
    expect(vbm_model_disk_cells(m, cells, 3), VBM_ERR_SIZE, "the disks hold 2 cells", "disk cells: wrong n");
    expect(vbm_model_disk_cells(m, NULL, 2), VBM_ERR_NULL, "cells is NULL", "disk cells: NULL");
    expect(vbm_model_disk_cells(m, cells, 2), VBM_OK, NULL, "disk cells");
    expect(vbm_model_compute_sources_sparse(m, 1, cells, velocity, NULL, source, NULL), VBM_ERR_SIZE,
           "1 cells given, but the disks hold 2", "sparse: wrong n");
    expect(vbm_model_compute_sources_sparse(m, 2, swapped, velocity, NULL, source, NULL), VBM_ERR_ORDER,
           "entry 0 is cell 1", "sparse: not the disk cells");
    velocity[4] = NAN;
    expect(vbm_model_compute_sources_sparse(m, 2, cells, velocity, NULL, source, NULL), VBM_ERR_INPUT,
           "velocity of cell 1 (sparse entry 1, in the disk", "sparse: NaN velocity");
    velocity[4] = 0.0;
    expect(memcmp(dense, source, sizeof dense) == 0 ? VBM_OK : -1, VBM_OK, NULL, "source untouched after sparse errors");
    /* Two fresh models, one dense and one sparse, give the same sources call after call (here
     * every cell is a disk cell, so the arrays line up). n = 0 is refused while disks hold cells. */
    expect(vbm_model_compute_sources_sparse(m, 0, NULL, NULL, NULL, NULL, NULL), VBM_ERR_SIZE,
           "0 cells given, but the disks hold 2", "sparse: n = 0");
    vbm_model *a = NULL, *b = NULL;
    expect(vbm_model_create_from_file(argv[1], &a), VBM_OK, NULL, "create dense twin");
    expect(vbm_model_create_from_file(argv[1], &b), VBM_OK, NULL, "create sparse twin");
    expect(vbm_model_set_cells(a, 2, centres, volumes), VBM_OK, NULL, "dense twin cells");
    expect(vbm_model_set_cells(b, 2, centres, volumes), VBM_OK, NULL, "sparse twin cells");
    double sparse[6];
    for (int call = 0; call < 4; ++call) {
        expect(vbm_model_compute_sources(a, 2, velocity, NULL, dense, NULL), VBM_OK, NULL, "dense twin call");
        expect(vbm_model_compute_sources_sparse(b, 2, cells, velocity, NULL, sparse, NULL), VBM_OK, NULL,
               "sparse twin call");
        expect(memcmp(dense, sparse, sizeof dense) == 0 ? VBM_OK : -1, VBM_OK, NULL, "sparse equals dense");
    }
    vbm_model_destroy(a);
    vbm_model_destroy(b);
    /* Rotor index out of range. */
    vbm_rotor_state state;
    expect(vbm_model_rotor_state(m, 5, &state), VBM_ERR_RANGE, "rotor 5 does not exist", "rotor out of range");
    expect(vbm_model_rotor_state(m, 0, &state), VBM_OK, NULL, "rotor state");
    /* Per-cell records and forces: sized by the rotor's cell count, checked. */
    size_t rows = 99;
    expect(vbm_model_rotor_cell_count(m, 0, &rows), VBM_OK, NULL, "rotor cell count");
    expect(vbm_model_rotor_cell_count(m, 3, &rows), VBM_ERR_RANGE, "rotor 3 does not exist", "cell count: no rotor");
    double records[VBM_RECORD_COLUMNS * 8], forces[3 * 8];
    expect(vbm_model_rotor_records(m, 0, rows + 1, records), VBM_ERR_SIZE, "size the array with vbm_model_rotor_cell_count",
           "records: wrong n");
    expect(vbm_model_rotor_records(m, 0, rows, NULL), rows ? VBM_ERR_NULL : VBM_OK, NULL, "records: NULL");
    expect(vbm_model_rotor_cell_forces(m, 0, rows + 1, forces), VBM_ERR_SIZE, "disk cells on this rank",
           "forces: wrong n");
    expect(vbm_record_column_name(VBM_RECORD_COLUMNS) == NULL ? VBM_OK : -1, VBM_OK, NULL, "no column past the last");
    expect(strcmp(vbm_record_column_unit(1), "deg") == 0 ? VBM_OK : -1, VBM_OK, NULL, "psi in degrees");
    /* A rotor's own cells: a bad area, cells out of order, NULL with n > 0 are refused. */
    const size_t own[2] = {1, 0};
    const double areas[2] = {0.01, -1.0};
    expect(vbm_model_set_rotor_cells(m, 0, 2, own, areas), VBM_ERR_INPUT, "areas must be finite and > 0",
           "rotor cells: a negative area");
    const double good[2] = {0.01, 0.01};
    expect(vbm_model_set_rotor_cells(m, 0, 2, own, good), VBM_ERR_INPUT, "ascending without repeats",
           "rotor cells: out of order");
    expect(vbm_model_set_rotor_cells(m, 0, 2, NULL, good), VBM_ERR_NULL, "cells is NULL", "rotor cells: NULL");
    /* The saved state: NULL buf asks for the size; a short buffer is a size error and untouched. */
    size_t needed = 0;
    expect(vbm_model_save_state(m, NULL, 0, &needed), VBM_OK, NULL, "state size");
    expect(vbm_model_save_state(m, NULL, 0, NULL), VBM_ERR_NULL, "len is NULL", "state: NULL len");
    char small[16] = "untouched";
    expect(vbm_model_save_state(m, small, sizeof small, &needed), VBM_ERR_SIZE, "bytes (with its NUL), but the buffer holds 16",
           "state: short buffer");
    expect(strcmp(small, "untouched") == 0 ? VBM_OK : -1, VBM_OK, NULL, "short buffer untouched");
    char *state_text = malloc(needed);
    expect(vbm_model_save_state(m, state_text, needed, &needed), VBM_OK, NULL, "save state");
    expect(strlen(state_text) + 1 == needed ? VBM_OK : -1, VBM_OK, NULL, "state NUL-terminated at its length");
    expect(vbm_model_restore_state(m, "{}"), VBM_ERR_INPUT, "the saved state is not valid", "restore garbage");
    expect(vbm_model_restore_state(m, NULL), VBM_ERR_NULL, "json is NULL", "restore NULL");
    expect(vbm_model_restore_state(m, "\xff"), VBM_ERR_UTF8, "not valid UTF-8", "restore non-UTF-8");
    expect(vbm_model_restore_state(m, state_text), VBM_OK, NULL, "restore own state");
    free(state_text);
    /* A host reduction that fails: the call fails with VBM_ERR_SYSTEM naming the code, writes
     * nothing, and the next call goes through. */
    vbm_model *r = NULL;
    expect(vbm_model_create_from_file(argv[1], &r), VBM_OK, NULL, "create (checked reduction)");
    expect(vbm_model_set_allreduce_checked(r, flaky_sum, NULL), VBM_OK, NULL, "set a checked reduction");
    expect(vbm_model_set_cells(r, 2, centres, volumes), VBM_OK, NULL, "cells (reduction working)");
    double reduced[6] = {7, 7, 7, 7, 7, 7};
    failing = 1;
    expect(vbm_model_compute_sources(r, 2, velocity, NULL, reduced, NULL), VBM_ERR_SYSTEM,
           "the host's callback returned 7", "reduction fails");
    expect(reduced[0] == 7 && reduced[5] == 7 ? VBM_OK : -1, VBM_OK, NULL, "source untouched after a failed reduction");
    failing = 0;
    expect(vbm_model_compute_sources(r, 2, velocity, NULL, reduced, NULL), VBM_OK, NULL, "reduction works again");
    vbm_model_destroy(r);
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
