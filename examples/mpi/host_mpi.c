/* The solver dummy of examples/c split over MPI ranks: each rank owns a contiguous range of
 * the cells and registers those, then its halo (the owned cells' neighbours on other ranks,
 * here the layer of NX * NY cells on either side of its range) with vbm_model_set_halo_cells;
 * vbm sums every global quantity through the callback (MPI_Allreduce on MPI_COMM_WORLD), so
 * every rank holds the same totals and trim angles. The velocity varies linearly through the
 * disk (w = -2 - 4z m/s) and vbm reads it at the disk plane, between the cells on either side:
 * on two ranks the split lies in that plane, and without the halo each rank would lose the
 * other side. Then 20 time steps with a pitch rate (vbm_model_set_rotor_rates, vbm_model_advance).
 * Rank 0 prints the totals, the flapping history and, if a second argument is given, writes
 * every owned cell's source after the time steps (gathered in global cell order) to that file.
 *
 * The run also shows what a host can count on when things go wrong, and how it restarts:
 * - a NaN velocity in one cell of one rank: every rank's call fails the same way, and nothing
 *   changes (the saved state before and after is the same text);
 * - the reduction failing in the middle of a trim update (the callback returns MPI's error
 *   code; here the failure is simulated at the same reduction on every rank, as a collective
 *   operation fails everywhere): every rank's call fails with VBM_ERR_SYSTEM, nothing changes;
 * - a checkpoint after 10 of the 20 time steps: every rank saves the same state, the model is
 *   made anew, the cells registered again and rank 0's state put back on every rank.
 * Neither changes the results: they equal those of a plain run (third argument "plain").
 *
 *   mpicc -std=c99 -Iinclude examples/mpi/host_mpi.c -Ltarget/release -lvbm -o host_mpi
 *   mpirun -np 3 ./host_mpi examples/host_rotor.json sources.txt [plain]
 */
#include <math.h>
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vbm.h"

enum { NX = 48, NY = 48, NZ = 4 };

/* Reductions left before a simulated failure of the communication (-1: none). */
static int reductions_before_failure = -1;

/* The sum across ranks; MPI's error code on failure (the communicator returns errors). */
static int sum_over_ranks(double *buf, size_t n, void *ctx) {
    if (reductions_before_failure == 0) {
        reductions_before_failure = -1;
        return MPI_ERR_OTHER;
    }
    if (reductions_before_failure > 0) --reductions_before_failure;
    MPI_Comm comm = *(MPI_Comm *)ctx;
    return MPI_Allreduce(MPI_IN_PLACE, buf, (int)n, MPI_DOUBLE, MPI_SUM, comm);
}

static void check(int status, const char *what, int rank) {
    if (status != VBM_OK) {
        char message[2048];
        vbm_last_error_message(message, sizeof message);
        fprintf(stderr, "rank %d: %s failed with status %d: %s\n", rank, what, status, message);
        MPI_Abort(MPI_COMM_WORLD, 1);
    }
}

/* The model's state as text (the caller frees it). */
static char *saved_state(const vbm_model *model, int rank) {
    size_t length = 0;
    check(vbm_model_save_state(model, NULL, 0, &length), "vbm_model_save_state (size)", rank);
    char *state = malloc(length);
    if (!state) MPI_Abort(MPI_COMM_WORLD, 1);
    check(vbm_model_save_state(model, state, length, &length), "vbm_model_save_state", rank);
    return state;
}

/* A model of `config` on this rank's cells, summing through `comm`. */
static vbm_model *make_model(const char *config, MPI_Comm *comm, size_t registered, size_t n, const double *centres,
                             const double *volumes, int rank) {
    vbm_model *model = NULL;
    check(vbm_model_create_from_file(config, &model), "vbm_model_create_from_file", rank);
    check(vbm_model_set_allreduce_checked(model, sum_over_ranks, comm), "vbm_model_set_allreduce_checked", rank);
    check(vbm_model_set_cells(model, registered, centres, volumes), "vbm_model_set_cells", rank);
    check(vbm_model_set_halo_cells(model, registered - n), "vbm_model_set_halo_cells", rank);
    return model;
}

