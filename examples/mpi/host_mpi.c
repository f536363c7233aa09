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
 *   mpicc -std=c99 -Iinclude examples/mpi/host_mpi.c -Ltarget/release -lvbm -o host_mpi
 *   mpirun -np 3 ./host_mpi examples/host_rotor.json sources.txt
 */
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>

#include "vbm.h"

enum { NX = 48, NY = 48, NZ = 4 };

static void sum_over_ranks(double *buf, size_t n, void *ctx) {
    MPI_Comm comm = *(MPI_Comm *)ctx;
    MPI_Allreduce(MPI_IN_PLACE, buf, (int)n, MPI_DOUBLE, MPI_SUM, comm);
}

static void check(int status, const char *what, int rank) {
    if (status != VBM_OK) {
        char message[2048];
        vbm_last_error_message(message, sizeof message);
        fprintf(stderr, "rank %d: %s failed with status %d: %s\n", rank, what, status, message);
        MPI_Abort(MPI_COMM_WORLD, 1);
    }
}

int main(int argc, char **argv) {
    MPI_Init(&argc, &argv);
    int rank, size;
    MPI_Comm comm = MPI_COMM_WORLD;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    const char *config = argc > 1 ? argv[1] : "examples/host_rotor.json";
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

    vbm_model *model = NULL;
    check(vbm_model_create_from_file(config, &model), "vbm_model_create_from_file", rank);
    check(vbm_model_set_allreduce(model, sum_over_ranks, &comm), "vbm_model_set_allreduce", rank);
    check(vbm_model_set_cells(model, registered, centres, volumes), "vbm_model_set_cells", rank);
    check(vbm_model_set_halo_cells(model, registered - n), "vbm_model_set_halo_cells", rank);
    for (int iteration = 0; iteration < 10; ++iteration)
        check(vbm_model_compute_sources(model, registered, velocity, NULL, source, NULL), "vbm_model_compute_sources",
              rank);
    vbm_rotor_state state;
    check(vbm_model_rotor_state_sized(model, 0, &state, sizeof state), "vbm_model_rotor_state_sized", rank);
    /* Time (docs/theory/time.md): the hub starts to pitch at 0.5 rad/s; 20 steps of 2 ms. Rank 0 prints
     * the flapping and CT after each step: the history must not depend on the ranks. */
    vbm_rotor_state timed;
    const double pitch_rate[3] = {0.0, 0.5, 0.0};
    check(vbm_model_set_rotor_rates(model, 0, pitch_rate), "vbm_model_set_rotor_rates", rank);
    for (int step = 1; step <= 20; ++step) {
        check(vbm_model_advance(model, 0.002), "vbm_model_advance", rank);
        check(vbm_model_compute_sources(model, registered, velocity, NULL, source, NULL), "vbm_model_compute_sources",
              rank);
        check(vbm_model_rotor_state_sized(model, 0, &timed, sizeof timed), "vbm_model_rotor_state_sized", rank);
        if (rank == 0)
            printf("history %d %.17g %.17g %.17g %.17g\n", step, timed.beta0_deg, timed.beta1c_deg, timed.beta1s_deg,
                   timed.ct);
    }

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