/* 1 on every rank if `ok` holds on every rank. */
static int everywhere(int ok, MPI_Comm comm) {
    int all = 0;
    MPI_Allreduce(&ok, &all, 1, MPI_INT, MPI_LAND, comm);
    return all;
}

/* The faults of the header comment, before steady call 6 (a trim update); 1 if every rank
 * refused both calls with the expected status and its state did not change. */
static int refuse_faults(vbm_model *model, double *velocity, size_t registered, double *source, MPI_Comm comm,
                         int rank) {
    char *before = saved_state(model, rank);
    /* The NaN: in the first disk cell of the highest rank that has one. */
    size_t m = 0;
    check(vbm_model_disk_cell_count(model, &m), "vbm_model_disk_cell_count", rank);
    size_t *cells = malloc((m ? m : 1) * sizeof *cells);
    check(vbm_model_disk_cells(model, cells, m), "vbm_model_disk_cells", rank);
    int mine = m > 0 ? rank : -1, target = -1;
    MPI_Allreduce(&mine, &target, 1, MPI_INT, MPI_MAX, comm);
    double kept = 0.0;
    if (rank == target) {
        kept = velocity[3 * cells[0] + 2];
        velocity[3 * cells[0] + 2] = NAN;
    }
    int nan_refused = vbm_model_compute_sources(model, registered, velocity, NULL, source, NULL) == VBM_ERR_INPUT;
    if (rank == target) velocity[3 * cells[0] + 2] = kept;
    free(cells);
    /* The failing reduction: the first column of the trim update's Jacobian (after the
     * bad-input flags and the current loads). */
    reductions_before_failure = 2;
    int status = vbm_model_compute_sources(model, registered, velocity, NULL, source, NULL);
    char message[2048];
    vbm_last_error_message(message, sizeof message);
    int reduce_refused = status == VBM_ERR_SYSTEM && strstr(message, "the host's callback returned") != NULL;
    char *after = saved_state(model, rank);
    int unchanged = strcmp(before, after) == 0;
    free(before);
    free(after);
    return everywhere(nan_refused && reduce_refused && unchanged, comm);
}

/* The checkpoint and restart: every rank's state is rank 0's, which every rank puts back on a
 * new model; returns it. */
static vbm_model *checkpoint_and_restart(vbm_model *model, const char *config, MPI_Comm *comm, size_t registered,
                                         size_t n, const double *centres, const double *volumes, int rank,
                                         int *same_state) {
    char *state = saved_state(model, rank);
    unsigned long long length = strlen(state) + 1;
    MPI_Bcast(&length, 1, MPI_UNSIGNED_LONG_LONG, 0, *comm);
    char *root = malloc(length);
    if (rank == 0) memcpy(root, state, length);
    MPI_Bcast(root, (int)length, MPI_CHAR, 0, *comm);
    *same_state = everywhere(strcmp(state, root) == 0, *comm);
    vbm_model_destroy(model);
    model = make_model(config, comm, registered, n, centres, volumes, rank);
    check(vbm_model_restore_state(model, root), "vbm_model_restore_state", rank);
    free(state);
    free(root);
    return model;
}

/* Since vbm 0.5, an actuator line (docs/theory/actuator-line.md): examples/host_line.json on
 * this rank's cells, 24 steps of 1 ms. Each element's kernel sums go through the reduction,
 * so the loads are the same on every rank and the cell forces of all ranks add up to them
 * exactly; the halo is not needed. Returns the mean thrust over the steps; `source_z` gets
 * the sum over every rank's cells of the source along z times the volume. */
static double line_rotor(MPI_Comm *comm, size_t registered, size_t n, const double *centres, const double *volumes,
                         const double *velocity, double *source_z, int rank) {
    vbm_model *model = make_model("examples/host_line.json", comm, registered, n, centres, volumes, rank);
    double *source = malloc(3 * registered * sizeof *source);
    if (!source) MPI_Abort(MPI_COMM_WORLD, 1);
    vbm_rotor_state state;
    double mean_thrust = 0.0, mine = 0.0;
    for (int step = 0; step < 24; ++step) {
        check(vbm_model_advance(model, 0.001), "vbm_model_advance (line)", rank);
        check(vbm_model_compute_sources(model, registered, velocity, NULL, source, NULL),
              "vbm_model_compute_sources (line)", rank);
        check(vbm_model_rotor_state_sized(model, 0, &state, sizeof state), "vbm_model_rotor_state_sized", rank);
        mean_thrust += state.thrust / 24.0;
    }
    for (size_t c = 0; c < n; ++c) mine += source[3 * c + 2] * volumes[c];
    MPI_Allreduce(&mine, source_z, 1, MPI_DOUBLE, MPI_SUM, *comm);
    vbm_model_destroy(model);
    free(source);
    return mean_thrust;
}

int main(int argc, char **argv) {
    MPI_Init(&argc, &argv);
    int rank, size;
    MPI_Comm comm = MPI_COMM_WORLD;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    MPI_Comm_set_errhandler(comm, MPI_ERRORS_RETURN);
    const char *config = argc > 1 ? argv[1] : "examples/host_rotor.json";
    const int plain = argc > 3 && strcmp(argv[3], "plain") == 0;
    const size_t total = (size_t)NX * NY * NZ;
    const size_t first = total * (size_t)rank / (size_t)size, last = total * (size_t)(rank + 1) / (size_t)size;
    const size_t n = last - first, layer = (size_t)NX * NY;
    /* The registered cells: the owned range, then the halo below and above it. */
    const size_t halo_lo = first >= layer ? first - layer : 0, halo_hi = last + layer <= total ? last + layer : total;
    const size_t registered = halo_hi - halo_lo;
    const double h = 0.05, lo[3] = {-1.2, -1.2, -0.1};
    double *centres = malloc(3 * registered * sizeof *centres), *volumes = malloc(registered * sizeof *volumes);
    double *velocity = malloc(3 * registered * sizeof *velocity), *source = malloc(3 * registered * sizeof *source);
    for (size_t c = 0; c < registered; ++c) {
        size_t g = first + c; /* owned first, then the halo below, then the halo above */
        if (c >= n) g = c - n < first - halo_lo ? halo_lo + (c - n) : last + (c - n - (first - halo_lo));
        size_t i = g % NX, j = (g / NX) % NY, k = g / layer;
        centres[3 * c + 0] = lo[0] + (i + 0.5) * h;
        centres[3 * c + 1] = lo[1] + (j + 0.5) * h;
        centres[3 * c + 2] = lo[2] + (k + 0.5) * h;
        volumes[c] = h * h * h;
        velocity[3 * c + 0] = 0.0;
        velocity[3 * c + 1] = 0.0;
        velocity[3 * c + 2] = -2.0 - 4.0 * centres[3 * c + 2];
    }

    vbm_model *model = make_model(config, &comm, registered, n, centres, volumes, rank);
    int faults_refused = -1, same_state = -1;
    for (int iteration = 0; iteration < 10; ++iteration) {
        if (iteration == 5 && !plain) faults_refused = refuse_faults(model, velocity, registered, source, comm, rank);
        check(vbm_model_compute_sources(model, registered, velocity, NULL, source, NULL), "vbm_model_compute_sources",
              rank);
    }
    vbm_rotor_state state;
    check(vbm_model_rotor_state_sized(model, 0, &state, sizeof state), "vbm_model_rotor_state_sized", rank);
    /* Time (docs/theory/time.md): the hub starts to pitch at 0.5 rad/s; 20 steps of 2 ms. Rank 0 prints
     * the flapping and CT after each step: the history must not depend on the ranks. */
    vbm_rotor_state timed;
    const double pitch_rate[3] = {0.0, 0.5, 0.0};
    check(vbm_model_set_rotor_rates(model, 0, pitch_rate), "vbm_model_set_rotor_rates", rank);
    for (int step = 1; step <= 20; ++step) {
        if (step == 11 && !plain)
            model = checkpoint_and_restart(model, config, &comm, registered, n, centres, volumes, rank, &same_state);
        check(vbm_model_advance(model, 0.002), "vbm_model_advance", rank);
        check(vbm_model_compute_sources(model, registered, velocity, NULL, source, NULL), "vbm_model_compute_sources",
              rank);
        check(vbm_model_rotor_state_sized(model, 0, &timed, sizeof timed), "vbm_model_rotor_state_sized", rank);
        if (rank == 0)
            printf("history %d %.17g %.17g %.17g %.17g\n", step, timed.beta0_deg, timed.beta1c_deg, timed.beta1s_deg,
                   timed.ct);
    }

    /* Run-time control (docs/integration/run-time-control.md): every rank makes the same change
     * between two steps, here an rpm trim to 250 N updated every step (30 steps of 2 ms), and
     * reaches the same speed. */
    check(vbm_model_update_rotor(model, 0,
                                 "{\"trim\": {\"mode\": \"thrust\", \"controls\": [\"rpm\"], \"target\": {\"thrust\": 250}, "
                                 "\"update_frequency\": 1, \"tolerance\": 1e-9}}"),
          "vbm_model_update_rotor", rank);
    for (int step = 1; step <= 30; ++step) {
        check(vbm_model_advance(model, 0.002), "vbm_model_advance", rank);
        check(vbm_model_compute_sources(model, registered, velocity, NULL, source, NULL), "vbm_model_compute_sources",
              rank);
    }
    vbm_rotor_state steered;
    check(vbm_model_rotor_state_sized(model, 0, &steered, sizeof steered), "vbm_model_rotor_state_sized", rank);
    double line_source_z = 0.0;
    const double line_mean_thrust =
        line_rotor(&comm, registered, n, centres, volumes, velocity, &line_source_z, rank);

    /* Every rank must hold the same totals: check it against rank 0. */
    double mine[4] = {state.thrust, state.torque, state.ct, state.collective_deg}, root[4];
    for (int k = 0; k < 4; ++k) root[k] = mine[k];
    MPI_Bcast(root, 4, MPI_DOUBLE, 0, comm);
    int same = mine[0] == root[0] && mine[1] == root[1] && mine[2] == root[2] && mine[3] == root[3], all_same;
    MPI_Allreduce(&same, &all_same, 1, MPI_INT, MPI_LAND, comm);

    int *counts = NULL, *offsets = NULL;
    double *all = NULL;
    if (rank == 0) {
        counts = malloc(size * sizeof *counts);
        offsets = malloc(size * sizeof *offsets);
        all = malloc(3 * total * sizeof *all);
        for (int r = 0; r < size; ++r) {
            size_t a = total * (size_t)r / (size_t)size, b = total * (size_t)(r + 1) / (size_t)size;
            counts[r] = (int)(3 * (b - a));
            offsets[r] = (int)(3 * a);
        }
    }
    MPI_Gatherv(source, (int)(3 * n), MPI_DOUBLE, all, counts, offsets, MPI_DOUBLE, 0, comm);
    if (rank == 0) {
        printf("ranks %d\nthrust %.17g\ntorque %.17g\nct %.17g\ncollective %.17g\ndisk_area %.17g\nnormal_z %.17g\n"
               "disk_cells %llu\nsame_on_all_ranks %d\nbeta0 %.17g\ninflow %.17g\n",
               size, state.thrust, state.torque, state.ct, state.collective_deg, state.disk_area, state.normal[2],
               (unsigned long long)state.disk_cells_global, all_same, state.beta0_deg, state.inflow);
        printf("time_beta0 %.17g\ntime_beta1c %.17g\ntime_beta1s %.17g\ntime_ct %.17g\n", timed.beta0_deg,
               timed.beta1c_deg, timed.beta1s_deg, timed.ct);
        printf("faults_refused_on_all_ranks %d\nstate_same_on_all_ranks %d\n", faults_refused, same_state);
        printf("control_thrust %.17g\ncontrol_rpm %.17g\n", steered.thrust, steered.rpm);
        printf("line_mean_thrust %.17g\nline_source_z %.17g\n", line_mean_thrust, line_source_z);
        if (argc > 2) {
            FILE *f = fopen(argv[2], "w");
            for (size_t k = 0; f && k < 3 * total; ++k) fprintf(f, "%.17g\n", all[k]);
            if (f) fclose(f);
        }
        free(counts);
        free(offsets);
        free(all);
    }
    vbm_model_destroy(model);
    free(centres);
    free(volumes);
    free(velocity);
    free(source);
    MPI_Finalize();
    return 0;
}
